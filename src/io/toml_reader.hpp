// SPDX-License-Identifier: Apache-2.0
// Typed, checked access to one TOML table of a case: every key read is remembered, and finish()
// rejects the keys nobody asked for, naming the closest known one.
#pragma once

#include <toml++/toml.h>

#include <optional>
#include <set>
#include <string>

#include "core/vec3.hpp"
#include "io/case_error.hpp"

namespace pdem {

class TomlReader {
 public:
  TomlReader(const toml::table& t, std::string path, std::string file)
      : t_(t), path_(std::move(path)), file_(std::move(file)) {}

  bool has(const std::string& key) {
    known_.insert(key);
    return t_.contains(key);
  }
  const toml::node* node(const std::string& key) {
    known_.insert(key);
    return t_.get(key);
  }
  double number(const std::string& key);
  double number(const std::string& key, double fallback);
  // A number that must be > 0 (or >= 0 with allow_zero).
  double positive(const std::string& key, std::optional<double> fallback = {},
                  bool allow_zero = false);
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& fallback);
  bool boolean(const std::string& key, bool fallback);
  // A name that the outputs write into CSV cells and JSON keys: not empty, without commas,
  // quotes or control characters (the fallback, when the key is absent, is checked as well).
  std::string name(const std::string& key, std::optional<std::string> fallback = {});
  // A file inside the run's folder: a relative path without "..", no control characters.
  std::string file_name(const std::string& key, const std::string& fallback);
  Vec3 vec3(const std::string& key);
  Vec3 vec3(const std::string& key, const Vec3& fallback);
  std::uint64_t integer(const std::string& key, std::uint64_t fallback);
  const toml::table* table(const std::string& key);
  // Throws for a required table that is absent: naming a present near miss ([simulaton]) when
  // there is one, else saying it is missing.
  [[noreturn]] void missing_table(const std::string& key, const std::string& hint) const;
  const toml::array* array(const std::string& key);

  // Throw on the first key of the table that no accessor asked for.
  void finish() const;

  std::string key_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  int line_of(const std::string& key) const;
  int line() const { return static_cast<int>(t_.source().begin.line); }
  [[noreturn]] void fail(const std::string& key, const std::string& problem,
                         const std::string& hint = {}) const;
  const std::string& file() const { return file_; }

 private:
  const toml::node& require(const std::string& key);
  static std::string fmt_positive(bool allow_zero);
  const toml::table& t_;
  std::string path_;
  std::string file_;
  std::set<std::string> known_;
};

// File and line of a node (overrides from --set report their own pseudo-file).
std::string source_file(const toml::node& n, const std::string& fallback);

}  // namespace pdem
