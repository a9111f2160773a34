// SPDX-License-Identifier: Apache-2.0
// The study subcommands: `doe plan`, `doe run`, `doe collect` (under the `doe` subcommand that
// add_doe_commands made), `optimize` and `compare`.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

namespace pdem {

// Holds the parsed options; must outlive the parse (CLI11 writes into it).
class StudyCommands {
 public:
  virtual ~StudyCommands() = default;
  virtual bool parsed() const = 0;
  // Runs what was parsed: 0 on success, 2 for a mistake in a study or case file or the request,
  // 1 when a run failed or is missing, 130 when stopped by a signal.
  virtual int run() const = 0;
};

// Call after add_doe_commands(app).
std::unique_ptr<StudyCommands> add_study_commands(CLI::App& app);

}  // namespace pdem
