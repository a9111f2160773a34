// SPDX-License-Identifier: Apache-2.0
// `pelletdem calibrate`: a small angle-of-repose rig (a 97.5 mm tube, 1.2 kg of laboratory
// pellets) run end to end under both parameter sets, its table checked, and the angle's
// response to rolling friction and to cohesion.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

std::string small_rig() {
  const std::string src = PDEM_SOURCE_DIR;
  return "materials = \"" + src + R"(/data/materials.toml"
[simulation]
duration = 4.5
dt = "auto"
seed = 3
[domain]
min = [-0.3, -0.3, -0.01]
max = [0.3, 0.3, 0.4]
[contact]
model = "hertz_mindlin_jkr"
rolling = "constant_torque"
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "rubber"
[[wall]]
type = "mesh"
file = ")" +
         src + R"(/cases/meshes/tube195.stl"
scale = 0.0005
translate = [0.0, 0.0, 0.002]
velocity = [0.0, 0.0, 0.1]
motion_start = 1.4
motion_stop = 2.6
material = "steel"
[[factory]]
material = "pellet"
box_min = [-0.028, -0.028, 0.01]
box_max = [0.028, 0.028, 0.145]
mass_rate = 1.5
stop = 0.8
interval = 0.02
size_distribution = { cumulative_csv = ")" +
         src + R"(/data/feed_psd_lab.csv", classes = 6 }
[output]
particles_csv = "particles.csv"
particles_interval = 0.5
)";
}

nlohmann::json calibrate(const fs::path& dir, const std::string& extra) {
  const fs::path cases = dir / "cases";
  fs::create_directories(cases);
  std::ofstream(cases / "angle_of_repose.toml") << small_rig();
  const std::string cmd = std::string(PDEM_EXE) +
                          " calibrate angle_of_repose -q --threads 1 --cases " + cases.string() +
                          " --out " + (dir / "out").string() + extra;
  const int rc = pdem::test::run_logged(cmd, dir / "log.txt");
  EXPECT_EQ(rc, 0) << pdem::test::read_text(dir / "log.txt");
  std::ifstream in(dir / "out" / "calibration.json");
  nlohmann::json j;
  in >> j;
  return j;
}

double angle(const nlohmann::json& j, const std::string& model) {
  for (const auto& r : j["rigs"])
    if (r["model"] == model) return r["simulated"].get<double>();
  ADD_FAILURE() << "no row for " << model;
  return NAN;
}

TEST(CalibrateCli, AngleOfReposeRisesWithRollingFrictionAndWithCohesion) {
  const fs::path base = pdem::test::fresh_dir("pdem_calibrate_base");
  const nlohmann::json j = calibrate(base, "");
  ASSERT_EQ(j["rigs"].size(), 2u);
  for (const auto& r : j["rigs"]) {
    EXPECT_EQ(r["test"], "angle_of_repose");
    EXPECT_EQ(r["quantity"], "angle");
    EXPECT_EQ(r["unit"], "deg");
    EXPECT_EQ(r["target"].get<double>(), 27.0);  // calibration_targets.csv
    EXPECT_NEAR(r["difference"].get<double>(),
                r["simulated"].get<double>() - r["target"].get<double>(), 1e-9);
    EXPECT_GT(r["spread"].get<double>(), 0.0);
  }
  EXPECT_TRUE(fs::exists(base / "out" / "calibration.csv"));
  EXPECT_TRUE(fs::exists(base / "out" / "angle_of_repose_hertz_mindlin" / "pile_profile.csv"));
  const double hm = angle(j, "hertz_mindlin"), jkr = angle(j, "hertz_mindlin_jkr");
  // Three times the rolling friction of every pair (the same set otherwise).
  const fs::path rough = pdem::test::fresh_dir("pdem_calibrate_rough");
  std::string set = pdem::test::read_text(fs::path(PDEM_SOURCE_DIR) / "data" / "materials.toml");
  for (const char* from :
       {"rolling_friction = 0.10", "rolling_friction = 0.25", "rolling_friction = 0.05"}) {
    const auto at = set.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    const double v = std::stod(std::string(from).substr(19));
    set.replace(at, std::string(from).size(), "rolling_friction = " + std::to_string(3.0 * v));
  }
  std::ofstream(rough / "rough.toml") << set;
  const nlohmann::json jr = calibrate(rough, " --materials " + (rough / "rough.toml").string());
  const double hm_rough = angle(jr, "hertz_mindlin");
  std::printf("small rig: Hertz-Mindlin %.1f deg, x3 rolling friction %.1f deg, JKR %.1f deg\n", hm,
              hm_rough, jkr);
  // The pile's sectors scatter by a few degrees: the responses must stand well clear of that.
  EXPECT_GT(hm_rough, hm + 3.0);
  EXPECT_GT(jkr, hm + 3.0);
}

