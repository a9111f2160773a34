// SPDX-License-Identifier: Apache-2.0
#include "study/optimize_study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "study/launcher.hpp"
#include "study/optimize.hpp"
#include "study/run_folder.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

nlohmann::json num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json names_of_terms(const ResponseModel& m) {
  nlohmann::json a = nlohmann::json::array();
  for (Term t : m.analysis.fit.terms) a.push_back(term_name(t));
  return a;
}

std::size_t response_index(const Study& s, const std::string& name) {
  for (std::size_t i = 0; i < s.responses.size(); ++i)
    if (s.responses[i].name == name) return i;
  std::string all;
  for (const auto& r : s.responses) all += (all.empty() ? "" : ", ") + r.name;
  throw DoeError(fmt::format("study {} has no response '{}' (responses: {})", s.name, name, all));
}

std::string limit_text(const Limit& l) {
  return fmt::format("{} {} {}", l.response, l.upper ? "<=" : ">=", format_level(l.value));
}

std::string settings_table(const Study& s, const std::vector<double>& z,
                           const std::vector<bool>& in_use, nlohmann::json& json) {
  std::string t = "  factor                          coded       value\n";
  json = nlohmann::json::array();
  for (std::size_t j = 0; j < s.factors.size(); ++j) {
    const StudyFactor& f = s.factors[j];
    const double x = 0.5 * (f.low() + f.high()) + z[j] * 0.5 * (f.high() - f.low());
    const bool used = in_use.empty() || in_use[j];
    t += fmt::format("  {} {:<28} {:+8.4f} {:>11.6g}{}\n", f.letter, f.name, z[j], x,
                     used ? "" : "  (in no model used: held at the centre)");
    json.push_back({{"letter", std::string(1, f.letter)},
                    {"name", f.name},
                    {"key", f.key},
                    {"coded", z[j]},
                    {"value", x},
                    {"in_model", used}});
  }
  return t;
}

