// SPDX-License-Identifier: Apache-2.0
#include "study/run_folder.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "machines/screen_info.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;  // a file cut short: the run did not finish writing it
  }
}

std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

const nlohmann::json* walk(const nlohmann::json& root, const std::string& path) {
  const nlohmann::json* n = &root;
  for (const auto& seg : split(path)) {
    if (n->is_object()) {
      const auto it = n->find(seg);
      if (it == n->end()) return nullptr;
      n = &*it;
    } else if (n->is_array()) {
      char* end = nullptr;
      const long i = std::strtol(seg.c_str(), &end, 10);
      if (seg.empty() || *end != '\0' || i < 0 || static_cast<std::size_t>(i) >= n->size())
        return nullptr;
      n = &(*n)[static_cast<std::size_t>(i)];
    } else {
      return nullptr;
    }
  }
  return n;
}

std::string key_list(const nlohmann::json& obj) {
  std::string s;
  if (!obj.is_object()) return s;
  for (auto it = obj.begin(); it != obj.end(); ++it) s += (s.empty() ? "" : ", ") + it.key();
  return s;
}

}  // namespace

bool RunFolder::complete() const {
  if (!run.is_object() || run.value("status", "") != "complete") return false;
  return !run.contains("screen") || kpis.is_object();
}

RunFolder read_run_folder(const fs::path& dir) {
  RunFolder f;
  f.dir = dir;
  f.run = read_json(dir / "run.json");
  f.kpis = read_json(dir / "kpis.json");
  return f;
}

std::optional<double> response_value(const RunFolder& f, const std::string& key) {
  const nlohmann::json* v = nullptr;
  std::string where;
  if (key.rfind("run:", 0) == 0) {
    if (!f.run.is_object()) throw std::runtime_error((f.dir / "run.json").string() + ": missing");
    v = walk(f.run, key.substr(4));
    where = (f.dir / "run.json").string();
    if (!v)
      throw std::runtime_error(fmt::format("{}: no key '{}' (top-level keys: {})", where,
                                           key.substr(4), key_list(f.run)));
  } else {
    where = (f.dir / "kpis.json").string();
    if (!f.kpis.is_object())
      throw std::runtime_error(where + ": missing (response '" + key +
                               "' reads kpis.json; use \"run:KEY\" for run.json)");
    if (key.find('.') == std::string::npos && f.kpis.contains("screen") &&
        f.kpis["screen"].contains(key))
      v = &f.kpis["screen"][key];
    else
      v = walk(f.kpis, key);
    if (!v)
      throw std::runtime_error(fmt::format(
          "{}: no key '{}' (indices: {}; other blocks: {})", where, key,
          f.kpis.contains("screen") ? key_list(f.kpis["screen"]) : "", key_list(f.kpis)));
  }
  if (v->is_null()) return std::nullopt;
  if (v->is_boolean()) return v->get<bool>() ? 1.0 : 0.0;
  if (v->is_number()) return v->get<double>();
  throw std::runtime_error(fmt::format("{}: '{}' is not a number", where, key));
}

std::vector<std::string> screen_index_keys(const RunFolder& f) {
  std::vector<std::string> keys;
  if (!f.kpis.is_object() || !f.kpis.contains("screen")) return keys;
  const auto& s = f.kpis["screen"];
  for (const char* k : k_screen_index_keys)
    if (s.contains(k)) keys.push_back(k);
  for (auto it = s.begin(); it != s.end(); ++it)
    if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) keys.push_back(it.key());
  return keys;
}

std::vector<std::string> run_json_keys(const RunFolder& f) {
  static const char* const keys[] = {"steps",
                                     "dt",
                                     "rayleigh_time",
                                     "simulated_time",
                                     "particles",
                                     "particle_steps",
                                     "balance.inserted",
                                     "balance.lost",
                                     "balance.inserted_kg",
                                     "wall_seconds"};
  std::vector<std::string> out;
  for (const char* k : keys)
    if (const auto* v = walk(f.run, k); v && v->is_number()) out.push_back(std::string("run:") + k);
  return out;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  write_file_atomic(p, text);
}

}  // namespace pdem
