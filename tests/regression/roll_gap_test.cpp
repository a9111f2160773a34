// SPDX-License-Identifier: Apache-2.0
// One pellet on the gap between two turning rolls (75 mm, 80 rpm, 8.8 mm apart, the base
// screen's undersize gap), exact and 50-faceted, with the calibrated pellet and JKR cohesion: a
// pellet smaller than the gap falls through, one larger stays on it, laid there or dropped from
// 50 mm (0.99 m/s), whatever the facets. (Its weight would squeeze a 9.3 mm pellet through only
// with 0.25 mm of overlap on each side, about 1.5 N each, sixty times its weight.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/csv_table.hpp"
#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

constexpr double k_r = 0.0375, k_gap = 0.0088;

std::string gap_case(double d, int facets, double drop) {
  const double r = 0.5 * d, xc = k_r + 0.5 * k_gap;
  // Resting on both rolls (a pellet smaller than the gap: released between them, 20 mm up).
  const double rest = k_r + r > xc ? std::sqrt((k_r + r) * (k_r + r) - xc * xc) + 3e-4 : 0.02;
  const double z = rest + drop;
  std::string rolls;
  for (const double x : {-xc, xc})
    rolls += "[[wall]]\ntype = \"cylinder\"\ncenter = [" + std::to_string(x) +
             ", 0.0, 0.0]\naxis = [0.0, 1.0, 0.0]\nradius = 0.0375\nlength = 0.06\n"
             "speed_rpm = 80.0\nfacets = " +
             std::to_string(facets) + "\nmaterial = \"steel\"\n";
  return "materials = \"" + std::string(PDEM_SOURCE_DIR) + "/data/materials.toml\"\n" +
         "[simulation]\nduration = 1.5\ndt = \"auto\"\n"
         "[domain]\nmin = [-0.1, -0.02, -0.1]\nmax = [0.1, 0.02, 0.1]\n"
         "periodic = [false, true, false]\n"
         "[contact]\nmodel = \"hertz_mindlin_jkr\"\nrolling = \"constant_torque\"\n" +
         rolls + "[[particle]]\nmaterial = \"pellet\"\nradius = " + std::to_string(r) +
         "\nposition = [0.0, 0.0, " + std::to_string(z) +
         "]\n[[sink]]\nname = \"through\"\nbox_min = [-0.1, -0.02, -0.1]\n"
         "box_max = [0.1, 0.02, -0.03]\n";
}

bool passes(double d, int facets, double drop) {
  const std::string tag = std::to_string(static_cast<int>(d * 1e5)) + "_" + std::to_string(facets) +
                          "_" + std::to_string(static_cast<int>(drop * 1e3));
  const fs::path dir = pdem::test::fresh_dir("pdem_roll_gap_" + tag);
  std::ofstream(dir / "gap.toml") << gap_case(d, facets, drop);
  const int rc =
      pdem::test::run_logged(std::string(PDEM_EXE) + " run " + (dir / "gap.toml").string() +
                                 " -q --threads 1 --out " + (dir / "out").string(),
                             dir / "log.txt");
  EXPECT_EQ(rc, 0) << pdem::test::read_text(dir / "log.txt");
  return fs::exists(dir / "out" / "collected.csv") &&
         pdem::CsvTable(dir / "out" / "collected.csv").rows() == 1;
}

TEST(RollGap, APelletPassesTheGapOnlyWhenSmallerThanIt) {
  for (const int facets : {0, 50}) {
    EXPECT_TRUE(passes(0.0083, facets, 0.0)) << facets << " facets";
    for (const double drop : {0.0, 0.05}) {
      EXPECT_FALSE(passes(0.0093, facets, drop)) << facets << " facets, drop " << drop;
      EXPECT_FALSE(passes(0.0100, facets, drop)) << facets << " facets, drop " << drop;
    }
  }
}

}  // namespace
