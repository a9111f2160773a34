// SPDX-License-Identifier: Apache-2.0
#include "study/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "analysis/screen_kpis.hpp"
#include "io/case_error.hpp"
#include "io/case_file.hpp"
#include "study/launcher.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

std::optional<double> value_or_null(const RunFolder& f, const std::string& key) {
  try {
    return response_value(f, key);
  } catch (const std::exception&) {
    return std::nullopt;  // an index one of the runs does not have (an extra on-size chute)
  }
}

std::optional<double> ci95(const RunFolder& f, const std::string& key) {
  if (key.find_first_of(".:") != std::string::npos || !f.kpis.is_object()) return std::nullopt;
  const auto it = f.kpis.find("screen_ci95");
  if (it == f.kpis.end() || !it->contains(key) || !(*it)[key].is_number()) return std::nullopt;
  return (*it)[key].get<double>();
}

std::string num(const std::optional<double>& v) {
  return v ? fmt::format("{:.5g}", *v) : "n/a";
}

std::string csv_num(const std::optional<double>& v) {
  return v ? fmt::format("{}", *v) : "";
}

}  // namespace

std::string compare_text(const std::vector<CompareColumn>& cols,
                         const std::vector<std::string>& keys, nlohmann::json* json,
                         std::string* csv) {
  std::size_t wk = 5, wc = 12;
  for (const auto& k : keys) wk = std::max(wk, k.size());
  for (const auto& c : cols) wc = std::max(wc, c.label.size() + 1);
  std::string t = fmt::format("{:<{}}", "index", wk);
  for (const auto& c : cols) t += fmt::format(" {:>{}}", c.label, wc);
  t += "\n";
  std::string d = fmt::format("\nDifferences to {} (* larger than the combined 95 % intervals):\n",
                              cols.front().label);
  d += fmt::format("{:<{}}", "index", wk);
  for (std::size_t c = 1; c < cols.size(); ++c)
    d += fmt::format(" {:>{}} {:>9}", cols[c].label, wc, "%");
  d += "\n";
  if (csv) {
    *csv = "index";
    for (const auto& c : cols) *csv += "," + c.label;
    for (std::size_t c = 1; c < cols.size(); ++c)
      *csv += fmt::format(",delta_{0},rel_delta_{0}", cols[c].label);
    *csv += "\n";
  }
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& k : keys) {
    std::vector<std::optional<double>> v;
    for (const auto& c : cols) v.push_back(value_or_null(c.folder, k));
    t += fmt::format("{:<{}}", k, wk);
    for (const auto& x : v) t += fmt::format(" {:>{}}", num(x), wc);
    t += "\n";
    d += fmt::format("{:<{}}", k, wk);
    nlohmann::json row = {{"index", k}};
    nlohmann::json vals = nlohmann::json::array(), deltas = nlohmann::json::array();
    for (const auto& x : v) vals.push_back(x ? nlohmann::json(*x) : nlohmann::json());
    if (csv) {
      *csv += k;
      for (const auto& x : v) *csv += "," + csv_num(x);
    }
    const auto ci0 = ci95(cols.front().folder, k);
    for (std::size_t c = 1; c < cols.size(); ++c) {
      std::optional<double> delta, rel;
      if (v[0] && v[c]) delta = *v[c] - *v[0];
      if (delta && *v[0] != 0) rel = 100 * *delta / std::abs(*v[0]);
      const auto ci = ci95(cols[c].folder, k);
      const bool sig = delta && ci0 && ci && std::abs(*delta) > std::hypot(*ci0, *ci);
      const std::string ds = delta ? fmt::format("{:+.4g}{}", *delta, sig ? "*" : " ") : "n/a ";
      d += fmt::format(" {:>{}} {:>9}", ds, wc, rel ? fmt::format("{:+.1f} %", *rel) : "");
      deltas.push_back({{"label", cols[c].label},
                        {"delta", delta ? nlohmann::json(*delta) : nlohmann::json()},
                        {"relative_percent", rel ? nlohmann::json(*rel) : nlohmann::json()},
                        {"beyond_ci95", sig}});
      if (csv) *csv += "," + csv_num(delta) + "," + csv_num(rel);
    }
    if (csv) *csv += "\n";
    d += "\n";
    row["values"] = vals;
    row["differences"] = deltas;
    rows.push_back(row);
  }
  if (json) {
    nlohmann::json c = nlohmann::json::array();
    for (const auto& col : cols)
      c.push_back({{"label", col.label}, {"dir", col.folder.dir.string()}});
    *json = {{"columns", c}, {"rows", rows}};
  }
  return cols.size() > 1 ? t + d : t;
}

