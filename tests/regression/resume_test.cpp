// SPDX-License-Identifier: Apache-2.0
// Checkpoint and resume: a run killed without warning (SIGKILL, at a moment drawn at random) or
// stopped with SIGINT and then resumed with --resume, on another thread count, writes the same
// bytes as a run never stopped, in every output but the timings; a corrupted newest checkpoint is
// skipped for the one before it; a checkpoint of another model is refused.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include "io/csv_table.hpp"
#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

// The quickstart screen for 2 s (`duration`) with every output a run can write, a checkpoint
// every 0.25 s.
std::vector<std::string> run_args(const fs::path& out, const char* threads,
                                  const char* duration = "simulation.duration=2") {
  return {PDEM_EXE,
          "run",
          std::string(PDEM_SOURCE_DIR) + "/cases/quickstart.toml",
          "-q",
          "--threads",
          threads,
          "--out",
          out.string(),
          "--set",
          duration,
          "--set",
          "output.checkpoint_interval=0.25",
          "--set",
          "output.particles_csv=particles.csv",
          "--set",
          "output.particles_interval=0.25",
          "--set",
          "output.vtk_interval=0.5"};
}

pid_t spawn(std::vector<std::string> args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    dup2(null, STDERR_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

std::string command(const std::vector<std::string>& args) {
  std::string c;
  for (const auto& a : args) c += (c.empty() ? "" : " ") + a;
  return c;
}

// Waits until run.json names a checkpoint at or after t_min (s); false after five minutes.
bool wait_for_checkpoint(const fs::path& out, double t_min) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      const auto run = nlohmann::json::parse(pdem::test::read_text(out / "run.json"));
      if (run.contains("checkpoint") && run.value("simulated_time", 0.0) >= t_min) return true;
    } catch (const std::exception&) {
    }
  }
  return false;
}

// Every file of `a` (but the timings) has the same bytes in `b`, and no file of `b` is missing
// from `a`; run.json agrees in everything but its timings.
void expect_same_outputs(const fs::path& a, const fs::path& b) {
  const std::set<std::string> timings = {"performance.csv", "run.json", "report.html"};
  std::size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    const fs::path rel = fs::relative(e.path(), a);
    if (!e.is_regular_file() || timings.count(rel.string()) ||
        rel.begin()->string() == "checkpoints")
      continue;
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    EXPECT_TRUE(pdem::test::read_text(e.path()) == pdem::test::read_text(b / rel))
        << rel << " differs";
    ++compared;
  }
  for (const auto& e : fs::recursive_directory_iterator(b))
    EXPECT_TRUE(fs::exists(a / fs::relative(e.path(), b))) << e.path() << " is not in " << a;
  // the tables, the particle table, 5 + 5 ParaView frames and their indices, the indices
  EXPECT_GE(compared, 18u);
  auto ja = nlohmann::json::parse(pdem::test::read_text(a / "run.json"));
  auto jb = nlohmann::json::parse(pdem::test::read_text(b / "run.json"));
  for (const char* k :
       {"wall_seconds", "particle_steps_per_second", "timings", "thread_busy_seconds",
        "thread_wait_fraction", "threads", "engine_bytes", "resumed_from_time", "checkpoint_writes",
        // steps whose deferred half-kick was finished where the run stopped (and, with it,
        // which step evaluated the pairs): the same bits
        "pairs_in_first_pass", "walls_in_first_pass"}) {
    ja.erase(k);
    jb.erase(k);
  }
  EXPECT_EQ(ja, jb);
}

class Resume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // ctest runs each test in a process of its own, side by side: a folder per process.
    dir_ = pdem::test::fresh_dir("pdem_resume_" + std::to_string(::getpid()));
    ASSERT_EQ(wait_exit(spawn(run_args(dir_ / "reference", "1"))), 0);
  }
  static fs::path dir_;
};
fs::path Resume::dir_;

TEST_F(Resume, KilledAtARandomMomentResumesToTheSameBytes) {
  std::random_device rd;
  const unsigned seed = rd();
  std::mt19937 gen(seed);
  const int delay_ms = std::uniform_int_distribution<int>(0, 1000)(gen);
  const fs::path out = dir_ / "killed";
  fs::remove_all(out);
  const pid_t pid = spawn(run_args(out, "2"));
  ASSERT_TRUE(wait_for_checkpoint(out, 0.25));
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  kill(pid, SIGKILL);
  const int rc = wait_exit(pid);
  const auto run = nlohmann::json::parse(pdem::test::read_text(out / "run.json"));
  SCOPED_TRACE("killed " + std::to_string(delay_ms) + " ms after the first checkpoint, at t = " +
               std::to_string(run.value("simulated_time", 0.0)) + " s");
  // (killed: -9; or it had finished before the signal came: 0)
  EXPECT_TRUE(rc == -SIGKILL || rc == 0) << rc;
  auto resume = run_args(out, "1");
  resume.push_back("--resume");
  ASSERT_EQ(pdem::test::run_logged(command(resume), dir_ / "killed.log"), 0)
      << pdem::test::read_text(dir_ / "killed.log");
  expect_same_outputs(dir_ / "reference", out);
}

