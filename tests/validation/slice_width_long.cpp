// SPDX-License-Identifier: Apache-2.0
// Long validation (label "long", about 20 minutes on 2 cores): the base screen's 100 mm
// periodic slice, which the main job runs, screens as its 300 mm slice does. The source study
// found a 300 mm slice reproduces the full screen's return rate; the quickstart rests on the
// 100 mm one reproducing the 300 mm one. Each index is a mean over batches of the steady
// window with a 95 % interval; the two slices agree when their difference lies within the two
// intervals combined (sqrt(ci_a^2 + ci_b^2): a two-sample test at about the 5 % level).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using pdem::test::fresh_dir;
using pdem::test::read_text;
using pdem::test::run_logged;

nlohmann::json run_slice(const fs::path& dir, const std::string& case_name) {
  const fs::path out = dir / case_name;
  const std::string cmd = std::string(PDEM_EXE) + " run " + PDEM_SOURCE_DIR + "/cases/" +
                          case_name + ".toml --out " + out.string() + " -q";
  EXPECT_EQ(run_logged(cmd, dir / (case_name + ".log")), 0)
      << read_text(dir / (case_name + ".log"));
  return nlohmann::json::parse(read_text(out / "kpis.json"));
}

TEST(SliceWidth, TheHundredMillimetreSliceScreensAsTheThreeHundred) {
  const fs::path dir = fresh_dir("pdem_slice_width");
  const nlohmann::json narrow = run_slice(dir, "base_slice100");
  const nlohmann::json wide = run_slice(dir, "base_slice300");
  ASSERT_TRUE(narrow["window"]["steady"].get<bool>());
  ASSERT_TRUE(wide["window"]["steady"].get<bool>());
  for (const char* key :
       {"return_rate", "fines_removal_efficiency", "product_screening_efficiency"}) {
    const double a = narrow["screen"][key].get<double>(), b = wide["screen"][key].get<double>();
    const double ca = narrow["screen_ci95"][key].get<double>(),
                 cb = wide["screen_ci95"][key].get<double>();
    EXPECT_LE(std::fabs(a - b), std::hypot(ca, cb))
        << key << ": 100 mm " << a << " +- " << ca << ", 300 mm " << b << " +- " << cb;
  }
}

}  // namespace
