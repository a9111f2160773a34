// SPDX-License-Identifier: Apache-2.0
// The labelled drawing of a roller screen: drawn from the model the case builds, so its labels
// follow the case; and the drawing in docs/ is the program's own for the shipped base case.
#include "report/screen_drawing.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/case_file.hpp"

namespace {

namespace fs = std::filesystem;

std::string base_case() {
  return (fs::path(PDEM_SOURCE_DIR) / "cases" / "base_case.toml").string();
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(ScreenDrawing, LabelsComeFromTheBuiltScreen) {
  const auto c = pdem::load_case(base_case());
  const std::string svg = pdem::report::screen_drawing_svg(c.model, c.screen);
  ASSERT_TRUE(svg.starts_with("<svg")) << svg.substr(0, 200);
  EXPECT_TRUE(svg.ends_with("</svg>"));
  // Every roll in each of the three views (the whole deck, the feed end, one gap), clipped.
  EXPECT_EQ(count(svg, "fill=\"#c8c8c8\""), 3u * 49u);
  EXPECT_NE(svg.find("gaps 36 × 8.8 mm"), std::string::npos);
  EXPECT_NE(svg.find("gaps 6 × 14 mm"), std::string::npos);
  EXPECT_NE(svg.find("gaps 6 × 18 mm"), std::string::npos);
  EXPECT_NE(svg.find("3.017 m"), std::string::npos);  // built length of the undersize section
  EXPECT_NE(svg.find("drop 0.3 m"), std::string::npos);
  EXPECT_NE(svg.find("head_offset -0.04 m"), std::string::npos);
  EXPECT_NE(svg.find("gap 8.8 mm"), std::string::npos);  // measured between the drawn rolls
  EXPECT_NE(svg.find("pitch 83.8 mm"), std::string::npos);
  EXPECT_NE(svg.find("Ø 75 mm"), std::string::npos);
  EXPECT_NE(svg.find(">15°<"), std::string::npos);

  // Another screen, another drawing: the gap measured between the drawn rolls follows the case.
  const auto other =
      pdem::load_case(base_case(), {"screen.sections.undersize.gap_mm=9.5", "screen.feed.drop=0.25",
                                    "screen.inclination_deg=12"});
  const std::string o = pdem::report::screen_drawing_svg(other.model, other.screen);
  EXPECT_NE(o.find("gap 9.5 mm"), std::string::npos);
  EXPECT_NE(o.find("pitch 84.5 mm"), std::string::npos);
  EXPECT_NE(o.find("drop 0.25 m"), std::string::npos);
  EXPECT_NE(o.find(">12°<"), std::string::npos);
  EXPECT_EQ(o.find("gap 8.8 mm"), std::string::npos);
}

TEST(ScreenDrawing, AShortScreenIsDrawnToo) {
  // One gap per section: four rolls; the gap inset shows the first gap.
  const auto c = pdem::load_case(
      base_case(), {"screen.sections.undersize.length=0.09",
                    "screen.sections.onsize_14.length=0.09", "screen.sections.onsize_18.length=0.1",
                    "screen.feed.head_offset=0.0", "screen.feed.drop=0.05"});
  ASSERT_EQ(c.screen.rolls, 4);
  const std::string svg = pdem::report::screen_drawing_svg(c.model, c.screen);
  EXPECT_EQ(count(svg, "fill=\"#c8c8c8\""), 3u * 4u);
  EXPECT_NE(svg.find("gap 8.8 mm"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(ScreenDrawing, NoScreenNoDrawing) {
  const auto c = pdem::load_case((fs::path(PDEM_SOURCE_DIR) / "cases" / "roll_drop.toml").string());
  EXPECT_TRUE(pdem::report::screen_drawing_svg(c.model, c.screen).empty());
}

// docs/img/screen_base_case.svg is what `pelletdem draw cases/base_case.toml` writes: the docs'
// drawing cannot drift from the code.
TEST(ScreenDrawing, TheDocsDrawingIsTheProgramsOwn) {
  const fs::path doc = fs::path(PDEM_SOURCE_DIR) / "docs" / "img" / "screen_base_case.svg";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << doc;
  std::stringstream ss;
  ss << in.rdbuf();
  const auto c = pdem::load_case(base_case());
  EXPECT_TRUE(ss.str() == pdem::report::screen_drawing_svg(c.model, c.screen) + "\n")
      << doc << " is out of date: build/release/pelletdem draw cases/base_case.toml --out " << doc;
}

}  // namespace
