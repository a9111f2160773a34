// SPDX-License-Identifier: Apache-2.0
// Designed-experiment analysis against published worked examples (Montgomery, Design and Analysis
// of Experiments: the 2^4 filtration rate example, Example 6.2, and the 2^2 with five centre points
// of chapter 6) and against hand computations done here with plain loops.
#include "analysis/doe.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

namespace pdem {
namespace {

// Filtration rate, standard order (A fastest): A temperature, B pressure, C formaldehyde
// concentration, D stirring rate.
const std::vector<double> k_rate = {45, 71,  48, 65,  68, 60, 80, 65,
                                    43, 100, 45, 104, 75, 86, 70, 96};

// A 2^k in standard order, factor j at `low[j]`/`high[j]`, `reps` copies of every run in turn.
DoeData factorial(int k, const std::vector<double>& y, std::vector<double> low = {},
                  std::vector<double> high = {}) {
  DoeData d;
  d.source = "test";
  d.response = "y";
  d.y = y;
  if (low.empty()) low.assign(static_cast<std::size_t>(k), -1.0);
  if (high.empty()) high.assign(static_cast<std::size_t>(k), 1.0);
  const std::size_t runs = std::size_t{1} << k;
  for (int j = 0; j < k; ++j) {
    d.factors.push_back(std::string(1, static_cast<char>('a' + j)));
    std::vector<double> x;
    for (std::size_t i = 0; i < y.size(); ++i)
      x.push_back(((i % runs) >> j) & 1 ? high[static_cast<std::size_t>(j)]
                                        : low[static_cast<std::size_t>(j)]);
    d.x.push_back(x);
  }
  return d;
}

double coded(int j, std::size_t i) {
  return (i >> j) & 1 ? 1.0 : -1.0;
}

const TermEstimate& estimate(const ModelFit& f, const std::string& name) {
  for (const auto& e : f.estimates)
    if (term_name(e.term) == name) return e;
  throw std::runtime_error("no term " + name);
}

const AnovaRow& anova(const ModelFit& f, const std::string& source) {
  for (const auto& r : f.anova)
    if (r.source == source) return r;
  throw std::runtime_error("no ANOVA row " + source);
}

TEST(doeFiltration, EffectsOfTheFullModelMatchTheBook) {
  const std::map<std::string, double> book = {
      {"A", 21.625},   {"B", 3.125},   {"C", 9.875},    {"D", 14.625},   {"AB", 0.125},
      {"AC", -18.125}, {"AD", 16.625}, {"BC", 2.375},   {"BD", -0.375},  {"CD", -1.125},
      {"ABC", 1.875},  {"ABD", 4.125}, {"ACD", -1.625}, {"BCD", -2.625}, {"ABCD", 1.375}};
  DoeOptions o;
  const DoeAnalysis a = analyze_doe(factorial(4, k_rate), o);
  ASSERT_EQ(a.fit.terms.size(), 15u);  // all estimable, none aliased
  EXPECT_TRUE(a.aliased.empty());
  EXPECT_EQ(a.fit.df_error, 0);
  for (const auto& [name, effect] : book) EXPECT_NEAR(estimate(a.fit, name).effect, effect, 1e-9);
  EXPECT_NEAR(estimate(a.fit, "Constant").coef, 70.0625, 1e-9);
  EXPECT_TRUE(std::isnan(estimate(a.fit, "A").p));  // no error df
  EXPECT_NEAR(a.fit.r2, 1.0, 1e-12);
  // Term order is Minitab's: main effects, then 2-way, ..., letters within an order.
  std::vector<std::string> names;
  for (Term t : a.fit.terms) names.push_back(term_name(t));
  EXPECT_EQ(names[4], "AB");
  EXPECT_EQ(names[10], "ABC");
  EXPECT_EQ(names[14], "ABCD");
}

TEST(doeFiltration, LenthPseudoStandardErrorByHand) {
  const DoeAnalysis a = analyze_doe(factorial(4, k_rate), DoeOptions{});
  ASSERT_TRUE(a.lenth.has_value());
  // Effects by hand: contrast / 8.
  std::vector<double> abs_e;
  for (Term t = 1; t < 16; ++t) {
    double contrast = 0;
    for (std::size_t i = 0; i < 16; ++i) {
      double x = 1;
      for (int j = 0; j < 4; ++j)
        if (t & (1u << j)) x *= coded(j, i);
      contrast += x * k_rate[i];
    }
    abs_e.push_back(std::abs(contrast / 8));
  }
  std::sort(abs_e.begin(), abs_e.end());
  const double s0 = 1.5 * abs_e[7];  // median of 15
  std::vector<double> small;
  for (double e : abs_e)
    if (e < 2.5 * s0) small.push_back(e);
  ASSERT_EQ(small.size(), 10u);  // C (9.875) just exceeds 2.5 s0 = 9.84375
  const double pse = 1.5 * 0.5 * (small[4] + small[5]);
  EXPECT_DOUBLE_EQ(pse, 2.625);  // 1.5 x 1.75, as in the book's Lenth analysis of this example
  EXPECT_NEAR(a.lenth->s0, s0, 1e-12);
  EXPECT_NEAR(a.lenth->pse, pse, 1e-12);
  EXPECT_NEAR(a.lenth->df, 5.0, 1e-12);
  EXPECT_NEAR(a.lenth->t_crit, 2.5706, 1e-4);  // t(0.975, 5) from tables
  EXPECT_NEAR(a.lenth->me, 6.75, 0.005);       // the book: ME = 2.571 x 2.625 = 6.75
  EXPECT_NEAR(a.lenth->sme, 13.70, 0.005);     // and SME = 5.219 x 2.625 = 13.70
  // Active at alpha 0.05: |effect| > ME: A, C, D, AC, AD.
  std::vector<std::string> active;
  for (std::size_t k = 0; k < a.fit.terms.size(); ++k)
    if (std::abs(a.fit.estimates[k + 1].effect) > a.lenth->me)
      active.push_back(term_name(a.fit.terms[k]));
  EXPECT_EQ(active, (std::vector<std::string>{"A", "C", "D", "AC", "AD"}));
  EXPECT_NEAR(a.lenth->t[0], 21.625 / 2.625, 1e-12);
  EXPECT_TRUE(a.charts.lenth);
  EXPECT_EQ(term_name(a.charts.pareto.front().term), "A");
  EXPECT_NEAR(a.charts.t_crit, 2.5706, 1e-4);
}

TEST(doeFiltration, ReducedModelMatchesTheBookAndAHandFit) {
  DoeOptions o;
  o.terms = "A C D AC AD";
  const DoeAnalysis a = analyze_doe(factorial(4, k_rate), o);
  const ModelFit& f = a.fit;
  EXPECT_NEAR(estimate(f, "Constant").coef, 70.0625, 1e-9);
  EXPECT_NEAR(estimate(f, "A").coef, 10.8125, 1e-9);
  EXPECT_NEAR(estimate(f, "C").coef, 4.9375, 1e-9);
  EXPECT_NEAR(estimate(f, "D").coef, 7.3125, 1e-9);
  EXPECT_NEAR(estimate(f, "AC").coef, -9.0625, 1e-9);
  EXPECT_NEAR(estimate(f, "AD").coef, 8.3125, 1e-9);

  // By hand: coefficients are contrasts / 16 (orthogonal +-1 columns), then residuals.
  const std::vector<std::vector<int>> cols = {{0}, {2}, {3}, {0, 2}, {0, 3}};
  std::vector<double> b(cols.size());
  double mean = 0;
  for (double y : k_rate) mean += y / 16;
  for (std::size_t c = 0; c < cols.size(); ++c)
    for (std::size_t i = 0; i < 16; ++i) {
      double x = 1;
      for (int j : cols[c]) x *= coded(j, i);
      b[c] += x * k_rate[i] / 16;
    }
  double sse = 0, sst = 0;
  for (std::size_t i = 0; i < 16; ++i) {
    double fit = mean;
    for (std::size_t c = 0; c < cols.size(); ++c) {
      double x = 1;
      for (int j : cols[c]) x *= coded(j, i);
      fit += b[c] * x;
    }
    sse += (k_rate[i] - fit) * (k_rate[i] - fit);
    sst += (k_rate[i] - mean) * (k_rate[i] - mean);
  }
  EXPECT_NEAR(sse, 195.125, 1e-9);
  const double s = std::sqrt(sse / 10), r2 = 1 - sse / sst;
  const double r2_adj = 1 - (sse / 10) / (sst / 15);
  // Every run has leverage p/n = 6/16 (X'X = 16 I), so PRESS = SSE / (1 - 6/16)^2.
  const double press = sse / std::pow(1 - 6.0 / 16, 2);
  EXPECT_EQ(f.df_error, 10);
  EXPECT_NEAR(f.sse, sse, 1e-9);
  EXPECT_NEAR(f.s, s, 1e-12);
  EXPECT_NEAR(f.r2, r2, 1e-12);
  EXPECT_NEAR(f.r2, 0.966, 5e-4);  // the book's R^2
  EXPECT_NEAR(f.r2_adj, r2_adj, 1e-12);
  EXPECT_NEAR(f.press, press, 1e-9);
  EXPECT_NEAR(f.r2_pred, 1 - press / sst, 1e-12);
  for (double h : f.leverage) EXPECT_NEAR(h, 0.375, 1e-12);
  EXPECT_NEAR(estimate(f, "A").se_coef, s / 4, 1e-12);
  EXPECT_NEAR(estimate(f, "A").t, 10.8125 / (s / 4), 1e-9);

  // The book's ANOVA of the reduced model: F against MS_E = 19.51 on 10 df.
  const std::map<std::string, double> book_f = {
      {"A", 95.86}, {"C", 19.99}, {"D", 43.85}, {"AC", 67.34}, {"AD", 56.66}};
  for (const auto& [name, fv] : book_f) {
    EXPECT_NEAR(anova(f, name).f, fv, 0.005) << name;
    EXPECT_DOUBLE_EQ(anova(f, name).seq_ss, anova(f, name).adj_ss);  // orthogonal design
  }
  EXPECT_NEAR(anova(f, "A").adj_ss, 1870.5625, 1e-9);
  EXPECT_NEAR(anova(f, "Error").adj_ms, 19.5125, 1e-9);
  EXPECT_NEAR(anova(f, "Model").adj_ss, sst - sse, 1e-9);
  EXPECT_NEAR(anova(f, "Linear").adj_ss, 1870.5625 + 390.0625 + 855.5625, 1e-9);
  EXPECT_NEAR(anova(f, "2-Way Interactions").adj_ss, 1314.0625 + 1105.5625, 1e-9);
  EXPECT_NEAR(anova(f, "Total").adj_ss, sst, 1e-9);

  // Without B the 16 runs are a replicated 2^3 in A, C, D: pure error from the 8 pairs.
  double ss_pe = 0;
  for (std::size_t i = 0; i < 16; ++i)
    if (!((i >> 1) & 1)) ss_pe += std::pow(k_rate[i] - k_rate[i + 2], 2) / 2;
  EXPECT_NEAR(ss_pe, 179.5, 1e-9);
  EXPECT_EQ(f.design_points, 8);
  EXPECT_EQ(anova(f, "Pure Error").df, 8);
  EXPECT_NEAR(anova(f, "Pure Error").adj_ss, ss_pe, 1e-9);
  EXPECT_EQ(anova(f, "Lack-of-Fit").df, 2);
  EXPECT_NEAR(anova(f, "Lack-of-Fit").adj_ss, sse - ss_pe, 1e-9);  // = SS_CD + SS_ACD
  EXPECT_NEAR(anova(f, "Lack-of-Fit").adj_ss, 5.0625 + 10.5625, 1e-9);
}

TEST(doeReduce, BackwardEliminationFromTheTwoWayModel) {
  // From the main effects and 2-way interactions (error df 5 from the 3- and 4-way terms),
  // Minitab-style hierarchical backward elimination at alpha 0.05 removes, by hand: AB (F 0.002),
  // BD (F 0.03), CD (F 0.28), then BC (F 1.35, p 0.27), after which B is no longer in an
  // interaction and goes too (F 2.25, p 0.17); A, C, D, AC, AD all have p < 0.002.
  DoeOptions o;
  o.terms = "A B C D AB AC AD BC BD CD";
  o.reduce = true;
  const DoeAnalysis a = analyze_doe(factorial(4, k_rate), o);
  std::vector<std::string> removed, kept;
  for (const auto& s : a.removed) removed.push_back(term_name(s.term));
  for (Term t : a.fit.terms) kept.push_back(term_name(t));
  EXPECT_EQ(removed, (std::vector<std::string>{"AB", "BD", "CD", "BC", "B"}));
  EXPECT_EQ(kept, (std::vector<std::string>{"A", "C", "D", "AC", "AD"}));
  EXPECT_EQ(a.removed.front().df_error, 5);
  EXPECT_NEAR(a.fit.r2, 1 - 195.125 / 5730.9375, 1e-12);

  o.terms.clear();  // the saturated full model has no error df to eliminate with
  EXPECT_THROW(analyze_doe(factorial(4, k_rate), o), DoeError);
}

TEST(doeReduce, HierarchyKeepsTheMainEffectsOfAnInteraction) {
  // Replicated 2^3, y = 10 + 5 AB with noise +e in one replicate and -e in the other: the A, B and
  // C effects are exactly zero, AB is large.
  const std::vector<double> e = {0.3, -0.5, 0.8, 0.2, -0.4, 0.6, -0.7, 0.1};
  std::vector<double> y;
  for (int rep = 0; rep < 2; ++rep)
    for (std::size_t i = 0; i < 8; ++i)
      y.push_back(10 + 5 * coded(0, i) * coded(1, i) + (rep ? -e[i] : e[i]));
  const CodedDesign d = code_design(factorial(3, y));
  const Elimination h = backward_eliminate(d, parse_terms("A B C AB", 3), 0.05, true);
  EXPECT_EQ(h.terms, (std::vector<Term>{1, 2, 3}));  // A B AB
  const Elimination free = backward_eliminate(d, parse_terms("A B C AB", 3), 0.05, false);
  EXPECT_EQ(free.terms, (std::vector<Term>{3}));  // AB alone
}

// Least squares by the normal equations and Gauss-Jordan elimination: plain loops, no library.
std::vector<double> lstsq(const std::vector<std::vector<double>>& x, const std::vector<double>& y) {
  const std::size_t p = x[0].size();
  std::vector<std::vector<double>> m(p, std::vector<double>(p + 1, 0.0));
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t a = 0; a < p; ++a) {
      for (std::size_t b = 0; b < p; ++b) m[a][b] += x[i][a] * x[i][b];
      m[a][p] += x[i][a] * y[i];
    }
  for (std::size_t c = 0; c < p; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < p; ++r)
      if (std::abs(m[r][c]) > std::abs(m[piv][c])) piv = r;
    std::swap(m[c], m[piv]);
    for (std::size_t r = 0; r < p; ++r) {
      if (r == c) continue;
      const double f = m[r][c] / m[c][c];
      for (std::size_t k = c; k <= p; ++k) m[r][k] -= f * m[c][k];
    }
  }
  std::vector<double> b(p);
  for (std::size_t c = 0; c < p; ++c) b[c] = m[c][p] / m[c][c];
  return b;
}

