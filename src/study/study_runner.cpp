// SPDX-License-Identifier: Apache-2.0
#include "study/study_runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "analysis/doe_report.hpp"
#include "io/case_error.hpp"
#include "io/case_file.hpp"
#include "io/checkpoint.hpp"
#include "report/report.hpp"
#include "study/launcher.hpp"
#include "study/run_folder.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

nlohmann::json study_run_json(const Study& s, const StudyRun& r, const CheckedRun& c) {
  nlohmann::json values = nlohmann::json::object();
  for (std::size_t j = 0; j < s.factors.size(); ++j)
    values[s.factors[j].name] = format_level(r.values[j]);
  return {{"study", s.name},
          {"std_order", r.std_order},
          {"run_order", r.run_order},
          {"replicate", r.replicate},
          {"centre_point", r.centre},
          {"values", values},
          {"base_case", s.base_case.string()},
          {"overrides", r.overrides},
          {"case_hash", c.hash}};
}

// The factor levels the folder's study_run.json records are this run's.
bool same_levels(const Study& s, const StudyRun& r) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text(r.dir / "study_run.json"));
  } catch (const std::exception&) {
    return false;
  }
  if (!j.contains("values") || !j["values"].is_object()) return false;
  for (std::size_t i = 0; i < s.factors.size(); ++i) {
    const auto& v = j["values"];
    if (!v.contains(s.factors[i].name) || !v[s.factors[i].name].is_string() ||
        v[s.factors[i].name].get<std::string>() != format_level(r.values[i]))
      return false;
  }
  return true;
}

std::string last_line(const fs::path& log) {
  std::string t;
  try {
    t = read_text(log);
  } catch (const std::exception&) {
    return "";
  }
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  const auto nl = t.find_last_of("\n\r");
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

std::string csv_cell(const std::optional<double>& v) {
  return v ? fmt::format("{}", *v) : std::string();
}

}  // namespace

