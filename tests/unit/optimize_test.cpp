// SPDX-License-Identifier: Apache-2.0
// Optimising fitted factorial models: Montgomery's filtration-rate 2^4 (Example 6.2), whose reduced
// model y = 70.0625 + 10.8125 A + 4.9375 C + 7.3125 D - 9.0625 AC + 8.3125 AD is maximised by hand
// at A+, C-, D+ (100.625); limits, minimising, the prediction's uncertainty, and a direct search.
#include "study/optimize.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pdem {
namespace {

// The filtration 2^4 in uncoded units: temp 20/40, pressure 10/15, conc 2/4, stir 15/30.
DoeData filtration() {
  const double rate[16] = {45, 71, 48, 65, 68, 60, 80, 65, 43, 100, 45, 104, 75, 86, 70, 96};
  const double low[4] = {20, 10, 2, 15}, high[4] = {40, 15, 4, 30};
  DoeData d;
  d.source = "filtration";
  d.response = "rate";
  d.factors = {"temp", "pressure", "conc", "stir"};
  d.x.assign(4, {});
  for (int i = 0; i < 16; ++i) {
    for (int j = 0; j < 4; ++j) d.x[j].push_back((i >> j) & 1 ? high[j] : low[j]);
    d.y.push_back(rate[i]);
  }
  return d;
}

DoeOptions reduced() {
  DoeOptions o;
  o.terms = "A C D AC AD";
  return o;
}

TEST(optimizeModels, MaximumOfTheFiltrationModelIsTheCornerFoundByHand) {
  const std::vector<ResponseModel> m{fit_response_model(filtration(), reduced())};
  EXPECT_EQ(m[0].sigma_from, "S");
  EXPECT_NEAR(m[0].sigma, std::sqrt(19.5125), 1e-12);
  EXPECT_EQ(m[0].df, 10);
  const Optimum o = optimize_models(m, 0, true, {}, {});
  EXPECT_TRUE(o.feasible);
  EXPECT_NEAR(o.objective, 100.625, 1e-9);
  EXPECT_EQ(o.z, (std::vector<double>{1, 0, -1, 1}));  // B is in no term: held at its centre
  EXPECT_EQ(o.in_use, (std::vector<bool>{true, false, true, true}));
  EXPECT_EQ(o.starts, 9);  // 2^3 corners and the centre

  // Minimum by hand: A- gives 59.25 + 14 C - D -> C-, D+: 44.25; A+ gives at least
  // 80.875 - 4.125 - 15.625 = 61.125.
  const Optimum lo = optimize_models(m, 0, false, {}, {});
  EXPECT_NEAR(lo.objective, 44.25, 1e-9);
  EXPECT_EQ(lo.z, (std::vector<double>{-1, 0, -1, 1}));
}

TEST(optimizeModels, PredictionUncertaintyFromTheModel) {
  const ResponseModel m = fit_response_model(filtration(), reduced());
  // Orthogonal +-1 design: (X'X)^-1 = I/16, so at a corner SE = S sqrt(6/16), at the centre S/4.
  const Prediction p = predict(m, {1, 0, -1, 1});
  EXPECT_NEAR(p.value, 100.625, 1e-9);
  EXPECT_NEAR(p.se, std::sqrt(19.5125 * 6 / 16), 1e-9);
  const double t10 = 2.228138851986274;  // t(0.975, 10)
  EXPECT_NEAR(p.hi - p.value, t10 * p.se, 1e-6);
  EXPECT_NEAR(p.value - p.lo, t10 * p.se, 1e-6);
  EXPECT_NEAR(predict(m, {0, 0, 0, 0}).se, std::sqrt(19.5125) / 4, 1e-9);

  // The saturated model has no error df: sigma from Lenth's PSE (2.625), PSE sqrt(16) / 2.
  const ResponseModel full = fit_response_model(filtration(), DoeOptions{});
  EXPECT_EQ(full.sigma_from, "Lenth PSE");
  EXPECT_NEAR(full.sigma, 5.25, 1e-12);
  EXPECT_EQ(full.df, 5);
  const Prediction q = predict(full, {1, 1, 1, 1});
  EXPECT_NEAR(q.value, 96, 1e-9);  // the run itself (abcd)
  EXPECT_NEAR(q.se, 5.25, 1e-9);   // x0'x0 = 16 over 16 runs
}

TEST(optimizeModels, LimitsHoldAtTheOptimum) {
  const std::vector<ResponseModel> m{fit_response_model(filtration(), reduced())};
  // The same response capped at 90: the best setting sits on the limit.
  const Optimum o = optimize_models(m, 0, true, {0}, {parse_limit("rate<=90")});
  EXPECT_TRUE(o.feasible);
  EXPECT_NEAR(o.objective, 90, 1e-6);
  EXPECT_NEAR(predict(m[0], o.z).value, 90, 1e-6);
  for (double z : o.z) EXPECT_LE(std::abs(z), 1.0);
  // Out of reach: reported as infeasible, with the closest point.
  const Optimum no = optimize_models(m, 0, true, {0}, {parse_limit("rate >= 120")});
  EXPECT_FALSE(no.feasible);
  EXPECT_NEAR(no.violation, 120 - 100.625, 1e-6);
  EXPECT_NEAR(no.objective, 100.625, 1e-6);
}

TEST(optimizeModels, LimitsParse) {
  Limit l = parse_limit(" onsize_contamination_tph <= 2.5");
  EXPECT_EQ(l.response, "onsize_contamination_tph");
  EXPECT_TRUE(l.upper);
  EXPECT_EQ(l.value, 2.5);
  l = parse_limit("gse>0.8");
  EXPECT_FALSE(l.upper);
  EXPECT_EQ(l.value, 0.8);
  EXPECT_THROW(parse_limit("gse=0.8"), DoeError);
  EXPECT_THROW(parse_limit("<=3"), DoeError);
  EXPECT_THROW(parse_limit("gse<=x"), DoeError);
}

TEST(optimizeModels, DirectSearchFindsASmoothOptimum) {
  int calls = 0;
  const DirectFunction f = [&](const std::vector<double>& z) {
    ++calls;
    const double y = -(z[0] - 0.3) * (z[0] - 0.3) - (z[1] + 0.5) * (z[1] + 0.5);
    return std::vector<double>{y, z[0] + z[1] - 0.5};  // and z0 + z1 <= 0.5
  };
  const DirectResult r = optimize_direct(2, f, 1, true, 200);
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(r.z[0], 0.3, 2e-3);
  EXPECT_NEAR(r.z[1], -0.5, 2e-3);
  EXPECT_EQ(r.evaluations, calls);  // each point simulated once
  // The limit active: z0 + z1 <= -0.6 puts the optimum at (0.3, -0.5) projected on the line,
  // (0.1, -0.7).
  const DirectFunction g = [&](const std::vector<double>& z) {
    const double y = -(z[0] - 0.3) * (z[0] - 0.3) - (z[1] + 0.5) * (z[1] + 0.5);
    return std::vector<double>{y, z[0] + z[1] + 0.6};
  };
  const DirectResult s = optimize_direct(2, g, 1, true, 300);
  EXPECT_TRUE(s.feasible);
  EXPECT_NEAR(s.z[0], 0.1, 5e-3);
  EXPECT_NEAR(s.z[1], -0.7, 5e-3);
}

}  // namespace
}  // namespace pdem