TEST(doeNonOrthogonal, MissingRunAgainstAHandFitAndLeaveOneOut) {
  // The filtration 2^4 without its last run (abcd): the columns are no longer orthogonal.
  const std::vector<double> y(k_rate.begin(), k_rate.end() - 1);
  DoeData data = factorial(4, y);
  DoeOptions o;
  o.terms = "A B C D AB AC AD";
  const DoeAnalysis a = analyze_doe(data, o);
  const ModelFit& f = a.fit;
  ASSERT_EQ(f.df_error, 15 - 8);
  const std::vector<std::vector<int>> cols = {{}, {0}, {1}, {2}, {3}, {0, 1}, {0, 2}, {0, 3}};
  auto row = [&](std::size_t i) {
    std::vector<double> r;
    for (const auto& c : cols) {
      double v = 1;
      for (int j : c) v *= coded(j, i);
      r.push_back(v);
    }
    return r;
  };
  std::vector<std::vector<double>> x;
  for (std::size_t i = 0; i < 15; ++i) x.push_back(row(i));
  const auto b = lstsq(x, y);
  double sse = 0, press = 0;
  for (std::size_t i = 0; i < 15; ++i) {
    double fit = 0;
    for (std::size_t c = 0; c < cols.size(); ++c) fit += b[c] * x[i][c];
    sse += (y[i] - fit) * (y[i] - fit);
    // Leave run i out, refit, predict it.
    std::vector<std::vector<double>> xi;
    std::vector<double> yi;
    for (std::size_t k = 0; k < 15; ++k)
      if (k != i) {
        xi.push_back(x[k]);
        yi.push_back(y[k]);
      }
    const auto bi = lstsq(xi, yi);
    double pred = 0;
    for (std::size_t c = 0; c < cols.size(); ++c) pred += bi[c] * x[i][c];
    press += (y[i] - pred) * (y[i] - pred);
  }
  for (std::size_t c = 0; c < cols.size(); ++c) EXPECT_NEAR(f.estimates[c].coef, b[c], 1e-9);
  EXPECT_NEAR(f.sse, sse, 1e-8);
  EXPECT_NEAR(f.press, press, 1e-7);
  // Adjusted SS of a single-df term is t^2 MSE; sequential SS add up to the model SS and agree
  // with the adjusted SS only for the term entered last.
  const double mse = f.sse / f.df_error;
  double seq_sum = 0;
  for (std::size_t c = 1; c < f.estimates.size(); ++c) {
    const auto& r = anova(f, term_name(f.estimates[c].term));
    EXPECT_NEAR(r.adj_ss, f.estimates[c].t * f.estimates[c].t * mse, 1e-8);
    seq_sum += r.seq_ss;
  }
  EXPECT_NEAR(seq_sum, f.sst - f.sse, 1e-8);
  EXPECT_NEAR(anova(f, "AD").seq_ss, anova(f, "AD").adj_ss, 1e-8);
  EXPECT_GT(std::abs(anova(f, "A").seq_ss - anova(f, "A").adj_ss), 1e-3);
}

