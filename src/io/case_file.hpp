// SPDX-License-Identifier: Apache-2.0
// Reading a case file (TOML) into a validated Model and the initial particles.
#pragma once

#include <string>
#include <vector>

#include "core/model.hpp"
#include "core/step.hpp"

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
};

// Parse, apply `--set key.path=value` overrides, validate. Throws CaseError on any mistake.
Case load_case(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace pdem
