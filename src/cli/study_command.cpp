// SPDX-License-Identifier: Apache-2.0
// The study subcommands.
#include "cli/study_command.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "analysis/doe.hpp"
#include "cli/cli_checks.hpp"
#include "io/case_error.hpp"
#include "report/report.hpp"
#include "study/cluster.hpp"
#include "study/compare.hpp"
#include "study/optimize_study.hpp"
#include "study/study_runner.hpp"

namespace pdem {
namespace {

class StudyCommandsImpl final : public StudyCommands {
 public:
  explicit StudyCommandsImpl(CLI::App& app) {
    CLI::App* doe = app.get_subcommand("doe");
    plan_ = doe->add_subcommand("plan", "write a study's design table (STUDY_DIR/design.csv)");
    run_ = doe->add_subcommand(
        "run", "run a study's cases N at a time (resuming a stopped study), collect results.csv");
    collect_ = doe->add_subcommand("collect", "gather results.csv from a study's run folders");
    for (CLI::App* c : {plan_, run_, collect_}) study_options(c);
    plan_->add_flag("--quiet,-q", quiet_, "print only where the files went");
    run_->add_option("--jobs,-j", jobs_, "runs at once on this machine (per MPI rank)")
        ->check(pdem::cli::positive);
    run_->add_option("--threads", threads_,
                     "threads of each run (default: the usable cores / jobs, at least 1)")
        ->check(pdem::cli::positive);
    run_->add_option("--only", only_, "run only these std orders, e.g. 7 or 1,4,9-12");
    for (CLI::App* c : {run_, collect_})
      c->add_flag("--analyze", analyze_,
                  "then `doe analyze` each response into STUDY_DIR/analysis/<response>/");

    optimize_ = app.add_subcommand(
        "optimize", "the factor settings that maximise (or minimise) a response of a study");
    study_options(optimize_);
    auto* mx = optimize_->add_option("--maximize", opt_.response,
                                     "response to maximise (default global_screening_efficiency)");
    auto* mn = optimize_->add_option("--minimize", minimize_, "response to minimise instead");
    mx->excludes(mn);
    optimize_
        ->add_option("--limit", opt_.limits,
                     "a limit on a response, e.g. onsize_contamination_tph<=2.5 (repeat)")
        ->take_all();
    optimize_->add_option("--terms", opt_.model.terms,
                          "model terms of every response (as doe analyze)");
    optimize_->add_option("--max-order", opt_.model.max_order, "highest interaction order")
        ->check(CLI::NonNegativeNumber);
    optimize_->add_flag("--reduce", opt_.model.reduce, "backward elimination at --alpha");
    optimize_->add_option("--alpha", opt_.model.alpha, "significance level (default 0.05)")
        ->check(CLI::Range(0.0, 1.0));
    optimize_->add_flag("--direct", opt_.direct,
                        "simulate at the points the search asks for instead of using the models");
    optimize_->add_option("--max-evals", opt_.max_evals, "--direct: at most this many simulations")
        ->check(pdem::cli::positive);
    optimize_->add_option("--threads", opt_.threads, "--direct: threads of each simulation")
        ->check(pdem::cli::positive);

    compare_ = app.add_subcommand(
        "compare", "run or read several cases or run folders; their indices side by side");
    compare_->add_option("inputs", inputs_, "case files (run unless finished) or run folders")
        ->required()
        ->expected(1, -1);
    compare_->add_option("--out", cmp_out_, "folder of the case runs and the tables (out/compare)");
    compare_->add_option("--set", cmp_.sets, "override a key of every case run")->take_all();
    compare_->add_option("--key", cmp_.keys, "rows to compare (response keys; default every index)")
        ->take_all();
    compare_->add_option("--jobs,-j", cmp_.jobs, "cases run at once")->check(pdem::cli::positive);
    compare_->add_option("--threads", cmp_.threads, "threads of each case run")
        ->check(pdem::cli::positive);
    compare_->add_flag("--rerun", cmp_.rerun, "run the cases even when finished folders exist");
  }

  bool parsed() const override {
    return plan_->parsed() || run_->parsed() || collect_->parsed() || optimize_->parsed() ||
           compare_->parsed();
  }

  int run() const override {
    return cli::guarded([&] {
      if (compare_->parsed()) {
        CompareOptions o = cmp_;
        if (!cmp_out_.empty()) o.out = cmp_out_;
        const int rc = compare_command(inputs_, o);
        if (rc == 0) write_report_or_warn(o.out);
        return rc;
      }
      const Study s = load_study(study_, sets_, out_);
      if (optimize_->parsed()) {
        OptimizeRequest r = opt_;
        if (!minimize_.empty()) {
          r.response = minimize_;
          r.maximize = false;
        }
        const int rc = optimize_study(s, r);
        write_report_or_warn(s.dir);
        return rc;
      }
      const std::vector<StudyRun> runs = plan_runs(s);
      if (plan_->parsed()) {
        check_runs(s, runs);
        const std::string text = write_plan(s, runs);
        if (!quiet_) fmt::print("{}\n", text);
        fmt::print("-> {}, {}\n", (s.dir / "design.csv").string(), (s.dir / "design.txt").string());
        return 0;
      }
      if (collect_->parsed()) {
        const Collected c = collect_results(s, runs);
        std::string missing;
        for (int m : c.missing) missing += fmt::format(" run_{}", m);
        fmt::print("results: {} of {} runs -> {}{}\n", c.rows, runs.size(),
                   (s.dir / "results.csv").string(), missing.empty() ? "" : "; missing:" + missing);
        if ((analyze_ || s.analyze) && c.rows > 0) analyze_results(s);
        write_report_or_warn(s.dir);
        return c.missing.empty() ? 0 : 1;
      }
      RunRequest req;
      req.jobs = jobs_;
      req.threads = threads_;
      req.analyze = analyze_;
      if (!only_.empty()) req.only = parse_run_list(only_);
      Cluster cluster;
      return run_study(s, req, cluster);
    });
  }

 private:
  void study_options(CLI::App* c) {
    c->add_option("study", study_, "study file (TOML)")->required()->check(CLI::ExistingFile);
    c->add_option("--set", sets_, "override a case key in every run, e.g. simulation.duration=5")
        ->take_all();
    c->add_option("--out", out_, "study folder (default: the study's out, or out/<name>)");
  }

  CLI::App *plan_ = nullptr, *run_ = nullptr, *collect_ = nullptr, *optimize_ = nullptr,
           *compare_ = nullptr;
  std::string study_, out_, only_, minimize_, cmp_out_;
  std::vector<std::string> sets_, inputs_;
  int jobs_ = 1, threads_ = 0;
  bool quiet_ = false, analyze_ = false;
  OptimizeRequest opt_;
  CompareOptions cmp_;
};

}  // namespace

std::unique_ptr<StudyCommands> add_study_commands(CLI::App& app) {
  return std::make_unique<StudyCommandsImpl>(app);
}

}  // namespace pdem