int from_models(const Study& s, const OptimizeRequest& req) {
  const fs::path csv = s.dir / "results.csv";
  if (!fs::exists(csv))
    throw DoeError(csv.string() + ": not found (run `pelletdem doe run` or `doe collect` first)");
  std::vector<std::string> names;
  for (const auto& f : s.factors) names.push_back(f.name);
  std::vector<ResponseModel> models;
  std::vector<std::string> skipped;
  std::vector<int> model_of(s.responses.size(), -1);
  for (std::size_t i = 0; i < s.responses.size(); ++i) {
    try {
      models.push_back(
          fit_response_model(read_doe_csv(csv, s.responses[i].name, names), req.model));
      model_of[i] = static_cast<int>(models.size()) - 1;
    } catch (const DoeError& e) {
      skipped.push_back(fmt::format("{}: {}", s.responses[i].name, e.what()));
    }
  }
  auto model_for = [&](const std::string& name) {
    const std::size_t i = response_index(s, name);
    if (model_of[i] < 0) throw DoeError(fmt::format("response '{}' could not be fitted", name));
    return static_cast<std::size_t>(model_of[i]);
  };
  const std::size_t obj = model_for(req.response);
  std::vector<Limit> limits;
  std::vector<std::size_t> limit_models;
  for (const auto& text : req.limits) {
    limits.push_back(parse_limit(text));
    limit_models.push_back(model_for(limits.back().response));
  }
  const Optimum o = optimize_models(models, obj, req.maximize, limit_models, limits);

  fmt::print("Optimum of the fitted models ({}, {} runs): {} {}\n", csv.string(),
             models[obj].analysis.design.runs(), req.maximize ? "maximise" : "minimise",
             req.response);
  for (const auto& l : limits) fmt::print("  subject to {}\n", limit_text(l));
  fmt::print("  model of each response: {}; {} starts, {} model evaluations (NLopt SLSQP)\n",
             req.model.terms.empty()
                 ? (req.model.reduce ? "reduced by backward elimination" : "every estimable term")
                 : "terms " + req.model.terms,
             o.starts, o.evaluations);
  if (!o.feasible)
    fmt::print(
        "  ** no setting within the factor ranges meets the limits: the closest one (limit "
        "exceeded by {:.4g}) **\n",
        o.violation);
  nlohmann::json settings;
  fmt::print("\n{}", settings_table(s, o.z, o.in_use, settings));
  fmt::print("\nPredicted at the optimum (95 % confidence interval of the mean):\n");
  fmt::print("  {:<34} {:>11} {:>10} {:>23}  sigma from\n", "response", "predicted", "SE",
             "95 % CI");
  nlohmann::json preds = nlohmann::json::array();
  for (std::size_t i = 0; i < s.responses.size(); ++i) {
    if (model_of[i] < 0) continue;
    const ResponseModel& m = models[static_cast<std::size_t>(model_of[i])];
    const Prediction p = predict(m, o.z, 0.05);
    const std::string ci = std::isfinite(p.lo) ? fmt::format("[{:.5g}, {:.5g}]", p.lo, p.hi) : "*";
    fmt::print("  {:<34} {:>11.5g} {:>10} {:>23}  {}{}\n", m.name, p.value,
               std::isfinite(p.se) ? fmt::format("{:.3g}", p.se) : "*", ci, m.sigma_from,
               i == response_index(s, req.response) ? "  <- objective" : "");
    preds.push_back({{"response", m.name},
                     {"predicted", p.value},
                     {"se", num(p.se)},
                     {"ci95", {num(p.lo), num(p.hi)}},
                     {"sigma_from", m.sigma_from},
                     {"terms", names_of_terms(m)}});
  }
  for (const auto& sk : skipped) fmt::print("  (no model for {})\n", sk);
  nlohmann::json lj = nlohmann::json::array();
  for (const auto& l : limits) lj.push_back(limit_text(l));
  const nlohmann::json j = {{"method", "models"},
                            {"objective", {{"response", req.response}, {"maximize", req.maximize}}},
                            {"limits", lj},
                            {"feasible", o.feasible},
                            {"settings", settings},
                            {"predictions", preds}};
  fs::create_directories(s.dir / "optimize");
  write_text(s.dir / "optimize" / "optimum.json", j.dump(2) + "\n");
  fmt::print("-> {}\n", (s.dir / "optimize" / "optimum.json").string());
  return o.feasible ? 0 : 1;
}

