// SPDX-License-Identifier: Apache-2.0
// Case-file parsing: values land in the Model, mistakes give one clear error with file/line/key.
#include "io/case_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "io/case_error.hpp"

namespace {

namespace fs = std::filesystem;

const char* k_base = R"([simulation]
duration = 0.002
dt = 1.0e-7
gravity = [0.0, 0.0, 0.0]
[domain]
min = [-0.05, -0.05, -0.05]
max = [0.05, 0.05, 0.05]
[[material]]
name = "glass"
density = 2500.0
poisson = 0.25
youngs_modulus = 4.8e10
[[material]]
name = "steel"
density = 7800.0
poisson = 0.3
shear_modulus = 7.0e10
[[interaction]]
pair = ["glass", "glass"]
restitution = 0.5
static_friction = 0.3
[contact]
model = "hertz_mindlin"
[[particle]]
material = "glass"
radius = 0.01
position = [-0.0101, 0.0, 0.0]
velocity = [10.0, 0.0, 0.0]
[[particle]]
material = "glass"
radius = 0.01
position = [0.0101, 0.0, 0.0]
)";

// ctest runs each test in its own process, possibly at the same time: one folder per test.
fs::path write_case(const std::string& text, const std::string& name = "case.toml") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() / "pdem_case_test" / info->name();
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// Load a case expected to fail; return the error.
pdem::CaseError expect_error(const std::string& text, std::vector<std::string> sets = {}) {
  const auto p = write_case(text);
  try {
    pdem::load_case(p.string(), sets);
  } catch (const pdem::CaseError& e) {
    return e;
  }
  ADD_FAILURE() << "case loaded but should have failed:\n" << text;
  return pdem::CaseError("", 0, "", "");
}

TEST(CaseFile, ValuesReachTheModel) {
  const auto c = pdem::load_case(write_case(k_base).string());
  ASSERT_EQ(c.model.materials.size(), 2u);
  EXPECT_DOUBLE_EQ(c.model.materials[0].shear_modulus, 4.8e10 / 2.5);
  EXPECT_DOUBLE_EQ(c.model.materials[1].youngs_modulus, 2 * 7.0e10 * 1.3);
  EXPECT_DOUBLE_EQ(c.model.dt, 1e-7);
  ASSERT_EQ(c.particles.size(), 2u);
  EXPECT_DOUBLE_EQ(c.particles[0].vel.x, 10.0);
  // E* of two glass spheres: E / (2 (1 - nu^2)).
  EXPECT_NEAR(c.model.pair(0, 0).e_star, 4.8e10 / (2 * (1 - 0.0625)), 1.0);
  EXPECT_NEAR(c.model.pair(0, 0).beta, std::log(0.5) / std::hypot(std::log(0.5), M_PI), 1e-15);
}

TEST(CaseFile, UnknownKeyNamesLineAndSuggestion) {
  std::string t = k_base;
  t.replace(t.find("poisson = 0.25"), 14, "poison = 0.25");
  const auto e = expect_error(t);
  EXPECT_EQ(e.line(), 11);
  EXPECT_EQ(e.key(), "material[0].poison");
  EXPECT_NE(std::string(e.what()).find("did you mean 'poisson'"), std::string::npos) << e.what();
  std::string t2 = k_base;
  t2 += "colour = \"red\"\n";
  const auto e2 = expect_error(t2);
  EXPECT_EQ(e2.key(), "particle[1].colour");
  EXPECT_EQ(e2.line(), 33);
}

TEST(CaseFile, MisspeltOptionalKeyIsCaughtWithHint) {
  std::string t = k_base;
  t.replace(t.find("static_friction"), 15, "static_fricton");
  const auto e = expect_error(t);
  EXPECT_EQ(e.key(), "interaction[0].static_fricton");
  EXPECT_NE(std::string(e.what()).find("did you mean 'static_friction'"), std::string::npos)
      << e.what();
}

TEST(CaseFile, WrongTypeIsAnError) {
  std::string t = k_base;
  t.replace(t.find("density = 2500.0"), 16, "density = \"heavy\"");
  const auto e = expect_error(t);
  EXPECT_EQ(e.key(), "material[0].density");
  EXPECT_EQ(e.line(), 10);
  EXPECT_NE(std::string(e.what()).find("must be a number"), std::string::npos);
}

