// SPDX-License-Identifier: Apache-2.0
// Reading a case file (TOML) into a validated Model and the initial particles.
#pragma once

#include <string>
#include <vector>

#include "core/model.hpp"
#include "core/step.hpp"
#include "machines/screen_info.hpp"

namespace pdem {

struct Case {
  Model model;
  std::vector<ParticleInit> particles;  // initial particles, in case order (ids 0, 1, ...)
  std::string hash;                     // FNV-1a 64 of the file bytes and the overrides, hex
  std::vector<std::string> warnings;    // non-fatal findings (e.g. a large time step)
  double rayleigh_time = 0.0;           // s, of the smallest particle
  // What set dt: "given", "rayleigh" (25 % of rayleigh_time) or "jkr_dashpots" (the limit a
  // cohesive bed's dashpots need, below that: docs/physics.md, "Time step").
  std::string dt_rule;
  // What the roller-screen builder made (present: false without a [screen]): the decks, the
  // sections, the streams, the car, for the sensors, the outputs and the analysis.
  ScreenInfo screen;
};

// Bytes one particle costs at most while a run holds it: the engine's arrays with its contacts
// (run.json engine_bytes over particles: 1.00 kB on the quickstart screen, 1.01 kB on the full
// screen at 123 000 pellets) and its record once a sink takes it (56 B).
inline constexpr double k_bytes_per_particle = 1.1e3;
// Bytes of a checkpoint per particle (0.52 kB on the full screen at 100 000 pellets, 0.62 on the
// quickstart one).
inline constexpr double k_checkpoint_bytes_per_particle = 0.65e3;

// This machine's memory (bytes; 0 when unknown).
double physical_memory_bytes();

// What a run of the case may hold at once: the particles it places plus all its factories insert
// over the run, or as many as fill the domain at random close packing (64 %) if fewer.
struct MemoryEstimate {
  double particles = 0.0;
  double bytes = 0.0;             // k_bytes_per_particle each
  double checkpoint_bytes = 0.0;  // one checkpoint at that many particles
};
MemoryEstimate memory_estimate(const Case& c);

// Parse, apply `--set key.path=value` overrides, validate. Throws CaseError on any mistake.
Case load_case(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace pdem