TEST(CalibrateCli, ThePileComesToRestAtTheDefaultStep) {
  // The small rig run to 4.5 s (the tube lifted off by 2.6 s) at dt = "auto", under both
  // parameter sets, with the constant torque (EDEM's standard rolling friction, the rigs' and
  // the screens' model): the median pellet speed in the last particle table must be below
  // 1 um/s (a pellet diameter in three hours). Before the constant torque was integrated in the
  // kick, and at 25 % of the Rayleigh time with JKR, piles crept at 0.3-3 mm/s. (Without rolling
  // resistance spheres roll off the plate; rvd and EPSD piles do not rest yet: docs/physics.md.)
  const fs::path dir = pdem::test::fresh_dir("pdem_calibrate_rest");
  std::ofstream(dir / "rig.toml") << small_rig();
  for (const char* model : {"hertz_mindlin", "hertz_mindlin_jkr"})
    for (const std::string rolling : {"constant_torque"}) {
      const fs::path out = dir / (std::string(model) + "_" + rolling);
      std::string cmd = std::string(PDEM_EXE) + " run " + (dir / "rig.toml").string() +
                        " -q --threads 1 --out " + out.string() + " --set contact.model=\"" +
                        model + "\" --set contact.rolling=\"" + rolling + "\"";
      ASSERT_EQ(pdem::test::run_logged(cmd, dir / "log.txt"), 0)
          << pdem::test::read_text(dir / "log.txt");
      std::ifstream in(out / "particles.csv");
      std::string line;
      std::getline(in, line);                       // t,id,x,y,z,vx,vy,vz,...
      std::vector<std::pair<double, double>> rows;  // (t, speed)
      while (std::getline(in, line)) {
        std::istringstream cells(line);
        std::string c;
        double v[8];
        for (double& x : v) {
          std::getline(cells, c, ',');
          x = std::stod(c);
        }
        rows.emplace_back(v[0], std::sqrt(v[5] * v[5] + v[6] * v[6] + v[7] * v[7]));
      }
      ASSERT_FALSE(rows.empty());
      const double t_end = rows.back().first;
      std::vector<double> speed;
      for (const auto& [t, sp] : rows)
        if (t == t_end) speed.push_back(sp);
      std::nth_element(speed.begin(), speed.begin() + speed.size() / 2, speed.end());
      const double median = speed[speed.size() / 2];
      std::printf("%-18s %-16s %zu pellets at %.2f s: median speed %.3g m/s\n", model,
                  rolling.c_str(), speed.size(), t_end, median);
      EXPECT_LT(median, 1e-6) << model << " " << rolling;
    }
}

