// SPDX-License-Identifier: Apache-2.0
#include "cli/calibrate_command.hpp"

#include <fmt/format.h>
#include <nlopt.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "analysis/rigs.hpp"
#include "cli/cli_checks.hpp"
#include "io/atomic_file.hpp"
#include "io/case_error.hpp"
#include "io/case_file.hpp"
#include "io/csv_table.hpp"
#include "io/runner.hpp"
#include "report/report.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

// The two parameter sets every rig runs with, both the source's, by their [contact] model:
// Hertz-Mindlin with the calibrated friction and rolling friction and no cohesion (what it
// calibrated on the mill), and Hertz-Mindlin + JKR with the calibrated surface energies (what it
// used for every screen).
const std::vector<std::string> k_sets = {"hertz_mindlin", "hertz_mindlin_jkr"};

// The rigs, each a case file cases/calibration/<rig>.toml, in the order `calibrate` runs them.
const std::vector<std::string> k_rigs = {"drop", "angle_of_repose", "tumbling_mill", "compression",
                                         "handling_bench"};

class Calibrate final : public CalibrateCommand {
 public:
  explicit Calibrate(CLI::App& app) {
    cmd_ = app.add_subcommand("calibrate",
                              fmt::format("run the laboratory calibration tests as rigs and "
                                          "compare them with the laboratory (rigs: {})",
                                          fmt::join(k_rigs, ", ")));
    cmd_->add_option("rigs", rigs_, "rigs to run (default: all)");
    cmd_->add_option("--out", out_, "output folder")->required();
    cmd_->add_option("--materials", materials_,
                     "material set (default: the rigs' own, "
                     "data/materials.toml)")
        ->check(CLI::ExistingFile);
    cmd_->add_option("--threads", threads_, "OpenMP threads")->check(pdem::cli::positive);
    cmd_->add_option("--set", sets_,
                     "KEY=VALUE override applied to every rig's case (as `run --set`), e.g. "
                     "contact.jkr_rolling_load=\"net\"")
        ->take_all();
    cmd_->add_option("--mill-speeds", mill_speeds_,
                     "the tumbling mill's speeds, rpm (default: 40 54, the laboratory's)")
        ->check(pdem::cli::positive);
    cmd_->add_option("--cases", cases_, "folder of the rig case files")
        ->check(CLI::ExistingDirectory);
    cmd_->add_option("--targets", targets_, "laboratory values (calibration_targets.csv)")
        ->check(CLI::ExistingFile);
    cmd_->add_flag("--quiet,-q", quiet_, "no progress lines");
    cmd_->add_option("--fit", fit_,
                     "fit these interaction values to the targets, e.g. "
                     "rolling_friction.pellet-pellet,surface_energy.pellet-pellet");
    cmd_->add_option("--start", start_, "with --fit: NAME=VALUE, a start other than the set's")
        ->take_all();
    cmd_->add_option("--bounds", bounds_, "with --fit: NAME=LO:HI, other bounds")->take_all();
    cmd_->add_option("--model", model_,
                     "one parameter set only: hertz_mindlin or hertz_mindlin_jkr (default: "
                     "both; with --fit JKR when a surface energy is fitted)")
        ->check(CLI::IsMember(k_sets));
    cmd_->add_option("--max-evals", max_evals_, "with --fit: most rig runs (default 15)")
        ->check(pdem::cli::positive);
    cmd_->add_option("--xtol", xtol_, "with --fit: relative tolerance on the parameters (0.02)")
        ->check(pdem::cli::positive);
  }
  bool parsed() const override { return cmd_->parsed(); }

  int run() const override {
    std::vector<std::string> rigs = rigs_.empty() ? k_rigs : rigs_;
    for (const auto& r : rigs)
      if (std::find(k_rigs.begin(), k_rigs.end(), r) == k_rigs.end()) {
        fmt::print(stderr, "error: unknown rig '{}' (rigs: {})\n", r, fmt::join(k_rigs, ", "));
        return 2;
      }
    return cli::guarded([&] {
      const auto targets = read_targets(targets_file());
      fs::create_directories(out_);
      if (!fit_.empty()) return fit(rigs, targets);
      std::vector<RigResult> results;
      const std::vector<std::string> sets =
          model_.empty() ? k_sets : std::vector<std::string>{model_};
      if (!run_rigs(rigs, sets, materials_, out_, targets, results)) return 130;
      write_outputs(results, out_);
      return 0;
    });
  }

