// SPDX-License-Identifier: Apache-2.0
// Browser reports: one self-contained HTML file per run or study folder (data, pictures and the
// Vega-Lite chart libraries inlined), which opens offline in any browser.
//
//   pelletdem report DIR     (re)builds DIR/report.html
//
// A run folder (run.json; for a roller screen also kpis.json, streams.csv, partition.csv,
// classes.csv, particles.pvd + vtk/) gets the run page: the case, mass flow per stream against
// time with the steady window, partition curves, the indices with confidence intervals per screen
// and per sector, the mass balance, run time and throughput, a picture of the screen.
//
// A study folder gets the study page, each part where its file exists:
//   results.csv                              design table with results (one row per run)
//   analysis/<response>/analysis.json        `pelletdem doe analyze --out analysis/<response>`:
//   analysis/<response>/charts.json            model, coefficients, ANOVA, equation, Pareto,
//                                               normal / half-normal, main effects, interactions,
//                                               cube plot (also analysis.json + charts.json
//                                               directly in DIR: a `doe analyze` output folder)
//   optimize.json (or optimization.json, optimum.json)   the optimisation result, shown as tables
//   compare.json (or comparison.json)                    comparison of designs, side by side
//   study.json                                           the study's description, if any
//
// Charts need vega.min.js, vega-lite.min.js and vega-embed.min.js: from $PDEM_JS_DIR when set,
// else from <source dir>/node_modules (installed by scripts/setup with `npm ci`). Without them the
// page still has every table and says how to get the charts.
#pragma once

#include <filesystem>
#include <string>

namespace pdem {

struct ReportResult {
  std::filesystem::path file;  // DIR/report.html
  std::string kind;            // "run", "calibration" or "study"
  std::size_t charts = 0;      // charts on the page
  bool charts_drawn = false;   // false: the chart libraries were not found
};

// Builds DIR/report.html (written through a temporary file and a rename). Throws
// std::runtime_error when DIR is neither a run folder nor a study folder, or a file in it cannot
// be read.
ReportResult write_report(const std::filesystem::path& dir);

// write_report for the end of `pelletdem run` / `doe run`: prints where the report went (unless
// quiet) and, instead of throwing, a warning on stderr. Returns false when no report was written.
bool write_report_or_warn(const std::filesystem::path& dir, bool quiet = false);

}  // namespace pdem