std::vector<int> parse_run_list(const std::string& text) {
  std::vector<int> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    const auto dash = item.find('-');
    std::size_t used = 0;
    const int a = std::stoi(item.substr(0, dash), &used);
    int b = a;
    if (dash != std::string::npos) b = std::stoi(item.substr(dash + 1));
    if (a < 1 || b < a) throw std::invalid_argument("bad run list '" + text + "'");
    for (int k = a; k <= b; ++k) out.push_back(k);
    pos = comma + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string write_plan(const Study& s, const std::vector<StudyRun>& runs) {
  fs::create_directories(s.dir);
  const std::string text = design_text(s, runs);
  write_text(s.dir / "design.csv", design_csv(s, runs));
  write_text(s.dir / "design.txt", text);
  return text;
}

std::vector<CheckedRun> check_runs(const Study& s, const std::vector<StudyRun>& runs) {
  std::vector<CheckedRun> out;
  for (const auto& r : runs) {
    try {
      const Case c = load_case(s.base_case.string(), r.overrides);
      out.push_back({c.hash, c.screen.present});
    } catch (const CaseError& e) {
      throw CaseError(e.file(), e.line(), e.key(),
                      fmt::format("in run {} of study {}: {}", r.std_order, s.name, e.what()));
    }
  }
  return out;
}

FolderState folder_state(const StudyRun& r, const CheckedRun& c) {
  if (!fs::exists(r.dir)) return FolderState::absent;
  const RunFolder f = read_run_folder(r.dir);
  if (!f.complete() || (c.screen && !f.kpis.is_object())) return FolderState::partial;
  if (f.run.value("case_hash", "") != c.hash) return FolderState::changed;
  return FolderState::finished;
}

bool resumable(const StudyRun& r, const CheckedRun& c) {
  if (list_checkpoints(r.dir).empty()) return false;
  try {
    const RunFolder f = read_run_folder(r.dir);
    return f.run.is_object() && f.run.value("case_hash", "") == c.hash;
  } catch (const std::exception&) {
    return false;  // run.json unreadable: start afresh
  }
}

Collected collect_results(const Study& s, const std::vector<StudyRun>& runs) {
  Collected out;
  std::string t;
  t += "std_order,run_order";
  for (const auto& f : s.factors) t += "," + f.name;
  for (const auto& r : s.responses) t += "," + r.name;
  t += "\n";
  for (const auto& r : runs) {
    const RunFolder f = read_run_folder(r.dir);
    if (!f.complete() || !same_levels(s, r)) {
      out.missing.push_back(r.std_order);
      continue;
    }
    t += fmt::format("{},{}", r.std_order, r.run_order);
    for (double v : r.values) t += "," + format_level(v);
    for (const auto& resp : s.responses) t += "," + csv_cell(response_value(f, resp.key));
    t += "\n";
    ++out.rows;
  }
  fs::create_directories(s.dir);
  write_text(s.dir / "results.csv", t);
  return out;
}

int analyze_results(const Study& s) {
  int failed = 0;
  std::vector<std::string> names;
  for (const auto& f : s.factors) names.push_back(f.name);
  const fs::path csv = s.dir / "results.csv";
  for (const auto& r : s.responses) {
    try {
      const DoeData data = read_doe_csv(csv, r.name, names);
      const DoeAnalysis a = analyze_doe(data, s.analysis);
      const fs::path dir = s.dir / "analysis" / r.name;
      fs::create_directories(dir);
      write_text(dir / "analysis.json", doe_analysis_json(a).dump(2) + "\n");
      write_text(dir / "terms.csv", doe_terms_csv(a));
      write_text(dir / "charts.json", doe_charts_json(a).dump(2) + "\n");
      write_text(dir / "summary.txt", doe_summary_text(a) + "\n");
      std::string active;
      for (std::size_t i = 1; i < a.fit.estimates.size(); ++i) {
        const TermEstimate& e = a.fit.estimates[i];
        const bool on = a.lenth ? std::abs(e.effect) > a.lenth->me : e.p < s.analysis.alpha;
        if (on) active += " " + term_name(e.term);
      }
      const std::string r2 =
          std::isfinite(a.fit.r2) ? fmt::format("{:6.2f} %", 100 * a.fit.r2) : "       *";
      fmt::print("  {:<34} R2 {}  {}: {}\n", r.name, r2,
                 a.lenth ? "active (Lenth)" : fmt::format("p < {}", s.analysis.alpha),
                 active.empty() ? " none" : active);
    } catch (const std::exception& e) {
      ++failed;
      fmt::print("  {:<34} not analysed: {}\n", r.name, e.what());
    }
  }
  fmt::print("-> {}/analysis/<response>/ (analysis.json, terms.csv, charts.json, summary.txt)\n",
             s.dir.string());
  return failed;
}

int run_study(const Study& s, const RunRequest& req, Cluster& cluster) {
  const std::vector<StudyRun> all = plan_runs(s);
  const std::vector<CheckedRun> checked = check_runs(s, all);  // every rank: all fail alike
  if (cluster.rank() == 0) write_plan(s, all);

  // The selected runs in run order; rank r takes the r-th, (r+K)-th, ... of them.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!req.only.empty() &&
        !std::binary_search(req.only.begin(), req.only.end(), all[i].std_order))
      continue;
    order.push_back(i);
  }
  for (int o : req.only)
    if (o > static_cast<int>(all.size()))
      throw std::invalid_argument(fmt::format("--only {}: the study has {} runs", o, all.size()));
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return all[a].run_order < all[b].run_order; });
  std::vector<std::size_t> mine;
  for (std::size_t q = 0; q < order.size(); ++q)
    if (static_cast<int>(q % static_cast<std::size_t>(cluster.size())) == cluster.rank())
      mine.push_back(order[q]);

  const std::string who =
      cluster.mpi() ? fmt::format("rank {}/{}: ", cluster.rank(), cluster.size()) : "";
  int kept = 0, partial = 0, changed = 0;
  std::vector<std::size_t> todo;
  std::vector<char> resume(all.size(), 0);  // half-finished with a checkpoint of this very case
  for (std::size_t i : mine) {
    switch (folder_state(all[i], checked[i])) {
      case FolderState::finished:
        ++kept;
        continue;
      case FolderState::partial:
        ++partial;
        resume[i] = resumable(all[i], checked[i]);
        break;
      case FolderState::changed:
        ++changed;
        break;
      case FolderState::absent:
        break;
    }
    todo.push_back(i);
  }
  int cores = usable_cores();
  if (cluster.mpi() && cores == static_cast<int>(std::thread::hardware_concurrency()))
    cores = std::max(1, cores / cluster.local_size());  // unbound ranks share the machine
  const int jobs = std::max(1, req.jobs);
  const int threads = req.threads > 0 ? req.threads : threads_per_child(cores, jobs);
  fmt::print(
      "{}doe run {}: {} of {} runs here: {} finished (kept), {} half-finished and {} with "
      "changed settings (redone), {} to run; {} at a time, {} thread{} each{}\n",
      who, s.name, mine.size(), all.size(), kept, partial, changed, todo.size(), jobs, threads,
      threads == 1 ? "" : "s",
      partial > 0 ? fmt::format("; {} of the half-finished go on from their checkpoints",
                                std::count(resume.begin(), resume.end(), 1))
                  : "");
  std::fflush(stdout);

  std::vector<ChildJob> children;
  for (std::size_t i : todo) {
    ChildJob j;
    j.args = {"run",       s.base_case.string(),    "--out", all[i].dir.string(),
              "--threads", std::to_string(threads), "-q"};
    for (const auto& o : all[i].overrides) {
      j.args.push_back("--set");
      j.args.push_back(o);
    }
    if (resume[i]) j.args.push_back("--resume");
    j.log = all[i].dir / (resume[i] ? "log_resumed.txt" : "log.txt");
    children.push_back(std::move(j));
  }
  int failed = 0, done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto on_start = [&](std::size_t k) {
    const StudyRun& r = all[todo[k]];
    if (resume[todo[k]]) return;  // it goes on where its checkpoint left it
    fs::remove_all(r.dir);        // other half-finished folders start afresh
    fs::create_directories(r.dir);
    write_text(r.dir / "study_run.json", study_run_json(s, r, checked[todo[k]]).dump(2) + "\n");
  };
  const auto on_end = [&](const JobEnd& e) {
    const StudyRun& r = all[todo[e.index]];
    ++done;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta =
        el / done * static_cast<double>(todo.size() - static_cast<std::size_t>(done));
    const bool ok = e.status == 0 && read_run_folder(r.dir).complete();
    // Ctrl-C reaches the children too; a run stopped so is redone by the next `doe run`.
    const bool stopped = !ok && (e.status == 130 || e.status == 128 + SIGTERM);
    if (!ok && !stopped) ++failed;
    const std::string what = ok        ? "done"
                             : stopped ? fmt::format("stopped (exit {}), to be redone", e.status)
                                       : fmt::format("FAILED (exit {})", e.status);
    fmt::print("{}[{}/{}] run_{} (run order {}) {} in {}; elapsed {}, ETA {}\n", who, kept + done,
               mine.size(), r.std_order, r.run_order, what, format_seconds(e.seconds),
               format_seconds(el),
               done == static_cast<int>(todo.size()) ? "0s" : format_seconds(eta));
    if (!ok && !stopped)
      fmt::print("{}  {}: {}\n", who, children[e.index].log.string(),
                 last_line(children[e.index].log));
    std::fflush(stdout);
  };
  const bool complete = run_jobs(children, jobs, on_start, on_end);

  const int interrupted = cluster.wait_and_sum(complete ? 0 : 1);
  const int failures = cluster.wait_and_sum(failed);
  if (cluster.rank() != 0) return interrupted ? 130 : (failures ? 1 : 0);
  if (!req.only.empty()) {  // a share of the study (a job array task): `doe collect` gathers it
    fmt::print("{} of the {} runs asked for failed; `pelletdem doe collect` writes results.csv\n",
               failures, order.size());
    return interrupted ? 130 : (failures ? 1 : 0);
  }
  const Collected c = collect_results(s, all);
  std::string missing;
  for (int m : c.missing) missing += fmt::format(" run_{}", m);
  fmt::print("results: {} of {} runs -> {}{}\n", c.rows, all.size(),
             (s.dir / "results.csv").string(), missing.empty() ? "" : "; missing:" + missing);
  if ((req.analyze || s.analyze) && c.rows > 0) analyze_results(s);
  write_report_or_warn(s.dir);  // STUDY_DIR/report.html
  if (interrupted) return 130;
  return failures || !c.missing.empty() ? 1 : 0;
}

}  // namespace pdem
