// SPDX-License-Identifier: Apache-2.0
// `pelletdem bed`: a packed bed read layer by layer (analysis/bed.hpp) from any particle table
// with x, y, z and radius columns.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

namespace pdem {

class BedCommand {
 public:
  virtual ~BedCommand() = default;
  virtual bool parsed() const = 0;
  // Writes DIR/bed.json and DIR/bed_profile.csv: 0 done, 2 for a mistake in the request or the
  // table, 1 otherwise.
  virtual int run() const = 0;
};

std::unique_ptr<BedCommand> add_bed_command(CLI::App& app);

}  // namespace pdem
