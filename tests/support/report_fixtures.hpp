// SPDX-License-Identifier: Apache-2.0
// Synthetic run and study folders for the report tests: every file a real roller-screen run and
// a study write, with known, plausible content, made in a second without simulating anything.
#pragma once

#include <filesystem>
#include <string>

namespace pdem::test {

// A 0.3 m slice of a 1.8 m screen (12 undersize gaps of 8.8 mm, 3 of 14 mm, 3 of 18 mm, 15°)
// fed 130 t/h for 30 s: run.json with its screen block, classes.csv, streams.csv (nothing leaves
// for 3 s, then a ramp, then steady flows with noise), one particle frame and one wall frame
// (particles.pvd, walls.pvd, vtk/), then kpis.json and partition.csv from screen_kpis.
// `dir` is emptied first.
std::filesystem::path make_report_run(const std::filesystem::path& dir);

// A study of an unreplicated 2^4 design (undersize gap, roll speed, feed rate, inclination) with
// two responses, laid out as `doe run` leaves it: results.csv (std_order, run_order, factors,
// responses; runs/run_1/ holds a minimal run), analysis/onsize_tph/ (two-factor-interaction
// model, t tests) and analysis/fre/ (full model, Lenth) written by `<exe> doe analyze`,
// optimize/optimum.json as `doe optimize` writes it, and a compare.json of three screens as
// `doe compare` writes it. `dir` is emptied first. Throws std::runtime_error when doe analyze
// fails.
std::filesystem::path make_report_study(const std::filesystem::path& dir, const std::string& exe);

// A `pelletdem calibrate --out` folder: calibration.json with angle-of-repose rows under both
// parameter sets, one mill row (40 rpm, shoulder 330 deg, toe 150 deg), one compression row and
// one handling-bench row, each with the files its run folder leaves for the page
// (pile_profile.csv of a 27 deg cone, a particles.csv of a bed in the drum,
// force_deformation.csv of a Hertz curve, bench_profile.csv). `dir` is emptied first.
std::filesystem::path make_report_calibration(const std::filesystem::path& dir);

}  // namespace pdem::test
