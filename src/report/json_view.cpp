// SPDX-License-Identifier: Apache-2.0
// Any JSON value as HTML, for files whose layout the report does not know in advance.
#include <algorithm>
#include <stdexcept>

#include "report/html.hpp"

namespace pdem::report {

namespace {

using Json = nlohmann::ordered_json;

bool scalar(const Json& j) {
  return !j.is_object() && !j.is_array();
}

bool scalar_list(const Json& j) {
  return j.is_array() && std::all_of(j.begin(), j.end(), scalar);
}

std::string scalar_html(const Json& j) {
  if (j.is_null()) return "–";
  if (j.is_boolean()) return j.get<bool>() ? "yes" : "no";
  if (j.is_number_integer() || j.is_number_unsigned()) return esc(j.dump());
  if (j.is_number()) return num(j.get<double>());
  return esc(j.get<std::string>());
}

// Union of the keys of the objects in `objects`, in order of first appearance.
template <class Range>
std::vector<std::string> key_union(const Range& objects) {
  std::vector<std::string> keys;
  for (const auto& o : objects)
    for (const auto& [k, v] : o.items())
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  return keys;
}

}  // namespace

std::string json_html(const nlohmann::json& j) {
  return json_html(Json::parse(j.dump()), 0);
}

std::optional<Json> read_ordered_json(const std::filesystem::path& path) {
  const auto text = read_text(path);
  if (!text) return std::nullopt;
  try {
    return Json::parse(*text);
  } catch (const Json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

std::string json_html(const Json& j, int depth) {
  if (scalar(j)) return scalar_html(j);
  if (depth > 6) return "<code>" + esc(j.dump()) + "</code>";
  if (scalar_list(j)) {
    std::string s;
    for (const auto& v : j) s += (s.empty() ? "" : ", ") + scalar_html(v);
    return j.empty() ? "–" : s;
  }
  if (j.is_array()) {
    if (std::all_of(j.begin(), j.end(), [](const auto& v) { return v.is_object(); })) {
      Table t;
      const auto keys = key_union(j);
      for (const auto& k : keys) t.header.push_back(esc(k));
      for (const auto& o : j) {
        std::vector<std::string> row;
        for (const auto& k : keys) row.push_back(o.contains(k) ? json_html(o[k], depth + 1) : "");
        t.rows.push_back(row);
      }
      for (const auto& k : keys)
        t.numeric.push_back(std::all_of(j.begin(), j.end(), [&k](const auto& o) {
          return !o.contains(k) || o[k].is_number() || o[k].is_null();
        }));
      return t.html();
    }
    std::string s = "<ol>";
    for (const auto& v : j) s += "<li>" + json_html(v, depth + 1) + "</li>";
    return s + "</ol>";
  }
  // An object of objects: side by side, one column per member.
  const bool side_by_side =
      j.size() >= 2 && std::all_of(j.begin(), j.end(), [](const auto& v) {
        return v.is_object() && std::all_of(v.begin(), v.end(), [](const auto& x) {
                 return scalar(x) || scalar_list(x);
               });
      });
  if (side_by_side) {
    std::vector<Json> members;
    Table t;
    t.header.push_back("");
    for (const auto& [k, v] : j.items()) {
      t.header.push_back(esc(k));
      members.push_back(v);
    }
    for (const auto& key : key_union(members)) {
      std::vector<std::string> row{"<b>" + esc(key) + "</b>"};
      for (const auto& m : members)
        row.push_back(m.contains(key) ? json_html(m[key], depth + 1) : "");
      t.rows.push_back(row);
    }
    t.numeric.assign(t.header.size(), true);
    t.numeric[0] = false;
    return t.html();
  }
  std::vector<std::pair<std::string, std::string>> items;
  for (const auto& [k, v] : j.items()) items.emplace_back(esc(k), json_html(v, depth + 1));
  return j.empty() ? "–" : facts(items);
}

}  // namespace pdem::report
