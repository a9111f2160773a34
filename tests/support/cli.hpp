// SPDX-License-Identifier: Apache-2.0
// Helpers of the tests that drive the pelletdem executable: a fresh folder, a file's text, a
// shell command's exit status with its output in a log.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace pdem::test {

// temp/<name>, emptied and created.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// `text` as the file `name` of the running test, in a folder of its own (per process, suite and
// test, so that parallel ctest runs do not meet); returns its path.
inline std::filesystem::path write_test_file(const std::string& name, const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() / ("pdem_" + std::to_string(::getpid())) /
                   info->test_suite_name() / info->name();
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

// The file's bytes.
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `cmd` through the shell, stdout and stderr into `log`; its exit status (-1: it did not
// exit).
inline int run_logged(const std::string& cmd, const std::filesystem::path& log) {
  const std::string full = cmd + " > " + log.string() + " 2>&1";
  const int rc = std::system(full.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace pdem::test
