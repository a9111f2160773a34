// SPDX-License-Identifier: Apache-2.0
#include "report/report.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "io/atomic_file.hpp"
#include "report/html.hpp"
#include "report/pages.hpp"

namespace pdem {

namespace fs = std::filesystem;

ReportResult write_report(const fs::path& dir) {
  using namespace report;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": not a folder");
  ReportResult r;
  r.file = dir / "report.html";
  const std::string name = fs::absolute(dir).lexically_normal().filename().string();
  std::optional<Page> page;
  if (auto run = read_json(dir / "run.json")) {
    r.kind = "run";
    const std::string what = run->contains("screen") ? "Roller screen run" : "Run";
    page.emplace(what + ": " + name,
                 fmt::format("{} · {} · pelletdem {}", run->value("case", std::string("?")),
                             run->value("status", std::string("?")),
                             run->value("version", std::string("?"))));
    build_run_page(*page, dir, *run);
  } else if (is_calibration_dir(dir)) {
    r.kind = "calibration";
    page.emplace("Calibration rigs: " + name, dir.string());
    build_calibration_page(*page, dir);
  } else if (is_study_dir(dir)) {
    r.kind = "study";
    page.emplace("Study: " + name, dir.string());
    build_study_page(*page, dir);
  } else {
    throw std::runtime_error(
        dir.string() +
        ": neither a run folder (run.json), a calibration folder (calibration.json) nor a "
        "study folder (results.csv, "
        "analysis/<response>/analysis.json, analysis.json, optimize.json, "
        "compare.json)");
  }
  const JsLibraries js = page->charts() ? find_js_libraries() : JsLibraries{};
  r.charts = page->charts();
  r.charts_drawn = r.charts > 0 && js.ok();
  write_file_atomic(r.file, page->finish(js));
  return r;
}

bool write_report_or_warn(const fs::path& dir, bool quiet) {
  try {
    const ReportResult r = write_report(dir);
    if (!quiet) fmt::print("report -> {}\n", r.file.string());
    if (r.charts && !r.charts_drawn)
      fmt::print(stderr,
                 "warning: {}: tables only; the charts need the Vega-Lite libraries "
                 "(run scripts/setup, or set PDEM_JS_DIR)\n",
                 r.file.string());
    return true;
  } catch (const std::exception& e) {
    fmt::print(stderr, "warning: no report: {}\n", e.what());
    return false;
  }
}

}  // namespace pdem
