// SPDX-License-Identifier: Apache-2.0
// Study files: what they read, the runs they plan (overrides in order), the mistakes they refuse,
// and `pelletdem doe plan`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/case_error.hpp"
#include "study/study.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("pdem_study_file_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string k_base = std::string(PDEM_SOURCE_DIR) + "/cases/two_spheres.toml";

std::string study_text(const std::string& extra_study = "", const std::string& design = "",
                       const std::string& factor_b_key = "interaction[0].restitution") {
  return "[study]\nbase = \"" + k_base +
         "\"\nresponses = [\"run:rayleigh_time\", { name = \"lost\", key = \"run:balance.lost\" "
         "}]\n" +
         extra_study + "\n[design]\n" + design +
         "\n[[factor]]\nname = \"density\"\nkey = \"material[0].density\"\nlevels = [2500, 3000]\n"
         "\n[[factor]]\nname = \"e\"\nkey = \"" +
         factor_b_key + "\"\nlevels = [0.5, 1.0]\n";
}

fs::path write_study(const fs::path& dir, const std::string& text) {
  const fs::path p = dir / "tiny.toml";
  std::ofstream(p) << text;
  return p;
}

std::string study_error(const std::string& text) {
  const auto dir = temp_dir("error");
  try {
    load_study(write_study(dir, text));
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

int run(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(PDEM_EXE) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(studyFile, ReadsFactorsResponsesAndPlansOverridesInOrder) {
  const auto dir = temp_dir("read");
  const fs::path p =
      write_study(dir, study_text("duration_s = 0.0001\nset = [\"simulation.seed=3\"]\n",
                                  "centre_points = 1\nrandomize = false\n"));
  const Study s = load_study(p, {"output.particles_interval=1e-5"});
  EXPECT_EQ(s.name, "tiny");
  EXPECT_EQ(s.dir, fs::path("out/tiny"));
  EXPECT_EQ(s.base_case, fs::path(k_base).lexically_normal());
  ASSERT_EQ(s.factors.size(), 2u);
  EXPECT_EQ(s.factors[1].letter, 'B');
  EXPECT_EQ(s.factors[1].levels, (std::vector<double>{0.5, 1.0}));
  ASSERT_EQ(s.responses.size(), 2u);
  EXPECT_EQ(s.responses[0].name, "run_rayleigh_time");
  EXPECT_EQ(s.responses[1].name, "lost");
  EXPECT_EQ(s.responses[1].key, "run:balance.lost");
  EXPECT_EQ(s.design.type, "full");
  ASSERT_EQ(s.design.runs.size(), 5u);

  const auto runs = plan_runs(s);
  ASSERT_EQ(runs.size(), 5u);
  EXPECT_EQ(runs[1].dir, fs::path("out/tiny/runs/run_2"));
  EXPECT_EQ(runs[1].overrides,
            (std::vector<std::string>{"simulation.duration=0.0001", "simulation.seed=3",
                                      "output.particles_interval=1e-5", "material[0].density=3000",
                                      "interaction[0].restitution=0.5"}));
  EXPECT_EQ(runs[4].values, (std::vector<double>{2750, 0.75}));  // the centre point
  EXPECT_TRUE(runs[4].centre);

  const std::string csv = design_csv(s, runs);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "std_order,run_order,replicate,centre_point,density,e,coded_A,coded_B");
  EXPECT_NE(csv.find("\n2,2,1,0,3000,0.5,1,-1\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n5,5,0,1,2750,0.75,0,0\n"), std::string::npos) << csv;
  const std::string text = design_text(s, runs);
  EXPECT_NE(text.find("Design: 2^2 full factorial, 1 centre point, 5 runs"), std::string::npos)
      << text;
  EXPECT_NE(text.find("--set simulation.duration=0.0001 --set simulation.seed=3"),
            std::string::npos)
      << text;
  EXPECT_EQ(load_study(p, {}, "elsewhere").dir, fs::path("elsewhere"));
}

TEST(studyFile, MistakesNameTheFileLineAndKey) {
  std::string e = study_error(study_text("basis = 1\n"));
  EXPECT_NE(e.find("'study.basis': unknown key"), std::string::npos) << e;
  e = study_error(study_text("", "type = \"box\"\n"));
  EXPECT_NE(e.find("unknown design type"), std::string::npos) << e;
  e = study_error(study_text("", "type = \"full\"\ngenerators = [\"B = A\"]\n"));
  EXPECT_NE(e.find("a full factorial has no generators"), std::string::npos) << e;
  e = study_error(study_text("set = [\"interaction.0.restitution=0.9\"]\n"));
  EXPECT_NE(e.find("sets the key of factor B"), std::string::npos) << e;
  e = study_error(study_text("", "", "material[0].density"));
  EXPECT_NE(e.find("two factors set the same key"), std::string::npos) << e;
  std::string t = study_text();
  t.replace(t.find("[2500, 3000]"), 12, "[3000, 2500]");
  e = study_error(t);
  EXPECT_NE(e.find("tiny.toml:10: 'factor[0].levels': levels must be distinct and ascending"),
            std::string::npos)
      << e;
  t = study_text();
  t.replace(t.find(k_base), k_base.size(), "nowhere.toml");
  EXPECT_NE(study_error(t).find("base case not found"), std::string::npos);
  t = study_text();
  t.replace(t.find("name = \"lost\""), 13, "name = \"density\"");
  EXPECT_NE(study_error(t).find("\"density\" is used twice"), std::string::npos) << study_error(t);
}

TEST(studyFile, PlanWritesTheDesignTable) {
  const auto dir = temp_dir("plan");
  const fs::path p = write_study(dir, study_text("", "seed = 11\nreplicates = 2\n"));
  const fs::path out = dir / "out";
  ASSERT_EQ(run("doe plan " + p.string() + " --out " + out.string(), dir / "log.txt"), 0)
      << read(dir / "log.txt");
  const std::string csv = read(out / "design.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  EXPECT_NE(
      read(dir / "log.txt").find("2^2 full factorial, 2 replicates, 8 runs (randomised, seed 11)"),
      std::string::npos)
      << read(dir / "log.txt");
  EXPECT_EQ(read(out / "design.txt").substr(0, 12), "Study tiny: ");

  // A factor key the case does not have: refused before anything runs, naming the run.
  const fs::path bad = write_study(dir, study_text("", "", "interaction[0].restitutio"));
  EXPECT_EQ(run("doe plan " + bad.string() + " --out " + out.string(), dir / "log.txt"), 2);
  EXPECT_NE(read(dir / "log.txt").find("in run 1 of study tiny"), std::string::npos)
      << read(dir / "log.txt");
  EXPECT_NE(read(dir / "log.txt").find("restitutio"), std::string::npos);
}

}  // namespace
}  // namespace pdem
