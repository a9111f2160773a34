// SPDX-License-Identifier: Apache-2.0
// Child processes of pelletdem itself, run a few at a time: each study run (or compared case) is a
// `pelletdem run` of its own, so a crash or a stop takes only that run with it.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace pdem {

struct ChildJob {
  std::vector<std::string> args;  // arguments after the program, e.g. {"run", "case.toml", ...}
  std::filesystem::path log;      // the child's stdout and stderr (truncated at its start)
};

struct JobEnd {
  std::size_t index = 0;  // into the jobs
  int status = 0;         // exit code; 128 + signal number when killed; 127 when it did not start
  double seconds = 0;     // wall time
};

// The running executable (/proc/self/exe resolved).
std::string self_exe();

// Starts the jobs in the order given, at most `parallel` at once, each `self_exe() args...` (the
// binary of /proc/self/exe, the one running even if the file was replaced since) with
// stdin from /dev/null; `on_start` runs just before a job starts (to prepare its folder), `on_end`
// when it has ended. On SIGINT or SIGTERM no further job starts, the running ones get SIGTERM and
// are waited for; the return value is then false (true when every job ran).
bool run_jobs(const std::vector<ChildJob>& jobs, int parallel,
              const std::function<void(std::size_t)>& on_start,
              const std::function<void(const JobEnd&)>& on_end);

// The CPUs this process may run on (taskset, cgroup cpusets, an MPI launcher's binding).
int usable_cores();

// Threads for each of `parallel` children sharing `cores`: cores / parallel, at least 1.
int threads_per_child(int cores, int parallel);

std::string format_seconds(double s);  // "42s", "3m05s", "1h02m"

}  // namespace pdem
