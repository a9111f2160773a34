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
  const auto& s = m.screen;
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
  EXPECT_EQ(m.screen.sections[0].rolls, 41);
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
  const auto& p = c.model.screen.plant;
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
  EXPECT_FALSE(c.model.screen.plant_source.empty());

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
  for (const auto& f : own.model.screen.plant)
    if (f.key == "onsize_14_tph") chute = &f;
  ASSERT_NE(chute, nullptr);
  EXPECT_DOUBLE_EQ(chute->low, 45.0);
  EXPECT_DOUBLE_EQ(chute->high, 55.0);
  EXPECT_EQ(own.model.screen.plant.size(), 5u);  // the base's three and these two
  // An inline table replaces the base's figure whole (its band goes with it); a section
  // ([screen.feed.size_distribution]) changes only the keys it names.
  const auto again = pdem::load_case(write("again.toml",
                                           "return_rate = { value = 0.14, spread = 0.03 }\n"
                                           "[screen.feed.size_distribution]\n"
                                           "diameter_scale = 0.96\n"));
  for (const auto& f : again.model.screen.plant)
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
