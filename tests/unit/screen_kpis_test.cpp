// SPDX-License-Identifier: Apache-2.0
// Screening indices from saved run outputs: a synthetic run whose streams are known exactly.
#include "analysis/screen_kpis.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "analysis/steady_state.hpp"

namespace {

namespace fs = std::filesystem;

// Split of each feed category to the streams (fractions of the category's feed).
struct Split {
  double fines, product, coarse;
};
const Split k_under{0.9, 0.05, 0.0}, k_on14{0.1, 0.5, 0.0}, k_on18{0.0, 0.4, 0.3},
    k_over{0.0, 0.05, 0.7};

// A 0.3 m slice of a 1.8 m screen fed 1 kg/s (10 % fines of 6 mm, 80 % product of 12 mm,
// 10 % coarse of 20 mm) for 20 s; nothing leaves for the first 5 s, then every 0.5 s bin
// carries the splits above, times (1 + wobble(b)).
fs::path make_run(const std::string& name, double wobble, const std::string& plant = "",
                  const std::string& top = "") {
  const fs::path dir = fs::temp_directory_path() / "pdem_kpis" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "run.json") << R"({"simulated_time": 20.0, "streams_interval": 0.5,
    "screen": {"domain": "slice", "width_m": 1.8, "simulated_width_m": 0.3, "sector_factor": 11,
    "feed_tph": 21.6, "fines_below_mm": 8.0, "coarse_above_mm": 18.0,
    "streams": [{"sink": "spill", "kind": "spill"}, {"sink": "undersize", "kind": "undersize"},
                {"sink": "onsize_14", "kind": "onsize"}, {"sink": "onsize_18", "kind": "onsize"},
                {"sink": "oversize", "kind": "oversize"}])"
                                  << (plant.empty() ? "" : ", \"plant\": " + plant) << "}" << top
                                  << "}";
  std::ofstream(dir / "classes.csv")
      << "factory,class,diameter_mm,lower_mm,upper_mm,target_mass_fraction,inserted_count,"
         "inserted_kg,inserted_mass_fraction\n"
      << "feed,0,6,5.9,6.1,0.1,1,2.0,0.1\nfeed,1,12,11,13,0.8,1,16.0,0.8\n"
         "feed,2,20,19,21,0.1,1,2.0,0.1\n";
  std::ofstream st(dir / "streams.csv");
  st << "t_start,t_end,sink,class,diameter_mm,mass_kg,count\n";
  const double feed[3] = {0.05, 0.4, 0.05};  // kg per bin and category
  const double dmm[3] = {6, 12, 20};
  for (int b = 0; b < 40; ++b) {
    const double f = b < 10 ? 0.0 : 1.0 + wobble * ((b % 2) ? 1.0 : -1.0) * (1 + b % 3);
    for (const auto& [sink, sp] : {std::pair{"undersize", k_under}, std::pair{"onsize_14", k_on14},
                                   std::pair{"onsize_18", k_on18}, std::pair{"oversize", k_over}}) {
      const double split[3] = {sp.fines, sp.product, sp.coarse};
      for (int c = 0; c < 3; ++c)
        st << fmt::format("{},{},{},{},{},{:.12g},1\n", 0.5 * b, 0.5 * b + 0.5, sink, c, dmm[c],
                          f * feed[c] * split[c]);
    }
  }
  return dir;
}

