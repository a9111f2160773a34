// SPDX-License-Identifier: Apache-2.0
// Golden outputs: a few small cases whose particle tables (and collections) are committed under
// tests/golden/ and must come out byte for byte. The determinism test catches a result that
// depends on the thread count; these catch a change of result that every thread count shares
// (a refactor of the contact law, the integrator or the neighbour lists must leave them alone;
// a physics change regenerates them in its own commit, with its evidence). Regenerate with
// PDEM_UPDATE_GOLDEN=1 ctest -R Golden (it writes the files into the source tree).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using pdem::test::fresh_dir;
using pdem::test::read_text;
using pdem::test::run_logged;

struct Golden {
  const char* name;
  const char* case_file;  // under cases/
  const char* sets;       // extra --set arguments
  std::vector<const char*> files;
};

const Golden k_goldens[] = {
    // JKR pellets from a factory onto a turning roll, two sinks (5 snapshots).
    {"roll_drop",
     "roll_drop.toml",
     "--set output.particles_interval=0.5",
     {"particles.csv", "collected.csv"}},
    // A belt, a box and a turning mesh roll.
    {"belt_and_box",
     "belt_and_box.toml",
     "--set output.particles_interval=0.5",
     {"particles.csv", "collected.csv"}},
    // The implicit rolling resistance holding three pellets at rest.
    {"three_pellet_stack",
     "calibration/three_pellet_stack.toml",
     "--set output.particles_interval=0.5",
     {"particles.csv"}},
    // The screen builder: the quickstart's first 1.5 s (belt, fall, exact rolls, JKR, chutes).
    {"quickstart_1_5s",
     "quickstart.toml",
     "--set simulation.duration=1.5 --set output.particles_interval=1.5",
     {"particles.csv", "collected.csv"}},
};

// The first line where two texts differ, both versions, or "" when they are the same.
std::string first_difference(const std::string& want, const std::string& got) {
  if (want == got) return "";
  std::istringstream a(want), b(got);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ha = static_cast<bool>(std::getline(a, la)),
               hb = static_cast<bool>(std::getline(b, lb));
    if (!ha && !hb) return "they differ in their line endings";
    if (!ha || !hb || la != lb)
      return "line " + std::to_string(line) + "\n  golden: " + (ha ? la : "(end)") +
             "\n  now:    " + (hb ? lb : "(end)");
  }
}

TEST(Golden, SmallCasesGiveTheCommittedOutputsByteForByte) {
  const bool update = std::getenv("PDEM_UPDATE_GOLDEN") != nullptr;
  const fs::path dir = fresh_dir("pdem_golden");
  for (const Golden& g : k_goldens) {
    SCOPED_TRACE(g.name);
    const fs::path out = dir / g.name;
    const std::string cmd =
        std::string(PDEM_EXE) + " run " + PDEM_SOURCE_DIR + "/cases/" + g.case_file + " --out " +
        out.string() + " -q --threads 2 --set output.particles_csv=\\\"particles.csv\\\" " + g.sets;
    ASSERT_EQ(run_logged(cmd, dir / (std::string(g.name) + ".log")), 0)
        << cmd << "\n"
        << read_text(dir / (std::string(g.name) + ".log"));
    const fs::path golden = fs::path(PDEM_SOURCE_DIR) / "tests" / "golden" / g.name;
    for (const char* f : g.files) {
      const std::string got = read_text(out / f);
      ASSERT_FALSE(got.empty()) << f << " was not written";
      if (update) {
        fs::create_directories(golden);
        fs::copy_file(out / f, golden / f, fs::copy_options::overwrite_existing);
        continue;
      }
      ASSERT_TRUE(fs::exists(golden / f)) << golden / f << " is missing: PDEM_UPDATE_GOLDEN=1";
      const std::string diff = first_difference(read_text(golden / f), got);
      EXPECT_TRUE(diff.empty()) << f << " differs from " << (golden / f).string() << " at " << diff;
    }
  }
}

}  // namespace
