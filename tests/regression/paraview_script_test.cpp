// SPDX-License-Identifier: Apache-2.0
// scripts/paraview_run.py headless: a tiny screen run (a short deck 60 mm wide between two side
// guides, 1 s, two ParaView frames) is shown by the script under pvpython on a virtual X display
// (xvfb-run; Debian's ParaView renders through X only), once coloured by diameter at the last
// frame, once by size category at t = 0.5 s; each screenshot must have the asked size and show,
// below the title band, grey walls and coloured pellets on a white background
// (tests/regression/check_screenshot.py). The guides face the camera: were they drawn, they would
// hide the pellets. Skipped without pvpython (Debian packages paraview, python3-paraview) or
// without xvfb-run and a display (package xvfb); under CI (after scripts/setup) that is a failure.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using pdem::test::read_text;
using pdem::test::run_logged;

bool have(const std::string& tool) {
  return std::system(fmt::format("command -v {} > /dev/null 2>&1", tool).c_str()) == 0;
}

// The command prefix that gives pvpython a display ("" for the one in $DISPLAY); why not in `why`.
bool display_prefix(std::string& prefix, std::string& why) {
  if (!have("pvpython")) {
    why = "no pvpython (scripts/setup installs paraview and python3-paraview)";
    return false;
  }
  if (have("xvfb-run")) {
    prefix = "xvfb-run -a -s '-screen 0 1280x1024x24' ";
    return true;
  }
  if (std::getenv("DISPLAY") != nullptr) {
    prefix = "";
    return true;
  }
  why = "no xvfb-run and no DISPLAY (scripts/setup installs xvfb)";
  return false;
}

std::string tiny_screen() {
  return fmt::format(R"([simulation]
duration = 1.0
dt = "auto"
seed = 5
[contact]
model = "hertz_mindlin_jkr"
rolling = "constant_torque"
[screen]
materials = "{}/data/materials.toml"
inclination_deg = 20.0
width = 0.06
domain = "full"
order = ["undersize", "onsize"]
[screen.sections.undersize]
length = 0.4
gap_mm = 8.0
[screen.sections.onsize]
length = 0.27
gap_mm = 14.0
[screen.feed]
rate_tph = 15.0
belt_length = 0.4
size_distribution = {{ classes_mm = [6.0, 7.0, 8.5, 11.0, 14.0, 20.0], mass_fractions = [1, 1, 1, 1, 1, 1] }}
[output]
streams_interval = 0.25
vtk_interval = 0.5
)",
                     PDEM_SOURCE_DIR);
}

// Runs the script (up to twice more when the virtual display did not come up: xvfb-run can lose
// a race for a display number, and on a loaded machine the server can be slow to answer), then
// the pixel check; returns its statistics.
nlohmann::json render(const std::string& prefix, const fs::path& run, const fs::path& png,
                      const std::string& options) {
  const fs::path src(PDEM_SOURCE_DIR);
  const fs::path log = png.string() + ".log";
  const std::string cmd = fmt::format("{}pvpython '{}' '{}' --screenshot '{}' {}", prefix,
                                      (src / "scripts" / "paraview_run.py").string(), run.string(),
                                      png.string(), options);
  int rc = run_logged(cmd, log);
  for (int retry = 0;
       retry < 2 && rc != 0 && read_text(log).find("bad X server connection") != std::string::npos;
       ++retry)
    rc = run_logged(cmd, log);
  EXPECT_EQ(rc, 0) << cmd << "\n" << read_text(log);
  if (rc != 0 || !fs::exists(png)) {
    ADD_FAILURE() << "no screenshot " << png;
    return {};
  }
  const fs::path stats = png.string() + ".check.log";
  const std::string check =
      fmt::format("pvpython '{}' '{}'",
                  (src / "tests" / "regression" / "check_screenshot.py").string(), png.string());
  EXPECT_EQ(run_logged(check, stats), 0) << check << "\n" << read_text(stats);
  // pvpython may print more than the script does: the statistics are the last line.
  std::string text = read_text(stats), last;
  for (std::size_t a = 0; a < text.size();) {
    const std::size_t b = text.find('\n', a);
    const std::string line = text.substr(a, b == std::string::npos ? std::string::npos : b - a);
    if (!line.empty() && line.front() == '{') last = line;
    if (b == std::string::npos) break;
    a = b + 1;
  }
  const nlohmann::json j = nlohmann::json::parse(last, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << text;
  return j.is_discarded() ? nlohmann::json{} : j;
}

void expect_screen_picture(const nlohmann::json& s, int w, int h) {
  ASSERT_TRUE(s.is_object()) << s;
  EXPECT_EQ(s.value("width", 0), w) << s;
  EXPECT_EQ(s.value("height", 0), h) << s;
  EXPECT_GT(s.value("colours", 0), 300) << s;       // shaded spheres, not a flat fill
  EXPECT_GT(s.value("background", 0.0), 0.5) << s;  // the white background, not a wall in front
  EXPECT_GT(s.value("grey", 0.0), 0.01) << s;       // the rolls
  EXPECT_GT(s.value("coloured", 0.0), 0.005) << s;  // the pellets
}

TEST(ParaviewScript, ShowsATinyScreenRunHeadless) {
  std::string prefix, why;
  if (!display_prefix(prefix, why)) {
    if (std::getenv("CI") != nullptr) FAIL() << why;
    GTEST_SKIP() << why;
  }
  const fs::path dir = pdem::test::fresh_dir("pdem_paraview_script");
  std::ofstream(dir / "case.toml") << tiny_screen();
  const fs::path run = dir / "run";
  const std::string sim = fmt::format("'{}' run '{}' --out '{}' --threads 1 -q", PDEM_EXE,
                                      (dir / "case.toml").string(), run.string());
  ASSERT_EQ(run_logged(sim, dir / "run.log"), 0) << sim << "\n" << read_text(dir / "run.log");
  ASSERT_TRUE(fs::exists(run / "particles.pvd"));
  ASSERT_TRUE(fs::exists(run / "walls.pvd"));

  expect_screen_picture(render(prefix, run, dir / "diameter.png", "--last --resolution 640x360"),
                        640, 360);
  expect_screen_picture(render(prefix, run, dir / "category.png",
                               "--time 0.5 --colour category --resolution 600x400"),
                        600, 400);
  std::cout << "screenshots in " << dir.string() << "\n";
}

}  // namespace
