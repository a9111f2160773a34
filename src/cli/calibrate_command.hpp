// SPDX-License-Identifier: Apache-2.0
// `pelletdem calibrate`: the source's laboratory calibration tests run as rigs with the
// calibrated parameters, each under both of its parameter sets, against the laboratory's values.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>

namespace pdem {

class CalibrateCommand {
 public:
  virtual ~CalibrateCommand() = default;
  virtual bool parsed() const = 0;
  // Runs the rigs: 0 done, 2 for a mistake in the request or a rig's case, 1 otherwise.
  virtual int run() const = 0;
};

std::unique_ptr<CalibrateCommand> add_calibrate_command(CLI::App& app);

}  // namespace pdem
