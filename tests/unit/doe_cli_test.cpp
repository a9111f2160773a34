// SPDX-License-Identifier: Apache-2.0
// Designed experiments: reading results tables, and `pelletdem doe analyze` end to end.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "analysis/doe.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("pdem_doe_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path write(const fs::path& dir, const std::string& text) {
  const fs::path p = dir / "results.csv";
  std::ofstream(p) << text;
  return p;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The message read_doe_csv throws for `text` ("" when it reads).
std::string csv_error(const std::string& text, const std::string& response = "y",
                      const std::vector<std::string>& factors = {"a", "b"}) {
  const auto dir = temp_dir("csv");
  const auto p = write(dir, text);
  try {
    read_doe_csv(p, response, factors);
  } catch (const DoeError& e) {
    return e.what();
  }
  return "";
}

TEST(doeCsv, ReadsTheNamedColumnsAndSkipsTheRest) {
  const auto dir = temp_dir("read");
  const auto p = write(dir,
                       "# a comment\n"
                       "run, note, a, b, y\n"
                       "1, \"first, quoted\", 10, 2, 5.5\r\n"
                       "\n"
                       "2, second, 20, 2, 6.5e0\n"
                       "3, , 10, 4, -1\n");
  const DoeData d = read_doe_csv(p, "y", {"b", "a"});
  EXPECT_EQ(d.factors, (std::vector<std::string>{"b", "a"}));
  EXPECT_EQ(d.x[0], (std::vector<double>{2, 2, 4}));
  EXPECT_EQ(d.x[1], (std::vector<double>{10, 20, 10}));
  EXPECT_EQ(d.y, (std::vector<double>{5.5, 6.5, -1}));
}

TEST(doeCsv, ErrorsNameTheFileLineAndColumn) {
  std::string e = csv_error("a,b,y\n1,2,3\n1,x,4\n");
  EXPECT_NE(e.find("results.csv:3: column 2 'b': 'x' is not a finite number"), std::string::npos)
      << e;
  e = csv_error("a,b,y\n1,2,3\n1,2\n");
  EXPECT_NE(e.find("results.csv:3: 2 fields, but the header (line 1) has 3"), std::string::npos)
      << e;
  e = csv_error("a,b,y\n1,2,\n");
  EXPECT_NE(e.find(":2: column 3 'y' is empty"), std::string::npos) << e;
  e = csv_error("a,b,y\n1,2,3\n", "rate");
  EXPECT_NE(e.find("no column 'rate' in the header (columns: a, b, y)"), std::string::npos) << e;
  e = csv_error("a,b,y\n1,2,nan\n");
  EXPECT_NE(e.find("'nan' is not a finite number"), std::string::npos) << e;
  // A value whose square overflows double would give T 0, P 1 without a word.
  e = csv_error("a,b,y\n1,2,3\n1,3,1e308\n");
  EXPECT_NE(e.find(":3: column 3 'y': 1e308 is too large to analyse"), std::string::npos) << e;
  // Bytes of a binary file are shown escaped, never echoed to the terminal.
  e = csv_error(std::string("a,b,y\n1,2,3\n1,2,\x01\x1b[2J\xff\n"));
  EXPECT_NE(e.find("'\\x01\\x1b[2J\\xff' is not a finite number"), std::string::npos) << e;
  EXPECT_EQ(e.find('\x1b'), std::string::npos) << e;
  EXPECT_NE(csv_error("a,b,y\n").find("no data rows"), std::string::npos);
  EXPECT_NE(csv_error("a,b,y\n1,2,3\n", "a").find("named twice"), std::string::npos);
  e = csv_error("a,b,y\n1,2,3\n1,3,4\n");
  EXPECT_EQ(e, "");
  // A factor at one value cannot be coded.
  const auto dir = temp_dir("single");
  const DoeData d = read_doe_csv(write(dir, "a,b,y\n1,2,3\n1,3,4\n"), "y", {"a", "b"});
  try {
    code_design(d);
    FAIL();
  } catch (const DoeError& err) {
    EXPECT_NE(std::string(err.what()).find("factor A ('a') has the single value 1"),
              std::string::npos)
        << err.what();
  }
}

// Montgomery's filtration rate 2^4 in uncoded units, runs shuffled, with extra columns.
std::string filtration_csv() {
  const double rate[16] = {45, 71, 48, 65, 68, 60, 80, 65, 43, 100, 45, 104, 75, 86, 70, 96};
  const double low[4] = {20, 10, 2, 15}, high[4] = {40, 15, 4, 30};
  std::string s = "run,temp,pressure,conc,stir,status,rate\n";
  for (int k = 0; k < 16; ++k) {
    const int i = (7 * k + 3) % 16;  // a permutation of the standard order
    s += std::to_string(k + 1);
    for (int j = 0; j < 4; ++j) s += "," + fmt::format("{}", (i >> j) & 1 ? high[j] : low[j]);
    s += ",ok," + fmt::format("{}", rate[i]) + "\n";
  }
  return s;
}