int compare_command(const std::vector<std::string>& inputs, const CompareOptions& o) {
  struct Item {
    std::string label;
    fs::path dir, case_path;
    std::string hash;
    bool run = false;
  };
  std::vector<Item> items;
  std::map<std::string, int> seen;
  for (const auto& in : inputs) {
    Item it;
    const fs::path p(in);
    if (fs::is_directory(p)) {
      it.dir = p;
      it.label = p.filename().empty() ? p.parent_path().filename().string() : p.filename().string();
    } else if (fs::is_regular_file(p)) {
      it.case_path = p;
      it.label = p.stem().string();
    } else {
      throw CaseError(in, 0, "", "neither a case file nor a run folder");
    }
    if (int n = ++seen[it.label]; n > 1) it.label += fmt::format("_{}", n);
    if (!it.case_path.empty()) {
      const Case c = load_case(it.case_path.string(), o.sets);
      it.hash = c.hash;
      it.dir = o.out / it.label;
      const RunFolder f = read_run_folder(it.dir);
      it.run = o.rerun || !f.complete() || f.run.value("case_hash", "") != it.hash;
    }
    items.push_back(std::move(it));
  }
  std::vector<ChildJob> jobs;
  std::vector<std::size_t> which;
  const int threads = o.threads > 0 ? o.threads : threads_per_child(usable_cores(), o.jobs);
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!items[i].run) {
      if (!items[i].case_path.empty())
        fmt::print("{}: finished in {} (kept)\n", items[i].label, items[i].dir.string());
      continue;
    }
    ChildJob j;
    j.args = {"run",       items[i].case_path.string(), "--out", items[i].dir.string(),
              "--threads", std::to_string(threads),     "-q"};
    for (const auto& s : o.sets) {
      j.args.push_back("--set");
      j.args.push_back(s);
    }
    j.log = items[i].dir / "log.txt";
    jobs.push_back(std::move(j));
    which.push_back(i);
  }
  int failed = 0;
  if (!jobs.empty()) {
    fmt::print("compare: running {} case(s), {} at a time, {} thread(s) each\n", jobs.size(),
               o.jobs, threads);
    std::fflush(stdout);
    const bool all = run_jobs(
        jobs, std::max(1, o.jobs),
        [&](std::size_t k) {
          fs::remove_all(items[which[k]].dir);
          fs::create_directories(items[which[k]].dir);
        },
        [&](const JobEnd& e) {
          const Item& it = items[which[e.index]];
          const bool ok = e.status == 0 && read_run_folder(it.dir).complete();
          if (!ok) ++failed;
          fmt::print("{}: {} in {} -> {}\n", it.label,
                     ok ? "done" : fmt::format("FAILED (exit {})", e.status),
                     format_seconds(e.seconds), it.dir.string());
          std::fflush(stdout);
        });
    if (!all) return 130;
  }
  std::vector<CompareColumn> cols;
  for (const auto& it : items) {
    RunFolder f = read_run_folder(it.dir);
    if (f.run.is_object() && f.run.value("status", "") == "complete" && f.run.contains("screen") &&
        !f.kpis.is_object()) {
      screen_kpis(it.dir);  // a folder from an older run: compute its indices
      f = read_run_folder(it.dir);
    }
    if (!f.complete()) {
      fmt::print(stderr, "error: {}: not a finished run (run.json status \"complete\")\n",
                 it.dir.string());
      ++failed;
      continue;
    }
    cols.push_back({it.label, f});
  }
  if (cols.empty()) return 1;
  std::vector<std::string> keys = o.keys;
  if (keys.empty()) keys = screen_index_keys(cols.front().folder);
  if (keys.empty()) keys = run_json_keys(cols.front().folder);
  nlohmann::json json;
  std::string csv;
  fmt::print("\n{}", compare_text(cols, keys, &json, &csv));
  fs::create_directories(o.out);
  write_text(o.out / "compare.csv", csv);
  write_text(o.out / "compare.json", json.dump(2) + "\n");
  fmt::print("-> {}, {}\n", (o.out / "compare.csv").string(), (o.out / "compare.json").string());
  return failed ? 1 : 0;
}

}  // namespace pdem