TEST(doeCentrePoints, MontgomeryTwoSquaredWithFiveCentrePoints) {
  // Montgomery, chapter 6, centre points: reaction time 30/40 min, temperature 150/160 C; factorial
  // runs (1) 39.3, a 40.9, b 40.0, ab 41.5 and centre runs (35 min, 155
  // C) 40.3 40.5 40.7 40.2 40.6.
  DoeData data;
  data.source = "test";
  data.response = "yield";
  data.factors = {"time", "temp"};
  data.x = {{30, 40, 30, 40, 35, 35, 35, 35, 35}, {150, 150, 160, 160, 155, 155, 155, 155, 155}};
  data.y = {39.3, 40.9, 40.0, 41.5, 40.3, 40.5, 40.7, 40.2, 40.6};
  const DoeAnalysis a = analyze_doe(data, DoeOptions{});
  const ModelFit& f = a.fit;
  EXPECT_EQ(a.design.factors[0].n_centre, 5);
  EXPECT_NEAR(estimate(f, "A").effect, 1.55, 1e-12);
  EXPECT_NEAR(estimate(f, "B").effect, 0.65, 1e-12);
  EXPECT_NEAR(estimate(f, "AB").effect, -0.05, 1e-12);
  EXPECT_NEAR(estimate(f, "Constant").coef, 364.0 / 9, 1e-12);  // the book's 40.44

  // By hand: pure error from the centre runs only (the factorial runs are single).
  double cmean = 0, ss_pe = 0;
  for (std::size_t i = 4; i < 9; ++i) cmean += data.y[i] / 5;
  for (std::size_t i = 4; i < 9; ++i) ss_pe += std::pow(data.y[i] - cmean, 2);
  EXPECT_NEAR(ss_pe, 0.1720, 1e-9);  // the book's SS_E, 4 df
  const double fmean = (39.3 + 40.9 + 40.0 + 41.5) / 4;
  const double ss_curv = 4.0 * 5.0 * std::pow(fmean - cmean, 2) / 9;  // the book's 0.0027
  EXPECT_NEAR(ss_curv, 0.0027, 5e-5);
  EXPECT_EQ(anova(f, "Pure Error").df, 4);
  EXPECT_NEAR(anova(f, "Pure Error").adj_ss, ss_pe, 1e-12);
  EXPECT_EQ(anova(f, "Lack-of-Fit").df, 1);  // the model has no curvature term
  EXPECT_NEAR(anova(f, "Lack-of-Fit").adj_ss, ss_curv, 1e-12);
  EXPECT_NEAR(anova(f, "Error").adj_ss, ss_pe + ss_curv, 1e-12);
  ASSERT_TRUE(a.curvature.has_value());
  EXPECT_NEAR(a.curvature->ss, ss_curv, 1e-12);
  EXPECT_EQ(a.curvature->df_pure_error, 4);
  // The book tests against MS_E = 0.0430: F = 55.87 (A), 9.83 (B), 0.06 (AB), 0.06 (curvature).
  const double ms_pe = anova(f, "Pure Error").adj_ms;
  EXPECT_NEAR(ms_pe, 0.0430, 1e-12);
  EXPECT_NEAR(anova(f, "A").adj_ss / ms_pe, 55.87, 0.005);
  EXPECT_NEAR(anova(f, "B").adj_ss / ms_pe, 9.83, 0.005);
  EXPECT_NEAR(anova(f, "AB").adj_ss / ms_pe, 0.06, 0.005);
  EXPECT_NEAR(a.curvature->f, 0.06, 0.005);
  EXPECT_NEAR(anova(f, "Lack-of-Fit").f, a.curvature->f, 1e-12);

  // Uncoded: b_AB (time - 35)(temp - 155) / 25 puts -35 b_AB / 25 on temp's coefficient.
  const double b_b = 0.325, b_ab = -0.025;
  double temp_coef = 0;
  for (const auto& u : a.equation)
    if (u.term == 2) temp_coef = u.coef;
  EXPECT_NEAR(temp_coef, b_b / 5 + b_ab * (-35.0 / 5) / 5, 1e-12);
  EXPECT_EQ(a.charts.main_effects[0].levels.size(), 3u);  // low, centre, high
  EXPECT_NEAR(a.charts.main_effects[0].levels[1].mean, cmean, 1e-12);
}

