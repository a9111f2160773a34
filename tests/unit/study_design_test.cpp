// SPDX-License-Identifier: Apache-2.0
// Experimental designs: 2^k in standard order, fractions from generators and their alias
// structure, centre points, replicates, general factorials and the randomised run order.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>

#include "study/design.hpp"

namespace pdem {
namespace {

DesignSpec two_level(int k) {
  DesignSpec s;
  s.levels.assign(static_cast<std::size_t>(k), 2);
  s.randomize = false;
  return s;
}

std::string design_error(const DesignSpec& s) {
  try {
    make_design(s);
  } catch (const DoeError& e) {
    return e.what();
  }
  return "";
}

TEST(studyDesign, FullFactorialInStandardOrder) {
  const Design d = make_design(two_level(5));
  EXPECT_EQ(d.type, "full");
  ASSERT_EQ(d.runs.size(), 32u);
  EXPECT_EQ(d.corner_runs, 32);
  for (std::size_t i = 0; i < 32; ++i) {
    EXPECT_EQ(d.runs[i].std_order, static_cast<int>(i) + 1);
    EXPECT_EQ(d.runs[i].run_order, static_cast<int>(i) + 1);  // not randomised
    for (std::size_t j = 0; j < 5; ++j)
      EXPECT_EQ(d.runs[i].coded[j], (i >> j) & 1 ? 1.0 : -1.0)
          << "run " << i + 1 << " factor " << j;
  }
  // Yates: (1), a, b, ab, c, ...
  EXPECT_EQ(d.runs[0].coded, (std::vector<double>{-1, -1, -1, -1, -1}));
  EXPECT_EQ(d.runs[1].coded, (std::vector<double>{1, -1, -1, -1, -1}));
  EXPECT_EQ(d.runs[3].coded, (std::vector<double>{1, 1, -1, -1, -1}));
  EXPECT_EQ(d.runs[31].coded, (std::vector<double>{1, 1, 1, 1, 1}));
  // Every pair of columns orthogonal, every column balanced.
  for (std::size_t a = 0; a < 5; ++a) {
    double sum = 0;
    for (const auto& r : d.runs) sum += r.coded[a];
    EXPECT_EQ(sum, 0);
    for (std::size_t b = a + 1; b < 5; ++b) {
      double dot = 0;
      for (const auto& r : d.runs) dot += r.coded[a] * r.coded[b];
      EXPECT_EQ(dot, 0);
    }
  }
  EXPECT_TRUE(alias_structure(d).size() == 31u);  // every effect alone
  EXPECT_EQ(d.summary(), "2^5 full factorial, 32 runs (standard order)");
}

TEST(studyDesign, HalfFractionWithGeneratorEisABCD) {
  DesignSpec s = two_level(5);
  s.generators = {"E = ABCD"};
  const Design d = make_design(s);
  EXPECT_EQ(d.type, "fractional");
  EXPECT_EQ(d.p, 1);
  EXPECT_EQ(d.resolution, 5);
  ASSERT_EQ(d.runs.size(), 16u);
  for (std::size_t i = 0; i < 16; ++i) {
    const auto& z = d.runs[i].coded;
    for (std::size_t j = 0; j < 4; ++j) EXPECT_EQ(z[j], (i >> j) & 1 ? 1.0 : -1.0);
    EXPECT_EQ(z[4], z[0] * z[1] * z[2] * z[3]);
  }
  ASSERT_EQ(d.defining_relation.size(), 1u);
  EXPECT_EQ(term_name(d.defining_relation[0].word), "ABCDE");
  const auto chains = alias_structure(d);
  ASSERT_EQ(chains.size(), 16u);
  EXPECT_EQ(alias_text(chains),
            "I + ABCDE\nA + BCDE\nB + ACDE\nC + ABDE\nD + ABCE\nE + ABCD\nAB + CDE\nAC + BDE\n"
            "AD + BCE\nAE + BCD\nBC + ADE\nBD + ACE\nBE + ACD\nCD + ABE\nCE + ABD\nDE + ABC\n");
  EXPECT_EQ(alias_text(alias_structure(d, 2)).substr(0, 21), "I\nA\nB\nC\nD\nE\nAB\nAC\nAD\n");
  EXPECT_EQ(d.summary(),
            "2^(5-1) fractional factorial (1/2 fraction), resolution V, 16 runs (standard order)");

  // The other half: E = -ABCD.
  s.generators = {"E=-A*B*C*D"};
  const Design n = make_design(s);
  for (const auto& r : n.runs)
    EXPECT_EQ(r.coded[4], -r.coded[0] * r.coded[1] * r.coded[2] * r.coded[3]);
  EXPECT_EQ(alias_text(alias_structure(n)).substr(0, 19), "I - ABCDE\nA - BCDE\n");
}

TEST(studyDesign, QuarterFractionChainsAndResolution) {
  DesignSpec s = two_level(6);
  s.generators = {"E = ABC", "F = BCD"};
  const Design d = make_design(s);
  EXPECT_EQ(d.resolution, 4);
  ASSERT_EQ(d.defining_relation.size(), 3u);
  std::set<std::string> words;
  for (const auto& w : d.defining_relation) words.insert(term_name(w.word));
  EXPECT_EQ(words, (std::set<std::string>{"ABCE", "BCDF", "ADEF"}));
  const std::string text = alias_text(alias_structure(d));
  EXPECT_NE(text.find("\nAB + CE + ACDF + BDEF\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nA + BCE + DEF + ABCDF\n"), std::string::npos) << text;
  EXPECT_EQ(alias_structure(d).size(), 16u);
}

TEST(studyDesign, CentrePointsAndReplicates) {
  DesignSpec s = two_level(3);
  s.replicates = 2;
  s.centre_points = 3;
  const Design d = make_design(s);
  ASSERT_EQ(d.runs.size(), 19u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(d.runs[i].replicate, 1);
    EXPECT_EQ(d.runs[i + 8].replicate, 2);
    EXPECT_EQ(d.runs[i + 8].coded, d.runs[i].coded);
    EXPECT_FALSE(d.runs[i].centre);
  }
  for (std::size_t i = 16; i < 19; ++i) {
    EXPECT_TRUE(d.runs[i].centre);
    EXPECT_EQ(d.runs[i].replicate, 0);
    EXPECT_EQ(d.runs[i].coded, (std::vector<double>{0, 0, 0}));
    EXPECT_EQ(d.runs[i].std_order, static_cast<int>(i) + 1);
  }
  EXPECT_EQ(d.summary(),
            "2^3 full factorial, 2 replicates, 3 centre points, 19 runs (standard order)");
}

TEST(studyDesign, GeneralFullFactorial) {
  DesignSpec s;
  s.levels = {3, 2};
  s.general = true;
  s.randomize = false;
  const Design d = make_design(s);
  ASSERT_EQ(d.runs.size(), 6u);
  const std::vector<std::vector<double>> want = {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(d.runs[i].coded, want[i]);
  EXPECT_TRUE(alias_structure(d).empty());
  s.centre_points = 1;
  EXPECT_NE(design_error(s).find("centre points"), std::string::npos);
}

TEST(studyDesign, RandomisedOrderIsAReproduciblePermutation) {
  DesignSpec s = two_level(5);
  s.randomize = true;
  s.seed = 2011;
  const Design a = make_design(s), b = make_design(s);
  std::vector<int> order;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].run_order, b.runs[i].run_order);
    EXPECT_EQ(a.runs[i].coded, b.runs[i].coded);  // randomising leaves the standard order alone
    order.push_back(a.runs[i].run_order);
  }
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> one_to_n(32);
  std::iota(one_to_n.begin(), one_to_n.end(), 1);
  EXPECT_EQ(sorted, one_to_n);
  EXPECT_NE(order, one_to_n);
  s.seed = 2012;
  const Design c = make_design(s);
  int same = 0;
  for (std::size_t i = 0; i < c.runs.size(); ++i) same += c.runs[i].run_order == order[i];
  EXPECT_LT(same, 8);
  // Fisher-Yates on mt19937_64 (whose output the standard fixes) with rejection sampling: these
  // numbers, recorded from the first build, on every platform.
  EXPECT_EQ(permutation(8, 2011), (std::vector<int>{7, 3, 5, 1, 4, 2, 6, 0}));
  EXPECT_EQ(permutation(1, 5), (std::vector<int>{0}));
  EXPECT_TRUE(permutation(0, 5).empty());
}

TEST(studyDesign, BadGeneratorsAreRefused) {
  DesignSpec s = two_level(5);
  s.generators = {"E = ABCE"};
  EXPECT_NE(design_error(s).find("cannot generate itself"), std::string::npos) << design_error(s);
  s.generators = {"F = ABC"};
  EXPECT_NE(design_error(s).find("no factor F"), std::string::npos) << design_error(s);
  s.generators = {"D = AB", "E = AB"};
  EXPECT_NE(design_error(s).find("alias main effects"), std::string::npos) << design_error(s);
  s.generators = {"D = ABC", "E = ABD"};
  EXPECT_NE(design_error(s).find("names a generated factor"), std::string::npos) << design_error(s);
  s.generators = {"E ABCD"};
  EXPECT_NE(design_error(s).find("must look like"), std::string::npos);
  s.generators = {"E = A"};
  EXPECT_NE(design_error(s).find("resolution II"), std::string::npos) << design_error(s);
  DesignSpec t = two_level(2);
  t.levels[1] = 3;
  EXPECT_NE(design_error(t).find("general design"), std::string::npos);
}

}  // namespace
}  // namespace pdem
