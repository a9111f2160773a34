// SPDX-License-Identifier: Apache-2.0
// A run killed with SIGKILL (a power cut, the out-of-memory killer) leaves a folder that says
// how far it got: run.json still "running" but with the steps, time and balance of the last
// finished time bin, agreeing with the tables written with it; `pelletdem kpis` reads it as a
// partial run and says so, instead of presenting it as a finished one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "io/csv_table.hpp"
#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

TEST(KilledRun, FolderSaysHowFarItGot) {
  const fs::path dir = pdem::test::fresh_dir("pdem_killed_run");
  const fs::path out = dir / "out";
  const std::string quickstart = std::string(PDEM_SOURCE_DIR) + "/cases/quickstart.toml";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(PDEM_EXE, PDEM_EXE, "run", quickstart.c_str(), "-q", "--threads", "1", "--out",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for three finished time bins (0.5 s each), then kill without warning.
  nlohmann::json run;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    try {
      run = nlohmann::json::parse(pdem::test::read_text(out / "run.json"));
    } catch (const std::exception&) {
      continue;  // not there yet (it is replaced whole, never seen half-written)
    }
    if (run.value("simulated_time", 0.0) >= 1.5) break;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  run = nlohmann::json::parse(pdem::test::read_text(out / "run.json"));
  EXPECT_EQ(run["status"], "running");
  const double t = run["simulated_time"].get<double>();
  ASSERT_GE(t, 1.5);
  EXPECT_GT(run["steps"].get<long>(), 0);
  // The balance written with the tables is the tables' own: every collected particle a row.
  const pdem::CsvTable collected(out / "collected.csv");
  std::uint64_t n = 0;
  for (const auto& [sink, count] : run["balance"]["collected"].items())
    n += count.get<std::uint64_t>();
  EXPECT_EQ(collected.rows(), n);
  for (std::size_t r = 0; r < collected.rows(); ++r) EXPECT_LE(collected.number(r, 0), t + 1e-9);
  // kpis: the indices of what it did, with a warning that names the partial run.
  const int rc =
      pdem::test::run_logged(std::string(PDEM_EXE) + " kpis " + out.string(), dir / "kpis.txt");
  const std::string log = pdem::test::read_text(dir / "kpis.txt");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_NE(log.find("the run is running at"), std::string::npos) << log;
  const auto kpis = nlohmann::json::parse(pdem::test::read_text(out / "kpis.json"));
  EXPECT_EQ(kpis["run_status"], "running");
}

}  // namespace
