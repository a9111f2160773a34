// SPDX-License-Identifier: Apache-2.0
// `pelletdem bed` on a particle table as a run writes it: the snapshot asked for, the files and
// their keys, and errors for a window without spheres or a table without radii.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using pdem::test::read_text;
using pdem::test::run_logged;
using pdem::test::write_test_file;

// Two snapshots of 12 mm spheres: at t = 1 a simple cubic lattice (voidage 1 - pi/6), at t = 2
// the same lattice with every other sphere gone (about twice the void).
std::string table() {
  std::string s = "t,id,x,y,z,radius\n";
  const double a = 0.012;
  int id = 0;
  for (int snap = 1; snap <= 2; ++snap)
    for (int i = -1; i < 6; ++i)
      for (int j = -1; j < 6; ++j)
        for (int k = 0; k < 6; ++k, ++id)
          if (snap == 1 || (i + j + k) % 2 == 0)
            s += std::to_string(snap) + "," + std::to_string(id) + "," +
                 std::to_string((i + 0.5) * a + 0.001) + "," +
                 std::to_string((j + 0.5) * a + 0.002) + "," + std::to_string((k + 0.5) * a) +
                 ",0.006\n";
  return s;
}

TEST(BedCli, ReadsTheSnapshotAskedForAndWritesTheProfile) {
  const fs::path csv = write_test_file("particles.csv", table());
  const fs::path dir = csv.parent_path();
  const std::string base = std::string(PDEM_EXE) + " bed " + csv.string() +
                           " --box 0,0,0.012,0.048,0.048,0.06 --slab 0.012 --out ";
  ASSERT_EQ(run_logged(base + (dir / "one").string() + " --time 1.2", dir / "one.log"), 0)
      << read_text(dir / "one.log");
  const auto one = nlohmann::json::parse(read_text(dir / "one" / "bed.json"));
  EXPECT_NEAR(one["voidage"].get<double>(), 1.0 - M_PI / 6.0, 1e-6);
  EXPECT_EQ(one["spheres"].get<int>(), 5 * 5 * 4);  // layers k = 1..4, the sides' cut ones too
  EXPECT_EQ(one["layers"].size(), 4u);
  EXPECT_NE(one["source"].get<std::string>().find("t = 1 s"), std::string::npos);
  const std::string profile = read_text(dir / "one" / "bed_profile.csv");
  EXPECT_EQ(profile.substr(0, 34), "z_low_m,z_high_m,voidage,solids_m3");
  // Default: the last snapshot, half the spheres.
  ASSERT_EQ(run_logged(base + (dir / "last").string(), dir / "last.log"), 0)
      << read_text(dir / "last.log");
  const auto last = nlohmann::json::parse(read_text(dir / "last" / "bed.json"));
  EXPECT_NEAR(1.0 - last["voidage"].get<double>(), 0.5 * M_PI / 6.0, 1e-6);
  // A window beside the bed, and a table without radii.
  EXPECT_EQ(run_logged(std::string(PDEM_EXE) + " bed " + csv.string() +
                           " --box 1,1,0,2,2,1 --slab 0.01 --out " + (dir / "none").string(),
                       dir / "none.log"),
            2);
  EXPECT_NE(read_text(dir / "none.log").find("no sphere has its centre in the window"),
            std::string::npos);
  const fs::path bad = write_test_file("bad.csv", "x,y,z\n0,0,0\n");
  EXPECT_EQ(
      run_logged(std::string(PDEM_EXE) + " bed " + bad.string() + " --box 0,0,0,1,1,1 --slab 0.01",
                 dir / "bad.log"),
      2);
  EXPECT_NE(read_text(dir / "bad.log").find("radius"), std::string::npos)
      << read_text(dir / "bad.log");
}

}  // namespace