TEST(ScreenKpis, IndicesOfAKnownScreen) {
  const auto dir = make_run("exact", 0.0);
  const auto k = pdem::screen_kpis(dir);
  EXPECT_TRUE(k["window"]["steady"].get<bool>());
  EXPECT_DOUBLE_EQ(k["window"]["start_s"].get<double>(), 5.0);  // the empty start is cut off
  const auto& s = k["screen"];
  // Per screen: simulated kg/s x 3.6 (t/h) x 1.8/0.3 (width); feed 1 kg/s -> 21.6 t/h.
  const double to_tph = 3.6 * 6.0;
  const double ff = 0.1, fp = 0.8, fc = 0.1;  // feed fractions; kg/s of feed = 1
  auto tph = [&](const Split& sp) {
    return (ff * sp.fines + fp * sp.product + fc * sp.coarse) * to_tph;
  };
  EXPECT_NEAR(s["undersize_tph"].get<double>(), tph(k_under), 1e-9);
  EXPECT_NEAR(s["onsize_tph"].get<double>(), tph(k_on14) + tph(k_on18), 1e-9);
  EXPECT_NEAR(s["onsize_14_tph"].get<double>(), tph(k_on14), 1e-9);
  EXPECT_NEAR(s["oversize_tph"].get<double>(), tph(k_over), 1e-9);
  EXPECT_NEAR(s["loss_to_undersize_tph"].get<double>(), fp * 0.05 * to_tph, 1e-9);
  EXPECT_NEAR(s["loss_to_oversize_tph"].get<double>(), fp * 0.05 * to_tph, 1e-9);
  EXPECT_NEAR(s["total_loss_tph"].get<double>(), fp * 0.1 * to_tph, 1e-9);
  EXPECT_NEAR(s["product_share_in_undersize"].get<double>(), fp * 0.05 * to_tph / tph(k_under),
              1e-12);
  EXPECT_NEAR(s["return_rate"].get<double>(), (tph(k_under) + tph(k_over)) / 21.6, 1e-12);
  EXPECT_NEAR(s["onsize_contamination_tph"].get<double>(), ff * 0.1 * to_tph, 1e-9);
  EXPECT_NEAR(s["onsize_contamination_share"].get<double>(),
              ff * 0.1 * to_tph / (tph(k_on14) + tph(k_on18)), 1e-12);
  EXPECT_NEAR(s["fines_removal_efficiency"].get<double>(), 0.9, 1e-12);
  EXPECT_NEAR(s["product_screening_efficiency"].get<double>(), 0.9, 1e-12);
  EXPECT_NEAR(s["global_screening_efficiency"].get<double>(), 0.81, 1e-12);
  EXPECT_NEAR(k["sector"]["onsize_tph"].get<double>(), 11.0 * s["onsize_tph"].get<double>(), 1e-9);
  EXPECT_DOUBLE_EQ(k["sector"]["fines_removal_efficiency"].get<double>(), 0.9);
  EXPECT_NEAR(k["screen_ci95"]["onsize_tph"].get<double>(), 0.0, 1e-9);
  // Undersize cut: fraction not passing the undersize gaps is 0.1, 0.95, 1 at 6, 12, 20 mm.
  const double t = (0.5 - 0.1) / (0.95 - 0.1);
  EXPECT_NEAR(k["partition"]["undersize_d50_mm"].get<double>(),
              std::exp(std::log(6.0) + t * (std::log(12.0) - std::log(6.0))), 1e-9);
  // Corrected cut: passing over the finest class's (0.9): 1, 0.05/0.9, 0; half at
  const double tc = 0.5 / (1.0 - 0.05 / 0.9);
  EXPECT_NEAR(k["partition"]["undersize_d50c_mm"].get<double>(),
              std::exp(std::log(6.0) + tc * (std::log(12.0) - std::log(6.0))), 1e-9);
  EXPECT_TRUE(fs::exists(dir / "partition.csv"));
}

TEST(ScreenKpis, ConfidenceIntervalFromBatchMeans) {
  const auto dir = make_run("wobble", 0.05);
  const auto k = pdem::screen_kpis(dir);
  // The window is 30 bins in 10 batches of 3; recompute the on-size flow per batch by hand.
  const double start = k["window"]["start_s"].get<double>();
  ASSERT_EQ(start, 5.0);
  std::vector<double> batch;
  const double per_bin_on = 0.1 * (0.1 + 0.0) + 0.8 * (0.5 + 0.4) + 0.1 * (0.0 + 0.3);
  for (int q = 0; q < 10; ++q) {
    double m = 0.0;
    for (int b = 10 + 3 * q; b < 13 + 3 * q; ++b)
      m += (1.0 + 0.05 * ((b % 2) ? 1.0 : -1.0) * (1 + b % 3)) * 0.5 * per_bin_on;
    batch.push_back(m / 1.5 * 3.6 * 6.0);
  }
  double mean = 0.0, ss = 0.0;
  for (double v : batch) mean += v / 10.0;
  for (double v : batch) ss += (v - mean) * (v - mean);
  const double t975_9 = 2.2621571627982053;  // Student t, 9 degrees of freedom
  EXPECT_NEAR(k["screen_ci95"]["onsize_tph"].get<double>(),
              t975_9 * std::sqrt(ss / 9.0) / std::sqrt(10.0), 1e-9);
  EXPECT_NEAR(pdem::ci95_half_width(batch), t975_9 * std::sqrt(ss / 9.0) / std::sqrt(10.0), 1e-12);
}

