// SPDX-License-Identifier: Apache-2.0
// The roller-screen builder: the screen it builds from the plant's numbers, and the screens it
// refuses.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/case_error.hpp"
#include "io/case_file.hpp"

namespace {

namespace fs = std::filesystem;

fs::path base_case() {
  return fs::path(PDEM_SOURCE_DIR) / "cases" / "base_case.toml";
}

pdem::CaseError expect_error(const std::vector<std::string>& sets) {
  try {
    pdem::load_case(base_case().string(), sets);
  } catch (const pdem::CaseError& e) {
    return e;
  }
  ADD_FAILURE() << "the screen was accepted";
  return pdem::CaseError("", 0, "", "");
}

TEST(RollerScreen, BaseCaseHasTheSourcesGeometry) {
  const auto c = pdem::load_case(base_case().string());
  const auto& m = c.model;
  const auto& s = c.screen;
  ASSERT_TRUE(s.present);
  EXPECT_EQ(s.rolls, 49);  // 36 + 6 + 6 gaps
  ASSERT_EQ(m.cylinders.size(), 49u);
  ASSERT_EQ(s.sections.size(), 3u);
  EXPECT_EQ(s.sections[0].rolls, 36);
  EXPECT_EQ(s.sections[1].rolls, 6);
  EXPECT_EQ(s.sections[2].rolls, 6);
  // Pitch = diameter + gap along the deck; tops in one plane inclined at 15 degrees.
  const double th = 15.0 * M_PI / 180.0;
  const pdem::Vec3 down{std::cos(th), 0.0, -std::sin(th)}, up{std::sin(th), 0.0, std::cos(th)};
  const auto& r0 = m.cylinders[0];
  for (std::size_t k = 1; k < 49; ++k) {
    const auto& a = m.cylinders[k - 1];
    const auto& b = m.cylinders[k];
    const double gap = k <= 36 ? 0.0088 : (k <= 42 ? 0.014 : 0.018);
    EXPECT_NEAR(pdem::dot(b.center - a.center, down), 0.075 + gap, 1e-12) << k;
    EXPECT_NEAR(pdem::dot(b.center - r0.center, up), 0.0, 1e-12) << "tops aligned " << k;
    EXPECT_NEAR(b.omega, 80.0 * 2.0 * M_PI / 60.0, 1e-12);
    EXPECT_NEAR(2.0 * b.half_length, 1.8, 1e-12);
  }
  // Feed 130 t/h, full width; sinks: spill, the three sections' streams, oversize.
  ASSERT_EQ(m.factories.size(), 1u);
  EXPECT_NEAR(m.factories[0].mass_rate, 130e3 / 3600.0, 1e-9);
  EXPECT_EQ(m.sinks.size(), 5u);
  EXPECT_EQ(m.planes.size(), 2u);  // two side guides
}

TEST(RollerScreen, MixedDiametersKeepTopsAligned) {
  const auto c = pdem::load_case(
      base_case().string(),
      {"screen.sections.undersize.roll_diameter_mm=63.5", "screen.sections.undersize.gap_mm=8.5"});
  const auto& m = c.model;
  const double th = 15.0 * M_PI / 180.0;
  const pdem::Vec3 up{std::sin(th), 0.0, std::cos(th)};
  const auto& first = m.cylinders.front();
  for (const auto& r : m.cylinders)
    EXPECT_NEAR(pdem::dot(r.center - first.center, up) - (first.radius - r.radius), 0.0, 1e-12);
  // 63.5 + 8.5 = 72 mm pitch: 41 gaps fit in 3.02 m.
  EXPECT_EQ(c.screen.sections[0].rolls, 41);
}

TEST(RollerScreen, SliceAndHalfScaleTheFeed) {
  const auto slice =
      pdem::load_case(base_case().string(), {"screen.domain=slice", "screen.slice_width=0.3"});
  EXPECT_NEAR(slice.model.factories[0].mass_rate, 130e3 / 3600.0 * 0.3 / 1.8, 1e-9);
  EXPECT_TRUE(slice.model.periodic[1]);
  EXPECT_TRUE(slice.model.planes.empty());
  const auto half = pdem::load_case(base_case().string(), {"screen.domain=half"});
  EXPECT_NEAR(half.model.factories[0].mass_rate, 130e3 / 3600.0 * 0.5, 1e-9);
  ASSERT_EQ(half.model.planes.size(), 2u);
  EXPECT_TRUE(half.model.planes[1].frictionless);  // the symmetry wall at mid-width
}

TEST(RollerScreen, ImpossibleScreensAreRefused) {
  auto what = [](const pdem::CaseError& e) { return std::string(e.what()); };
  EXPECT_NE(what(expect_error({"screen.sections.undersize.gap_mm=-1.0"})).find("impossible"),
            std::string::npos);
  EXPECT_NE(
      what(expect_error({"screen.sections.onsize_14.length=0.05"})).find("less than one pitch"),
      std::string::npos);
  EXPECT_NE(what(expect_error({"screen.feed.head_offset=-3.0"})).find("off the rolls"),
            std::string::npos);
  EXPECT_NE(what(expect_error({"screen.domain=quarter"})).find("unknown domain"),
            std::string::npos);
  EXPECT_NE(
      what(expect_error({"screen.sections.extra.length=1.0", "screen.sections.extra.gap_mm=9"}))
          .find("every section once"),
      std::string::npos);
  const auto e = expect_error({"screen.sections.undersize.gap_mm=-1.0"});
  EXPECT_EQ(e.key(), "screen.sections.undersize.gap_mm");
}

TEST(RollerScreen, VariantsExtendTheBase) {
  const auto wet =
      pdem::load_case((fs::path(PDEM_SOURCE_DIR) / "cases" / "wet_feed.toml").string());
  EXPECT_DOUBLE_EQ(wet.model.pair(0, 0).gamma, 2.7);
  EXPECT_DOUBLE_EQ(wet.model.pair(0, 1).gamma, 0.5);
  const auto soft =
      pdem::load_case((fs::path(PDEM_SOURCE_DIR) / "cases" / "soft_pellets.toml").string());
  EXPECT_DOUBLE_EQ(soft.model.materials[0].shear_modulus, 1.0e6);
  const auto facets =
      pdem::load_case((fs::path(PDEM_SOURCE_DIR) / "cases" / "faceted_rolls.toml").string());
  // 49 exact 50-sided prisms, or (roll_facet_geometry = "mesh") the same as 49 triangle meshes.
  ASSERT_EQ(facets.model.cylinders.size(), 49u);
  EXPECT_EQ(facets.model.meshes.size(), 0u);
  for (const auto& c : facets.model.cylinders) EXPECT_EQ(c.facets, 50);
  const auto meshes =
      pdem::load_case((fs::path(PDEM_SOURCE_DIR) / "cases" / "faceted_rolls.toml").string(),
                      {"screen.roll_facet_geometry=\"mesh\""});
  EXPECT_EQ(meshes.model.cylinders.size(), 0u);
  EXPECT_EQ(meshes.model.meshes.size(), 49u);
  EXPECT_NE(wet.hash, pdem::load_case(base_case().string()).hash);
}

}  // namespace

