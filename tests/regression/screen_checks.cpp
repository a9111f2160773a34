// SPDX-License-Identifier: Apache-2.0
// Whole roller-screen runs through the CLI on a short screen slice: exact mass balance, the
// streams adding up to the feed, the extreme screens, and the source's finding that a wider
// undersize gap raises the undersize return rate and the product lost to undersize, and does not
// lower FRE nor raise PSE (beyond their noise).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// A 50 mm slice of a short screen at 20 degrees: 0.6 m of undersize gaps, 0.27 m of 14 mm gaps,
// fed 18 t/h per screen of seven pellet sizes around the cut, from 6 to 16 mm in equal masses.
std::string mini_screen(double gap_mm, double onsize_gap_mm, double duration) {
  return fmt::format(R"([simulation]
duration = {}
dt = "auto"
seed = 3
[contact]
model = "hertz_mindlin_jkr"
rolling = "constant_torque"
[screen]
materials = "{}/data/materials.toml"
inclination_deg = 20.0
width = 1.8
domain = "slice"
slice_width = 0.05
order = ["undersize", "onsize"]
[screen.sections.undersize]
length = 0.6
gap_mm = {}
[screen.sections.onsize]
length = 0.27
gap_mm = {}
[screen.feed]
rate_tph = 18.0
belt_length = 0.4
size_distribution = {{ classes_mm = [6.0, 7.0, 8.5, 9.5, 11.0, 13.0, 16.0], mass_fractions = [1, 1, 1, 1, 1, 1, 1] }}
[output]
streams_interval = 0.25
)",
                     duration, PDEM_SOURCE_DIR, gap_mm, onsize_gap_mm);
}

struct Result {
  nlohmann::json run, kpis;
};

Result run_screen(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "pdem_screen_checks" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "case.toml") << text;
  const std::string cmd =
      fmt::format("{} run {} --out {} --threads 1 -q > {} 2>&1", PDEM_EXE,
                  (dir / "case.toml").string(), (dir / "out").string(), (dir / "log.txt").string());
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  Result r;
  std::ifstream(dir / "out" / "run.json") >> r.run;
  std::ifstream(dir / "out" / "kpis.json") >> r.kpis;
  return r;
}

// A CSV line's cells (no quoting in the run's tables).
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cell;
  for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
    b = std::min(line.find(',', a), line.size());
    cell.push_back(line.substr(a, b - a));
  }
  return cell;
}

double collected(const Result& r, const std::string& sink) {
  return r.run["balance"]["collected_kg"][sink].get<double>();
}

void expect_exact_balance(const Result& r) {
  const auto& b = r.run["balance"];
  EXPECT_TRUE(b["exact"].get<bool>());
  double kg =
      b["in_domain_kg"].get<double>() + b["lost_kg"].get<double>() + b.value("crushed_kg", 0.0);
  for (auto& [k, v] : b["collected_kg"].items()) kg += v.get<double>();
  EXPECT_NEAR(kg, b["inserted_kg"].get<double>(), 1e-9);
  // Counted either way; a stray bounce out of the domain is rare (at most 1 % of the feed).
  EXPECT_LE(b["lost"].get<double>(), 0.01 * b["inserted"].get<double>());
}

// Every gap wider than the largest pellet (16 mm): everything falls through the undersize gaps.
TEST(ScreenChecks, WideGapsSendEverythingToUndersize) {
  const Result r = run_screen("wide", mini_screen(25.0, 30.0, 4.0));
  expect_exact_balance(r);
  const double under = collected(r, "undersize");
  const double out = under + collected(r, "onsize") + collected(r, "oversize");
  EXPECT_GT(under, 0.1);
  // Of what crossed the deck, a pellet can still bounce over a roll or two now and then: over
  // eight seeds 0.5 % of the ~420 pellets did (0 to 4 per run), so 2 % of the mass (~6 average
  // pellets, a Poisson tail below 1 %) is the noise bound; a screen that sieves at all is far
  // above it.
  EXPECT_GT(under / out, 0.98);
}

