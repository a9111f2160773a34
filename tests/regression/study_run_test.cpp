// SPDX-License-Identifier: Apache-2.0
// `pelletdem doe run / collect` end to end on a tiny engine case (two spheres, a few hundred
// steps): every run in its own folder, results.csv, resuming (a half-finished folder is redone, a
// finished one kept), --only and collect, --analyze, and the same study over two MPI ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/csv_table.hpp"
#include "study/cluster.hpp"
#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  return pdem::test::fresh_dir("pdem_study_run_" + name);
}

std::string read(const fs::path& p) {
  return pdem::test::read_text(p);
}

int run(const std::string& cmd, const fs::path& log) {
  return pdem::test::run_logged(cmd, log);
}

// A 2^2 on density and restitution with a centre point: 5 runs of 0.1 ms (1000 steps).
fs::path write_study(const fs::path& dir) {
  const fs::path p = dir / "spheres.toml";
  std::ofstream(p) << "[study]\nbase = \"" << PDEM_SOURCE_DIR
                   << "/cases/two_spheres.toml\"\nout = \"" << (dir / "study").string()
                   << "\"\nduration_s = 0.0001\n"
                      "set = [\"output.particles_interval=1e-5\"]\n"
                      "responses = [\"run:rayleigh_time\", \"run:steps\", "
                      "{ name = \"inserted\", key = \"run:balance.inserted\" }]\n"
                      "[design]\ncentre_points = 1\nseed = 5\n"
                      "[[factor]]\nname = \"density\"\nkey = \"material[0].density\"\n"
                      "levels = [2500, 3000]\n"
                      "[[factor]]\nname = \"restitution\"\nkey = \"interaction[0].restitution\"\n"
                      "levels = [0.5, 1.0]\n";
  return p;
}

const std::string k_exe = PDEM_EXE;

void expect_results(const fs::path& csv) {
  const pdem::CsvTable t(csv);
  ASSERT_EQ(t.rows(), 5u);
  EXPECT_EQ(t.header(),
            (std::vector<std::string>{"std_order", "run_order", "density", "restitution",
                                      "run_rayleigh_time", "run_steps", "inserted"}));
  const double density[5] = {2500, 3000, 2500, 3000, 2750};
  const double restitution[5] = {0.5, 0.5, 1, 1, 0.75};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(t.number(i, 0), static_cast<double>(i + 1));
    EXPECT_EQ(t.number(i, 2), density[i]);
    EXPECT_EQ(t.number(i, 3), restitution[i]);
    EXPECT_EQ(t.number(i, 5), 1000);  // 0.1 ms at dt = 1e-7
    EXPECT_EQ(t.number(i, 6), 2);     // the two spheres
    // T_R grows as the square root of the density.
    EXPECT_NEAR(t.number(i, 4) / t.number(0, 4), std::sqrt(density[i] / 2500), 1e-12);
  }
}

TEST(studyRun, RunsEveryCaseInItsFolderAndCollectsResults) {
  const auto dir = temp_dir("all");
  const fs::path study = write_study(dir);
  ASSERT_EQ(run(k_exe + " doe run " + study.string() + " --jobs 2 --analyze", dir / "log.txt"), 0)
      << read(dir / "log.txt");
  const std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("5 to run; 2 at a time, 1 thread each"), std::string::npos) << log;
  EXPECT_NE(log.find("[5/5] run_"), std::string::npos) << log;
  EXPECT_NE(log.find("ETA"), std::string::npos) << log;
  const fs::path root = dir / "study";
  expect_results(root / "results.csv");
  for (int k = 1; k <= 5; ++k) {
    const fs::path rd = root / "runs" / ("run_" + std::to_string(k));
    const auto j = nlohmann::json::parse(read(rd / "run.json"));
    EXPECT_EQ(j["status"], "complete");
    EXPECT_EQ(j["threads"], 1);
    const auto sr = nlohmann::json::parse(read(rd / "study_run.json"));
    EXPECT_EQ(sr["std_order"], k);
    EXPECT_EQ(sr["case_hash"], j["case_hash"]);
  }
  EXPECT_TRUE(fs::exists(root / "design.csv"));
  const auto a =
      nlohmann::json::parse(read(root / "analysis" / "run_rayleigh_time" / "analysis.json"));
  EXPECT_EQ(a["factors"][0]["name"], "density");
  EXPECT_TRUE(fs::exists(root / "analysis" / "run_rayleigh_time" / "summary.txt"));
}

