// SPDX-License-Identifier: Apache-2.0
// Pellets crushed in a nip (the overlap guard's "crush" action): a small green pellet on a steel
// plate, pressed by a larger one driven down at a constant speed (kinematic, like a roll), is
// removed as crushed when its overlap with the larger one passes the guard's limit, at the
// moment the closed form of two Hertz contacts in series gives; the balance counts it and the
// run goes on. With "stop" the same press stops the run, and a run that crushes more than its
// limit's share of what it inserted stops too.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using pdem::test::read_text;
using pdem::test::run_logged;
using pdem::test::write_test_file;

constexpr double k_r = 0.003, k_big = 0.007;  // m: the small pellet and the press
constexpr double k_speed = 0.05;              // m/s, the press's downward speed
constexpr double k_limit = 0.75;              // the guard's overlap fraction
constexpr double k_dt = 2e-5;                 // s

// `presses` small pellets in a row 30 mm apart, each under a press that starts touching it.
std::string press_case(const std::string& action, int presses) {
  std::string c =
      "[simulation]\nduration = 0.09\ndt = 2.0e-5\nguard_overlap_action = \"" + action +
      "\"\n[domain]\nmin = [-0.05, -0.05, -0.01]\nmax = [" + std::to_string(0.03 * presses) +
      ", 0.05, 0.05]\n"
      // The source study's green pellet (E = 4.5 MPa from its compression tests) and steel.
      "[[material]]\nname = \"pellet\"\ndensity = 3150.0\npoisson = 0.25\nshear_modulus = "
      "1.8e6\n[[material]]\nname = \"steel\"\ndensity = 7800.0\npoisson = 0.25\nshear_modulus = "
      "7.0e10\n[[interaction]]\npair = [\"pellet\", \"pellet\"]\nrestitution = 0.05\n"
      "static_friction = 0.3\n[[interaction]]\npair = [\"pellet\", \"steel\"]\nrestitution = "
      "0.08\nstatic_friction = 0.35\n[[wall]]\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\n"
      "normal = [0.0, 0.0, 1.0]\nmaterial = \"steel\"\n";
  for (int k = 0; k < presses; ++k) {
    const std::string x = std::to_string(0.03 * k);
    c += "[[particle]]\nmaterial = \"pellet\"\nradius = 0.003\nposition = [" + x +
         ", 0.0, 0.003]\n[[particle]]\nmaterial = \"pellet\"\nradius = 0.007\nposition = [" + x +
         ", 0.0, 0.013]\nvelocity = [0.0, 0.0, -0.05]\nfixed_velocity = true\n";
  }
  return c;
}

nlohmann::json run_json(const fs::path& out) {
  return nlohmann::json::parse(read_text(out / "run.json"));
}

TEST(Crush, APelletPressedPastTheLimitIsCrushedWhenTheHertzContactsInSeriesSaySo) {
  const fs::path cas = write_test_file("press.toml", press_case("crush", 1));
  const fs::path out = cas.parent_path() / "out";
  ASSERT_EQ(
      run_logged(std::string(PDEM_EXE) + " run " + cas.string() + " --out " + out.string() + " -q",
                 cas.parent_path() / "log.txt"),
      0)
      << read_text(cas.parent_path() / "log.txt");
  const nlohmann::json run = run_json(out);
  EXPECT_EQ(run["status"], "complete");
  EXPECT_EQ(run["guard_overlap_action"], "crush");
  const auto& b = run["balance"];
  ASSERT_EQ(b["crushed"].get<int>(), 1);
  EXPECT_TRUE(b["exact"].get<bool>());
  const double mass = 4.0 / 3.0 * M_PI * k_r * k_r * k_r * 3150.0;
  EXPECT_NEAR(b["crushed_kg"].get<double>(), mass, 1e-9 * mass);
  ASSERT_EQ(run["crushed"].size(), 1u);
  const auto& c = run["crushed"][0];
  EXPECT_EQ(c["id"].get<int>(), 0) << "the small pellet breaks, not the press";
  EXPECT_EQ(c["partner_id"].get<int>(), 1);
  EXPECT_NEAR(c["diameter_mm"].get<double>(), 6.0, 1e-9);
  EXPECT_GT(c["overlap_fraction"].get<double>(), k_limit);
  // When: quasi-statically the two contacts carry one force, 4/3 E*√R* δ^{3/2} for each, so
  // the plate's overlap is the pair's times (E*pp² R*pp / (E*pw² r))^{1/3}, and the press has
  // travelled the sum of both. E*pp = E / (2(1 − ν²)), E*pw ≈ E / (1 − ν²) (steel 3.9·10⁴ times
  // stiffer). The guard looks every 32 steps, so the crush comes up to 32 dt after the limit.
  const double e_pellet = 2.0 * 1.8e6 * 1.25, e_steel = 2.0 * 7.0e10 * 1.25;
  const double e_pp = e_pellet / (2.0 * (1.0 - 0.0625));
  const double e_pw = 1.0 / ((1.0 - 0.0625) / e_pellet + (1.0 - 0.0625) / e_steel);
  const double r_pp = k_r * k_big / (k_r + k_big);
  const double pair = k_limit * k_r;
  const double plate = pair * std::cbrt(e_pp * e_pp * r_pp / (e_pw * e_pw * k_r));
  const double t_limit = (pair + plate) / k_speed;
  const double t = c["time"].get<double>();
  EXPECT_GE(t, t_limit - 0.02 * t_limit) << "closed form " << t_limit << " s";
  EXPECT_LE(t, t_limit + 32.0 * k_dt + 0.02 * t_limit) << "closed form " << t_limit << " s";
  // The press moves on alone: nothing else was removed or lost.
  EXPECT_EQ(b["in_domain"].get<int>(), 1);
  EXPECT_EQ(b["lost"].get<int>(), 0);
}

TEST(Crush, StopStopsAndTooManyCrushedStopTheRun) {
  const fs::path cas = write_test_file("press.toml", press_case("stop", 1));
  const fs::path log = cas.parent_path() / "log.txt";
  EXPECT_EQ(run_logged(std::string(PDEM_EXE) + " run " + cas.string() + " --out " +
                           (cas.parent_path() / "out").string() + " -q",
                       log),
            1);
  EXPECT_NE(read_text(log).find("guard_overlap_fraction"), std::string::npos) << read_text(log);

  // Twelve presses: twelve of 24 inserted crushed, more than ten and than the default limit.
  const fs::path many = write_test_file("many.toml", press_case("crush", 12));
  const fs::path many_log = many.parent_path() / "many_log.txt";
  EXPECT_EQ(run_logged(std::string(PDEM_EXE) + " run " + many.string() + " --out " +
                           (many.parent_path() / "many").string() + " -q",
                       many_log),
            1);
  const std::string text = read_text(many_log);
  EXPECT_NE(text.find("guard_crush_limit"), std::string::npos) << text;
  EXPECT_NE(text.find("12 particles have been crushed of 24"), std::string::npos) << text;
  // With a limit of one half they are all crushed and the run ends.
  EXPECT_EQ(run_logged(std::string(PDEM_EXE) + " run " + many.string() + " --out " +
                           (many.parent_path() / "half").string() +
                           " -q --set simulation.guard_crush_limit=0.5",
                       many_log),
            0)
      << read_text(many_log);
  EXPECT_EQ(run_json(many.parent_path() / "half")["balance"]["crushed"].get<int>(), 12);
}

}  // namespace