TEST_F(Resume, InterruptedRunCheckpointsWhereItStopped) {
  const fs::path out = dir_ / "interrupted";
  fs::remove_all(out);
  const pid_t pid = spawn(run_args(out, "2"));
  ASSERT_TRUE(wait_for_checkpoint(out, 0.5));
  kill(pid, SIGINT);
  ASSERT_EQ(wait_exit(pid), 130);
  const auto run = nlohmann::json::parse(pdem::test::read_text(out / "run.json"));
  EXPECT_EQ(run["status"], "interrupted");
  // Its checkpoint is the state where it stopped, not the last periodic one.
  const std::string ckpt = run["checkpoint"].get<std::string>();
  const long step = std::stol(ckpt.substr(ckpt.find('_') + 1));
  EXPECT_EQ(step, run["steps"].get<long>());
  auto resume = run_args(out, "2");
  resume.push_back("--resume");
  ASSERT_EQ(pdem::test::run_logged(command(resume), dir_ / "interrupted.log"), 0)
      << pdem::test::read_text(dir_ / "interrupted.log");
  expect_same_outputs(dir_ / "reference", out);
}

TEST_F(Resume, CorruptedNewestCheckpointIsSkippedForTheOneBefore) {
  const fs::path out = dir_ / "corrupted";
  fs::remove_all(out);
  const pid_t pid = spawn(run_args(out, "2"));
  ASSERT_TRUE(wait_for_checkpoint(out, 0.5));  // two checkpoints on disk
  kill(pid, SIGKILL);
  wait_exit(pid);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(out / "checkpoints")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 2u);
  {  // one byte flipped in the middle of the newest
    std::fstream f(files.back(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(fs::file_size(files.back()) / 2));
    char c = 0;
    f.read(&c, 1);
    f.seekp(static_cast<std::streamoff>(fs::file_size(files.back()) / 2));
    c = static_cast<char>(c ^ 0x10);
    f.write(&c, 1);
  }
  auto resume = run_args(out, "2");
  resume.push_back("--resume");
  resume.erase(resume.begin() + 3);  // not -q: the warning names the file it skipped
  ASSERT_EQ(pdem::test::run_logged(command(resume), dir_ / "corrupted.log"), 0)
      << pdem::test::read_text(dir_ / "corrupted.log");
  const std::string log = pdem::test::read_text(dir_ / "corrupted.log");
  EXPECT_NE(log.find("corrupted or cut short (checksum)"), std::string::npos) << log;
  EXPECT_NE(log.find(files.back().filename().string()), std::string::npos) << log;
  expect_same_outputs(dir_ / "reference", out);
}

TEST(ResumeRefused, CheckpointOfAnotherModel) {
  const fs::path dir = pdem::test::fresh_dir("pdem_resume_other_" + std::to_string(::getpid()));
  const fs::path out = dir / "other";
  ASSERT_EQ(wait_exit(spawn(run_args(out, "1", "simulation.duration=0.2"))), 0);
  const std::string streams = pdem::test::read_text(out / "streams.csv");
  auto resume = run_args(out, "1", "simulation.duration=0.4");
  resume.push_back("--resume");
  resume.push_back("--set");
  resume.push_back("screen.speed_rpm=60");
  const int rc = pdem::test::run_logged(command(resume), dir / "other.log");
  const std::string log = pdem::test::read_text(dir / "other.log");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_NE(log.find("belongs to another model"), std::string::npos) << log;
  // Nothing written over the folder's results.
  EXPECT_EQ(pdem::test::read_text(out / "streams.csv"), streams);
}

TEST(ResumeRefused, FolderWithoutACheckpoint) {
  const fs::path dir = pdem::test::fresh_dir("pdem_resume_empty_" + std::to_string(::getpid()));
  const fs::path out = dir / "empty";
  fs::create_directories(out);
  auto resume = run_args(out, "1");
  resume.push_back("--resume");
  const int rc = pdem::test::run_logged(command(resume), dir / "empty.log");
  const std::string log = pdem::test::read_text(dir / "empty.log");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_NE(log.find("holds no checkpoint"), std::string::npos) << log;
}

}  // namespace

