// SPDX-License-Identifier: Apache-2.0
#include "io/case_error.hpp"

#include <fmt/format.h>

namespace pdem {

std::string CaseError::format(const std::string& file, int line, const std::string& key,
                              const std::string& problem, const std::string& hint) {
  std::string s = line > 0 ? fmt::format("{}:{}: ", file, line) : fmt::format("{}: ", file);
  if (!key.empty()) s += fmt::format("'{}': ", key);
  s += problem;
  if (!hint.empty()) s += fmt::format("\n  hint: {}", hint);
  return s;
}

}  // namespace pdem