namespace {

TEST(RollerScreen, WarnsOfValuesNoScreenUses) {
  // The base case as shipped: no warning. A gap in metres where millimetres are meant, rolls of
  // 0.075 mm, or gaps that every pellet of the feed passes: each a warning naming the key.
  EXPECT_TRUE(pdem::load_case(base_case().string()).warnings.empty());
  auto warned = [](const std::vector<std::string>& sets, const std::string& text) {
    for (const auto& w : pdem::load_case(base_case().string(), sets).warnings)
      if (w.find(text) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(warned({"screen.sections.undersize.gap_mm=0.0088"},
                     "screen.sections.undersize.gap_mm: a gap of 0.0088 mm"));
  EXPECT_TRUE(warned({"screen.roll_diameter_mm=0.075"}, "rolls of 0.075 mm"));
  EXPECT_TRUE(warned({"screen.speed_rpm=8000"}, "8000 rpm"));
  EXPECT_TRUE(warned({"screen.sections.undersize.gap_mm=25", "screen.sections.onsize_14.gap_mm=25",
                      "screen.sections.onsize_18.gap_mm=25"},
                     "every pellet passes every gap"));
}

// [screen.plant]: the base case declares the plant's return rate, FRE and product size; a value
// typed as a percentage, a key that is no index, or a table without a figure are refused at
// their key.
TEST(RollerScreen, PlantFiguresAreReadAndChecked) {
  const auto c = pdem::load_case(base_case().string());
  const auto& p = c.screen.plant;
  ASSERT_EQ(p.size(), 3u);
  auto find = [&](const std::string& key) -> const pdem::PlantFigure* {
    for (const auto& f : p)
      if (f.key == key) return &f;
    return nullptr;
  };
  ASSERT_NE(find("return_rate"), nullptr);
  EXPECT_DOUBLE_EQ(find("return_rate")->value, 0.1152);
  EXPECT_DOUBLE_EQ(find("return_rate")->low, 0.086);
  ASSERT_NE(find("onsize_share_8_16mm"), nullptr);
  EXPECT_TRUE(std::isnan(find("onsize_share_8_16mm")->value));
  EXPECT_DOUBLE_EQ(find("onsize_share_8_16mm")->low, 0.80);
  EXPECT_FALSE(c.screen.plant_source.empty());

  const auto pct = expect_error({"screen.plant.return_rate=11.5"});
  EXPECT_EQ(pct.key(), "screen.plant.return_rate");
  EXPECT_NE(std::string(pct.what()).find("11.5 % is 0.115"), std::string::npos);
  const auto bogus = expect_error({"screen.plant.retrun_rate=0.1"});
  EXPECT_EQ(bogus.key(), "screen.plant.retrun_rate");
  EXPECT_NE(std::string(bogus.what()).find("not an index"), std::string::npos);

  // A case of one's own that extends the base: spread about a value, a chute's flow, a stream's
  // d50; a table with no figure is refused.
  const fs::path dir = fs::temp_directory_path() / "pdem_plant_case";
  fs::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& body) {
    std::ofstream(dir / name) << "extends = \"" << base_case().generic_string() << "\"\n"
                              << "[screen.plant]\n"
                              << body;
    return (dir / name).string();
  };
  const auto own = pdem::load_case(write("own.toml",
                                         "onsize_14_tph = { value = 50.0, spread = 5.0 }\n"
                                         "oversize_d50_mm = 17.5\n"));
  const pdem::PlantFigure* chute = nullptr;
  for (const auto& f : own.screen.plant)
    if (f.key == "onsize_14_tph") chute = &f;
  ASSERT_NE(chute, nullptr);
  EXPECT_DOUBLE_EQ(chute->low, 45.0);
  EXPECT_DOUBLE_EQ(chute->high, 55.0);
  EXPECT_EQ(own.screen.plant.size(), 5u);  // the base's three and these two
  // An inline table replaces the base's figure whole (its band goes with it); a section
  // ([screen.feed.size_distribution]) changes only the keys it names.
  const auto again = pdem::load_case(write("again.toml",
                                           "return_rate = { value = 0.14, spread = 0.03 }\n"
                                           "[screen.feed.size_distribution]\n"
                                           "diameter_scale = 0.96\n"));
  for (const auto& f : again.screen.plant)
    if (f.key == "return_rate") {
      EXPECT_DOUBLE_EQ(f.value, 0.14);
      EXPECT_DOUBLE_EQ(f.low, 0.14 - 0.03);
      EXPECT_DOUBLE_EQ(f.high, 0.14 + 0.03);
      EXPECT_TRUE(f.note.empty()) << f.note;
    }
  const auto base = pdem::load_case(base_case().string());
  ASSERT_EQ(again.model.classes.size(), base.model.classes.size());  // the curve kept, scaled
  EXPECT_NEAR(again.model.classes[3].diameter, 0.96 * base.model.classes[3].diameter, 1e-12);
  try {
    pdem::load_case(write("empty.toml", "undersize_tph = { note = \"no figure\" }\n"));
    ADD_FAILURE() << "a figure without a value was accepted";
  } catch (const pdem::CaseError& e) {
    EXPECT_EQ(e.key(), "screen.plant.undersize_tph");
    EXPECT_NE(std::string(e.what()).find("gives no figure"), std::string::npos);
  }
}

}  // namespace

namespace {

fs::path ddrs_case() {
  return fs::path(PDEM_SOURCE_DIR) / "cases" / "ddrs_actual.toml";
}

std::string ddrs_error(const std::vector<std::string>& sets) {
  try {
    pdem::load_case(ddrs_case().string(), sets);
  } catch (const pdem::CaseError& e) {
    return e.key() + ": " + e.what();
  }
  ADD_FAILURE() << "the double deck was accepted";
  return {};
}

TEST(RollerScreen, DoubleDeckStandsAboveTheLowerOneAndFeedsTheCar) {
  const auto c = pdem::load_case(ddrs_case().string());
  const auto& m = c.model;
  const auto& s = c.screen;
  ASSERT_TRUE(s.upper_deck.present);
  ASSERT_TRUE(s.car.present);
  // The lower deck: 2.5 m of 8.2 mm gaps between 94 mm rolls (pitch 102.2 mm: 24 gaps); the
  // partial upper deck: 1.25 m of 18 mm gaps (pitch 112 mm: 11 gaps), both at 21 degrees.
  EXPECT_EQ(s.rolls, 25);
  EXPECT_EQ(s.upper_deck.rolls, 12);
  ASSERT_EQ(m.cylinders.size(), 37u);
  const double th = 21.0 * M_PI / 180.0;
  const pdem::Vec3 down{std::cos(th), 0.0, -std::sin(th)}, up{std::sin(th), 0.0, std::cos(th)};
  for (std::size_t k = 1; k < 37; ++k) {
    if (k == 25) continue;  // the upper deck's first roll
    const auto& a = m.cylinders[k - 1];
    const auto& b = m.cylinders[k];
    EXPECT_NEAR(pdem::dot(b.center - a.center, down), 0.094 + (k < 25 ? 0.0082 : 0.018), 1e-12)
        << k;
    EXPECT_NEAR(pdem::dot(b.center - a.center, up), 0.0, 1e-12) << k;
    EXPECT_NEAR(b.omega, 108.0 * 2.0 * M_PI / 60.0, 1e-12);
  }
  // The upper deck's first roll stands `height` (0.25 m) straight above the lower deck's first.
  const pdem::Vec3 lift = m.cylinders[25].center - m.cylinders[0].center;
  EXPECT_NEAR(lift.x, 0.0, 1e-12);
  EXPECT_NEAR(lift.z, 0.25, 1e-12);
  // The car: a floor 0.55 m (bed 0.4 + 0.15) below the lower deck's last roll top, moving
  // downstream at the speed that lays the feed's product (what the 8.2 mm gaps hold back) 0.4 m
  // deep at a voidage of 0.4 over the 4 m width.
  const auto& last = m.cylinders[24];
  const double last_top = last.center.z + last.radius * std::cos(th);  // centre + radius * up
  EXPECT_NEAR(s.car.floor_z, last_top - 0.55, 1e-12);
  double share = 0.0;
  for (const auto& k : m.factories[0].classes)
    if (k.diameter > 0.0082) share += k.mass_fraction;
  EXPECT_GT(share, 0.9);
  const double speed = 1144e3 / 3600.0 * share / (3150.0 * 0.6 * 4.0 * 0.4);
  EXPECT_NEAR(s.car.speed, speed, 1e-12);
  bool floor = false;
  for (const auto& r : m.rects)
    if (r.normal.z == 1.0 && std::fabs(r.center.z - s.car.floor_z) < 1e-12) {
      floor = true;
      EXPECT_NEAR(r.surface_velocity.x, speed, 1e-15);
      EXPECT_NEAR(r.center.x - r.half_u, s.car.x_start, 1e-12);
      EXPECT_NEAR(r.center.x + r.half_u, s.car.x_end, 1e-12);
    }
  EXPECT_TRUE(floor);
  // The windows end exit_margin before the exit and start past the landing (1.5 bed heights).
  EXPECT_NEAR(s.car.window_x0 + 3 * 0.15 + 0.1, s.car.x_end, 1e-12);
  EXPECT_GE(s.car.window_x0, s.car.discharge_x + 0.6 - 1e-12);
  // Streams: spill, the lower deck's undersize, and the car (the product); no oversize.
  ASSERT_EQ(s.streams.size(), 3u);
  EXPECT_EQ(s.streams[2].sink, "car");
  EXPECT_EQ(s.streams[2].kind, "onsize");
  for (const auto& st : s.streams) EXPECT_NE(st.kind, "oversize");
  // The car's bed is measured from particle snapshots, one per new bed in the windows.
  EXPECT_EQ(m.output.particles_csv, "particles.csv");
  EXPECT_NEAR(m.output.particles_interval, 0.45 / speed, 1e-12);
}

TEST(RollerScreen, CompleteUpperDeckDischargesBeyondTheLowerOne) {
  const auto c =
      pdem::load_case(ddrs_case().string(), {"screen.upper_deck.kind=\"complete\"",
                                             "screen.upper_deck.sections.upper.length=2.6",
                                             "screen.upper_deck.sections.upper.gap_mm=12.5"});
  const auto& s = c.screen;
  EXPECT_EQ(s.upper_deck.rolls, 25);  // 2.6 m of 106.5 mm pitches: 24 gaps
  const auto& upper_last = c.model.cylinders.back();
  EXPECT_GT(upper_last.center.x, c.model.cylinders[24].center.x);
  // The car's windows start past the upper deck's discharge, which lies beyond the lower one's.
  EXPECT_GT(s.car.discharge_x, c.model.cylinders[24].center.x);
  EXPECT_GE(s.car.window_x0, s.car.discharge_x + 0.6 - 1e-12);
}

TEST(RollerScreen, DoubleDecksThatCannotWorkAreRefused) {
  auto has = [](const std::string& e, const std::string& what) {
    return e.find(what) != std::string::npos;
  };
  EXPECT_TRUE(has(ddrs_error({"screen.upper_deck.sections.upper.length=2.6"}),
                  "must end above the lower deck"));
  EXPECT_TRUE(has(ddrs_error({"screen.upper_deck.kind=\"complete\""}),
                  "discharges beyond the lower deck's end"));
  EXPECT_TRUE(has(ddrs_error({"screen.upper_deck.kind=\"half\""}), "unknown upper deck"));
  // 0.12 m between the roll tops leaves 0.12 cos(21°) - 0.094 = 18 mm under the upper rolls.
  EXPECT_TRUE(has(ddrs_error({"screen.upper_deck.height=0.12"}), "needs 1.5 times its size"));
  EXPECT_TRUE(has(ddrs_error({"screen.upper_deck.sections.upper.stream=\"fines\""}), "no chutes"));
  EXPECT_TRUE(has(ddrs_error({"screen.car.length=0.5"}), "shorter than"));
  EXPECT_TRUE(has(ddrs_error({"simulation.duration=5"}), "screen.car.measure_from"));
}

}  // namespace
