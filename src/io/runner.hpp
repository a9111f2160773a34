// SPDX-License-Identifier: Apache-2.0
// Running a loaded case to its end: outputs, progress line, run.json, clean stop on a signal.
#pragma once

#include <string>

#include "io/case_file.hpp"

namespace pdem {

struct RunOptions {
  std::string out_dir;  // created if missing
  int threads = 0;      // 0: OpenMP default
  bool quiet = false;   // no progress line
};

struct RunSummary {
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double particle_steps = 0.0;
  bool interrupted = false;
};

RunSummary run_case(const Case& c, const RunOptions& opt);

}  // namespace pdem