TEST(doeEquation, UncodedPredictionsEqualCodedOnes) {
  const std::vector<double> low = {20, 10, 2, 15}, high = {40, 15, 4, 30};
  const DoeAnalysis a = analyze_doe(factorial(4, k_rate, low, high), DoeOptions{});
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> z(4), x(4);
    for (std::size_t j = 0; j < 4; ++j) {
      z[j] = u(rng);
      x[j] = 0.5 * (low[j] + high[j]) + z[j] * 0.5 * (high[j] - low[j]);
    }
    EXPECT_NEAR(predict_uncoded(a.equation, x), predict_coded(a.fit, z), 1e-9);
  }
  // At the runs themselves, the saturated model returns the data.
  for (std::size_t i = 0; i < 16; ++i) {
    std::vector<double> x(4);
    for (std::size_t j = 0; j < 4; ++j) x[j] = coded(static_cast<int>(j), i) > 0 ? high[j] : low[j];
    EXPECT_NEAR(predict_uncoded(a.equation, x), k_rate[i], 1e-9);
  }
  // A non-hierarchical model expands as well.
  DoeOptions o;
  o.terms = "A ACD";
  const DoeAnalysis b = analyze_doe(factorial(4, k_rate, low, high), o);
  EXPECT_FALSE(b.warnings.empty());
  const std::vector<double> x = {27, 11, 3.3, 21};
  std::vector<double> z(4);
  for (std::size_t j = 0; j < 4; ++j)
    z[j] = (x[j] - 0.5 * (low[j] + high[j])) / (0.5 * (high[j] - low[j]));
  EXPECT_NEAR(predict_uncoded(b.equation, x), predict_coded(b.fit, z), 1e-9);
}