namespace {

// A filled bed reused: the quickstart screen run to 1 s, then the same screen at another roll
// speed started from its checkpoint and run to 1.5 s.
TEST(FromCheckpoint, AnotherSettingStartsOnTheSameBed) {
  const fs::path dir = pdem::test::fresh_dir("pdem_from_ckpt_" + std::to_string(::getpid()));
  const std::string q = std::string(PDEM_SOURCE_DIR) + "/cases/quickstart.toml";
  const std::string exe = PDEM_EXE;
  ASSERT_EQ(pdem::test::run_logged(exe + " run " + q + " -q --threads 1 --out " +
                                       (dir / "bed").string() + " --set simulation.duration=1",
                                   dir / "bed.log"),
            0)
      << pdem::test::read_text(dir / "bed.log");
  const auto bed = nlohmann::json::parse(pdem::test::read_text(dir / "bed" / "run.json"));
  const fs::path ckpt = dir / "bed" / bed["checkpoint"].get<std::string>();
  const std::string from = " --from-checkpoint " + ckpt.string();
  ASSERT_EQ(pdem::test::run_logged(exe + " run " + q + " -q --threads 2 --out " +
                                       (dir / "slower").string() + from +
                                       " --set simulation.duration=1.5 --set screen.speed_rpm=60",
                                   dir / "slower.log"),
            0)
      << pdem::test::read_text(dir / "slower.log");
  const auto run = nlohmann::json::parse(pdem::test::read_text(dir / "slower" / "run.json"));
  const double t0 = bed["simulated_time"].get<double>();
  EXPECT_NEAR(run["started_from"]["time"].get<double>(), t0, 1e-12);
  const double dt = run["dt"].get<double>();
  EXPECT_EQ(run["steps"].get<long>(),
            static_cast<long>(std::ceil(1.5 / dt - 1e-9)) - bed["steps"].get<long>());
  // The bed is there from the start: the balance counts it as inserted, and it holds.
  EXPECT_TRUE(run["balance"]["exact"].get<bool>());
  EXPECT_EQ(run["balance"]["inserted"].get<std::uint64_t>(),
            bed["balance"]["in_domain"].get<std::uint64_t>() +
                run["factories"][0]["inserted"].get<std::uint64_t>());
  // The factory owes its rate from the checkpoint's time, not from the start.
  // (it feeds until its stop, by default the duration: 1 s, then 1.5 s)
  const double rate_kg = bed["factories"][0]["target_kg"].get<double>() / 1.0;
  EXPECT_NEAR(run["factories"][0]["target_kg"].get<double>(), rate_kg * (1.5 - t0), 1e-9 * rate_kg);
  EXPECT_NEAR(run["factories"][0]["inserted_kg"].get<double>(), rate_kg * (1.5 - t0),
              0.02 * rate_kg);
  // The sinks start empty: every collected particle was taken after t0.
  const pdem::CsvTable collected(dir / "slower" / "collected.csv");
  for (std::size_t r = 0; r < collected.rows(); ++r) EXPECT_GT(collected.number(r, 0), t0);
  // The indices begin with the run's own first bin.
  const auto kpis = nlohmann::json::parse(pdem::test::read_text(dir / "slower" / "kpis.json"));
  EXPECT_GE(kpis["window"]["start_s"].get<double>(), 1.0);

  // Another geometry, or a duration that ends before the checkpoint: refused, nothing run.
  int rc = pdem::test::run_logged(exe + " run " + q + " -q --out " + (dir / "wider").string() +
                                      from + " --set simulation.duration=1.5" +
                                      " --set screen.roll_diameter_mm=80",
                                  dir / "wider.log");
  EXPECT_EQ(rc, 1);
  EXPECT_NE(pdem::test::read_text(dir / "wider.log").find("another geometry"), std::string::npos)
      << pdem::test::read_text(dir / "wider.log");
  rc = pdem::test::run_logged(exe + " run " + q + " -q --out " + (dir / "short").string() + from +
                                  " --set simulation.duration=0.5",
                              dir / "short.log");
  EXPECT_EQ(rc, 1);
  EXPECT_NE(pdem::test::read_text(dir / "short.log").find("give a longer one"), std::string::npos)
      << pdem::test::read_text(dir / "short.log");
  // --resume and --from-checkpoint together: a command-line mistake.
  rc = pdem::test::run_logged(
      exe + " run " + q + " -q --resume --out " + (dir / "both").string() + from, dir / "both.log");
  EXPECT_EQ(rc, 2) << pdem::test::read_text(dir / "both.log");
}

}  // namespace
