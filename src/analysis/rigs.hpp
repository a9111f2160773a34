// SPDX-License-Identifier: Apache-2.0
// The calibration rigs measured from their run folders (cases/calibration/<rig>.toml run by
// `pelletdem calibrate`): each rig's quantities as calibration_targets.csv names them, with the
// laboratory's value beside them.
#pragma once

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "io/case_file.hpp"

namespace pdem {

// One row of the comparison, as calibration_targets.csv names the test and quantity.
struct RigResult {
  std::string test, quantity, model, unit;
  double simulated = NAN, spread = NAN, target = NAN;
  double wall_s = 0.0;
  std::string note;
  nlohmann::json extra = nlohmann::json::object();  // rig-specific columns (the mill's angles)
};

// calibration_targets.csv: (test, quantity) -> (target, unit).
using Targets = std::map<std::pair<std::string, std::string>, std::pair<double, std::string>>;
Targets read_targets(const std::filesystem::path& file);

// The laboratory's value of a rig row, NaN where it gave none.
double target_of(const Targets& targets, const std::string& test, const std::string& quantity);

// Each rig's rows from its run folder `dir`, run with the parameter set `model` (the case `c`
// it ran, `wall` its wall seconds).

// The still pile's flanks over eight azimuths (both sides of every diameter), fitted between
// 30 % and 80 % of its height; the spread is the sectors' standard deviation. Rest: the median
// pellet speed in the last particle table, which must be far below a pellet's size per second.
RigResult measure_angle_of_repose(const std::filesystem::path& dir, const std::string& model,
                                  const Case& c, const Targets& targets, double wall);

// The bench's pile and flow (handling_bench.toml). The bulkhead is the rig's first rectangle;
// its lower edge (x_e, z_e) is where the flow leaves it. The pile: the pellets below that edge
// in the last particle table, in three bands across the flow (each 60 mm, the bulkhead's width
// split in three), its height in 20 mm bins along the flow the highest sphere top of the bin;
// per band the peak, and a line fitted to each flank's bins between 30 % and 80 % of the peak's
// height (upstream: towards the bulkhead). Mean and spread over the bands. The flow angle: the
// direction below horizontal of every pellet moving faster than 0.1 m/s within 30 mm past the
// edge (and at most 50 mm below it) in every particle table; mean and spread over them.
std::vector<RigResult> measure_handling_bench(const std::filesystem::path& dir,
                                              const std::string& model, const Case& c,
                                              const Targets& targets, double wall);

// The upper platen (the rig's first mesh) closes on the pellet (its first particle) resting on
// the lower one (the second mesh): its load F from the mesh force table, the total deformation
// alpha = d - gap from the platens' poses. E* = 3F/(d^1/2 alpha^3/2) (the laboratory's formula;
// Hertz for a sphere between two platens gives E* = 1/((1 - nu^2)/E + (1 - nu_p^2)/E_p)) by
// least squares over the rows carrying at least 10 % of the largest load, where the pellet's
// weight (on the lower contact only) shifts alpha by under 1 %. The spread: the standard
// deviation of the row-by-row values over the same rows. force_deformation.csv: every row with
// the fitted Hertz curve.
RigResult measure_compression(const std::filesystem::path& dir, const std::string& model,
                              const Case& c, const Targets& targets, double wall);

// Each free pellet's centre over time: released 1 m above its surface, its rebound the height
// it regains above where it touched; e = sqrt(rebound / drop) per pellet, the mean and spread
// over the sizes per surface (drop.toml: the surface by lane of x). One that never leaves the
// surface again (JKR can hold a slow pellet) counts as e = 0 and is named in the note.
std::vector<RigResult> measure_drop(const std::filesystem::path& dir, const std::string& model,
                                    const Targets& targets, double wall);

// The drum's cross-section (its axis along x through the origin), in every particle table
// from 3 s on (the drum turns from 1 s): angles from the top, in the direction the drum turns.
// A pellet is in flight when its force is its weight alone (it touches nothing). The bed is
// the rest: its dynamic angle the inclination of its cross-section's principal axis; its toe
// and shoulder the ends of the arc of pellets touching the mantle (the arc's complement is the
// largest empty gap between them). Mean over the tables (angles as circular means), the spread
// the tables' standard deviation. Regime: cataracting when at least 1 % of the pellets are in
// flight; slumping when the bed's centroid swings by more than 10 degrees from table to table
// (it rides up as a lump and falls back); slipping when the bed's surface stays within 10
// degrees of level (the wall slides under it); rolling otherwise.
RigResult measure_mill(const std::filesystem::path& dir, const std::string& model, double rpm,
                       const Case& c, const Targets& targets, double wall);

}  // namespace pdem
