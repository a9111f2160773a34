// SPDX-License-Identifier: Apache-2.0
// `pelletdem compare`: several cases (run here, or taken from their finished folders) or run
// folders, their indices side by side and the differences to the first.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "study/run_folder.hpp"

namespace pdem {

struct CompareOptions {
  std::filesystem::path out = "out/compare";  // cases run into out/<case stem>/; tables go here
  std::vector<std::string> sets;              // --set for every case run
  std::vector<std::string> keys;              // rows (response keys); empty: every index
  int jobs = 1, threads = 0;
  bool rerun = false;  // run cases even when a finished folder for them exists
};

// One column of the comparison: its label and its finished folder.
struct CompareColumn {
  std::string label;
  RunFolder folder;
};

// The tables (text: values side by side, then the differences to the first column, flagged where
// larger than the combined 95 % intervals of kpis.json's screen_ci95); `json` gets the same.
std::string compare_text(const std::vector<CompareColumn>& cols,
                         const std::vector<std::string>& keys, nlohmann::json* json,
                         std::string* csv);

// The whole command: inputs are case files (.toml) or run folders. Returns the exit code: 0, 1
// when a run failed, 2 for a mistake in a case.
int compare_command(const std::vector<std::string>& inputs, const CompareOptions& options);

}  // namespace pdem
