// SPDX-License-Identifier: Apache-2.0
// Screening indices, partition curves and the steady window of a roller-screen run, computed
// from its saved outputs (run.json, streams.csv, classes.csv), never from the simulation itself.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace pdem {

// Read the run folder, write kpis.json and partition.csv into it, return kpis.json's content.
// A run that never reached steady state still gets indices (over its last half), with
// "window": {"steady": false, ...} and a message in `warning`.
nlohmann::json screen_kpis(const std::filesystem::path& run_dir, std::string* warning = nullptr);

// d at which an increasing partition curve crosses `level`, by linear interpolation in log d
// between the first pair of points that brackets it; NaN when it never does.
double cut_size(const std::vector<double>& d, const std::vector<double>& curve, double level);

}  // namespace pdem
