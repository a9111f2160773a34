// SPDX-License-Identifier: Apache-2.0
// Bit-for-bit reproducibility: a 2 000-pellet settling case (JKR + rolling friction, walls) gives
// byte-identical particle CSVs with 1, 2 and 4 threads (no atomics on force sums: nothing sums
// floating-point values across threads; see ARCHITECTURE.md, "The step").
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

// 2 000 pellets of 8-16 mm on a jittered lattice in a 0.14 m x 0.14 m box, falling and settling.
std::string settling_case() {
  std::string t = R"([simulation]
duration = 0.25
dt = "auto"
gravity = [0.0, 0.0, -9.81]
[domain]
min = [0.0, 0.0, 0.0]
max = [0.14, 0.14, 0.7]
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
restitution = 0.05
static_friction = 0.30
rolling_friction = 0.10
surface_energy = 1.5
[[interaction]]
pair = ["pellet", "steel"]
restitution = 0.08
static_friction = 0.35
rolling_friction = 0.25
surface_energy = 0.5
[contact]
model = "hertz_mindlin_jkr"
rolling = "constant_torque"
[output]
particles_csv = "particles.csv"
particles_interval = 0.05
)";
  const char* walls[5][2] = {{"[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]"},
                             {"[0.0, 0.0, 0.0]", "[1.0, 0.0, 0.0]"},
                             {"[0.14, 0.0, 0.0]", "[-1.0, 0.0, 0.0]"},
                             {"[0.0, 0.0, 0.0]", "[0.0, 1.0, 0.0]"},
                             {"[0.0, 0.14, 0.0]", "[0.0, -1.0, 0.0]"}};
  for (auto& w : walls)
    t += fmt::format("[[wall]]\ntype = \"plane\"\npoint = {}\nnormal = {}\nmaterial = \"steel\"\n",
                     w[0], w[1]);
  std::uint64_t lcg = 12345;
  auto uniform = [&] {
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(lcg >> 11) * 0x1.0p-53;
  };
  int n = 0;
  for (int k = 0; n < 2000; ++k)
    for (int j = 0; j < 8 && n < 2000; ++j)
      for (int i = 0; i < 8 && n < 2000; ++i, ++n) {
        const double r = 0.004 + 0.004 * uniform();
        t += fmt::format(
            "[[particle]]\nmaterial = \"pellet\"\nradius = {:.17g}\nposition = [{:.17g}, {:.17g}, "
            "{:.17g}]\nvelocity = [{:.17g}, {:.17g}, 0.0]\n",
            r, 0.0095 + 0.0172 * i + 0.001 * uniform(), 0.0095 + 0.0172 * j + 0.001 * uniform(),
            0.01 + 0.0172 * k, 0.2 * (uniform() - 0.5), 0.2 * (uniform() - 0.5));
      }
  return t;
}

// Pairs of spheres that overlap in the particle CSV's last snapshot (columns t, id, x, y, z,
// ..., radius last).
int contacts_at_the_end(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  struct Sphere {
    double t, x, y, z, r;
  };
  std::vector<Sphere> all;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');)
      v.push_back(std::strtod(cell.c_str(), nullptr));  // (stod refuses subnormal values)
    all.push_back({v.front(), v[2], v[3], v[4], v.back()});
  }
  const double t_last = all.empty() ? 0.0 : all.back().t;
  std::vector<Sphere> last;
  for (const Sphere& s : all)
    if (s.t == t_last) last.push_back(s);
  int contacts = 0;
  for (std::size_t i = 0; i < last.size(); ++i)
    for (std::size_t j = i + 1; j < last.size(); ++j) {
      const double dx = last[i].x - last[j].x, dy = last[i].y - last[j].y,
                   dz = last[i].z - last[j].z, rr = last[i].r + last[j].r;
      if (dx * dx + dy * dy + dz * dz < rr * rr) ++contacts;
    }
  return contacts;
}

TEST(Determinism, SettlingBedIsBitIdenticalAcrossThreadCounts) {
  const fs::path dir = fs::temp_directory_path() / "pdem_determinism";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path case_path = dir / "settle.toml";
  std::ofstream(case_path) << settling_case();
  std::string ref;
  for (int threads : {1, 2, 4}) {
    const fs::path out = dir / fmt::format("t{}", threads);
    // Passive waiting keeps 4 threads on a 2-core machine from spinning against each other.
    const std::string cmd =
        fmt::format("OMP_WAIT_POLICY=passive {} run {} --out {} --threads {} -q", PDEM_EXE,
                    case_path.string(), out.string(), threads);
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const std::string csv = pdem::test::read_text(out / "particles.csv");
    ASSERT_GT(csv.size(), 100000u);
    if (ref.empty()) {
      ref = csv;
      // The bed must really have interacted: at the last snapshot the 2 000 pellets (none of
      // which touches another at the start: lattice spacing 17.2 mm, diameters below 16 mm)
      // are in more contacts than there are pellets.
      const std::string run = pdem::test::read_text(out / "run.json");
      EXPECT_NE(run.find("\"in_domain\": 2000"), std::string::npos) << run;
      EXPECT_GT(contacts_at_the_end(csv), 2000) << "contacts at the last snapshot";
    } else {
      EXPECT_TRUE(csv == ref) << "particle CSV differs between 1 and " << threads << " threads";
    }
  }
}

}  // namespace
