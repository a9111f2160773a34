// SPDX-License-Identifier: Apache-2.0
// Command-line checks with messages a user reads at a glance.
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace pdem::cli {

// A number above zero ("--threads 0: must be a positive number").
inline const CLI::Validator positive(
    [](std::string& v) -> std::string {
      try {
        std::size_t used = 0;
        const double x = std::stod(v, &used);
        if (used == v.size() && std::isfinite(x) && x > 0.0) return {};
      } catch (const std::exception&) {
      }
      return fmt::format("must be a positive number, not {}", v);
    },
    "POSITIVE");

// Parses the command line: 0 and the help text for --help and --version, exit status 2 and one
// line naming the mistake for any other error, -1 to go on.
inline int parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(
        stderr, "error: {}\n  hint: pelletdem {}--help lists the options\n", e.what(),
        app.get_subcommands().empty() ? "" : app.get_subcommands().front()->get_name() + " ");
    return 2;
  }
  return -1;
}

}  // namespace pdem::cli
