// SPDX-License-Identifier: Apache-2.0
// Running a study: every run a child `pelletdem run` in STUDY_DIR/runs/run_<std order>/, N at a
// time (and over MPI ranks), resuming a stopped study; results.csv; the analysis of each response.
#pragma once

#include <string>
#include <vector>

#include "study/cluster.hpp"
#include "study/study.hpp"

namespace pdem {

// Writes STUDY_DIR/design.csv and STUDY_DIR/design.txt; returns design_text().
std::string write_plan(const Study& s, const std::vector<StudyRun>& runs);

// Loads the base case with each run's overrides: the hash its run.json will carry, and whether it
// is a screen. Throws CaseError (prefixed with the run) for a case the overrides break.
struct CheckedRun {
  std::string hash;
  bool screen = false;
};
std::vector<CheckedRun> check_runs(const Study& s, const std::vector<StudyRun>& runs);

enum class FolderState {
  absent,    // never started
  finished,  // run.json "complete" for this very case (hash), kpis.json there for a screen
  partial,   // started but not finished: resumed from its checkpoint (resumable()), else redone
  changed,   // finished, but for other settings (the study or its base changed): redone
};
FolderState folder_state(const StudyRun& r, const CheckedRun& c);
// A half-finished folder that `doe run` resumes (run --resume) instead of starting afresh: its
// run.json is of this very case (hash) and it holds a checkpoint.
bool resumable(const StudyRun& r, const CheckedRun& c);

struct RunRequest {
  int jobs = 1;           // children at once on this machine (per rank under MPI)
  int threads = 0;        // per child; 0: the cores this process may use / jobs
  std::vector<int> only;  // std orders to run; empty: all
  bool analyze = false;   // after collecting, `doe analyze` every response
};

// The whole of `doe run`: 0 when every run of the study is finished and collected, 1 when a run
// failed or is missing, 130 when stopped by a signal (finished runs stay; the next run resumes).
int run_study(const Study& s, const RunRequest& req, Cluster& cluster);

// results.csv from the finished runs, a plain CSV with one row each in standard order: std_order,
// run_order, the factors by name, the responses (empty where an index is undefined). Runs whose
// folder is not finished, or ran other factor levels, are left out and listed in `missing`.
struct Collected {
  int rows = 0;
  std::vector<int> missing;
};
Collected collect_results(const Study& s, const std::vector<StudyRun>& runs);

// `doe analyze` of results.csv for every response into STUDY_DIR/analysis/<response>/; one line
// per response on stdout. Returns the number of responses that could not be analysed.
int analyze_results(const Study& s);

// "3,7,10-12" -> {3, 7, 10, 11, 12}; throws std::invalid_argument.
std::vector<int> parse_run_list(const std::string& text);

}  // namespace pdem