TEST(CaseFile, MissingMaterialIsNamed) {
  std::string t = k_base;
  t.replace(t.rfind("material = \"glass\""), 18, "material = \"basalt\"");
  const auto e = expect_error(t);
  EXPECT_EQ(e.key(), "particle[1].material");
  EXPECT_NE(std::string(e.what()).find("basalt"), std::string::npos);
}

TEST(CaseFile, ParticleOutsideDomain) {
  std::string t = k_base;
  t.replace(t.find("[0.0101, 0.0, 0.0]"), 18, "[0.0101, 0.0, 0.2]");
  const auto e = expect_error(t);
  EXPECT_EQ(e.key(), "particle[1].position");
  EXPECT_EQ(e.line(), 32);
}

TEST(CaseFile, UndefinedPairNamesBothMaterials) {
  std::string t = k_base;
  t += "[[wall]]\ntype = \"plane\"\npoint = [0.0, 0.0, -0.04]\nnormal = [0.0, 0.0, 1.0]\n"
       "material = \"steel\"\n";
  const auto e = expect_error(t);
  const std::string what = e.what();
  EXPECT_NE(what.find("\"glass\" - \"steel\""), std::string::npos) << what;
}

TEST(CaseFile, TimeStepChecksAgainstRayleigh) {
  // Glass R = 10 mm: T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
  const double g = 4.8e10 / 2.5;
  const double tr = M_PI * 0.01 * std::sqrt(2500.0 / g) / (0.1631 * 0.25 + 0.8766);
  std::string t = k_base;
  t.replace(t.find("dt = 1.0e-7"), 11, "dt = \"auto\"");
  const auto c = pdem::load_case(write_case(t).string());
  EXPECT_NEAR(c.model.dt, 0.25 * tr, 1e-12 * tr);
  EXPECT_TRUE(c.warnings.empty());
  // Above 40 %: a warning. Above 100 %: an error unless allow_large_dt.
  const auto warn =
      pdem::load_case(write_case(k_base).string(), {"simulation.dt=" + std::to_string(0.5 * tr)});
  ASSERT_EQ(warn.warnings.size(), 1u);
  const auto e = expect_error(k_base, {"simulation.dt=" + std::to_string(1.5 * tr)});
  EXPECT_EQ(e.key(), "simulation.dt");
  EXPECT_NO_THROW(pdem::load_case(
      write_case(k_base).string(),
      {"simulation.dt=" + std::to_string(1.5 * tr), "simulation.allow_large_dt=true"}));
}

