// SPDX-License-Identifier: Apache-2.0
// The `pelletdem doe` subcommands.
#include "cli/doe_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "analysis/doe.hpp"
#include "analysis/doe_report.hpp"
#include "cli/cli_checks.hpp"

namespace pdem {
namespace {

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

class DoeCommandsImpl final : public DoeCommands {
 public:
  explicit DoeCommandsImpl(CLI::App& app) {
    doe_ = app.add_subcommand("doe", "designed experiments");
    doe_->require_subcommand(1);
    analyze_ = doe_->add_subcommand(
        "analyze", "fit a two-level factorial model to a results table (Minitab-style)");
    analyze_->add_option("results", results_, "results table (CSV with a header row)")
        ->required()
        ->check(CLI::ExistingFile);
    analyze_->add_option("--response", opt_response_, "response column")->required();
    analyze_
        ->add_option("--factor", factors_,
                     "factor column; repeat for each factor, lettered A, B, ... in order")
        ->required()
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    analyze_->add_option("--terms", options_.terms,
                         "model terms, e.g. \"A C D AC AD\" (default: every estimable term)");
    analyze_
        ->add_option("--max-order", options_.max_order,
                     "highest interaction order of the default model (0: no limit)")
        ->check(CLI::NonNegativeNumber);
    analyze_->add_flag("--reduce", options_.reduce, "backward elimination at --alpha");
    analyze_->add_option("--alpha", options_.alpha, "significance level (default 0.05)")
        ->check(CLI::Range(0.0, 1.0));
    analyze_->add_flag("--no-hierarchy", no_hierarchy_,
                       "let --reduce drop terms contained in higher-order terms");
    analyze_->add_option("--cube", options_.cube, "cube-plot factors, e.g. ABD (default ABC)");
    analyze_->add_option("--out", out_, "output folder")->required();
    analyze_->add_flag("--quiet,-q", quiet_, "print only where the files went");
  }

  bool parsed() const override { return analyze_->parsed(); }

  int run() const override {
    return cli::guarded([&] {
      DoeOptions o = options_;
      o.hierarchy = !no_hierarchy_;
      const DoeData data = read_doe_csv(results_, opt_response_, factors_);
      const DoeAnalysis a = analyze_doe(data, o);
      const std::filesystem::path dir(out_);
      std::filesystem::create_directories(dir);
      write_file(dir / "analysis.json", doe_analysis_json(a).dump(2) + "\n");
      write_file(dir / "terms.csv", doe_terms_csv(a));
      write_file(dir / "charts.json", doe_charts_json(a).dump(2) + "\n");
      if (!quiet_) fmt::print("{}\n", doe_summary_text(a));
      for (const auto& w : a.warnings)
        if (quiet_) fmt::print(stderr, "warning: {}\n", w);
      fmt::print("-> {}, {}, {}\n", (dir / "analysis.json").string(), (dir / "terms.csv").string(),
                 (dir / "charts.json").string());
      return 0;
    });
  }

 private:
  CLI::App* doe_ = nullptr;
  CLI::App* analyze_ = nullptr;
  std::string results_, opt_response_, out_;
  std::vector<std::string> factors_;
  DoeOptions options_;
  bool no_hierarchy_ = false, quiet_ = false;
};

}  // namespace

std::unique_ptr<DoeCommands> add_doe_commands(CLI::App& app) {
  return std::make_unique<DoeCommandsImpl>(app);
}

}  // namespace pdem