int run(const std::string& args, const fs::path& log) {
  const std::string cmd =
      std::string(PDEM_EXE) + " doe analyze " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(doeCli, AnalyzeWritesTheTablesAndTheReducedModel) {
  const auto dir = temp_dir("cli");
  const auto csv = write(dir, filtration_csv());
  const fs::path out = dir / "out";
  const std::string factors = " --factor temp --factor pressure --factor conc --factor stir";
  ASSERT_EQ(
      run(csv.string() + " --response rate" + factors +
              " --terms \"A B C D AB AC AD BC BD CD\" --reduce --alpha 0.05 --out " + out.string(),
          dir / "log.txt"),
      0)
      << read(dir / "log.txt");
  const std::string log = read(dir / "log.txt");
  EXPECT_NE(log.find("Coded Coefficients"), std::string::npos) << log;
  EXPECT_NE(log.find("Lack-of-Fit"), std::string::npos) << log;
  EXPECT_NE(log.find("rate = "), std::string::npos) << log;

  const auto j = nlohmann::json::parse(read(out / "analysis.json"));
  EXPECT_EQ(j["model"]["terms"], nlohmann::json({"A", "C", "D", "AC", "AD"}));
  EXPECT_EQ(j["model"]["removed"].size(), 5u);
  EXPECT_NEAR(j["summary"]["R2"].get<double>(), 1 - 195.125 / 5730.9375, 1e-12);
  EXPECT_NEAR(j["summary"]["S"].get<double>(), std::sqrt(19.5125), 1e-12);
  EXPECT_EQ(j["terms"][0]["term"], "Constant");
  EXPECT_TRUE(j["terms"][0]["effect"].is_null());
  EXPECT_NEAR(j["terms"][1]["effect"].get<double>(), 21.625, 1e-9);
  EXPECT_EQ(j["df"]["error"], 10);
  EXPECT_EQ(j["df"]["pure_error"], 8);
  EXPECT_EQ(j["factors"][1]["name"], "pressure");
  // The uncoded equation reproduces the coded model at a run: temp 40, conc 2, stir 30 is
  // A+, C-, D+: 70.0625 + 10.8125 - 4.9375 + 7.3125 + 9.0625 + 8.3125.
  double y = 0;
  const std::map<std::string, double> x = {{"temp", 40}, {"conc", 2}, {"stir", 30}};
  for (const auto& t : j["equation"]["terms"]) {
    double v = t["coef"].get<double>();
    std::string name = t["term"];
    if (name != "Constant")
      for (std::size_t pos = 0; pos <= name.size();) {
        const auto star = std::min(name.find('*', pos), name.size());
        v *= x.at(name.substr(pos, star - pos));
        pos = star + 1;
      }
    y += v;
  }
  EXPECT_NEAR(y, 100.625, 1e-9);

  const std::string terms = read(out / "terms.csv");
  EXPECT_EQ(terms.substr(0, terms.find('\n')), "term,effect,coef,se_coef,t,p");
  EXPECT_NE(terms.find("\nConstant,,70.0625,"), std::string::npos) << terms;
  EXPECT_NE(terms.find("\nAC,-18.125,-9.0625,"), std::string::npos) << terms;
  const auto c = nlohmann::json::parse(read(out / "charts.json"));
  EXPECT_EQ(c["method"], "t");
  EXPECT_EQ(c["pareto"]["bars"][0]["term"], "A");
  EXPECT_EQ(c["cube"]["corners"].size(), 8u);
  EXPECT_EQ(c["interactions"]["pairs"].size(), 6u);
}

TEST(doeCli, UnreplicatedFullModelUsesLenth) {
  const auto dir = temp_dir("lenth");
  const auto csv = write(dir, filtration_csv());
  ASSERT_EQ(run(csv.string() +
                    " --response rate --factor temp --factor pressure --factor conc "
                    "--factor stir --out " +
                    (dir / "out").string(),
                dir / "log.txt"),
            0)
      << read(dir / "log.txt");
  const auto j = nlohmann::json::parse(read(dir / "out" / "analysis.json"));
  EXPECT_NEAR(j["lenth"]["pse"].get<double>(), 2.625, 1e-12);
  EXPECT_EQ(j["terms"].size(), 16u);
  EXPECT_TRUE(j["terms"][1]["p"].is_null());
  EXPECT_TRUE(j["summary"]["S"].is_null());
  const auto c = nlohmann::json::parse(read(dir / "out" / "charts.json"));
  EXPECT_EQ(c["method"], "lenth");
  EXPECT_EQ(c["normal"]["points"].size(), 15u);
  EXPECT_NEAR(c["normal"]["line_sd"].get<double>(), 2.625, 1e-12);
  EXPECT_NE(read(dir / "log.txt").find("Lenth"), std::string::npos);
}

TEST(doeCli, MistakesExitWithTwoAndSayWhat) {
  const auto dir = temp_dir("mistake");
  const auto csv = write(dir, filtration_csv());
  EXPECT_EQ(run(csv.string() + " --response speed --factor temp --out " + (dir / "o").string(),
                dir / "log.txt"),
            2);
  EXPECT_NE(read(dir / "log.txt").find("no column 'speed'"), std::string::npos)
      << read(dir / "log.txt");
  EXPECT_EQ(
      run(csv.string() + " --response rate --factor temp --terms AB --out " + (dir / "o").string(),
          dir / "log.txt"),
      2);
  EXPECT_NE(read(dir / "log.txt").find("no factor B"), std::string::npos) << read(dir / "log.txt");
  EXPECT_FALSE(fs::exists(dir / "o" / "analysis.json"));
}

}  // namespace
}  // namespace pdem
