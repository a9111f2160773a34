// SPDX-License-Identifier: Apache-2.0
// `[output] mesh_forces_csv`: the force the particles put on each mesh wall. A settled layer of
// pellets on a flat mesh plate must load it with its weight (the plate carries everything), the
// plate above them nothing, and the table must not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/csv_table.hpp"
#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

std::string plate_case() {
  const std::string src = PDEM_SOURCE_DIR;
  std::string text = R"([simulation]
duration = 1.5
dt = "auto"
seed = 5
[domain]
min = [-0.04, -0.04, -0.01]
max = [0.04, 0.04, 0.1]
[[material]]
name = "pellet"
poisson = 0.25
shear_modulus = 1.8e6
density = 3150.0
[[material]]
name = "steel"
poisson = 0.25
shear_modulus = 7.0e10
density = 7800.0
[[interaction]]
pair = ["pellet", "pellet"]
restitution = 0.3
static_friction = 0.3
rolling_friction = 0.1
[[interaction]]
pair = ["pellet", "steel"]
restitution = 0.3
static_friction = 0.35
rolling_friction = 0.25
[contact]
rolling = "constant_torque"
[[wall]]
type = "mesh"
name = "floor"
file = ")" + src + R"(/cases/meshes/platen60.stl"
scale = 0.001
material = "steel"
[[wall]]
type = "mesh"
name = "lid"
file = ")" + src + R"(/cases/meshes/platen60.stl"
scale = 0.001
translate = [0.0, 0.0, 0.09]
material = "steel"
)";
  // A 5 x 5 layer of 10 mm pellets 1 mm apart, dropped from 2 to 12 mm above the floor.
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      std::ostringstream p;
      p << "[[particle]]\nmaterial = \"pellet\"\nradius = 0.005\nposition = [" << 0.011 * (i - 2)
        << ", " << 0.011 * (j - 2) << ", " << 0.007 + 0.0004 * (i * 5 + j) << "]\n";
      text += p.str();
    }
  text += "[output]\nmesh_forces_csv = \"plates.csv\"\nmesh_forces_interval = 0.05\n";
  return text;
}

TEST(MeshForces, ASettledLayerLoadsTheFloorWithItsWeight) {
  const fs::path dir = pdem::test::fresh_dir("pdem_mesh_forces");
  std::ofstream(dir / "plates.toml") << plate_case();
  std::map<int, std::string> tables;
  for (int threads : {1, 2}) {
    const fs::path out = dir / ("t" + std::to_string(threads));
    const std::string cmd = std::string(PDEM_EXE) + " run " + (dir / "plates.toml").string() +
                            " -q --threads " + std::to_string(threads) + " --out " + out.string();
    ASSERT_EQ(pdem::test::run_logged(cmd, dir / "log.txt"), 0)
        << pdem::test::read_text(dir / "log.txt");
    tables[threads] = pdem::test::read_text(out / "plates.csv");
  }
  EXPECT_EQ(tables[1], tables[2]);
  const pdem::CsvTable t(dir / "t1" / "plates.csv");
  const std::vector<std::string> header = {"time_s", "mesh", "fx_N", "fy_N", "fz_N", "contacts"};
  EXPECT_EQ(t.header(), header);
  EXPECT_EQ(t.rows(), 2u * 31u);  // t = 0, 0.05, ..., 1.5 for both meshes
  // The last rows: the floor's and the lid's (time, fx, fy, fz, contacts).
  std::map<std::string, std::vector<double>> last;
  for (std::size_t r = 0; r < t.rows(); ++r)
    last[t.text(r, 1)] = {t.number(r, 0), t.number(r, 2), t.number(r, 3), t.number(r, 4),
                          t.number(r, 5)};
  ASSERT_EQ(last.count("floor"), 1u);
  ASSERT_EQ(last.count("lid"), 1u);
  const double weight = 25 * 3150.0 * 4.0 / 3.0 * M_PI * std::pow(0.005, 3) * 9.81;
  const std::vector<double>& floor = last["floor"];
  EXPECT_NEAR(floor[0], 1.5, 1e-3);  // the last row time: the step at or past 1.45 s + 0.05 s
  // Settled (e = 0.3, 1.5 s after a 7 mm drop): the floor carries the weight to 0.1 %, pushed
  // down (-z); nothing sideways beyond friction's remnants.
  EXPECT_NEAR(floor[3], -weight, 1e-3 * weight);
  EXPECT_LT(std::hypot(floor[1], floor[2]), 1e-3 * weight);
  EXPECT_GE(floor[4], 25.0);  // every pellet on the floor (the layer has room for all)
  EXPECT_EQ(last["lid"][3], 0.0);
  EXPECT_EQ(last["lid"][4], 0.0);
}

}  // namespace