// With JKR cohesion the automatic step is the smaller of 25 % of the Rayleigh time and the
// limit the bed's dashpots need: 6 contacts of the smallest pellets, each with the damping of a
// contact at its zero-load radius a0 = (9 pi gamma R*^2 / E*)^{1/3}, summed to c dt / m* = 1.5.
TEST(CaseFile, JkrTimeStepKeepsTheDashpotsStable) {
  const char* pellets = R"([simulation]
duration = 0.01
dt = "auto"
[domain]
min = [-0.05, -0.05, -0.05]
max = [0.05, 0.05, 0.05]
[[material]]
name = "pellet"
density = 3150.0
poisson = 0.25
shear_modulus = 1.8e6
[[interaction]]
pair = ["pellet", "pellet"]
restitution = 0.05
surface_energy = 1.5
[contact]
model = "hertz_mindlin_jkr"
[[particle]]
material = "pellet"
radius = 0.0033
position = [0.0, 0.0, 0.0]
[[particle]]
material = "pellet"
radius = 0.006
position = [0.02, 0.0, 0.0]
)";
  const double r = 0.0033, g = 1.8e6, nu = 0.25, e = 2.0 * g * (1.0 + nu);
  const double tr = M_PI * r * std::sqrt(3150.0 / g) / (0.1631 * nu + 0.8766);
  const double e_star = e / (2.0 * (1.0 - nu * nu)), r_eff = r / 2.0;
  const double m_eff = 3150.0 * 4.0 / 3.0 * M_PI * r * r * r / 2.0;
  const double le = std::log(0.05), beta = le / std::sqrt(le * le + M_PI * M_PI);
  // The zero-load dashpot: S_n = 2 E* a_s with a_s the overlap's sqrt(R* delta0) = a0 / sqrt(3)
  // (the default), or a0 itself with jkr_stiffness = "contact_radius".
  auto limit = [&](double gamma, bool overlap) {
    const double a0 = std::cbrt(9.0 * M_PI * gamma * r_eff * r_eff / e_star);
    const double a_s = overlap ? std::sqrt(r_eff * a0 * a0 / (3.0 * r_eff)) : a0;
    const double c0 = -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(2.0 * e_star * a_s * m_eff);
    return 1.4 * m_eff / (6.0 * c0);
  };
  const auto c = pdem::load_case(write_case(pellets).string());
  EXPECT_EQ(c.dt_rule, "jkr_dashpots");
  EXPECT_NEAR(c.model.dt, limit(1.5, true), 1e-9 * limit(1.5, true));
  EXPECT_NEAR(c.model.dt / tr, 0.190, 0.005);  // (the rig rests at 20 %: docs/physics.md)
  const auto ca =
      pdem::load_case(write_case(pellets).string(), {"contact.jkr_stiffness=\"contact_radius\""});
  EXPECT_NEAR(ca.model.dt, limit(1.5, false), 1e-9 * limit(1.5, false));
  EXPECT_NEAR(ca.model.dt / tr, 0.145, 0.005);  // (the rig rests at 15 %)
  // Wetter pellets (2.7 J/m2) have a larger a0, so a smaller step.
  const auto wet =
      pdem::load_case(write_case(pellets).string(), {"interaction[0].surface_energy=2.7"});
  EXPECT_NEAR(wet.model.dt, limit(2.7, true), 1e-9 * limit(2.7, true));
  EXPECT_LT(wet.model.dt, c.model.dt);
  // Without cohesion the Rayleigh rule alone.
  const auto hm =
      pdem::load_case(write_case(pellets).string(), {"contact.model=\"hertz_mindlin\""});
  EXPECT_EQ(hm.dt_rule, "rayleigh");
  EXPECT_NEAR(hm.model.dt, 0.25 * tr, 1e-12 * tr);
  // A step given above the limit is taken, with a warning.
  const auto given =
      pdem::load_case(write_case(pellets).string(), {"simulation.dt=" + std::to_string(0.25 * tr)});
  EXPECT_EQ(given.dt_rule, "given");
  ASSERT_EQ(given.warnings.size(), 1u);
  EXPECT_NE(given.warnings[0].find("JKR"), std::string::npos) << given.warnings[0];
}

// Every case the repository ships (cases/, cases/calibration/) loads; the study files beside
// them (a [study] table, no [simulation]) are the study command's. The calibration rigs, which
// carry the JKR set, get the dashpots' step unless they give a smaller one.
TEST(CaseFile, EveryShippedCaseLoads) {
  int loaded = 0;
  for (const char* sub : {"cases", "cases/calibration"})
    for (const auto& e : fs::directory_iterator(fs::path(PDEM_SOURCE_DIR) / sub)) {
      if (e.path().extension() != ".toml") continue;
      std::ifstream in(e.path());
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      if (text.find("[study]") != std::string::npos) continue;
      try {
        const auto c = pdem::load_case(e.path().string());
        ++loaded;
        if (std::string(sub) == "cases/calibration" && c.model.normal == pdem::NormalModel::jkr &&
            e.path().stem() != "drop" && e.path().stem() != "compression") {
          // (the drops and the compression set their own, smaller steps)
          EXPECT_EQ(c.dt_rule, "jkr_dashpots") << e.path();
        }
      } catch (const std::exception& ex) {
        ADD_FAILURE() << e.path() << ": " << ex.what();
      }
    }
  EXPECT_GE(loaded, 20);
}

// simulation.skin_check: "local" by default, "global" for the classic Verlet test, anything else
// an error naming the key.
TEST(CaseFile, SkinCheckIsLocalGlobalOrAnError) {
  EXPECT_TRUE(pdem::load_case(write_case(k_base).string()).model.skin_check_local);
  EXPECT_FALSE(pdem::load_case(write_case(k_base).string(), {"simulation.skin_check=\"global\""})
                   .model.skin_check_local);
  const auto e = expect_error(k_base, {"simulation.skin_check=\"nearby\""});
  EXPECT_EQ(e.key(), "simulation.skin_check");
  EXPECT_NE(std::string(e.what()).find("\"local\""), std::string::npos) << e.what();
}