TEST(studyRun, ResumeKeepsFinishedRunsAndRedoesHalfFinishedOnes) {
  const auto dir = temp_dir("resume");
  const fs::path study = write_study(dir);
  ASSERT_EQ(run(k_exe + " doe run " + study.string(), dir / "log.txt"), 0) << read(dir / "log.txt");
  const fs::path runs = dir / "study" / "runs";
  std::ofstream(runs / "run_1" / "marker.txt") << "kept\n";
  // run_2 stopped after a checkpoint: run.json says "running", a stray file lies there; it goes
  // on from its checkpoint (its files kept). run_5 stopped before its first: redone afresh.
  std::string rj = read(runs / "run_2" / "run.json");
  rj.replace(rj.find("\"complete\""), 10, "\"running\"");
  std::ofstream(runs / "run_2" / "run.json") << rj;
  std::ofstream(runs / "run_2" / "stray.txt") << "half\n";
  {
    std::string rj5 = read(runs / "run_5" / "run.json");
    rj5.replace(rj5.find("\"complete\""), 10, "\"running\"");
    std::ofstream(runs / "run_5" / "run.json") << rj5;
    std::ofstream(runs / "run_5" / "stray.txt") << "half\n";
    fs::remove_all(runs / "run_5" / "checkpoints");
  }
  // run_3 never wrote run.json; run_4 is gone.
  fs::remove(runs / "run_3" / "run.json");
  fs::remove_all(runs / "run_4");
  ASSERT_EQ(run(k_exe + " doe run " + study.string(), dir / "log.txt"), 0) << read(dir / "log.txt");
  const std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("5 of 5 runs here: 1 finished (kept), 3 half-finished and 0 with changed "
                     "settings (redone), 4 to run"),
            std::string::npos)
      << log;
  EXPECT_TRUE(fs::exists(runs / "run_1" / "marker.txt"));
  EXPECT_NE(log.find("1 of the half-finished go on from their checkpoints"), std::string::npos)
      << log;
  EXPECT_TRUE(fs::exists(runs / "run_2" / "stray.txt"));
  EXPECT_TRUE(
      nlohmann::json::parse(read(runs / "run_2" / "run.json")).contains("resumed_from_time"));
  EXPECT_FALSE(fs::exists(runs / "run_5" / "stray.txt"));
  for (int k = 2; k <= 5; ++k)
    EXPECT_EQ(
        nlohmann::json::parse(read(runs / ("run_" + std::to_string(k)) / "run.json"))["status"],
        "complete");
  expect_results(dir / "study" / "results.csv");

  // Other settings for every run (a --set): finished folders no longer count.
  ASSERT_EQ(run(k_exe + " doe run " + study.string() + " --only 1,5 --set simulation.seed=9",
                dir / "log.txt"),
            0)
      << read(dir / "log.txt");
  EXPECT_NE(read(dir / "log.txt")
                .find("2 of 5 runs here: 0 finished (kept), 0 half-finished and 2 "
                      "with changed settings (redone)"),
            std::string::npos)
      << read(dir / "log.txt");
  EXPECT_FALSE(fs::exists(runs / "run_1" / "marker.txt"));

  // collect: every finished folder whose levels are the plan's; a missing one is listed.
  fs::remove_all(runs / "run_3");
  EXPECT_EQ(run(k_exe + " doe collect " + study.string(), dir / "log.txt"), 1);
  EXPECT_NE(read(dir / "log.txt").find("results: 4 of 5 runs"), std::string::npos)
      << read(dir / "log.txt");
  EXPECT_NE(read(dir / "log.txt").find("missing: run_3"), std::string::npos);
  EXPECT_EQ(pdem::CsvTable(dir / "study" / "results.csv").rows(), 4u);
  ASSERT_EQ(run(k_exe + " doe run " + study.string() + " --only 3", dir / "log.txt"), 0);
  EXPECT_EQ(run(k_exe + " doe collect " + study.string(), dir / "log.txt"), 0)
      << read(dir / "log.txt");
  EXPECT_EQ(pdem::CsvTable(dir / "study" / "results.csv").rows(), 5u);
}

TEST(studyRun, FailedRunsAreReportedAndLeftOut) {
  const auto dir = temp_dir("fail");
  const fs::path study = write_study(dir);
  // A mistake in the case: refused before anything runs, naming the run.
  EXPECT_EQ(
      run(k_exe + " doe run " + study.string() + " --set simulation.dt=1e-3", dir / "log.txt"), 2);
  EXPECT_NE(read(dir / "log.txt").find("in run 1 of study spheres"), std::string::npos)
      << read(dir / "log.txt");
  EXPECT_FALSE(fs::exists(dir / "study" / "runs"));
  // A failure while running (the file system refuses a particle file name longer than its
  // 255-byte limit): every run fails, none is collected, and the log of each says why.
  EXPECT_EQ(run(k_exe + " doe run " + study.string() +
                    " --set output.particles_csv=" + std::string(300, 'p') + ".csv",
                dir / "log.txt"),
            1);
  const std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("FAILED (exit 1)"), std::string::npos) << log;
  EXPECT_NE(log.find("cannot write"), std::string::npos) << log;
  EXPECT_NE(log.find("results: 0 of 5 runs"), std::string::npos) << log;
  EXPECT_NE(read(dir / "study" / "runs" / "run_2" / "log.txt").find("cannot write"),
            std::string::npos);
}

TEST(studyRun, TwoMpiRanksShareTheRuns) {
  if (!pdem::Cluster::built_with_mpi()) GTEST_SKIP() << "built without MPI";
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  const auto dir = temp_dir("mpi");
  const fs::path study = write_study(dir);
  ASSERT_EQ(run("mpirun --allow-run-as-root --oversubscribe -np 2 " + k_exe + " doe run " +
                    study.string(),
                dir / "log.txt"),
            0)
      << read(dir / "log.txt");
  const std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("rank 0/2: doe run spheres: 3 of 5 runs here"), std::string::npos) << log;
  EXPECT_NE(log.find("rank 1/2: doe run spheres: 2 of 5 runs here"), std::string::npos) << log;
  EXPECT_EQ(log.find("results: 5 of 5 runs"), log.rfind("results: 5 of 5 runs"));  // rank 0 only
  expect_results(dir / "study" / "results.csv");
}

}  // namespace