TEST(ScreenKpis, DriftingSeriesIsNotSteady) {
  std::vector<double> ramp;
  for (int k = 0; k < 60; ++k) ramp.push_back(static_cast<double>(k));
  EXPECT_FALSE(pdem::mser(ramp).steady);
  std::vector<double> settled(60, 3.0);
  for (int k = 0; k < 12; ++k) settled[k] = 0.25 * k;
  const auto w = pdem::mser(settled);
  EXPECT_TRUE(w.steady);
  EXPECT_EQ(w.first, 15u);  // first whole batch of 5 after the ramp
}

}  // namespace

// A flow that settles and then fluctuates, whose last two batches happen to agree: the smallest
// MSER statistic over every truncation lies there, so a search past the first half judged this
// stationary series unsettled (a 60 s base_slice300 run, flat from 18 s, did exactly that).
TEST(ScreenKpis, StationaryNoiseAfterTheTransientIsSteady) {
  std::vector<double> flow;
  for (int k = 0; k < 120; ++k) {
    if (k < 30) {
      flow.push_back(130.0 * k / 30.0);  // the screen filling
    } else if (k >= 110) {
      flow.push_back(130.0);  // two batches that agree exactly
    } else {
      flow.push_back(130.0 + 6.0 * std::sin(1.7 * k) + 3.0 * std::cos(0.9 * k));
    }
  }
  const auto w = pdem::mser(flow);
  EXPECT_TRUE(w.steady);
  EXPECT_GE(w.first, 25u);
  EXPECT_LE(w.first, 40u);
}