int by_simulation(const Study& s, const OptimizeRequest& req) {
  const std::size_t obj = response_index(s, req.response);
  std::vector<Limit> limits;
  std::vector<std::size_t> limit_resp;
  for (const auto& text : req.limits) {
    limits.push_back(parse_limit(text));
    limit_resp.push_back(response_index(s, limits.back().response));
  }
  const fs::path root = s.dir / "optimize";
  fs::create_directories(root);
  const int threads = req.threads > 0 ? req.threads : usable_cores();
  fmt::print("Direct search over {} factors (NLopt COBYLA), at most {} simulations: {} {}\n",
             s.factors.size(), req.max_evals, req.maximize ? "maximise" : "minimise", req.response);
  for (const auto& l : limits) fmt::print("  subject to {}\n", limit_text(l));
  std::fflush(stdout);
  int count = 0;
  std::map<std::vector<double>, fs::path> dirs;
  const auto f = [&](const std::vector<double>& z) {
    const fs::path dir = root / fmt::format("eval_{}", ++count);
    dirs[z] = dir;
    ChildJob job;
    job.args = {"run",       s.base_case.string(),    "--out", dir.string(),
                "--threads", std::to_string(threads), "-q"};
    std::vector<std::string> sets;
    if (s.duration_s) sets.push_back("simulation.duration=" + format_level(*s.duration_s));
    sets.insert(sets.end(), s.sets.begin(), s.sets.end());
    std::string where;
    for (std::size_t j = 0; j < s.factors.size(); ++j) {
      const StudyFactor& fa = s.factors[j];
      const double x = 0.5 * (fa.low() + fa.high()) + z[j] * 0.5 * (fa.high() - fa.low());
      sets.push_back(fa.key + "=" + format_level(x));
      where += fmt::format(" {}={:.6g}", fa.name, x);
    }
    for (const auto& o : sets) {
      job.args.push_back("--set");
      job.args.push_back(o);
    }
    job.log = dir / "log.txt";
    int status = 0;
    fs::remove_all(dir);
    run_jobs(
        {job}, 1, [&](std::size_t) { fs::create_directories(dir); },
        [&](const JobEnd& e) { status = e.status; });
    const RunFolder rf = read_run_folder(dir);
    if (status != 0 || !rf.complete())
      throw DoeError(fmt::format("simulation {} failed (exit {}): see {}", count, status,
                                 (dir / "log.txt").string()));
    const auto y = response_value(rf, s.responses[obj].key);
    if (!y) throw DoeError(fmt::format("{}: {} is undefined", dir.string(), req.response));
    std::vector<double> out{*y};
    for (std::size_t i = 0; i < limits.size(); ++i) {
      const auto v = response_value(rf, s.responses[limit_resp[i]].key);
      const double g = !v ? 1e300 : limits[i].upper ? *v - limits[i].value : limits[i].value - *v;
      out.push_back(g);
    }
    fmt::print("  [{}]{} -> {} = {:.6g}\n", count, where, req.response, *y);
    std::fflush(stdout);
    return out;
  };
  const DirectResult r = optimize_direct(static_cast<int>(s.factors.size()), f, limits.size(),
                                         req.maximize, req.max_evals);
  if (r.z.empty()) return 1;
  const fs::path best = dirs.at(r.z);
  fmt::print("\n{} simulations, {}{}\n", r.evaluations, r.stop,
             r.feasible ? "" : "; ** no simulated setting met the limits **");
  nlohmann::json settings;
  fmt::print("\n{}", settings_table(s, r.z, {}, settings));
  fmt::print(
      "\nSimulated at the optimum ({}; 95 % batch-means intervals where kpis.json has them):\n",
      best.string());
  const RunFolder rf = read_run_folder(best);
  nlohmann::json vals = nlohmann::json::array();
  for (const auto& resp : s.responses) {
    const auto v = response_value(rf, resp.key);
    std::optional<double> ci;
    if (resp.key.find_first_of(".:") == std::string::npos && rf.kpis.contains("screen_ci95") &&
        rf.kpis["screen_ci95"].contains(resp.key) && rf.kpis["screen_ci95"][resp.key].is_number())
      ci = rf.kpis["screen_ci95"][resp.key].get<double>();
    fmt::print("  {:<34} {:>11} {}\n", resp.name, v ? fmt::format("{:.5g}", *v) : "n/a",
               ci ? fmt::format("± {:.3g}", *ci) : "");
    vals.push_back({{"response", resp.name},
                    {"value", v ? nlohmann::json(*v) : nlohmann::json()},
                    {"ci95_half_width", ci ? nlohmann::json(*ci) : nlohmann::json()}});
  }
  const nlohmann::json j = {{"method", "direct"},
                            {"objective", {{"response", req.response}, {"maximize", req.maximize}}},
                            {"feasible", r.feasible},
                            {"simulations", r.evaluations},
                            {"run", best.string()},
                            {"settings", settings},
                            {"values", vals}};
  write_text(root / "optimum.json", j.dump(2) + "\n");
  fmt::print("-> {}\n", (root / "optimum.json").string());
  return r.feasible ? 0 : 1;
}

}  // namespace

int optimize_study(const Study& s, const OptimizeRequest& req) {
  return req.direct ? by_simulation(s, req) : from_models(s, req);
}

}  // namespace pdem