// Every gap well narrower than the smallest pellet (6 mm): (almost) nothing passes, all rides
// over the end. (Soft green pellets, E = 4.5 MPa, are squeezed through a 5 mm gap by the rolls
// now and then.)
TEST(ScreenChecks, NarrowGapsSendEverythingToOversize) {
  const Result r = run_screen("narrow", mini_screen(4.0, 4.5, 10.0));
  expect_exact_balance(r);
  // Even at 4 mm: a 6 mm pellet pressed into the gap by the bed carries about three times its
  // weight at 1 mm overlap on each roll, so now and then one is pushed through (one 0.36 g
  // pellet of the calibrated JKR set's run). Hardly any may.
  EXPECT_LT(collected(r, "undersize"), 0.005 * collected(r, "oversize"));
  EXPECT_LT(collected(r, "onsize"), 0.005 * collected(r, "oversize"));
  EXPECT_GT(collected(r, "oversize"), 0.1);
}

// The source's finding, and the partition curves behind it: a wider undersize gap sends more to
// undersize (return rate up, FRE not down), loses more product (PSE not up) and moves the
// undersize cut up.
TEST(ScreenChecks, WiderUndersizeGapRaisesFreAndReturnLowersPse) {
  const Result narrow = run_screen("gap75", mini_screen(7.5, 14.0, 12.0));
  const Result wide = run_screen("gap90", mini_screen(9.0, 14.0, 12.0));
  for (const Result* r : {&narrow, &wide}) {
    expect_exact_balance(*r);
    // The streams add up to the feed over the window (within its statistical error, at most 15 %).
    const auto& s = r->kpis["screen"];
    EXPECT_NEAR(s["outflow_tph"].get<double>() / s["feed_tph"].get<double>(), 1.0, 0.15);
  }
  const auto& n = narrow.kpis["screen"];
  const auto& w = wide.kpis["screen"];
  EXPECT_GT(w["undersize_return_rate"].get<double>(), n["undersize_return_rate"].get<double>());
  const auto& nci = narrow.kpis["screen_ci95"];
  const auto& wci = wide.kpis["screen_ci95"];
  // FRE rises too, but on this deck by less than one run's noise: seeds 3-7 gave 0.303 against
  // 0.341 on average, each run scattering by ~0.03 (its batch-means interval is +-0.04 to 0.10),
  // so one seed orders them the right way only about 5 times in 6. The wider gap's FRE must
  // not come out significantly lower.
  EXPECT_GT(
      w["fines_removal_efficiency"].get<double>() - n["fines_removal_efficiency"].get<double>(),
      -std::hypot(nci["fines_removal_efficiency"].get<double>(),
                  wci["fines_removal_efficiency"].get<double>()));
  // The product the wider gap lets through is what lowers PSE: it must rise. PSE itself is
  // dominated on this short deck by the product riding over the on-size section to oversize,
  // whose noise over 12 s is +-0.1 (its batch-means interval; seeds 3-5 scatter as much): it must
  // not come out significantly higher.
  EXPECT_GT(w["loss_to_undersize_tph"].get<double>(), n["loss_to_undersize_tph"].get<double>());
  EXPECT_LT(w["product_screening_efficiency"].get<double>() -
                n["product_screening_efficiency"].get<double>(),
            std::hypot(nci["product_screening_efficiency"].get<double>(),
                       wci["product_screening_efficiency"].get<double>()));
  // On this short deck the fines do not all pass (the passing curve stays below one half), so
  // the cut is the corrected one: half the finest class's passing.
  const double d50n = narrow.kpis["partition"]["undersize_d50c_mm"].get<double>();
  const double d50w = wide.kpis["partition"]["undersize_d50c_mm"].get<double>();
  EXPECT_GT(d50w, d50n) << "the undersize cut moves with the gap";
  EXPECT_GT(d50n, 6.0);
  EXPECT_LT(d50w, 11.0);
}

}  // namespace

namespace {

// A double-deck slice: a partial upper deck of 14 mm gaps over a lower deck of 8 mm gaps, onto a
// pallet car moving at 0.1 m/s; the bed measured from 5 s, snapshots every 0.5 s.
std::string mini_double_deck(const std::string& car_extra = "") {
  return fmt::format(R"([simulation]
duration = 7.0
dt = "auto"
seed = 5
[contact]
model = "hertz_mindlin_jkr"
rolling = "constant_torque"
[screen]
materials = "{}/data/materials.toml"
inclination_deg = 20.0
width = 1.8
domain = "slice"
slice_width = 0.05
[screen.sections.undersize]
length = 0.6
gap_mm = 8.0
[screen.upper_deck]
kind = "partial"
height = 0.15
[screen.upper_deck.sections.upper]
length = 0.3
gap_mm = 14.0
[screen.car]
speed = 0.1
bed_height = 0.05
windows = 2
window_length = 0.05
exit_margin = 0.03
measure_from = 5.0
measure_interval = 0.5
slab = 0.01
{}
[screen.feed]
rate_tph = 54.0
belt_length = 0.4
size_distribution = {{ classes_mm = [6.0, 7.0, 8.5, 9.5, 11.0, 13.0, 16.0], mass_fractions = [1, 1, 1, 1, 1, 1, 1] }}
[output]
streams_interval = 0.25
particles_interval = 0.5
)",
                     PDEM_SOURCE_DIR, car_extra);
}

