// SPDX-License-Identifier: Apache-2.0
// Running a loaded case to its end: outputs, progress line, run.json, checkpoints, clean stop on
// a signal, resumption.
#pragma once

#include <string>

#include "io/case_file.hpp"

namespace pdem {

struct RunOptions {
  std::string out_dir;  // created if missing
  int threads = 0;      // 0: OpenMP default
  bool quiet = false;   // no progress line
  // Go on from the newest valid checkpoint in out_dir (io/checkpoint.hpp) instead of the start.
  bool resume = false;
  // Start from another run's checkpoint (io/checkpoint.hpp, import_checkpoint()), not from the
  // case's own start.
  std::string from_checkpoint;
  // Written as screen.svg in the output folder before the run starts, unless empty (the command
  // line passes the screen as built, drawn: report/screen_drawing.hpp).
  std::string screen_svg;
};

struct RunSummary {
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double particle_steps = 0.0;
  bool interrupted = false;
  bool resumed = false;                // it went on from a checkpoint
  int checkpoints = 0;                 // written by this session
  double checkpoint_seconds = 0.0;     // spent writing them
  std::uint64_t checkpoint_bytes = 0;  // size of the last
  double resumed_from = 0.0;           // s, the checkpoint's time
  std::string resumed_checkpoint;      // its file, relative to the output folder
};

RunSummary run_case(const Case& c, const RunOptions& opt);

}  // namespace pdem