TEST(CaseFile, OverridesReachArraysAndTables) {
  const auto c = pdem::load_case(
      write_case(k_base).string(),
      {"particle[1].radius=0.005", "material.0.density=3000", "contact.rolling=constant_torque"});
  EXPECT_DOUBLE_EQ(c.particles[1].radius, 0.005);
  EXPECT_DOUBLE_EQ(c.model.materials[0].density, 3000.0);
  EXPECT_EQ(c.model.rolling, pdem::RollingModel::constant_torque);
  const auto base = pdem::load_case(write_case(k_base).string());
  EXPECT_NE(base.hash, c.hash);
  const auto e = expect_error(k_base, {"particle[7].radius=0.005"});
  EXPECT_NE(std::string(e.what()).find("not an index"), std::string::npos);
}

TEST(CaseFile, InvalidTomlReportsLine) {
  std::string t = k_base;
  t.replace(t.find("radius = 0.01"), 13, "radius = = 0.01");
  const auto e = expect_error(t);
  EXPECT_EQ(e.line(), 26);
}

// The CLI: a bad case exits non-zero, prints one error and writes nothing.
TEST(CaseFile, CliRejectsBadCaseWithoutWriting) {
  std::string t = k_base;
  t.replace(t.find("poisson = 0.25"), 14, "poisson = 0.7");
  const auto p = write_case(t, "bad.toml");
  const fs::path out = p.parent_path() / "bad_out";
  fs::remove_all(out);
  const std::string cmd = std::string(PDEM_EXE) + " run " + p.string() + " --out " + out.string() +
                          " 2> " + (out.string() + ".err");
  const int rc = std::system(cmd.c_str());
  EXPECT_NE(rc, 0);
  EXPECT_FALSE(fs::exists(out));
  std::ifstream err(out.string() + ".err");
  std::string msg((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("bad.toml:11: 'material[0].poisson': must lie in (-1, 0.5)"),
            std::string::npos)
      << msg;
}

}  // namespace

namespace {

TEST(CaseFile, ALongChainOfExtendsLoadsAndALoopIsNamed) {
  // Ten cases, each extending the one before and changing the duration: the last one wins.
  const fs::path first = write_case(k_base, "c0.toml");
  const fs::path dir = first.parent_path();
  for (int k = 1; k <= 10; ++k)
    std::ofstream(dir / ("c" + std::to_string(k) + ".toml"))
        << "extends = \"c" << k - 1 << ".toml\"\n[simulation]\nduration = " << 0.001 * k << "\n";
  const pdem::Case c = pdem::load_case((dir / "c10.toml").string());
  EXPECT_DOUBLE_EQ(c.model.duration, 0.01);
  // a -> b -> a: refused, naming the chain.
  std::ofstream(dir / "a.toml") << "extends = \"b.toml\"\n";
  std::ofstream(dir / "b.toml") << "extends = \"a.toml\"\n";
  try {
    pdem::load_case((dir / "a.toml").string());
    ADD_FAILURE() << "a loop of extends was accepted";
  } catch (const pdem::CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("a loop: a.toml -> b.toml -> a.toml"), std::string::npos)
        << e.what();
  }
}

TEST(CaseFile, InheritedPathsAreRelativeToTheFileThatWroteThem) {
  // A case in another folder extending the repository's quickstart: the materials and the feed
  // curve the base names are found beside the base, not beside the child.
  const fs::path child = write_case("", "child.toml");
  const fs::path base = fs::path(PDEM_SOURCE_DIR) / "cases" / "quickstart.toml";
  std::ofstream(child) << "extends = \"" << fs::relative(base, child.parent_path()).string()
                       << "\"\n[simulation]\nduration = 1.0\n";
  const pdem::Case c = pdem::load_case(child.string());
  EXPECT_DOUBLE_EQ(c.model.duration, 1.0);
  EXPECT_EQ(c.model.factories.size(), 1u);
  EXPECT_EQ(c.model.materials.size(), 3u);
}

}  // namespace