 private:
  // Every rig under every parameter set of `sets` (the mill at both speeds), run into `out` with
  // the material set `materials` (empty: the rigs' own); false if a run was interrupted.
  bool run_rigs(const std::vector<std::string>& rigs, const std::vector<std::string>& sets,
                const std::string& materials, const fs::path& out, const Targets& targets,
                std::vector<RigResult>& results) const {
    const fs::path cases =
        cases_.empty() ? fs::path(PDEM_SOURCE_DIR) / "cases" / "calibration" : fs::path(cases_);
    for (const auto& rig : rigs)
      for (const std::string& set : sets)
        for (const double rpm : rig == "tumbling_mill" ? mill_speeds_ : std::vector<double>{0.0}) {
          const fs::path case_file = cases / (rig + ".toml");
          std::vector<std::string> over = {fmt::format("contact.model=\"{}\"", set)};
          if (rpm > 0.0) over.push_back(fmt::format("wall[0].speed_rpm={}", rpm));
          if (!materials.empty())
            over.push_back(fmt::format("materials=\"{}\"", fs::absolute(materials).string()));
          over.insert(over.end(), sets_.begin(), sets_.end());
          const Case c = load_case(case_file.string(), over);
          for (const auto& w : c.warnings) fmt::print(stderr, "warning: {}\n", w);
          RunOptions opt;
          opt.out_dir = (out / (rpm > 0.0 ? fmt::format("{}_{:g}rpm_{}", rig, rpm, set)
                                          : fmt::format("{}_{}", rig, set)))
                            .string();
          opt.threads = threads_;
          opt.quiet = quiet_;
          if (!quiet_) fmt::print("{} ({}): {}\n", rig, set, case_file.string());
          const RunSummary r = run_case(c, opt);
          if (r.interrupted) return false;
          const std::size_t first = results.size();
          if (rig == "angle_of_repose")
            results.push_back(
                measure_angle_of_repose(opt.out_dir, set, c, targets, r.wall_seconds));
          else if (rig == "compression")
            results.push_back(measure_compression(opt.out_dir, set, c, targets, r.wall_seconds));
          else if (rig == "handling_bench")
            for (RigResult& d :
                 measure_handling_bench(opt.out_dir, set, c, targets, r.wall_seconds))
              results.push_back(std::move(d));
          else if (rig == "tumbling_mill")
            results.push_back(measure_mill(opt.out_dir, set, rpm, c, targets, r.wall_seconds));
          else
            for (RigResult& d : measure_drop(opt.out_dir, set, targets, r.wall_seconds))
              results.push_back(std::move(d));
          // The run's folder relative to the command's --out (the report page links it).
          const std::string folder =
              fs::relative(fs::absolute(opt.out_dir), fs::absolute(out_)).generic_string();
          for (std::size_t k = first; k < results.size(); ++k)
            results[k].extra["run_folder"] = folder;
        }
    return true;
  }

  // One fitted parameter: an interaction key of one material pair, within bounds.
  struct FitParam {
    std::string name, key, a, b;
    double lo = 0.0, hi = 0.0, start = NAN;
  };