// The car drags its bed along at its own speed, what it carries out is the product, and the bed
// is measured.
TEST(ScreenChecks, ThePalletCarCarriesItsBedAtItsSpeed) {
  const Result r = run_screen("double_deck", mini_double_deck());
  expect_exact_balance(r);
  EXPECT_GT(collected(r, "car"), 0.05);
  EXPECT_GT(collected(r, "undersize"), 0.0);
  EXPECT_FALSE(r.run["balance"]["collected_kg"].contains("oversize"));
  // The pellets lying on the floor in the windows at the last snapshot move with it (friction
  // and adhesion hold the bed's bottom: within 5 % of 0.1 m/s).
  const auto& car = r.run["screen"]["car"];
  const double floor = car["floor_z_m"], x0 = car["window_x0_m"];
  const double x1 = x0 + 2 * car["window_length_m"].get<double>();
  const fs::path dir = fs::temp_directory_path() / "pdem_screen_checks" / "double_deck" / "out";
  std::ifstream in(dir / "particles.csv");
  std::string line;
  std::getline(in, line);  // t,id,x,y,z,vx,...,radius
  // The block held over the last hold_length before the exit (the bed continuing down the
  // grate) moves exactly at it.
  const double x_hold = car["x_end_m"].get<double>() - car["hold_length_m"].get<double>();
  double vx_sum = 0.0, t_last = -1.0, held_off = 0.0;
  int n = 0, n_all = 0, n_held = 0;
  while (std::getline(in, line)) {
    double v[18];
    const char* p = line.c_str();
    for (double& x : v) {
      char* end = nullptr;
      x = std::strtod(p, &end);
      p = *end == ',' ? end + 1 : end;
    }
    if (v[0] != t_last) {  // keep the last snapshot's
      vx_sum = held_off = 0.0;
      n = n_all = n_held = 0;
      t_last = v[0];
    }
    if (v[2] > x0 && v[2] < x1 && v[4] - v[17] < floor + 1e-3) vx_sum += v[5], ++n;
    if (v[2] > x0 && v[2] < x1 && v[4] > floor) ++n_all;  // the bed in the windows
    if (v[2] > x_hold + 0.002 && v[4] > floor)
      held_off = std::max(held_off, std::fabs(v[5] - 0.1)), ++n_held;
  }
  ASSERT_GT(n, 5);
  EXPECT_NEAR(vx_sum / n, 0.1, 0.005);
  EXPECT_GT(n_all, 50);
  ASSERT_GT(n_held, 5);
  EXPECT_LT(held_off, 1e-9);
  // The bed: measured in 2 windows of each snapshot from 5 s on, every 0.5 s.
  ASSERT_TRUE(r.kpis["bed"].is_object());
  EXPECT_EQ(r.kpis["bed"]["windows"].get<int>(), 2 * 5);
  EXPECT_GT(r.kpis["bed"]["bed_height_m"].get<double>(), 0.01);
  EXPECT_GT(r.kpis["bed"]["voidage"].get<double>(), 0.25);
  EXPECT_LT(r.kpis["bed"]["voidage"].get<double>(), 0.6);
  EXPECT_TRUE(fs::exists(dir / "bed.json"));
  EXPECT_TRUE(fs::exists(dir / "bed_profile.csv"));
  EXPECT_TRUE(fs::exists(dir / "bed_section.csv"));
  // The run drew the screen as built at its start.
  std::ifstream svg(dir / "screen.svg");
  std::getline(svg, line);
  EXPECT_EQ(line.rfind("<svg", 0), 0u) << line;
  // Deck by deck: the three 14 mm upper gaps pass more of the 6-7 mm pellets onto the lower deck
  // than of the product, and none of the 16 mm ones (larger than the gap: their column below);
  // the lower deck (under a partial upper deck) is fed everything.
  ASSERT_TRUE(r.kpis["decks"].is_object());
  const auto& u = r.kpis["decks"]["upper"];
  const auto& l = r.kpis["decks"]["lower"];
  EXPECT_GT(u["fines_passed_share"].get<double>(), u["product_passed_share"].get<double>());
  EXPECT_GT(u["fines_passed_share"].get<double>(), 0.5);
  EXPECT_GT(u["d50_mm"].get<double>(), 6.0);
  EXPECT_LT(u["d50_mm"].get<double>(), 16.0);
  EXPECT_NEAR(l["feed_tph"].get<double>(), u["feed_tph"].get<double>(), 1e-9);
  EXPECT_NEAR(l["undersize_tph"].get<double>(), r.kpis["screen"]["undersize_tph"].get<double>(),
              1e-9);
  double coarse_passed = 0.0, coarse = 0.0;
  std::ifstream cin(dir / "collected.csv");
  std::getline(cin, line);
  EXPECT_EQ(line, "t,id,sink,class,diameter_mm,mass_kg,x,y,z,through_upper");
  while (std::getline(cin, line)) {
    const std::vector<std::string> cell = split_csv(line);
    ASSERT_EQ(cell.size(), 10u) << line;
    if (std::strtod(cell[4].c_str(), nullptr) != 16.0) continue;  // diameter_mm
    coarse += 1;
    coarse_passed += cell[9] == "1" ? 1 : 0;
  }
  EXPECT_GT(coarse, 10);
  EXPECT_EQ(coarse_passed, 0);
}

