// SPDX-License-Identifier: Apache-2.0
// The reports in a real browser: a synthetic screen run and a synthetic study, their pages built
// by `pelletdem report`, opened in headless Chromium by tests/regression/report_check.mjs, which
// fails on any console error, page error, network request or chart that did not render, and
// saves a screenshot of each page.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/cli.hpp"
#include "support/report_fixtures.hpp"

namespace {

namespace fs = std::filesystem;

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Why the browser check cannot run here ("" when it can).
std::string missing_tools() {
  const fs::path src(PDEM_SOURCE_DIR);
  if (sh("command -v node > /dev/null 2>&1") != 0) return "no node (scripts/setup installs nodejs)";
  const char* chromium = std::getenv("PDEM_CHROMIUM");
  if (!fs::exists(chromium ? chromium : "/usr/bin/chromium"))
    return "no /usr/bin/chromium (scripts/setup installs it)";
  if (!fs::exists(src / "node_modules" / "playwright-core") ||
      !fs::exists(src / "node_modules" / "vega" / "build" / "vega.min.js"))
    return "no node_modules (scripts/setup runs npm ci)";
  return "";
}

TEST(ReportBrowser, RunAndStudyPagesRenderInChromium) {
  if (const std::string why = missing_tools(); !why.empty()) {
    // CI runs after scripts/setup, which installs them: there a missing tool is a failure.
    if (std::getenv("CI") != nullptr) FAIL() << why;
    GTEST_SKIP() << why;
  }
  const fs::path root = fs::temp_directory_path() / "pdem_report_browser";
  const fs::path run = pdem::test::make_report_run(root / "run");
  const fs::path tables = pdem::test::make_report_run(root / "run_tables_only");
  const fs::path study = pdem::test::make_report_study(root / "study", PDEM_EXE);
  const fs::path calibration = pdem::test::make_report_calibration(root / "calibration");
  const fs::path log = root / "report.log";
  const std::string exe = PDEM_EXE;
  for (const fs::path& d : {run, study, study / "runs" / "run_1", calibration})
    ASSERT_EQ(sh(fmt::format("\"{}\" report \"{}\" >> \"{}\" 2>&1", exe, d.string(), log.string())),
              0)
        << pdem::test::read_text(log);
  ASSERT_EQ(sh(fmt::format("PDEM_JS_DIR=/nonexistent \"{}\" report \"{}\" >> \"{}\" 2>&1", exe,
                           tables.string(), log.string())),
            0)
      << pdem::test::read_text(log);
  EXPECT_NE(pdem::test::read_text(log).find("tables only"), std::string::npos)
      << pdem::test::read_text(log);

  const fs::path shots = root / "screenshots";
  const fs::path out = root / "check.log";
  const std::string cmd = fmt::format(
      "cd \"{0}\" && node tests/regression/report_check.mjs --shots \"{1}\" "
      "\"{2}/report.html=charts:6\" "
      "\"{3}/report.html=charts:13\" \"{4}/report.html=tables\" \"{5}/report.html=plain\" "
      "\"{6}/report.html=charts:4\" > \"{7}\" 2>&1",
      PDEM_SOURCE_DIR, shots.string(), run.string(), study.string(), tables.string(),
      (study / "runs" / "run_1").string(), calibration.string(), out.string());
  const int rc = sh(cmd);
  const std::string report = pdem::test::read_text(out);
  EXPECT_EQ(rc, 0) << report;
  EXPECT_EQ(std::count(report.begin(), report.end(), '\n'), 5) << report;
  for (const char* shot :
       {"run.png", "study.png", "run_tables_only.png", "run_1.png", "calibration.png"})
    EXPECT_TRUE(fs::exists(shots / shot)) << shot;
  std::cout << "screenshots in " << shots.string() << "\n";
}

}  // namespace