  // "key.matA-matB" with the key's default bounds (or --bounds NAME=LO:HI), its start from the
  // material set (or --start NAME=VALUE).
  std::vector<FitParam> fit_params(const toml::table& set) const {
    std::vector<FitParam> out;
    std::string list = fit_;
    for (std::size_t pos = 0; pos <= list.size();) {
      const std::size_t comma = std::min(list.find(',', pos), list.size());
      const std::string name = list.substr(pos, comma - pos);
      pos = comma + 1;
      if (name.empty()) continue;
      FitParam p;
      p.name = name;
      const auto dot = name.find('.'), dash = name.find('-', dot == std::string::npos ? 0 : dot);
      if (dot == std::string::npos || dash == std::string::npos)
        throw std::invalid_argument("--fit " + name +
                                    ": expected KEY.MATERIAL-MATERIAL, e.g. "
                                    "rolling_friction.pellet-pellet");
      p.key = name.substr(0, dot);
      p.a = name.substr(dot + 1, dash - dot - 1);
      p.b = name.substr(dash + 1);
      const std::map<std::string, std::pair<double, double>> bounds = {
          {"rolling_friction", {0.01, 0.6}},
          {"static_friction", {0.05, 1.2}},
          {"surface_energy", {0.0, 5.0}},
          {"restitution", {0.02, 0.9}}};
      const auto bd = bounds.find(p.key);
      if (bd == bounds.end())
        throw std::invalid_argument("--fit " + name +
                                    ": the key must be rolling_friction, static_friction, "
                                    "surface_energy or restitution");
      p.lo = bd->second.first, p.hi = bd->second.second;
      p.start = (*interaction(set, p))[p.key].value<double>().value_or(0.0);
      for (const auto& [k, v] : option_map(bounds_, "--bounds"))
        if (k == name) {
          const auto colon = v.find(':');
          if (colon == std::string::npos)
            throw std::invalid_argument("--bounds " + k + "=" + v + ": expected LO:HI");
          p.lo = std::stod(v.substr(0, colon)), p.hi = std::stod(v.substr(colon + 1));
        }
      for (const auto& [k, v] : option_map(start_, "--start"))
        if (k == name) p.start = std::stod(v);
      if (!(p.lo < p.hi) || !(p.start >= p.lo && p.start <= p.hi))
        throw std::invalid_argument(fmt::format("--fit {}: start {} outside its bounds [{}, {}]",
                                                name, p.start, p.lo, p.hi));
      out.push_back(p);
    }
    if (out.empty()) throw std::invalid_argument("--fit names no parameter");
    return out;
  }

