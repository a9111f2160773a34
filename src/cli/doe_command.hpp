// SPDX-License-Identifier: Apache-2.0
// The `pelletdem doe` subcommands (doe analyze: factorial analysis of a results table).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

namespace pdem {

// Holds the parsed options; must outlive the parse (CLI11 writes into it).
class DoeCommands {
 public:
  virtual ~DoeCommands() = default;
  virtual bool parsed() const = 0;
  // Runs what was parsed: 0 on success, 2 for a mistake in the input or request, 1 otherwise.
  virtual int run() const = 0;
};

std::unique_ptr<DoeCommands> add_doe_commands(CLI::App& app);

}  // namespace pdem
