// SPDX-License-Identifier: Apache-2.0
// Command-line checks with messages a user reads at a glance, and the one way every command turns
// an exception into its exit status.
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <stdexcept>
#include <string>

#include "analysis/doe.hpp"
#include "io/case_error.hpp"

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

// Runs a command's body and returns its status; what it throws becomes one "error: ..." line on
// stderr and the status of the exit-code table (docs/case-file.md): 2 for a mistake in the input
// (a case, study or results table, a value: CaseError, DoeError, std::invalid_argument, or
// anything at all when `all_input`, for a body that only reads what it was given), 1 for a
// failure while running.
template <class Body>
int guarded(Body&& body, bool all_input = false) {
  try {
    return body();
  } catch (const CaseError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const DoeError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return all_input ? 2 : 1;
  }
}

}  // namespace pdem::cli
