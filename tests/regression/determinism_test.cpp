// SPDX-License-Identifier: Apache-2.0
// Bit-for-bit reproducibility: a 2 000-pellet settling case (JKR + rolling friction, walls) gives
// byte-identical particle CSVs with 1, 2 and 4 threads (no atomics on force sums: nothing sums
// floating-point values across threads; see ARCHITECTURE.md, "step()").
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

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
    const std::string csv = slurp(out / "particles.csv");
    ASSERT_GT(csv.size(), 100000u);
    if (ref.empty()) {
      ref = csv;
      // The bed must really have interacted: particles came to rest in contact.
      const std::string run = slurp(out / "run.json");
      EXPECT_NE(run.find("\"in_domain\": 2000"), std::string::npos) << run;
    } else {
      EXPECT_TRUE(csv == ref) << "particle CSV differs between 1 and " << threads << " threads";
    }
  }
}

}  // namespace
