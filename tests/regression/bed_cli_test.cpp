// SPDX-License-Identifier: Apache-2.0
// `pelletdem bed` on a particle table as a run writes it: the snapshot asked for, the files and
// their keys, and errors for a window without spheres or a table without radii; a poured bed of
// equal frictional spheres reads the voidage of a random loose packing.
#include <fmt/format.h>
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

// 1 400 spheres of 12 mm (E = 250 MPa: under the bed's weight they overlap by about 0.1 % of
// their diameter), sliding friction 0.5 and rolling friction 0.1 (constant torque) on each
// other and on a steel floor, rained from 0.25-0.45 m onto it over 1 s in a box 120 mm square,
// periodic across both horizontal axes (no side wall to order the packing), settled for 0.6 s.
std::string poured_bed(double rolling_friction) {
  return fmt::format(R"([simulation]
duration = 1.6
dt = "auto"
seed = 5
[domain]
min = [0.0, 0.0, -0.01]
max = [0.12, 0.12, 0.5]
periodic = [true, true, false]
[[material]]
name = "bead"
poisson = 0.25
shear_modulus = 1.0e8
density = 3150.0
[[material]]
name = "steel"
poisson = 0.25
shear_modulus = 7.0e10
density = 7800.0
[[interaction]]
pair = ["bead", "bead"]
restitution = 0.5
static_friction = 0.5
rolling_friction = {0}
[[interaction]]
pair = ["bead", "steel"]
restitution = 0.5
static_friction = 0.5
rolling_friction = {0}
[contact]
model = "hertz_mindlin"
rolling = "constant_torque"
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[factory]]
name = "pour"
material = "bead"
box_min = [0.0, 0.0, 0.25]
box_max = [0.12, 0.12, 0.45]
mass_rate = 4.0
stop = 1.0
size_distribution = {{ classes_mm = [12.0], mass_fractions = [1.0] }}
[output]
particles_csv = "particles.csv"
particles_interval = 0.4
)",
                     rolling_friction);
}

// The voidage of the settled bed 2 to 9 diameters above the floor (it stands about 12 deep),
// 1 diameter in from the periodic faces (a sphere across one has its other part outside the
// window, so none is cut short).
double poured_voidage(const std::string& name, double rolling_friction) {
  const fs::path toml = write_test_file(name + ".toml", poured_bed(rolling_friction));
  const fs::path dir = toml.parent_path();
  const fs::path out = dir / name;
  EXPECT_EQ(run_logged(fmt::format("{} run {} --out {} --threads 1 -q", PDEM_EXE, toml.string(),
                                   out.string()),
                       dir / (name + ".log")),
            0)
      << read_text(dir / (name + ".log"));
  EXPECT_EQ(
      run_logged(fmt::format("{} bed {} --box 0.012,0.012,0.024,0.108,0.108,0.108 --slab "
                             "0.012 --out {}",
                             PDEM_EXE, (out / "particles.csv").string(), (out / "bed").string()),
                 dir / (name + "_bed.log")),
      0)
      << read_text(dir / (name + "_bed.log"));
  const auto bed = nlohmann::json::parse(read_text(out / "bed" / "bed.json"));
  EXPECT_GT(bed["spheres"].get<int>(), 600);  // about 740 have their centres in the window
  return bed["voidage"].get<double>();
}

// Equal spheres poured loosely pack at 0.60-0.62 of the volume (Scott 1960, Nature 188, 908:
// "loose random packing" 0.60 against 0.637 shaken dense; Scott and Kilgour 1969, 0.601 poured),
// a voidage of 0.38-0.42 for a poured bed. Over seeds 5, 6 and 7 this pour read 0.396, 0.399 and
// 0.402, so the band holds it with room for the next seed. Without rolling friction the spheres
// roll into the holes below them and pack nearer the dense random limit (0.378 at seeds 5, 6).
TEST(BedCli, APouredBedOfEqualFrictionalSpheresIsRandomLoose) {
  const double loose = poured_voidage("rolling", 0.1);
  EXPECT_GT(loose, 0.38);
  EXPECT_LT(loose, 0.42);
  const double rolled = poured_voidage("free", 0.0);
  EXPECT_LT(rolled, loose - 0.01);
  EXPECT_GT(rolled, 0.36);  // no monosized random packing is denser than 0.64 (0.36 voidage)
}

}  // namespace
