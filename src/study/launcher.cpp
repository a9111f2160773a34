// SPDX-License-Identifier: Apache-2.0
#include "study/launcher.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sched.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <thread>

extern char** environ;

namespace pdem {
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int) {
  g_stop = 1;
}

struct Running {
  std::size_t index;
  pid_t pid;
  std::chrono::steady_clock::time_point start;
};

int decode(int st) {
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return 1;
}

// posix_spawn: fork and exec without copying the parent's address space (kinder under MPI).
// `exe` is the child's argv[0].
pid_t spawn(const std::string& exe, const ChildJob& job) {
  std::vector<std::string> args{exe};
  args.insert(args.end(), job.args.begin(), job.args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  const std::string log = job.log.string();
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  // /proc/self/exe, not the path: the very binary that runs, even when a rebuild replaced the file.
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

}  // namespace

std::string self_exe() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

int threads_per_child(int cores, int parallel) {
  return std::max(1, cores / std::max(1, parallel));
}

std::string format_seconds(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

bool run_jobs(const std::vector<ChildJob>& jobs, int parallel,
              const std::function<void(std::size_t)>& on_start,
              const std::function<void(const JobEnd&)>& on_end) {
  const std::string exe = self_exe();
  g_stop = 0;
  struct sigaction sa {
  }, old_int{}, old_term{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  std::vector<Running> running;
  std::size_t next = 0;
  bool forwarded = false;
  const auto now = [] { return std::chrono::steady_clock::now(); };
  while (next < jobs.size() || !running.empty()) {
    while (!g_stop && next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      const std::size_t i = next++;
      if (on_start) on_start(i);
      const pid_t pid = spawn(exe, jobs[i]);
      if (pid < 0) {
        if (on_end) on_end({i, 127, 0.0});
        continue;
      }
      running.push_back({i, pid, now()});
    }
    if (g_stop && !forwarded) {  // a terminal's Ctrl-C reaches the children by itself
      for (const auto& r : running) kill(r.pid, SIGTERM);
      forwarded = true;
    }
    if (g_stop) next = jobs.size();
    bool ended = false;
    for (std::size_t k = 0; k < running.size();) {
      int st = 0;
      const pid_t w = waitpid(running[k].pid, &st, WNOHANG);
      if (w == running[k].pid || (w < 0 && errno != EINTR)) {
        const double sec = std::chrono::duration<double>(now() - running[k].start).count();
        const JobEnd e{running[k].index, w < 0 ? 1 : decode(st), sec};
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
        if (on_end) on_end(e);
        ended = true;
      } else {
        ++k;
      }
    }
    if (!ended && !running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return g_stop == 0;
}

}  // namespace pdem
