// SPDX-License-Identifier: Apache-2.0
// The one error type for mistakes in a case: file, line, key and how to fix it.
#pragma once

#include <stdexcept>
#include <string>

namespace pdem {

class CaseError : public std::runtime_error {
 public:
  CaseError(std::string file, int line, std::string key, std::string problem, std::string hint = {})
      : std::runtime_error(format(file, line, key, problem, hint)),
        file_(std::move(file)),
        line_(line),
        key_(std::move(key)) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& problem, const std::string& hint);
  std::string file_;
  int line_ = 0;
  std::string key_;
};

}  // namespace pdem
