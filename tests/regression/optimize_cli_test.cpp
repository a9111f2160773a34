// SPDX-License-Identifier: Apache-2.0
// `pelletdem optimize STUDY` on a tiny engine study (two spheres; the Rayleigh time grows with
// the square root of the density and ignores the restitution): from the fitted models of
// results.csv, and by direct simulation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  return pdem::test::fresh_dir("pdem_optimize_" + name);
}

std::string read(const fs::path& p) {
  return pdem::test::read_text(p);
}

int run(const std::string& args, const fs::path& log) {
  return pdem::test::run_logged(std::string(PDEM_EXE) + " " + args, log);
}

fs::path write_study(const fs::path& dir) {
  const fs::path p = dir / "spheres.toml";
  std::ofstream(p) << "[study]\nbase = \"" << PDEM_SOURCE_DIR
                   << "/cases/two_spheres.toml\"\nout = \"" << (dir / "study").string()
                   << "\"\nduration_s = 0.00005\n"
                      "set = [\"output.particles_interval=1e-5\"]\n"
                      "responses = [{ name = \"tr\", key = \"run:rayleigh_time\" }, "
                      "{ name = \"dt_share\", key = \"run:dt_fraction_of_rayleigh\" }]\n"
                      "[design]\ncentre_points = 1\n"
                      "[[factor]]\nname = \"density\"\nkey = \"material[0].density\"\n"
                      "levels = [2000, 3000]\n"
                      "[[factor]]\nname = \"restitution\"\nkey = \"interaction[0].restitution\"\n"
                      "levels = [0.5, 1.0]\n";
  return p;
}

TEST(optimizeCli, FromTheFittedModels) {
  const auto dir = temp_dir("models");
  const fs::path study = write_study(dir);
  EXPECT_EQ(run("optimize " + study.string() + " --minimize tr", dir / "log.txt"), 2);
  EXPECT_NE(read(dir / "log.txt").find("results.csv: not found"), std::string::npos)
      << read(dir / "log.txt");
  ASSERT_EQ(run("doe run " + study.string() + " --jobs 2", dir / "log.txt"), 0)
      << read(dir / "log.txt");
  ASSERT_EQ(run("optimize " + study.string() + " --minimize tr", dir / "log.txt"), 0)
      << read(dir / "log.txt");
  const std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("minimise tr"), std::string::npos) << log;
  EXPECT_NE(log.find("Predicted at the optimum"), std::string::npos) << log;
  const auto j = nlohmann::json::parse(read(dir / "study" / "optimize" / "optimum.json"));
  EXPECT_EQ(j["settings"][0]["name"], "density");
  EXPECT_NEAR(j["settings"][0]["value"].get<double>(), 2000, 1e-9);
  EXPECT_EQ(j["predictions"][0]["sigma_from"], "S");  // the centre point leaves one error df
  EXPECT_TRUE(j["feasible"].get<bool>());

  // A limit on the other response (dt / T_R falls as the density rises; the fitted line, through
  // 0.00915 at 2000 kg/m3, 0.00747 at 3000 and the centre point, reaches 0.008 near 2670),
  // and one that no setting meets.
  ASSERT_EQ(run("optimize " + study.string() + " --minimize tr --limit \"dt_share<=0.008\"",
                dir / "log.txt"),
            0)
      << read(dir / "log.txt");
  EXPECT_NE(read(dir / "log.txt").find("subject to dt_share <= 0.008"), std::string::npos);
  const auto k = nlohmann::json::parse(read(dir / "study" / "optimize" / "optimum.json"));
  EXPECT_GT(k["settings"][0]["value"].get<double>(), 2600);
  EXPECT_LT(k["settings"][0]["value"].get<double>(), 2760);
  EXPECT_NEAR(k["predictions"][1]["predicted"].get<double>(), 0.008, 1e-9);
  EXPECT_EQ(
      run("optimize " + study.string() + " --limit \"tr<=0\" --maximize dt_share", dir / "log.txt"),
      1)
      << read(dir / "log.txt");
  EXPECT_NE(read(dir / "log.txt").find("no setting within the factor ranges"), std::string::npos);
  EXPECT_EQ(run("optimize " + study.string(), dir / "log.txt"), 2);  // no GSE in this study
  EXPECT_NE(read(dir / "log.txt").find("no response 'global_screening_efficiency'"),
            std::string::npos);
}

TEST(optimizeCli, ByDirectSimulation) {
  const auto dir = temp_dir("direct");
  const fs::path study = write_study(dir);
  ASSERT_EQ(run("optimize " + study.string() + " --direct --minimize tr --max-evals 12 --threads 1",
                dir / "log.txt"),
            0)
      << read(dir / "log.txt");
  const std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("Direct search over 2 factors"), std::string::npos) << log;
  EXPECT_NE(log.find("Simulated at the optimum"), std::string::npos) << log;
  const auto j = nlohmann::json::parse(read(dir / "study" / "optimize" / "optimum.json"));
  EXPECT_LE(j["simulations"].get<int>(), 12);
  EXPECT_NEAR(j["settings"][0]["value"].get<double>(), 2000, 1.0);
  EXPECT_TRUE(fs::exists(dir / "study" / "optimize" / "eval_1" / "run.json"));
}

}  // namespace