  static std::vector<std::pair<std::string, std::string>> option_map(
      const std::vector<std::string>& v, const char* opt) {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& e : v) {
      const auto eq = e.find('=');
      if (eq == std::string::npos)
        throw std::invalid_argument(std::string(opt) + " " + e + ": expected NAME=VALUE");
      out.emplace_back(e.substr(0, eq), e.substr(eq + 1));
    }
    return out;
  }

  // The [[interaction]] of the pair (either order) in a material set (a toml::table, const or
  // not).
  template <class Table>
  static std::conditional_t<std::is_const_v<Table>, const toml::table*, toml::table*> interaction(
      Table& set, const FitParam& p) {
    if (auto* arr = set["interaction"].as_array())
      for (auto& node : *arr)
        if (auto* t = node.as_table())
          if (const toml::array* pair = (*t)["pair"].as_array(); pair && pair->size() == 2) {
            const auto x = pair->get(0)->template value<std::string>(),
                       y = pair->get(1)->template value<std::string>();
            if (x && y && ((*x == p.a && *y == p.b) || (*x == p.b && *y == p.a))) return t;
          }
    throw std::invalid_argument("--fit " + p.name + ": the material set has no interaction " + p.a +
                                " - " + p.b);
  }

  // Bounded, derivative-free (NLopt's Subplex) on the weighted squared misfit of the rigs' rows
  // that have targets: sum of w ((simulated - target) / target)^2, w the targets file's `weight`
  // column where it has one. One parameter set: JKR when a surface energy is fitted, else
  // Hertz-Mindlin (or --model).
  int fit(const std::vector<std::string>& rigs, const Targets& targets) const {
    const fs::path base_file = materials_.empty()
                                   ? fs::path(PDEM_SOURCE_DIR) / "data" / "materials.toml"
                                   : fs::path(materials_);
    const toml::table base = toml::parse_file(base_file.string());
    const std::vector<FitParam> params = fit_params(base);
    bool cohesive = false;
    for (const FitParam& p : params) cohesive |= p.key == "surface_energy";
    const std::string model = !model_.empty() ? model_
                              : cohesive      ? "hertz_mindlin_jkr"
                                              : "hertz_mindlin";
    if (model != "hertz_mindlin" && model != "hertz_mindlin_jkr")
      throw std::invalid_argument("--model must be hertz_mindlin or hertz_mindlin_jkr");
    const std::vector<std::string> one = {model};
    const std::map<std::pair<std::string, std::string>, double> weights = read_weights();
    struct Eval {
      std::vector<double> x;
      double misfit;
      std::vector<RigResult> rows;
    };
    std::vector<Eval> path;
    auto set_with = [&](const std::vector<double>& x) {
      toml::table t = base;
      for (std::size_t k = 0; k < params.size(); ++k)
        interaction(t, params[k])->insert_or_assign(params[k].key, x[k]);
      return t;
    };
    auto evaluate = [&](const std::vector<double>& x) {
      const fs::path dir = fs::path(out_) / "fit" / fmt::format("eval_{:03d}", path.size());
      fs::create_directories(dir);
      {
        std::ostringstream text;
        text << "# " << base_file.string() << " with the fit's values\n" << set_with(x) << "\n";
        write_file_atomic(dir / "materials.toml", text.str());
      }
      std::vector<RigResult> rows;
      if (!run_rigs(rigs, one, (dir / "materials.toml").string(), dir, targets, rows))
        throw std::runtime_error("interrupted");
      double misfit = 0.0;
      int used = 0;
      for (const RigResult& r : rows) {
        if (!std::isfinite(r.target)) continue;
        const double d = r.extra.contains("difference") ? r.extra["difference"].get<double>()
                                                        : r.simulated - r.target;
        const double scale = std::fabs(r.target) > 0.0 ? std::fabs(r.target) : 1.0;
        const auto w = weights.find({r.test, r.quantity});
        const double term = std::isfinite(d) ? d / scale : 10.0;  // a rig without a value: far off
        misfit += (w != weights.end() ? w->second : 1.0) * term * term;
        ++used;
      }
      if (used == 0) throw std::invalid_argument("no rig row of these rigs has a target");
      std::string xs;
      for (std::size_t k = 0; k < x.size(); ++k)
        xs += fmt::format("{}{} = {:.5g}", k ? ", " : "", params[k].name, x[k]);
      fmt::print("fit {:3d}: {} -> misfit {:.5g}\n", path.size(), xs, misfit);
      path.push_back({x, misfit, rows});
      return misfit;
    };
    const unsigned n = static_cast<unsigned>(params.size());
    nlopt_opt opt = nlopt_create(NLOPT_LN_SBPLX, n);
    std::vector<double> lo(n), hi(n), x(n), step(n);
    for (unsigned k = 0; k < n; ++k) {
      lo[k] = params[k].lo, hi[k] = params[k].hi, x[k] = params[k].start;
      step[k] = 0.25 * (hi[k] - lo[k]);
    }
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_xtol_rel(opt, xtol_);
    nlopt_set_maxeval(opt, max_evals_);
    struct Ctx {
      decltype(evaluate)* f;
      nlopt_opt opt;
      std::string error;
    } ctx{&evaluate, opt, {}};
    nlopt_set_min_objective(
        opt,
        [](unsigned nn, const double* xx, double*, void* data) -> double {
          Ctx& c = *static_cast<Ctx*>(data);
          try {
            return (*c.f)(std::vector<double>(xx, xx + nn));
          } catch (const std::exception& e) {  // (no exception may cross NLopt's C code)
            c.error = e.what();
            nlopt_force_stop(c.opt);
            return HUGE_VAL;
          }
        },
        &ctx);
    double best = 0.0;
    const nlopt_result res = nlopt_optimize(opt, x.data(), &best);
    nlopt_destroy(opt);
    if (!ctx.error.empty()) throw std::runtime_error("fit stopped: " + ctx.error);
    if (path.empty())
      throw std::runtime_error(fmt::format("NLopt failed ({})", static_cast<int>(res)));
    const Eval& b = *std::min_element(
        path.begin(), path.end(), [](const Eval& p, const Eval& q) { return p.misfit < q.misfit; });
    // The path and the fitted set.
    std::string csv = "eval";
    for (const FitParam& p : params) csv += "," + p.name;
    csv += ",misfit";
    for (const RigResult& r : path.front().rows) csv += fmt::format(",{}:{}", r.test, r.quantity);
    csv += "\n";
    for (std::size_t e = 0; e < path.size(); ++e) {
      csv += std::to_string(e);
      for (double v : path[e].x) csv += fmt::format(",{:.8g}", v);
      csv += fmt::format(",{:.8g}", path[e].misfit);
      for (const RigResult& r : path[e].rows) csv += fmt::format(",{:.8g}", r.simulated);
      csv += "\n";
    }
    write_file_atomic(fs::path(out_) / "fit_path.csv", csv);
    std::ostringstream text;
    text << "# Fitted by pelletdem calibrate --fit " << fit_ << " (misfit " << b.misfit << ", "
         << path.size() << " runs) from " << base_file.string() << "\n"
         << set_with(b.x) << "\n";
    write_file_atomic(fs::path(out_) / "fitted_materials.toml", text.str());
    std::string xs;
    for (std::size_t k = 0; k < params.size(); ++k)
      xs += fmt::format("{}{} = {:.5g} (start {:.5g})", k ? ", " : "", params[k].name, b.x[k],
                        params[k].start);
    fmt::print("\nfitted ({} runs, NLopt {}): {}; misfit {:.5g}\n", path.size(),
               static_cast<int>(res), xs, b.misfit);
    write_outputs(b.rows, out_);
    fmt::print("-> {}/fitted_materials.toml, fit_path.csv\n", out_);
    return 0;
  }

  fs::path targets_file() const {
    return targets_.empty() ? fs::path(PDEM_SOURCE_DIR) / "data" / "calibration_targets.csv"
                            : fs::path(targets_);
  }

  // calibration_targets.csv's optional `weight` column.
  std::map<std::pair<std::string, std::string>, double> read_weights() const {
    std::map<std::pair<std::string, std::string>, double> out;
    const CsvTable tab(targets_file());
    if (!tab.has("weight")) return out;
    const std::size_t ct = tab.column("test"), cq = tab.column("quantity"),
                      cw = tab.column("weight");
    for (std::size_t k = 0; k < tab.rows(); ++k)
      out[{tab.text(k, ct), tab.text(k, cq)}] = tab.number(k, cw);
    return out;
  }

  void write_outputs(const std::vector<RigResult>& results, const fs::path& out) const {
    nlohmann::json rows = nlohmann::json::array();
    std::string csv = "test,quantity,model,simulated,spread,target,difference,unit,wall_s,note\n";
    fmt::print("\n{:<22} {:<18} {:<18} {:>10} {:>8} {:>8} {:>10}  {}\n", "test", "quantity",
               "model", "simulated", "spread", "target", "difference", "unit");
    // A value the rig could not give, or a target the laboratory did not: "-" on the terminal.
    auto cell = [](double v, const char* spec) {
      return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string("-");
    };
    for (const RigResult& r : results) {
      const double diff = r.extra.contains("difference") ? r.extra["difference"].get<double>()
                                                         : r.simulated - r.target;
      nlohmann::json j = {{"test", r.test}, {"quantity", r.quantity}, {"model", r.model},
                          {"unit", r.unit}, {"wall_s", r.wall_s},     {"note", r.note}};
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
      j["simulated"] = num(r.simulated);
      j["spread"] = num(r.spread);
      j["target"] = num(r.target);
      j["difference"] = num(diff);
      for (const auto& [k, v] : r.extra.items()) j[k] = v;
      rows.push_back(j);
      csv +=
          fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{},{:.1f},\"{}\"\n", r.test, r.quantity,
                      r.model, r.simulated, r.spread, r.target, diff, r.unit, r.wall_s, r.note);
      fmt::print("{:<22} {:<18} {:<18} {:>10} {:>8} {:>8} {:>10}  {}\n", r.test, r.quantity,
                 r.model, cell(r.simulated, "{:.4g}"), cell(r.spread, "{:.3g}"),
                 cell(r.target, "{:.4g}"), cell(diff, "{:+.3g}"), r.unit);
      fmt::print("    {} ({:.0f} s wall)\n", r.note, r.wall_s);
    }
    write_file_atomic(out / "calibration.json", nlohmann::json{{"rigs", rows}}.dump(2) + "\n");
    write_file_atomic(out / "calibration.csv", csv);
    fmt::print("-> {}/calibration.json, calibration.csv\n", out.string());
    write_report_or_warn(out, quiet_);
  }

  CLI::App* cmd_ = nullptr;
  std::vector<std::string> rigs_;
  std::string out_, materials_, cases_, targets_, fit_, model_;
  std::vector<std::string> start_, bounds_;
  std::vector<double> mill_speeds_{40.0, 54.0};
  std::vector<std::string> sets_;  // --set overrides for every rig
  int threads_ = 0, max_evals_ = 15;
  double xtol_ = 0.02;
  bool quiet_ = false;
};

}  // namespace

std::unique_ptr<CalibrateCommand> add_calibrate_command(CLI::App& app) {
  return std::make_unique<Calibrate>(app);
}

}  // namespace pdem
