// SPDX-License-Identifier: Apache-2.0
// SizeDistribution: interpolation, inverse CDF, sampling statistics, CSV reading.
#include "scene/size_distribution.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

namespace pdem {
namespace {

// The plant feed curve of Barbabela e Silva (2017) (also data/feed_psd_plant.csv).
std::vector<PassingPoint> plant_curve() {
  return {{5.0, 0.6},   {6.3, 1.0},   {8.0, 2.2},   {10.0, 9.2},
          {12.5, 38.8}, {16.0, 87.4}, {20.0, 100.0}};
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("pdem_psd_" + name + ".csv");
  std::ofstream(path) << text;
  return path;
}

// The message of the runtime_error that reading `text` throws ("" when none).
std::string csv_error(const std::string& name, const std::string& text) {
  const auto path = write_temp(name, text);
  std::string msg;
  try {
    read_passing_curve_csv(path);
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  std::filesystem::remove(path);
  return msg;
}

TEST(SizeDistribution, ReproducesTheCurveAtItsPoints) {
  const SizeDistribution sd(plant_curve(), 5.0, 20.0);
  for (const auto& p : plant_curve()) {
    EXPECT_NEAR(sd.passing_pct(p.diameter_mm), p.passing_pct, 1e-12) << p.diameter_mm;
    EXPECT_NEAR(sd.cdf(p.diameter_mm), (p.passing_pct - 0.6) / 99.4, 1e-12) << p.diameter_mm;
  }
}

TEST(SizeDistribution, CutRenormalises) {
  const SizeDistribution sd(plant_curve(), 5.9, 20.0);
  EXPECT_EQ(sd.cdf(5.9), 0.0);
  EXPECT_EQ(sd.cdf(5.0), 0.0);
  EXPECT_EQ(sd.cdf(20.0), 1.0);
  const double p0 = sd.passing_pct(5.9);
  EXPECT_GT(p0, 0.6);
  EXPECT_LT(p0, 1.0);
  EXPECT_NEAR(sd.cdf(12.5), (38.8 - p0) / (100.0 - p0), 1e-12);
}

TEST(SizeDistribution, MonotoneBetweenPoints) {
  const SizeDistribution sd(plant_curve(), 5.0, 20.0);
  double prev = -1.0;
  for (int k = 0; k <= 3000; ++k) {
    const double d = 5.0 * std::pow(4.0, k / 3000.0);
    const double c = sd.cdf(d);
    EXPECT_GE(c, prev) << d;
    prev = c;
  }
}

TEST(SizeDistribution, QuantileInvertsCdf) {
  const SizeDistribution sd(plant_curve(), 5.9, 20.0);
  EXPECT_EQ(sd.quantile(0.0), 5.9);
  EXPECT_EQ(sd.quantile(1.0), 20.0);
  for (int k = 1; k < 1000; ++k) {
    const double u = k / 1000.0;
    const double d = sd.quantile(u);
    EXPECT_GE(d, 5.9);
    EXPECT_LE(d, 20.0);
    EXPECT_NEAR(sd.cdf(d), u, 1e-12) << u;
  }
  for (const auto& p : plant_curve()) {
    if (p.diameter_mm <= 5.9) continue;
    EXPECT_NEAR(sd.quantile(sd.cdf(p.diameter_mm)), p.diameter_mm, 1e-9 * p.diameter_mm);
  }
}

TEST(SizeDistribution, FlatStretchesAreHandled) {
  // Nothing between 8 and 10 mm: no draw lands strictly inside the gap.
  const SizeDistribution sd({{5.0, 0.0}, {8.0, 40.0}, {10.0, 40.0}, {12.0, 100.0}}, 5.0, 12.0);
  std::mt19937_64 rng(7);
  for (int k = 0; k < 20000; ++k) {
    const double d = sd.sample(rng);
    EXPECT_FALSE(d > 8.0 + 1e-9 && d < 10.0 - 1e-9) << d;
  }
}

TEST(SizeDistribution, UniformIsOpenAndPortable) {
  std::mt19937_64 rng(12345);
  for (int k = 0; k < 100000; ++k) {
    const double u = uniform_open01(rng);
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  // std::mt19937_64 is specified exactly by the standard (its 10000th output from the default
  // seed is 9981545732273789042), so this mapping gives the same doubles everywhere.
  std::mt19937_64 std_rng;
  std_rng.discard(9999);
  const std::uint64_t top = 9981545732273789042ull >> 11;
  EXPECT_EQ(uniform_open01(std_rng), (static_cast<double>(top) + 0.5) / 9007199254740992.0);
}

TEST(SizeDistribution, DeterministicForASeed) {
  const SizeDistribution sd(plant_curve(), 5.9, 20.0);
  std::mt19937_64 a(42), b(42), c(43);
  bool differs = false;
  for (int k = 0; k < 1000; ++k) {
    const double da = sd.sample(a);
    EXPECT_EQ(da, sd.sample(b));
    differs = differs || da != sd.sample(c);
  }
  EXPECT_TRUE(differs);
}

// Count-based empirical CDF of 200k draws against the cut curve, at every table point inside the
// cut, within 5 binomial standard errors (a fixed seed makes the test deterministic).
TEST(SizeDistribution, EmpiricalCdfMatchesCurve) {
  const SizeDistribution sd(plant_curve(), 5.9, 20.0);
  constexpr int n = 200000;
  std::mt19937_64 rng(2024);
  std::vector<double> d(n);
  for (auto& v : d) v = sd.sample(rng);
  std::sort(d.begin(), d.end());
  EXPECT_GE(d.front(), 5.9);
  EXPECT_LE(d.back(), 20.0);
  for (const auto& p : plant_curve()) {
    if (p.diameter_mm <= 5.9 || p.diameter_mm >= 20.0) continue;
    const double expect = sd.cdf(p.diameter_mm);
    const double got =
        static_cast<double>(std::upper_bound(d.begin(), d.end(), p.diameter_mm) - d.begin()) / n;
    const double se = std::sqrt(expect * (1.0 - expect) / n);
    EXPECT_NEAR(got, expect, 5.0 * se) << "d = " << p.diameter_mm << " mm";
  }
}

// sample_by_mass: the *mass*-weighted empirical CDF follows the curve (delta-method standard
// error of a ratio estimator), and the count is finer than the curve.
TEST(SizeDistribution, MassWeightedSamplesMatchCurveByMass) {
  const SizeDistribution sd(plant_curve(), 5.9, 20.0);
  constexpr int n = 200000;
  std::mt19937_64 rng(99);
  std::vector<double> d(n);
  for (auto& v : d) v = sd.sample_by_mass(rng);
  double total = 0.0;
  for (double v : d) total += v * v * v;
  for (const auto& p : plant_curve()) {
    if (p.diameter_mm <= 5.9 || p.diameter_mm >= 20.0) continue;
    const double expect = sd.cdf(p.diameter_mm);
    double fine = 0.0, var = 0.0;
    for (double v : d)
      if (v <= p.diameter_mm) fine += v * v * v;
    const double got = fine / total;
    for (double v : d) {
      const double w = v * v * v, r = w * ((v <= p.diameter_mm ? 1.0 : 0.0) - got);
      var += r * r;
    }
    const double se = std::sqrt(var) / total;
    EXPECT_NEAR(got, expect, 5.0 * se) << "d = " << p.diameter_mm << " mm";
    const double by_count = static_cast<double>(std::count_if(
                                d.begin(), d.end(), [&](double v) { return v <= p.diameter_mm; })) /
                            n;
    EXPECT_GT(by_count, expect) << "d = " << p.diameter_mm << " mm";
  }
}

TEST(SizeDistribution, RejectsBadCurves) {
  using PP = std::vector<PassingPoint>;
  EXPECT_THROW(SizeDistribution(PP{{5.0, 0.0}}, 5.0, 6.0), std::invalid_argument);
  EXPECT_THROW(SizeDistribution(PP{{5.0, 50.0}, {6.0, 40.0}}, 5.0, 6.0), std::invalid_argument);
  EXPECT_THROW(SizeDistribution(PP{{5.0, 0.0}, {5.0, 40.0}}, 5.0, 6.0), std::invalid_argument);
  EXPECT_THROW(SizeDistribution(PP{{5.0, 0.0}, {6.0, 140.0}}, 5.0, 6.0), std::invalid_argument);
  EXPECT_THROW(SizeDistribution(PP{{-1.0, 0.0}, {6.0, 40.0}}, 5.0, 6.0), std::invalid_argument);
  EXPECT_THROW(SizeDistribution(plant_curve(), 4.0, 20.0), std::invalid_argument);
  EXPECT_THROW(SizeDistribution(plant_curve(), 6.0, 21.0), std::invalid_argument);
  EXPECT_THROW(SizeDistribution(plant_curve(), 12.0, 10.0), std::invalid_argument);
  EXPECT_THROW(SizeDistribution(PP{{5.0, 10.0}, {6.0, 10.0}, {7.0, 100.0}}, 5.0, 6.0),
               std::invalid_argument);  // no mass in the cut
  // Descending input (the source study's table order) is accepted and sorted.
  PP desc = plant_curve();
  std::reverse(desc.begin(), desc.end());
  const SizeDistribution sd(desc, 5.9, 20.0);
  EXPECT_EQ(sd.points().front().diameter_mm, 5.0);
  EXPECT_NEAR(sd.passing_pct(16.0), 87.4, 1e-12);
}

TEST(SizeDistributionCsv, ReadsThePlantCurve) {
  // The repo ships the plant curve in data/, so this test always runs.
  const auto file = std::filesystem::path(PDEM_SOURCE_DIR) / "data/feed_psd_plant.csv";
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  const auto pts = read_passing_curve_csv(file);
  ASSERT_EQ(pts.size(), 7u);
  EXPECT_EQ(pts.front().diameter_mm, 5.0);
  EXPECT_EQ(pts.front().passing_pct, 0.6);
  EXPECT_EQ(pts.back().diameter_mm, 20.0);
  EXPECT_EQ(pts.back().passing_pct, 100.0);
}

TEST(SizeDistributionCsv, ReadsTheLaboratorySieveTable) {
  // Sieves 19 .. 6.3 mm and a pan, retained % and cumulative passing %: the passing at a sieve
  // is the sum retained on the finer sieves and the pan (checked against the file's own column),
  // and the pan is no point of the curve.
  const auto file = std::filesystem::path(PDEM_SOURCE_DIR) / "data/feed_psd_lab.csv";
  ASSERT_TRUE(std::filesystem::exists(file)) << file;
  const auto pts = read_passing_curve_csv(file);
  ASSERT_EQ(pts.size(), 7u);
  EXPECT_EQ(pts.front().diameter_mm, 6.3);
  EXPECT_EQ(pts.front().passing_pct, 1.2);
  EXPECT_EQ(pts[3].diameter_mm, 12.5);
  EXPECT_EQ(pts[3].passing_pct, 74.7);
  EXPECT_EQ(pts.back().diameter_mm, 19.0);
  EXPECT_EQ(pts.back().passing_pct, 100.0);
  // The retained column alone gives the same curve (up to rounding: 1.2 + 2.0 + 11.9 = 15.1).
  const auto path = write_temp("retained",
                               "sieve_mm,retained_pct\n19.0,0.0\n16.0,1.6\n14.0,5.1\n12.5,18.6\n"
                               "9.5,59.6\n8.0,11.9\n6.3,2.0\n0,1.2\n");
  const auto from_retained = read_passing_curve_csv(path);
  std::filesystem::remove(path);
  ASSERT_EQ(from_retained.size(), 7u);
  EXPECT_EQ(from_retained.front().diameter_mm, 19.0);  // in the file's order
  for (std::size_t k = 0; k < 7; ++k) {
    EXPECT_EQ(from_retained[k].diameter_mm, pts[6 - k].diameter_mm);
    EXPECT_NEAR(from_retained[k].passing_pct, pts[6 - k].passing_pct, 1e-9);
  }
}

TEST(SizeDistributionCsv, SieveTableErrors) {
  auto expect_msg = [](const std::string& msg, const std::string& where, const std::string& what) {
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  };
  expect_msg(csv_error("sum", "sieve_mm,retained_pct,x\n10,50,1\n5,30,1\n0,10,1\n"),
             "pdem_psd_sum.csv:", "add up to");
  expect_msg(csv_error("mismatch",
                       "sieve_mm,retained_pct,cumulative_passing_pct\n10,50,50\n5,40,20\n0,10,0\n"),
             "pdem_psd_mismatch.csv:3:", "does not match");
  expect_msg(csv_error("noname", "a,b,c\n10,50,50\n5,50,0\n"),
             "pdem_psd_noname.csv:1:", "retained_pct");
  expect_msg(csv_error("cols3", "sieve_mm,retained_pct,c\n10,50\n"),
             "pdem_psd_cols3.csv:2:", "3 comma-separated");
  expect_msg(
      csv_error("panpass", "sieve_mm,retained_pct,cumulative_passing_pct\n10,90,10\n0,10,5\n"),
      "pdem_psd_panpass.csv:3:", "pan");
}

TEST(SizeDistributionCsv, AcceptsCrlfBlankLinesAndSpaces) {
  const auto path = write_temp("ok", "d,p\r\n 5.0 , 0\r\n\r\n10,+50\r\n20,100\r\n");
  const auto pts = read_passing_curve_csv(path);
  std::filesystem::remove(path);
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[1].diameter_mm, 10.0);
  EXPECT_EQ(pts[1].passing_pct, 50.0);
}

TEST(SizeDistributionCsv, ErrorsNameFileAndLine) {
  auto expect_msg = [](const std::string& msg, const std::string& where, const std::string& what) {
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  };
  expect_msg(csv_error("nonnum", "d,p\n5,0\n10,abc\n20,100\n"),
             "pdem_psd_nonnum.csv:3:", "not a number");
  expect_msg(csv_error("cols", "d,p\n5,0,1\n"), "pdem_psd_cols.csv:2:", "two comma-separated");
  expect_msg(csv_error("nohead", "5,0\n10,50\n"), "pdem_psd_nohead.csv:1:", "header");
  expect_msg(csv_error("range", "d,p\n5,0\n10,150\n"), "pdem_psd_range.csv:3:", "[0, 100]");
  expect_msg(csv_error("order", "d,p\n5,0\n10,50\n8,60\n"), "pdem_psd_order.csv:4:", "sorted");
  expect_msg(csv_error("decr", "d,p\n5,10\n10,5\n"), "pdem_psd_decr.csv:3:", "decrease");
  expect_msg(csv_error("short", "d,p\n5,10\n"), "pdem_psd_short.csv:2:", "two points");
  expect_msg(csv_error("empty", ""), "pdem_psd_empty.csv", "empty");
  EXPECT_THROW(read_passing_curve_csv("/nonexistent/curve.csv"), std::runtime_error);
}

}  // namespace
}  // namespace pdem
