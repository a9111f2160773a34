// SPDX-License-Identifier: Apache-2.0
// The hostile-input corpus (tests/hostile/*.toml): each file is a broken or absurd case that a
// user could write, with what pelletdem must say about it in its first lines:
//   # <what is wrong>
//   # expect: <text the output must contain>
//   # exit: <status, 2 unless given>            # command: <check (default) or run>
//   # args: <more command-line arguments>
// A refusal exits 2 with the file, line and key, and writes no run folder; a case that must run
// (exit 0) must finish with run.json "complete". None may crash, hang or finish "complete" when
// it should have been refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

struct HostileCase {
  fs::path file;
  std::string why, expect, command = "check", args;
  int exit = 2;
};

std::vector<HostileCase> corpus() {
  std::vector<HostileCase> all;
  for (const auto& e : fs::directory_iterator(fs::path(PDEM_SOURCE_DIR) / "tests" / "hostile")) {
    if (e.path().extension() != ".toml") continue;
    HostileCase c;
    c.file = e.path();
    std::ifstream in(e.path());
    std::string line;
    while (std::getline(in, line) && line.rfind("# ", 0) == 0) {
      const std::string body = line.substr(2);
      const auto colon = body.find(": ");
      const std::string key = colon == std::string::npos ? "" : body.substr(0, colon);
      const std::string value = colon == std::string::npos ? "" : body.substr(colon + 2);
      if (key == "expect")
        c.expect = value;
      else if (key == "exit")
        c.exit = std::stoi(value);
      else if (key == "command")
        c.command = value;
      else if (key == "args")
        c.args = value;
      else if (c.why.empty())
        c.why = body;
    }
    all.push_back(c);
  }
  std::sort(all.begin(), all.end(),
            [](const HostileCase& a, const HostileCase& b) { return a.file < b.file; });
  return all;
}

// gtest names each case by its file (not by the bytes of the struct).
void PrintTo(const HostileCase& c, std::ostream* os) {
  *os << c.file.filename().string();
}

class Hostile : public ::testing::TestWithParam<HostileCase> {};

TEST_P(Hostile, IsAnsweredClearly) {
  const HostileCase& c = GetParam();
  ASSERT_FALSE(c.expect.empty()) << c.file << " has no '# expect:' line";
  const fs::path dir = pdem::test::fresh_dir("pdem_hostile_" + c.file.stem().string());
  const fs::path out = dir / "out";
  std::string cmd = "cd " + c.file.parent_path().string() + " && timeout 120 " +
                    std::string(PDEM_EXE) + " " + c.command + " " + c.file.filename().string() +
                    " " + c.args;
  if (c.command == "run") cmd += " -q --threads 1 --out " + out.string();
  const int rc = pdem::test::run_logged(cmd, dir / "log.txt");
  const std::string log = pdem::test::read_text(dir / "log.txt");
  EXPECT_EQ(rc, c.exit) << c.why << "\n" << log;
  EXPECT_NE(log.find(c.expect), std::string::npos)
      << c.why << ": expected \"" << c.expect << "\" in\n"
      << log;
  if (c.exit == 2) {
    // One clear line: "error: FILE:LINE: 'key': problem" (command-line mistakes name the flag).
    EXPECT_EQ(log.rfind("error: ", 0), 0u) << log;
    EXPECT_FALSE(fs::exists(out / "run.json")) << "a refused case must not start a run";
  }
  if (c.command == "run" && c.exit == 0) {
    const std::string run = pdem::test::read_text(out / "run.json");
    EXPECT_NE(run.find("\"status\": \"complete\""), std::string::npos) << run;
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, Hostile, ::testing::ValuesIn(corpus()),
                         [](const ::testing::TestParamInfo<HostileCase>& p) {
                           return p.param.file.stem().string();
                         });

TEST(HostileCorpus, HoldsAtLeastSixtyCases) {
  EXPECT_GE(corpus().size(), 60u);
}

}  // namespace
