// SPDX-License-Identifier: Apache-2.0
// A whole scene run through the CLI (belt, roll, factory, sinks, periodic axis, ParaView output):
// the balance is exact, the stream table adds up to what the sinks collected, the class table to
// what the factory inserted, and every ParaView frame asked for is there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

// Rows of a CSV with a header, as maps from column name to text.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::string> cols;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    std::size_t k = 0;
    for (std::string v; std::getline(ls, v, ',') && k < cols.size(); ++k) row[cols[k]] = v;
    rows.push_back(row);
  }
  return rows;
}

TEST(SceneRun, RollDropBalancesAndWritesEveryOutput) {
  const fs::path out = fs::temp_directory_path() / "pdem_scene_run";
  fs::remove_all(out);
  const std::string cmd = std::string(PDEM_EXE) + " run " + PDEM_SOURCE_DIR +
                          "/cases/roll_drop.toml --out " + out.string() +
                          " -q --set output.vtk_interval=0.2";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  nlohmann::json run;
  std::ifstream(out / "run.json") >> run;
  ASSERT_EQ(run["status"], "complete");
  const auto& b = run["balance"];
  std::uint64_t collected = 0;
  double collected_kg = 0.0;
  for (auto& [name, n] : b["collected"].items()) collected += n.get<std::uint64_t>();
  for (auto& [name, kg] : b["collected_kg"].items()) collected_kg += kg.get<double>();
  EXPECT_GT(collected, 50u) << "pellets reached the sinks";
  EXPECT_EQ(b["inserted"].get<std::uint64_t>(),
            b["in_domain"].get<std::uint64_t>() + b["lost"].get<std::uint64_t>() + collected);
  EXPECT_NEAR(b["inserted_kg"].get<double>(),
              b["in_domain_kg"].get<double>() + b["lost_kg"].get<double>() + collected_kg, 1e-9);
  EXPECT_TRUE(b["exact"].get<bool>());

  double stream_kg = 0.0;
  for (const auto& row : read_csv(out / "streams.csv")) stream_kg += std::stod(row.at("mass_kg"));
  EXPECT_NEAR(stream_kg, collected_kg, 1e-6 * collected_kg);
  EXPECT_EQ(read_csv(out / "collected.csv").size(), collected);

  double class_kg = 0.0, fraction = 0.0;
  const auto classes = read_csv(out / "classes.csv");
  EXPECT_EQ(classes.size(), 36u);
  for (const auto& row : classes) {
    class_kg += std::stod(row.at("inserted_kg"));
    fraction += std::stod(row.at("target_mass_fraction"));
  }
  EXPECT_NEAR(class_kg, b["inserted_kg"].get<double>(), 1e-6);
  EXPECT_NEAR(fraction, 1.0, 1e-6);

  // The physics as the case gave it (roll_drop.toml: JKR, pellet on steel).
  ASSERT_TRUE(run.contains("contact"));
  EXPECT_EQ(run["contact"]["model"], "hertz_mindlin_jkr");
  bool pellet_steel = false;
  for (const auto& in : run["contact"]["interactions"])
    if (in["pair"][0] == "pellet" && in["pair"][1] == "steel") {
      pellet_steel = true;
      EXPECT_GT(in["restitution"].get<double>(), 0.0);
    }
  EXPECT_TRUE(pellet_steel);
  // performance.csv: cumulative, its last row is the whole run of run.json.
  const auto perf = read_csv(out / "performance.csv");
  ASSERT_GE(perf.size(), 2u);
  EXPECT_EQ(std::stoll(perf.back().at("steps")), run["steps"].get<long long>());
  EXPECT_NEAR(std::stod(perf.back().at("particle_steps")), run["particle_steps"].get<double>(),
              0.5);
  for (std::size_t k = 1; k < perf.size(); ++k)
    EXPECT_GE(std::stod(perf[k].at("wall_s")), std::stod(perf[k - 1].at("wall_s")));
  // Each phase's seconds: cumulative, at the end run.json's timings (to the 1e-6 s printed), and
  // over the rows together no more than the wall time between them (phases do not overlap).
  double phases = 0.0;
  for (const char* name : {"integrate", "rebuild", "pair_forces", "wall_forces", "gather"}) {
    const std::string col = std::string(name) + "_s";
    for (std::size_t k = 1; k < perf.size(); ++k)
      EXPECT_GE(std::stod(perf[k].at(col)), std::stod(perf[k - 1].at(col))) << col;
    EXPECT_NEAR(std::stod(perf.back().at(col)), run["timings"][name].get<double>(), 1e-6) << col;
    phases += std::stod(perf.back().at(col)) - std::stod(perf.front().at(col));
  }
  EXPECT_LE(phases,
            std::stod(perf.back().at("wall_s")) - std::stod(perf.front().at("wall_s")) + 1e-5);

  // Wall frames at t = 0, 0.2, ..., 2.0; particle frames from the first that holds a pellet (the
  // factory's first pellets appear after t = 0: ParaView opens a series on a frame with
  // something in it), listed in the series files.
  auto frames = [&](const std::string& base) {
    std::ifstream pvd(out / (base + ".pvd"));
    std::string text((std::istreambuf_iterator<char>(pvd)), std::istreambuf_iterator<char>());
    std::size_t count = 0;
    for (std::size_t at = text.find("<DataSet"); at != std::string::npos;
         at = text.find("<DataSet", at + 1))
      ++count;
    return std::pair{count, text};
  };
  for (int k = 0; k <= 10; ++k)
    EXPECT_TRUE(fs::exists(out / "vtk" / ("walls_" + std::to_string(k) + ".vtp"))) << k;
  EXPECT_EQ(frames("walls").first, 11u);
  const auto [n, text] = frames("particles");
  EXPECT_EQ(n, 10u);  // t = 0.2 ... 2.0
  EXPECT_EQ(text.find("timestep=\"0\""), std::string::npos) << text;
  for (std::size_t k = 0; k < n; ++k)
    EXPECT_TRUE(fs::exists(out / "vtk" / ("particles_" + std::to_string(k) + ".vtp"))) << k;
  std::ifstream first(out / "vtk" / "particles_0.vtp");
  const std::string head((std::istreambuf_iterator<char>(first)), std::istreambuf_iterator<char>());
  EXPECT_EQ(head.find("NumberOfPoints=\"0\""), std::string::npos) << "frame 0 is empty";
  EXPECT_NE(head.find("NumberOfPoints=\""), std::string::npos);
}

}  // namespace

namespace {

TEST(SceneRun, CollectedPelletsLeaveTheParticleTable) {
  // A particle a sink took (or the domain lost) waits in the arrays for the next rebuild; the
  // particle table must not carry it on, frozen where it left.
  const fs::path out = fs::temp_directory_path() / "pdem_scene_run_table";
  fs::remove_all(out);
  const std::string cmd =
      std::string(PDEM_EXE) + " run " + PDEM_SOURCE_DIR + "/cases/roll_drop.toml --out " +
      out.string() +
      " -q --set output.particles_csv=\\\"p.csv\\\" --set output.particles_interval=0.002";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::map<std::string, double> taken;  // id -> time collected
  for (const auto& row : read_csv(out / "collected.csv"))
    taken[row.at("id")] = std::stod(row.at("t"));
  ASSERT_GT(taken.size(), 50u);
  std::size_t rows = 0, after = 0;
  for (const auto& row : read_csv(out / "p.csv")) {
    ++rows;
    const auto it = taken.find(row.at("id"));
    if (it != taken.end() && std::stod(row.at("t")) >= it->second) ++after;
  }
  EXPECT_GT(rows, 1000u);
  EXPECT_EQ(after, 0u) << "rows of collected particles after their collection";
}

}  // namespace