namespace {

// The streams' size distributions of the known screen, counted by hand: the on-size stream
// holds 0.005 kg of 6 mm (5.9-6.1), 0.36 of 12 mm (11-13) and 0.015 of 20 mm (19-21) per bin.
TEST(ScreenKpis, StreamSizeDistributionsAsASieveReadsThem) {
  const auto k = pdem::screen_kpis(make_run("psd", 0.0));
  const auto& on = k["size_distributions"]["onsize"];
  const double tot = 0.005 + 0.36 + 0.015;
  EXPECT_NEAR(on["classes"][0]["mass_fraction"].get<double>(), 0.005 / tot, 1e-12);
  EXPECT_NEAR(on["classes"][1]["passing_upper_pct"].get<double>(), 100.0 * 0.365 / tot, 1e-9);
  // 8 and 16 mm fall between classes: the share is the 12 mm class alone.
  EXPECT_NEAR(on["share_8_16mm"].get<double>(), 0.36 / tot, 1e-12);
  // 12.5 mm cuts the 11-13 mm class: the part of it below, in log d.
  const double cut = std::log(12.5 / 11.0) / std::log(13.0 / 11.0);
  EXPECT_NEAR(on["share_9_5_12_5mm"].get<double>(), 0.36 * cut / tot, 1e-12);
  // d50 inside the 11-13 mm class: where 0.005 + 0.36 t reaches half the total.
  const double t50 = (0.5 * tot - 0.005) / 0.36;
  EXPECT_NEAR(on["d50_mm"].get<double>(), 11.0 * std::pow(13.0 / 11.0, t50), 1e-9);
  // The undersize: 0.045 kg of 6 mm, 0.02 of 12 mm; d10 inside the 6 mm class.
  const auto& un = k["size_distributions"]["undersize"];
  const double tu = 0.045 + 0.02;
  EXPECT_NEAR(un["d10_mm"].get<double>(), 5.9 * std::pow(6.1 / 5.9, 0.1 * tu / 0.045), 1e-9);
  EXPECT_NEAR(un["d90_mm"].get<double>(), 11.0 * std::pow(13.0 / 11.0, (0.9 * tu - 0.045) / 0.02),
              1e-9);
  // The feed: its classes as inserted (10 / 80 / 10 %); the spill stream is empty.
  EXPECT_NEAR(k["size_distributions"]["feed"]["share_8_16mm"].get<double>(), 0.8, 1e-12);
  EXPECT_TRUE(k["size_distributions"]["spill"]["d50_mm"].is_null());
}

// The case's plant figures against the run's: the verdict for a band, an open bound and a bare
// value; a stream's size figure; an index the run has no value for.
TEST(ScreenKpis, PlantFiguresBesideTheRuns) {
  const std::string plant = R"({"source": "test plant", "figures": [
      {"key": "return_rate", "value": 0.1152, "low": 0.086, "high": 0.144, "note": "n"},
      {"key": "fines_removal_efficiency", "value": null, "low": 0.8, "high": null, "note": ""},
      {"key": "onsize_share_8_16mm", "value": null, "low": 0.95, "high": null, "note": ""},
      {"key": "onsize_tph", "value": 20.0, "low": null, "high": null, "note": ""},
      {"key": "spill_tph", "value": null, "low": null, "high": 0.5, "note": ""},
      {"key": "product_share_in_undersize", "value": null, "low": 0.2, "high": 0.4, "note": ""}]})";
  const auto wobbly = pdem::screen_kpis(make_run("plant_wobble", 0.3, plant));
  const auto k = pdem::screen_kpis(make_run("plant", 0.0, plant));
  ASSERT_TRUE(k.contains("plant_comparison"));
  EXPECT_EQ(k["plant_comparison"]["source"], "test plant");
  const auto& f = k["plant_comparison"]["figures"];
  ASSERT_EQ(f.size(), 6u);
  // Return rate (0.13 + 0.11) / 1 = 0.24, above 8.6-14.4 %; no spread, so its interval is the
  // point and does not reach the band.
  EXPECT_EQ(f[0]["key"], "return_rate");
  EXPECT_NEAR(f[0]["simulated"].get<double>(), 0.24, 1e-12);
  EXPECT_EQ(f[0]["verdict"], "above");
  EXPECT_FALSE(f[0]["interval_reaches_plant"].get<bool>());
  EXPECT_DOUBLE_EQ(f[0]["plant_value"].get<double>(), 0.1152);
  EXPECT_EQ(f[0]["note"], "n");
  EXPECT_EQ(f[1]["verdict"], "within");  // FRE 0.9 >= 0.8
  // On-size: 0.01 kg of 6 mm, 0.72 of 12 mm (11-13 mm), 0.03 of 20 mm: 0.72 / 0.76 in 8-16 mm.
  EXPECT_NEAR(f[2]["simulated"].get<double>(), 0.72 / 0.76, 1e-12);
  EXPECT_EQ(f[2]["verdict"], "below");
  EXPECT_TRUE(f[2]["simulated_ci95"].is_null());
  // A bare value is a band of one value: 16.416 t/h is below 20.
  EXPECT_NEAR(f[3]["simulated"].get<double>(), 0.76 * 21.6, 1e-9);
  EXPECT_EQ(f[3]["verdict"], "below");
  EXPECT_EQ(f[4]["verdict"], "within");  // nothing spilt, at most 0.5 t/h
  // Product share of the undersize 0.04 / 0.13 = 0.308: within 0.2-0.4.
  EXPECT_EQ(f[5]["verdict"], "within");
  // With batch-to-batch spread the return rate keeps its verdict and gains an interval; its
  // verdict agrees with where the value lies.
  const auto& w = wobbly["plant_comparison"]["figures"][0];
  ASSERT_TRUE(w["simulated_ci95"].is_number());
  EXPECT_GT(w["simulated_ci95"].get<double>(), 0.0);
  const double sim = w["simulated"].get<double>(), ci = w["simulated_ci95"].get<double>();
  EXPECT_EQ(w["verdict"], sim > 0.144 ? "above" : sim < 0.086 ? "below" : "within");
  EXPECT_EQ(w["interval_reaches_plant"].get<bool>(), sim - ci <= 0.144 && sim + ci >= 0.086);
  // A run without [screen.plant] has no comparison.
  EXPECT_FALSE(pdem::screen_kpis(make_run("no_plant", 0.0)).contains("plant_comparison"));
}

}  // namespace

TEST(ScreenKpis, PelletsCrushedInTheWindowPerScreen) {
  // Crushed at 2 s (before the window, which starts at 5 s), 10 s and 15 s.
  const auto dir = make_run("crushed", 0.0, "",
                            R"(, "crushed": [{"time": 2.0, "mass_kg": 0.004},
                               {"time": 10.0, "mass_kg": 0.001}, {"time": 15.0, "mass_kg": 0.002}])");
  const auto k = pdem::screen_kpis(dir);
  const auto& c = k["crushed"];
  EXPECT_EQ(c["count"].get<int>(), 2);
  EXPECT_EQ(c["count_run"].get<int>(), 3);
  EXPECT_NEAR(c["kg"].get<double>(), 0.003, 1e-15);
  EXPECT_NEAR(c["kg_run"].get<double>(), 0.007, 1e-15);
  // 3 g over the 15 s window of a 0.3 m slice of a 1.8 m screen: t/h per screen.
  EXPECT_NEAR(c["tph"].get<double>(), 0.003e-3 / (15.0 / 3600.0) * 6.0, 1e-12);
  // A run without crushed pellets reports none.
  EXPECT_EQ(pdem::screen_kpis(make_run("none_crushed", 0.0))["crushed"]["count_run"].get<int>(), 0);
}