TEST(doeAliasing, HalfFractionKeepsOneTermOfEachAliasChain) {
  // 2^(4-1) with D = ABC (I = ABCD): AB = CD, AC = BD, AD = BC.
  DoeData data = factorial(3, {45, 100, 45, 65, 75, 60, 80, 96});
  data.factors.push_back("d");
  std::vector<double> xd;
  for (std::size_t i = 0; i < 8; ++i) xd.push_back(data.x[0][i] * data.x[1][i] * data.x[2][i]);
  data.x.push_back(xd);
  const DoeAnalysis a = analyze_doe(data, DoeOptions{});
  std::vector<std::string> kept;
  for (Term t : a.fit.terms) kept.push_back(term_name(t));
  EXPECT_EQ(kept, (std::vector<std::string>{"A", "B", "C", "D", "AB", "AC", "AD"}));
  EXPECT_EQ(a.aliased.size(), 8u);
  const CodedDesign d = code_design(data);
  try {
    fit_model(d, parse_terms("A B C D AD BC", 4));
    FAIL() << "BC is aliased with AD";
  } catch (const DoeError& e) {
    EXPECT_NE(std::string(e.what()).find("term BC"), std::string::npos) << e.what();
  }
}

TEST(doeTerms, ParsingNamingAndOrder) {
  EXPECT_EQ(parse_terms("ca, A*D  b", 4), (std::vector<Term>{2, 5, 9}));  // B AC AD
  EXPECT_EQ(term_name(0), "Constant");
  EXPECT_EQ(term_name(13), "ACD");
  EXPECT_THROW(parse_terms("A E", 4), DoeError);
  EXPECT_THROW(parse_terms("AA", 4), DoeError);
  EXPECT_THROW(parse_terms("AC CA", 4), DoeError);
  EXPECT_THROW(parse_terms(" , ", 4), DoeError);
  EXPECT_THROW(parse_terms("A1", 4), DoeError);
}

