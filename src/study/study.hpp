// SPDX-License-Identifier: Apache-2.0
// A study file (TOML): a base case, factors that are case keys, a design and the responses; and
// the runs it plans, each a base case with `--set` overrides in its own folder.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "analysis/doe.hpp"
#include "study/design.hpp"

namespace pdem {

struct StudyFactor {
  std::string name;            // results.csv column, e.g. "gap_mm"
  std::string key;             // case key, e.g. "screen.sections.undersize.gap_mm"
  std::vector<double> levels;  // low, high (or every level of a general design), ascending
  char letter = 'A';
  double low() const { return levels.front(); }
  double high() const { return levels.back(); }
};

// A response: `key` is a path in the run's kpis.json ("global_screening_efficiency" alone means
// kpis.json's "screen" block; "partition.undersize_d50_mm", "sector.onsize_tph" are paths), or
// "run:PATH" for run.json ("run:balance.lost", "run:dt") for cases without a screen.
struct StudyResponse {
  std::string name;  // results.csv column (default: the key, '.' and ':' as '_')
  std::string key;
};

struct Study {
  std::filesystem::path file;       // the study file
  std::string name;                 // [study] name, default the file's stem
  std::filesystem::path base_case;  // resolved (relative to the study file)
  std::filesystem::path dir;        // STUDY_DIR: [study] out, default out/<name>
  std::vector<StudyFactor> factors;
  std::vector<StudyResponse> responses;
  DesignSpec spec;
  Design design;
  std::optional<double> duration_s;  // overrides simulation.duration
  std::vector<std::string> sets;     // [study] set, then the command line's --set
  bool analyze = false;              // run `doe analyze` for every response after `doe run`
  DoeOptions analysis;               // [analysis]: terms, max_order, reduce, alpha, hierarchy
};

// Reads and checks a study file; `cli_sets` are appended to its `set`, `out` (when not empty)
// replaces its folder. Throws CaseError (file, line, key, hint) for mistakes.
Study load_study(const std::filesystem::path& file, const std::vector<std::string>& cli_sets = {},
                 const std::string& out = {});

// One run of the study.
struct StudyRun {
  int std_order = 0, run_order = 0, replicate = 1;
  bool centre = false;
  std::vector<double> values;          // factor levels in the factors' units
  std::vector<std::string> overrides;  // every --set the run gets: the study's, then the factors'
  std::filesystem::path dir;           // STUDY_DIR/runs/run_<std order>
};

std::vector<StudyRun> plan_runs(const Study& s);  // in standard order
std::string format_level(double v);               // shortest text that reads back to v

// design.csv: std_order, run_order, replicate, centre_point, then one column per factor (levels)
// and one per factor letter (coded).
std::string design_csv(const Study& s, const std::vector<StudyRun>& runs);
// What `doe plan` prints: the design, the factors, the alias structure, the runs in run order.
std::string design_text(const Study& s, const std::vector<StudyRun>& runs);

}  // namespace pdem
