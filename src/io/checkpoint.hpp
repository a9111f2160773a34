// SPDX-License-Identifier: Apache-2.0
// Checkpoints: the complete State of a run plus the runner's own counters, in one binary file
// with a checksum, written atomically into <out>/checkpoints/; a run resumed from one goes on
// with the same bits as if it had never stopped.
//
// File layout (little-endian, as the machine writes it): the magic "PDEMCKPT", a format number,
// the pelletdem version, the model, geometry and contact-law fingerprints, the case hash, the
// material names, the time and step, the State's fields, the factories and sinks (with their
// counts), the runner's counters, and last the FNV-1a 64 checksum of every byte before it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/state.hpp"
#include "io/case_file.hpp"

namespace pdem {

// What the runner keeps besides the State, to go on writing its outputs as if it had never
// stopped.
struct RunCounters {
  std::int64_t steps = 0;  // steps of this run (all sessions)
  double particle_steps = 0.0;
  double wall_seconds = 0.0;       // all sessions together
  std::int64_t particles_out = 0;  // index of the next particle-table output
  double next_vtk = 0.0;           // s
  std::int64_t mesh_out = 0;       // index of the next mesh-force row time
  double next_streams = 0.0;       // s, end of the current streams bin
  double next_checkpoint = 0.0;    // s
  std::string mesh_rows;           // mesh-force table so far
  std::string performance;         // performance.csv so far
  std::int64_t performance_steps = -1;
  std::uint64_t particles_csv_bytes = 0;  // length of the particle table
  // Where the run started when it started from another run's checkpoint (--from-checkpoint):
  // that file and its time (s); empty and 0 otherwise.
  std::string started_checkpoint;
  double started_from = 0.0;
  std::vector<std::pair<double, std::string>> vtk_particles, vtk_walls;  // ParaView frames
};

// A digest of everything in the Model that decides the run's trajectory (materials,
// interactions, walls and their motion, meshes, factories, sinks, domain, time step, initial
// particles), but not its duration or its outputs: a checkpoint resumes only into the same model,
// possibly run longer.
std::string model_fingerprint(const Case& c);

// A digest of the model's geometry alone: the walls' shapes and poses over time (a faceted
// roll's speed, a mesh's motion), the domain and its periodic axes; not materials, interactions,
// factories, sinks, time step or the speed of a round roll. A run may start from the checkpoint of
// another whose geometry is this one's (--from-checkpoint).
std::string geometry_fingerprint(const Model& m);

// The checkpoints of a run folder, newest first.
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& out_dir);

// Write a checkpoint of (s, rc) into out_dir/checkpoints/ (temporary file, fsync, rename) and
// keep only the newest `keep` of them. Throws std::runtime_error when it cannot be written; the
// older checkpoints are then left as they were. Returns the file.
std::filesystem::path write_checkpoint(const std::filesystem::path& out_dir, const Case& c,
                                       const State& s, const RunCounters& rc, int keep);

struct LoadedCheckpoint {
  State state;
  RunCounters counters;
  std::filesystem::path file;
  std::vector<std::string> skipped;  // the newer files that were not valid, and why
};

// The newest valid checkpoint of out_dir for case c. A truncated or corrupted file (checksum) is
// skipped for the one before it; one from another model or pelletdem version is refused
// (std::runtime_error naming the file and the difference). nullopt when there is none.
std::optional<LoadedCheckpoint> load_checkpoint(const std::filesystem::path& out_dir,
                                                const Case& c);

// Another run's checkpoint `file` as the start of case c (--from-checkpoint: a filled bed reused,
// as a designed experiment's runs are, or a run gone wrong restarted with corrected settings).
// The geometry (geometry_fingerprint()) and the material names must be the checkpoint's; the
// particles keep their places, velocities, spins and contacts and get this case's masses; the
// contacts keep their memory where the contact law is the checkpoint's; the sinks start empty, the
// factories owe their rate from the checkpoint's time, which the run starts at (on this case's
// time step) and goes on from to its duration. Throws std::runtime_error with the difference.
LoadedCheckpoint import_checkpoint(const std::filesystem::path& file, const Case& c);

}  // namespace pdem
