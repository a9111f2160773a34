// SPDX-License-Identifier: Apache-2.0
// pelletdem: the command line.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>

#include "cli/bed_command.hpp"
#include "cli/calibrate_command.hpp"
#include "cli/cli_checks.hpp"
#include "cli/doe_command.hpp"
#include "cli/screen_output.hpp"
#include "cli/study_command.hpp"
#include "io/atomic_file.hpp"
#include "io/case_file.hpp"
#include "io/runner.hpp"
#include "pelletdem/version.hpp"
#include "report/report.hpp"
#include "report/screen_drawing.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pelletdem: DEM of green iron-ore pellets on roller screens"};
  app.set_version_flag("--version", std::string("pelletdem ") + pdem::k_version);
  app.require_subcommand(1);

  std::string case_path, out_dir;
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false;
  bool resume = false;
  std::string from_checkpoint;

  auto* run = app.add_subcommand("run", "run a case file and write its results");
  run->add_option("case", case_path, "case file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out", out_dir, "output folder (default out/<case name>)");
  run->add_option("--threads", threads, "OpenMP threads (results are identical for any count)")
      ->check(pdem::cli::positive);
  run->add_option("--set", sets, "override a case key, e.g. --set simulation.dt=1e-7")->take_all();
  run->add_flag("--quiet,-q", quiet, "no progress line");
  auto* from_opt =
      run->add_option(
             "--from-checkpoint", from_checkpoint,
             "start from another run's checkpoint (a bed on the same screen), not from the "
             "case's start")
          ->check(CLI::ExistingFile);
  run->add_flag("--resume", resume,
                "go on from the newest checkpoint in the output folder (the same case, possibly "
                "with a longer duration): the same results as a run never stopped")
      ->excludes(from_opt);

  auto* check = app.add_subcommand("check", "parse and validate a case file, run nothing");
  check->add_option("case", case_path, "case file (TOML)")->required()->check(CLI::ExistingFile);
  check->add_option("--set", sets, "override a case key")->take_all();

  std::string drawing_out;
  auto* draw = app.add_subcommand(
      "draw", "draw a roller screen's geometry as the case builds it (labelled SVG), run nothing");
  draw->add_option("case", case_path, "case file (TOML) with a [screen]")
      ->required()
      ->check(CLI::ExistingFile);
  draw->add_option("--out", drawing_out, "SVG file to write (default <case name>_screen.svg)");
  draw->add_option("--set", sets, "override a case key")->take_all();

  std::string kpi_dir;
  auto* kpis = app.add_subcommand("kpis", "(re)compute the screening indices of a run folder");
  kpis->add_option("dir", kpi_dir, "output folder of a roller-screen run")
      ->required()
      ->check(CLI::ExistingDirectory);

  std::string report_dir;
  auto* report = app.add_subcommand(
      "report", "(re)build DIR/report.html from a run or study folder (opens offline)");
  report->add_option("dir", report_dir, "run folder (run.json) or study folder (results.csv, ...)")
      ->required()
      ->check(CLI::ExistingDirectory);

  const auto doe = pdem::add_doe_commands(app);
  const auto study = pdem::add_study_commands(app);  // doe plan/run/collect, optimize, compare
  const auto calibrate = pdem::add_calibrate_command(app);
  const auto bed = pdem::add_bed_command(app);

  if (const int rc = pdem::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (study->parsed()) return study->run();
  if (calibrate->parsed()) return calibrate->run();
  if (bed->parsed()) return bed->run();
  if (doe->parsed()) return doe->run();
  if (report->parsed()) {
    return pdem::cli::guarded([&] {
      const pdem::ReportResult r = pdem::write_report(report_dir);
      fmt::print(
          "{} report -> {}{}\n", r.kind, r.file.string(),
          r.charts && !r.charts_drawn
              ? " (tables only: the charts need scripts/setup's node_modules, or PDEM_JS_DIR)"
              : "");
      return 0;
    });
  }
  if (kpis->parsed()) return pdem::cli::guarded([&] { return pdem::report_screen_kpis(kpi_dir); });
  return pdem::cli::guarded([&] {
    const pdem::Case c = pdem::load_case(case_path, sets);
    for (const auto& w : c.warnings) fmt::print(stderr, "warning: {}\n", w);
    if (draw->parsed()) {
      if (!c.screen.present) {
        fmt::print(stderr, "error: {}: no [screen] to draw\n", case_path);
        return 2;
      }
      const std::string file = drawing_out.empty() ? c.model.name + "_screen.svg" : drawing_out;
      pdem::write_file_atomic(file, pdem::report::screen_drawing_svg(c.model, c.screen) + "\n");
      fmt::print("{}: the screen as built -> {}\n", case_path, file);
      return 0;
    }
    if (check->parsed()) {
      const pdem::Model& m = c.model;
      const std::size_t walls =
          m.planes.size() + m.rects.size() + m.boxes.size() + m.cylinders.size() + m.meshes.size();
      fmt::print(
          "{}: ok: {} materials, {} particles, {} walls, {} factories, {} sinks, dt = {:.4g} s "
          "({:.0f} % of the Rayleigh time), {} steps\n",
          case_path, m.materials.size(), c.particles.size(), walls, m.factories.size(),
          m.sinks.size(), m.dt, c.rayleigh_time > 0 ? 100.0 * m.dt / c.rayleigh_time : 0.0,
          static_cast<long long>(std::ceil(m.duration / m.dt - 1e-9)));
      const pdem::MemoryEstimate me = pdem::memory_estimate(c);
      fmt::print(
          "memory: at most ~{:.3g} particles at once (all it places and inserts, or a domain "
          "packed full), ~{:.3g} GB; a checkpoint ~{:.3g} MB (two kept)\n",
          me.particles, me.bytes / 1e9, me.checkpoint_bytes / 1e6);
      if (c.screen.present) pdem::print_screen_summary(m, c.screen);
      return 0;
    }
    pdem::RunOptions opt;
    opt.out_dir =
        out_dir.empty() ? (std::filesystem::path("out") / c.model.name).string() : out_dir;
    opt.threads = threads;
    opt.quiet = quiet;
    opt.resume = resume;
    opt.from_checkpoint = from_checkpoint;
    if (c.screen.present)
      opt.screen_svg = pdem::report::screen_drawing_svg(c.model, c.screen) + "\n";
    const pdem::RunSummary r = pdem::run_case(c, opt);
    fmt::print("{}: {} steps, {:.3g} particle-steps/s, {:.2f} s wall -> {}/run.json{}\n", case_path,
               r.steps, r.wall_seconds > 0 ? r.particle_steps / r.wall_seconds : 0.0,
               r.wall_seconds, opt.out_dir, r.interrupted ? " (interrupted)" : "");
    if (c.screen.present && !r.interrupted) pdem::report_screen_kpis(opt.out_dir);
    pdem::write_report_or_warn(opt.out_dir);
    return r.interrupted ? 130 : 0;
  });
}