TEST(doeScores, NormalScoresAreMinitabsNscores) {
  // Minitab's NSCORES example: 1.1 0.1 2.3 1.8 0.9 -> 0.00 -1.18 1.18 0.50 -0.50.
  const auto z = normal_scores({1.1, 0.1, 2.3, 1.8, 0.9});
  const std::vector<double> minitab = {0.0, -1.18, 1.18, 0.50, -0.50};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(z[i], minitab[i], 0.005);
  const auto tied = normal_scores({1, 2, 2, 3});
  EXPECT_DOUBLE_EQ(tied[1], tied[2]);
  EXPECT_NEAR(tied[1], 0.0, 1e-12);
  const auto h = half_normal_scores({-3, 1, 2});
  EXPECT_GT(h[0], h[2]);
  EXPECT_GT(h[1], 0.0);
}

TEST(doeCharts, FactorialPlotMeans) {
  DoeOptions o;
  o.terms = "A C D AC AD";
  o.cube = "ACD";
  const DoeAnalysis a = analyze_doe(factorial(4, k_rate), o);
  const Charts& c = a.charts;
  EXPECT_NEAR(c.grand_mean, 70.0625, 1e-12);
  double lo = 0, hi = 0;
  for (std::size_t i = 0; i < 16; ++i) (coded(0, i) > 0 ? hi : lo) += k_rate[i] / 8;
  ASSERT_EQ(c.main_effects[0].levels.size(), 2u);
  EXPECT_NEAR(c.main_effects[0].levels[0].mean, lo, 1e-12);
  EXPECT_NEAR(c.main_effects[0].levels[1].mean, hi, 1e-12);
  EXPECT_NEAR(hi - lo, 21.625, 1e-12);
  ASSERT_EQ(c.interactions.size(), 6u);
  const auto& ac = c.interactions[1];  // AB, AC, AD, BC, BD, CD
  EXPECT_EQ(ac.a, 0);
  EXPECT_EQ(ac.b, 2);
  // A high, C low: runs a, ab, ad, abd.
  EXPECT_NEAR(ac.mean[1][0], (71 + 65 + 100 + 104) / 4.0, 1e-12);
  EXPECT_EQ(ac.n[1][0], 4);
  ASSERT_EQ(c.cube.size(), 8u);
  for (const auto& corner : c.cube) EXPECT_EQ(corner.n, 2);  // B collapsed
  // Corner (A+, C-, D+): runs ad and abd; fitted from the reduced model.
  const auto& corner = c.cube[1 + 4];
  EXPECT_NEAR(corner.mean, (100 + 104) / 2.0, 1e-12);
  EXPECT_NEAR(corner.fitted, 70.0625 + 10.8125 - 4.9375 + 7.3125 + 9.0625 + 8.3125, 1e-9);
  // Pareto: |t| descending, reference t(0.975, 10) = 2.228.
  EXPECT_FALSE(c.lenth);
  EXPECT_NEAR(c.t_crit, 2.2281, 1e-4);
  EXPECT_EQ(term_name(c.pareto.front().term), "A");
  for (std::size_t k = 1; k < c.pareto.size(); ++k)
    EXPECT_GE(c.pareto[k - 1].value, c.pareto[k].value);
  for (std::size_t k = 1; k < c.normal.size(); ++k) {
    EXPECT_LE(c.normal[k - 1].value, c.normal[k].value);
    EXPECT_LT(c.normal[k - 1].score, c.normal[k].score);
  }
}

}  // namespace
}  // namespace pdem