namespace {

TEST(CaseFile, OverridesNameEntriesAsUsersThinkOfThem) {
  // interaction.<a>-<b> in either order, material.<name>: the same entries as by position.
  const fs::path qs = fs::path(PDEM_SOURCE_DIR) / "cases" / "quickstart.toml";
  const pdem::Case by_pos = pdem::load_case(qs.string(), {"interaction[1].restitution=0.2"});
  const pdem::Case by_name =
      pdem::load_case(qs.string(), {"interaction.steel-pellet.restitution=0.2"});
  EXPECT_NE(by_pos.hash, by_name.hash);                         // the overrides' text differs ...
  EXPECT_DOUBLE_EQ(by_name.model.pair(0, 1).restitution, 0.2);  // ... their effect does not
  EXPECT_DOUBLE_EQ(by_pos.model.pair(0, 1).restitution, 0.2);
  const pdem::Case dense = pdem::load_case(qs.string(), {"material.pellet.density=3300"});
  EXPECT_DOUBLE_EQ(dense.model.materials[0].density, 3300.0);
  try {
    pdem::load_case(qs.string(), {"interaction.pellet-glass.restitution=0.2"});
    ADD_FAILURE() << "an unknown pair was accepted";
  } catch (const pdem::CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("entries here: pellet-pellet, pellet-steel"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace

namespace {

// The memory estimate: a factory's particles over the run (mass / particle mass), bounded by as
// many as fill the domain at random close packing.
TEST(CaseFile, MemoryEstimateCountsTheFeedAndThePackedDomain) {
  std::string t = k_base;
  t += R"([[factory]]
name = "feed"
material = "glass"
box_min = [-0.04, -0.04, -0.04]
box_max = [0.04, 0.04, 0.04]
mass_rate = 0.01
size_distribution = { classes_mm = [4.0], mass_fractions = [1.0] }
)";
  const double m4 = 2500.0 * std::numbers::pi / 6.0 * 0.004 * 0.004 * 0.004;  // kg per particle
  const auto c = pdem::load_case(write_case(t).string());
  const pdem::MemoryEstimate e = pdem::memory_estimate(c);
  EXPECT_NEAR(e.particles, 2.0 + 0.01 * 0.002 / m4, 1e-9 * e.particles);
  EXPECT_DOUBLE_EQ(e.bytes, e.particles * pdem::k_bytes_per_particle);
  // 1000 s of it would make ~1.2e5 particles: more than the 0.1 m cube holds (0.64 of its volume
  // over a 4 mm sphere's, 1.9e4).
  const auto full = pdem::load_case(write_case(t).string(), {"simulation.duration=1000"});
  const double packed = 0.64 * 0.1 * 0.1 * 0.1 / (std::numbers::pi / 6.0 * 0.004 * 0.004 * 0.004);
  EXPECT_NEAR(pdem::memory_estimate(full).particles, packed, 1e-9 * packed);
}

}  // namespace

TEST(CaseFile, OverlapGuardCrushesOnAScreenAndStopsElsewhere) {
  using Action = pdem::Model::OverlapAction;
  EXPECT_EQ(pdem::load_case(write_case(k_base).string()).model.guard_overlap_action, Action::stop);
  const auto crush = pdem::load_case(
      write_case(k_base).string(),
      {"simulation.guard_overlap_action=\"crush\"", "simulation.guard_crush_limit=0.01"});
  EXPECT_EQ(crush.model.guard_overlap_action, Action::crush);
  EXPECT_DOUBLE_EQ(crush.model.guard_crush_limit, 0.01);
  const fs::path screen = fs::path(PDEM_SOURCE_DIR) / "cases" / "base_case.toml";
  EXPECT_EQ(pdem::load_case(screen.string()).model.guard_overlap_action, Action::crush);
  EXPECT_EQ(pdem::load_case(screen.string(), {"simulation.guard_overlap_action=\"stop\""})
                .model.guard_overlap_action,
            Action::stop);
  const auto e = expect_error(k_base, {"simulation.guard_overlap_action=\"crumble\""});
  EXPECT_EQ(e.key(), "simulation.guard_overlap_action");
  EXPECT_NE(std::string(e.what()).find("\"crush\""), std::string::npos) << e.what();
  EXPECT_EQ(expect_error(k_base, {"simulation.guard_crush_limit=2.0"}).key(),
            "simulation.guard_crush_limit");
}