// A hearth layer of 12 mm pellets, 20 mm deep, laid where the floor starts: it lies under the
// green bed, leaves with it, and counts in no stream of the screen.
TEST(ScreenChecks, TheCarsHearthLiesUnderTheBedAndIsNoStream) {
  const Result r =
      run_screen("hearth", mini_double_deck("hearth_height = 0.02\nhearth_diameter_mm = 12.0"));
  expect_exact_balance(r);
  const auto hearth = r.run["screen"]["car"]["hearth_classes"];
  ASSERT_EQ(hearth.size(), 1u);
  const long hc = hearth[0].get<long>();
  // The hearth leaves through the car's exit, none of it through a chute.
  const fs::path dir = fs::temp_directory_path() / "pdem_screen_checks" / "hearth" / "out";
  std::ifstream in(dir / "collected.csv");
  std::string line;
  std::getline(in, line);
  int hearth_car = 0, hearth_other = 0;
  double green_car_kg = 0.0, hearth_kg = 0.0;  // collected by the car in the window
  const double t0 = r.kpis["window"]["start_s"], t1 = r.kpis["window"]["end_s"];
  while (std::getline(in, line)) {
    const std::vector<std::string> cell = split_csv(line);
    const double t = std::strtod(cell[0].c_str(), nullptr);
    const double kg = std::strtod(cell[5].c_str(), nullptr);
    const bool is_hearth = std::strtol(cell[3].c_str(), nullptr, 10) == hc;
    if (is_hearth) (cell[2] == "car" ? hearth_car : hearth_other) += 1;
    if (cell[2] == "car" && t >= t0 && t < t1) (is_hearth ? hearth_kg : green_car_kg) += kg;
  }
  EXPECT_GT(hearth_car, 20);
  EXPECT_EQ(hearth_other, 0);
  // The screen's flows leave it out: the car's t/h per screen is its green pellets' alone (to
  // the 9 digits streams.csv and collected.csv print; with the hearth it would be 30 % more).
  const double per_kg = 1e-3 / ((t1 - t0) / 3600.0) * (1.8 / 0.05);
  EXPECT_GT(hearth_kg, 0.05 * green_car_kg);
  EXPECT_NEAR(r.kpis["screen"]["car_tph"].get<double>(), green_car_kg * per_kg,
              1e-6 * green_car_kg * per_kg);
  for (const auto& c : r.kpis["size_distributions"]["feed"]["classes"])
    if (c["class"].get<long>() == hc) {
      EXPECT_EQ(c["mass_fraction"].get<double>(), 0.0);
    }
  // In the bed, the lowest layer is the hearth's 12 mm pellets; the green bed above is finer.
  const auto bed = nlohmann::json::parse(std::ifstream(dir / "bed.json"));
  ASSERT_GE(bed["layers"].size(), 3u);
  EXPECT_GT(bed["layers"][0]["d_mean_mm"].get<double>(), 11.0);
  EXPECT_LT(bed["layers"][2]["d_mean_mm"].get<double>(), 11.0);
}

}  // namespace
