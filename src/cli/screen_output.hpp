// SPDX-License-Identifier: Apache-2.0
// What the command line prints about roller screens: the built screen and its indices.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/model.hpp"
#include "machines/screen_info.hpp"

namespace pdem {

void print_screen_summary(const Model& m, const ScreenInfo& screen);

// Compute the indices of a finished screen run folder (kpis.json, partition.csv) and print them.
// Returns 0, or 1 when the run never reached steady state (the indices are still written).
int report_screen_kpis(const std::filesystem::path& run_dir);

}  // namespace pdem
