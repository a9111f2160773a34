// SPDX-License-Identifier: Apache-2.0
// `pelletdem compare`: run folders side by side with the differences to the first, flagged where
// beyond the combined 95 % intervals; cases run once and then taken from their finished folders.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  return pdem::test::fresh_dir("pdem_compare_" + name);
}

std::string read(const fs::path& p) {
  return pdem::test::read_text(p);
}

int run(const std::string& args, const fs::path& log) {
  return pdem::test::run_logged(std::string(PDEM_EXE) + " " + args, log);
}

// A finished screen run folder with made-up indices.
void fake_screen_run(const fs::path& dir, double gse, double loss, double ci_gse, double ci_loss) {
  fs::create_directories(dir);
  std::ofstream(dir / "run.json") << R"({"status": "complete", "case_hash": "x", "screen": {}})";
  const nlohmann::json k = {
      {"screen",
       {{"feed_tph", 130.0},
        {"total_loss_tph", loss},
        {"global_screening_efficiency", gse},
        {"onsize_contamination_share", nullptr}}},
      {"screen_ci95",
       {{"feed_tph", 0.0}, {"total_loss_tph", ci_loss}, {"global_screening_efficiency", ci_gse}}}};
  std::ofstream(dir / "kpis.json") << k.dump(2);
}

TEST(compareCli, FoldersSideBySideWithDifferencesToTheFirst) {
  const auto dir = temp_dir("folders");
  fake_screen_run(dir / "base", 0.80, 10.0, 0.01, 1.0);
  fake_screen_run(dir / "A1", 0.85, 10.5, 0.01, 1.0);
  fake_screen_run(dir / "A2", 0.78, 13.0, 0.01, 1.0);
  const fs::path out = dir / "cmp";
  ASSERT_EQ(run("compare " + (dir / "base").string() + " " + (dir / "A1").string() + " " +
                    (dir / "A2").string() + " --out " + out.string(),
                dir / "log.txt"),
            0)
      << read(dir / "log.txt");
  const std::string log = read(dir / "log.txt");
  // Rows in the order Barbabela e Silva (2017) lists the indices; GSE +0.05 is beyond
  // sqrt(0.01^2 + 0.01^2), the loss +0.5 is not.
  EXPECT_LT(log.find("feed_tph"), log.find("total_loss_tph")) << log;
  EXPECT_LT(log.find("total_loss_tph"), log.find("global_screening_efficiency")) << log;
  EXPECT_NE(log.find("Differences to base"), std::string::npos) << log;
  EXPECT_NE(log.find("+0.05*"), std::string::npos) << log;
  EXPECT_NE(log.find("+6.2 %"), std::string::npos) << log;
  EXPECT_NE(log.find("+0.5 "), std::string::npos) << log;
  EXPECT_NE(log.find("+3*"), std::string::npos) << log;  // loss 13 vs 10 with intervals of 1

  const auto j = nlohmann::json::parse(read(out / "compare.json"));
  ASSERT_EQ(j["columns"].size(), 3u);
  EXPECT_EQ(j["columns"][1]["label"], "A1");
  const auto& rows = j["rows"];
  const nlohmann::json* gse = nullptr;
  const nlohmann::json* share = nullptr;
  for (const auto& r : rows) {
    if (r["index"] == "global_screening_efficiency") gse = &r;
    if (r["index"] == "onsize_contamination_share") share = &r;
  }
  ASSERT_TRUE(gse && share);
  EXPECT_NEAR((*gse)["differences"][0]["delta"].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR((*gse)["differences"][0]["relative_percent"].get<double>(), 6.25, 1e-9);
  EXPECT_TRUE((*gse)["differences"][0]["beyond_ci95"].get<bool>());
  EXPECT_NEAR((*gse)["differences"][1]["delta"].get<double>(), -0.02, 1e-12);
  EXPECT_TRUE((*share)["values"][0].is_null());  // undefined index: n/a, no difference
  EXPECT_TRUE((*share)["differences"][0]["delta"].is_null());
  const std::string csv = read(out / "compare.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "index,base,A1,A2,delta_A1,rel_delta_A1,delta_A2,rel_delta_A2");
  EXPECT_NE(csv.find("\nfeed_tph,130,130,130,0,0,0,0\n"), std::string::npos) << csv;

  // A folder that is not a finished run is an error.
  fs::create_directories(dir / "empty");
  EXPECT_EQ(run("compare " + (dir / "base").string() + " " + (dir / "empty").string() + " --out " +
                    out.string(),
                dir / "log.txt"),
            1);
  EXPECT_NE(read(dir / "log.txt").find("not a finished run"), std::string::npos);
}

TEST(compareCli, CasesRunOnceThenComeFromTheirFolders) {
  const auto dir = temp_dir("cases");
  const std::string spheres = std::string(PDEM_SOURCE_DIR) + "/cases/two_spheres.toml";
  // The same case twice under two labels, one heavier: a run.json comparison.
  const fs::path heavy = dir / "heavy.toml";
  std::ofstream(heavy) << "extends = \"" << spheres
                       << "\"\n[set]\n\"material[0].density\" = 5600.0\n";
  const std::string args = "compare " + spheres + " " + heavy.string() + " --out " +
                           (dir / "cmp").string() + " --jobs 2 --set simulation.duration=5e-5";
  ASSERT_EQ(run(args, dir / "log.txt"), 0) << read(dir / "log.txt");
  std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("running 2 case(s), 2 at a time"), std::string::npos) << log;
  EXPECT_NE(log.find("run:rayleigh_time"), std::string::npos) << log;
  EXPECT_NE(log.find("+41.4 %"), std::string::npos) << log;  // T_R ~ sqrt(density): sqrt(2) - 1
  EXPECT_TRUE(fs::exists(dir / "cmp" / "two_spheres" / "run.json"));
  EXPECT_TRUE(fs::exists(dir / "cmp" / "heavy" / "run.json"));
  ASSERT_EQ(run(args, dir / "log.txt"), 0) << read(dir / "log.txt");
  log = read(dir / "log.txt");
  EXPECT_NE(log.find("two_spheres: finished in"), std::string::npos) << log;
  EXPECT_EQ(log.find("running"), std::string::npos) << log;
  EXPECT_NE(log.find("+41.4 %"), std::string::npos) << log;
}

}  // namespace