TEST(CalibrateCli, FitMovesTheRollingFrictionTowardsTheTargetAngle) {
  // From a deliberately low start (0.02, a near-flat pile on the small rig), a few runs of the
  // bounded derivative-free fit must find a smaller misfit to the 27 degree target, write the
  // path and a material set holding the best value, and leave the other values as they were.
  const fs::path dir = pdem::test::fresh_dir("pdem_calibrate_fit");
  const fs::path cases = dir / "cases";
  fs::create_directories(cases);
  std::ofstream(cases / "angle_of_repose.toml") << small_rig();
  const std::string cmd =
      std::string(PDEM_EXE) + " calibrate angle_of_repose -q --threads 1 --cases " +
      cases.string() + " --out " + (dir / "out").string() +
      " --fit rolling_friction.pellet-pellet --start rolling_friction.pellet-pellet=0.02 "
      "--max-evals 5";
  ASSERT_EQ(pdem::test::run_logged(cmd, dir / "log.txt"), 0)
      << pdem::test::read_text(dir / "log.txt");
  const std::string path = pdem::test::read_text(dir / "out" / "fit_path.csv");
  std::istringstream lines(path);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("eval,rolling_friction.pellet-pellet,misfit,angle_of_repose:angle", 0), 0u)
      << line;
  std::vector<double> x, misfit;
  while (std::getline(lines, line)) {
    std::istringstream cells(line);
    std::string c;
    std::getline(cells, c, ',');
    std::getline(cells, c, ',');
    x.push_back(std::stod(c));
    std::getline(cells, c, ',');
    misfit.push_back(std::stod(c));
  }
  ASSERT_GE(x.size(), 3u);
  EXPECT_EQ(x.front(), 0.02);
  const double best = *std::min_element(misfit.begin(), misfit.end());
  EXPECT_LT(best, 0.5 * misfit.front());
  const double x_best = x[std::min_element(misfit.begin(), misfit.end()) - misfit.begin()];
  const toml::table fitted = toml::parse_file((dir / "out" / "fitted_materials.toml").string());
  int pairs = 0;
  for (const auto& node : *fitted["interaction"].as_array()) {
    const toml::table& t = *node.as_table();
    const auto a = t["pair"][0].value<std::string>(), b = t["pair"][1].value<std::string>();
    if (*a == "pellet" && *b == "pellet") {
      EXPECT_NEAR(*t["rolling_friction"].value<double>(), x_best, 1e-7 * x_best);
      EXPECT_EQ(*t["surface_energy"].value<double>(), 1.5);  // untouched
      ++pairs;
    } else if (*b == "steel") {
      EXPECT_EQ(*t["rolling_friction"].value<double>(), 0.25);  // untouched
    }
  }
  EXPECT_EQ(pairs, 1);
}

}  // namespace

namespace {

TEST(CalibrateCli, CompressionReturnsTheInputYoungsModulus) {
  // The shipped compression rig (one 11 mm pellet between steel platens, 0.6 mm deformation):
  // without cohesion the laboratory's formula E = 3F/(d^1/2 alpha^3/2) must give Hertz's
  // E/(1 - nu^2) of the calibrated pellet, so times (1 - nu^2) its Young's modulus, within 3 %
  // (the weight on the lower contact and the fit's range bias it by under 1 %). The modulus is
  // taken from the material set itself: E = 2G(1 + nu).
  const fs::path dir = pdem::test::fresh_dir("pdem_calibrate_compression");
  const std::string cmd = std::string(PDEM_EXE) + " calibrate compression -q --threads 1 --out " +
                          (dir / "out").string();
  ASSERT_EQ(pdem::test::run_logged(cmd, dir / "log.txt"), 0)
      << pdem::test::read_text(dir / "log.txt");
  std::ifstream in(dir / "out" / "calibration.json");
  nlohmann::json j;
  in >> j;
  const toml::table set =
      toml::parse_file((fs::path(PDEM_SOURCE_DIR) / "data" / "materials.toml").string());
  double g = NAN, nu = NAN;
  for (const auto& m : *set["material"].as_array())
    if ((*m.as_table())["name"] == "pellet") {
      g = (*m.as_table())["shear_modulus"].value<double>().value();
      nu = (*m.as_table())["poisson"].value<double>().value();
    }
  const double e = 2.0 * g * (1.0 + nu);
  ASSERT_EQ(j["rigs"].size(), 2u);
  for (const auto& r : j["rigs"]) {
    EXPECT_EQ(r["test"], "compression");
    EXPECT_EQ(r["quantity"], "young_modulus");
    EXPECT_EQ(r["target"].get<double>(), 4.5e6);  // calibration_targets.csv
    if (r["model"] != "hertz_mindlin") continue;
    EXPECT_NEAR(r["simulated"].get<double>() * (1.0 - nu * nu), e, 0.03 * e);
    EXPECT_NEAR(r["young_modulus_times_1_minus_nu2"].get<double>(), e, 0.03 * e);
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "compression_hertz_mindlin" / "force_deformation.csv"));
}

}  // namespace
