// SPDX-License-Identifier: Apache-2.0
#include "io/toml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

namespace pdem {
namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date/time";
  }
}

}  // namespace

std::string source_file(const toml::node& n, const std::string& fallback) {
  const auto& p = n.source().path;
  return p ? std::string(*p) : fallback;
}

int TomlReader::line_of(const std::string& key) const {
  const toml::node* n = t_.get(key);
  return n ? static_cast<int>(n->source().begin.line) : line();
}

void TomlReader::fail(const std::string& key, const std::string& problem,
                      const std::string& hint) const {
  const toml::node* n = key.empty() ? nullptr : t_.get(key);
  const std::string f = n ? source_file(*n, file_) : source_file(t_, file_);
  throw CaseError(f, key.empty() ? line() : line_of(key), key.empty() ? path_ : key_path(key),
                  problem, hint);
}

const toml::node& TomlReader::require(const std::string& key) {
  const toml::node* n = node(key);
  if (n) return *n;
  // A near miss among the keys present is the likely cause: point at it.
  for (auto&& [k, v] : t_) {
    const std::string present(k.str());
    if (!known_.count(present) && edit_distance(present, key) <= 2)
      throw CaseError(source_file(v, file_), static_cast<int>(k.source().begin.line),
                      key_path(present), "unknown key", "did you mean '" + key + "'?");
  }
  fail("", "missing key '" + key + "'", "add `" + key + " = ...` to [" + path_ + "]");
}

double TomlReader::number(const std::string& key) {
  const toml::node& n = require(key);
  if (auto v = n.value<double>(); v && n.is_number()) {
    if (!std::isfinite(*v)) fail(key, "must be a finite number");
    return *v;
  }
  fail(key, std::string("must be a number, found ") + type_name(n));
}

double TomlReader::number(const std::string& key, double fallback) {
  return has(key) ? number(key) : fallback;
}

double TomlReader::positive(const std::string& key, std::optional<double> fallback,
                            bool allow_zero) {
  if (!has(key) && fallback) return *fallback;
  const double v = number(key);
  if (v < 0.0 || (!allow_zero && v == 0.0)) fail(key, fmt_positive(allow_zero));
  return v;
}

std::string TomlReader::fmt_positive(bool allow_zero) {
  return allow_zero ? "must be zero or positive" : "must be positive";
}

std::string TomlReader::string(const std::string& key) {
  const toml::node& n = require(key);
  if (auto v = n.value<std::string>(); v && n.is_string()) return *v;
  fail(key, std::string("must be a string, found ") + type_name(n));
}

std::string TomlReader::string(const std::string& key, const std::string& fallback) {
  return has(key) ? string(key) : fallback;
}

std::string TomlReader::name(const std::string& key, std::optional<std::string> fallback) {
  const std::string v = (!has(key) && fallback) ? *fallback : string(key);
  if (v.empty()) fail(key, "must not be empty");
  for (const char ch : v)
    if (ch == ',' || ch == '"' || static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
      fail(key, fmt::format("\"{}\" cannot name anything: the output tables would split it", v),
           "use letters, digits, spaces, '-', '_' or '.'");
  return v;
}

std::string TomlReader::file_name(const std::string& key, const std::string& fallback) {
  const std::string v = string(key, fallback);
  if (v.empty()) return v;
  bool control = false;
  for (const char ch : v) control = control || static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f;
  const std::filesystem::path p(v);
  bool up = false;
  for (const auto& part : p) up = up || part == "..";
  if (p.is_absolute() || up || control || !p.has_filename())
    fail(key, fmt::format("\"{}\" is not a file inside the run's folder", v),
         "give a relative name such as \"particles.csv\" (folders below the run's are made)");
  return p.lexically_normal().string();
}

bool TomlReader::boolean(const std::string& key, bool fallback) {
  if (!has(key)) return fallback;
  const toml::node& n = require(key);
  if (n.is_boolean()) return *n.value<bool>();
  fail(key, std::string("must be true or false, found ") + type_name(n));
}

std::uint64_t TomlReader::integer(const std::string& key, std::uint64_t fallback) {
  if (!has(key)) return fallback;
  const toml::node& n = require(key);
  if (n.is_integer() && *n.value<std::int64_t>() >= 0)
    return static_cast<std::uint64_t>(*n.value<std::int64_t>());
  fail(key, "must be a non-negative integer");
}

Vec3 TomlReader::vec3(const std::string& key) {
  const toml::node& n = require(key);
  const toml::array* a = n.as_array();
  if (!a || a->size() != 3) fail(key, "must be an array of three numbers", "write it as [x, y, z]");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    const toml::node& e = *a->get(static_cast<std::size_t>(i));
    if (!e.is_number()) fail(key, "must be an array of three numbers", "write it as [x, y, z]");
    v[i] = *e.value<double>();
    if (!std::isfinite(v[i]))
      fail(key, fmt::format("must be three finite numbers; component {} is {}", i, v[i]));
  }
  return v;
}

Vec3 TomlReader::vec3(const std::string& key, const Vec3& fallback) {
  return has(key) ? vec3(key) : fallback;
}

const toml::table* TomlReader::table(const std::string& key) {
  const toml::node* n = node(key);
  if (!n) return nullptr;
  if (!n->is_table()) fail(key, std::string("must be a table, found ") + type_name(*n));
  return n->as_table();
}

void TomlReader::missing_table(const std::string& key, const std::string& hint) const {
  for (auto&& [k, v] : t_) {
    const std::string present(k.str());
    if (!known_.count(present) && edit_distance(present, key) <= 2)
      throw CaseError(source_file(v, file_), static_cast<int>(k.source().begin.line),
                      key_path(present), "unknown table [" + key_path(present) + "]",
                      "did you mean [" + key_path(key) + "]?");
  }
  fail("", "missing [" + key_path(key) + "] table", hint);
}

const toml::array* TomlReader::array(const std::string& key) {
  const toml::node* n = node(key);
  if (!n) return nullptr;
  if (!n->is_array())
    fail(key, std::string("must be an array of tables ([[") + key + "]]), found " + type_name(*n));
  return n->as_array();
}

void TomlReader::finish() const {
  for (auto&& [k, v] : t_) {
    const std::string key(k.str());
    if (known_.count(key)) continue;
    std::string best;
    std::size_t best_d = 4;
    for (const auto& cand : known_) {
      const std::size_t d = edit_distance(key, cand);
      if (d < best_d) best_d = d, best = cand;
    }
    std::string hint = best.empty() ? "" : "did you mean '" + best + "'?";
    if (best.empty() && !known_.empty()) {
      hint = "known keys here:";
      for (const auto& cand : known_) hint += " " + cand;
    }
    throw CaseError(source_file(v, file_), static_cast<int>(k.source().begin.line), key_path(key),
                    "unknown key", hint);
  }
}

}  // namespace pdem
