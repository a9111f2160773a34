// SPDX-License-Identifier: Apache-2.0
// What the roller-screen builder tells the analysis about the screen it built: which sink is
// which stream, how to scale a simulated width to a whole screen and a plant sector.
#pragma once

#include <string>
#include <vector>

namespace pdem {

struct ScreenStream {
  std::string sink;  // sink name
  std::string kind;  // "undersize", "onsize", "oversize" or "spill" (fell off before the rolls)
};

struct ScreenSection {
  std::string name;
  std::string stream;
  double length = 0.0;         // m, as asked
  double built_length = 0.0;   // m, between the centres of its first and last roll
  std::vector<double> gaps;    // m, every gap of the section, downhill
  double roll_diameter = 0.0;  // m
  double speed_rpm = 0.0;
  int rolls = 0;  // rolls added by this section
};

struct ScreenInfo {
  bool present = false;
  std::string domain;            // full, half, slice
  double width = 0.0;            // m, the screen's width (roll length)
  double simulated_width = 0.0;  // m
  double sector_factor = 11.0;   // identical screens in the plant
  double feed_tph = 0.0;         // per screen
  double inclination_deg = 0.0;
  double fines_below = 0.008;   // m: fines < 8 mm
  double coarse_above = 0.018;  // m: coarse > 18 mm
  std::vector<ScreenStream> streams;
  std::vector<ScreenSection> sections;
  int rolls = 0;
  double deck_length = 0.0;  // m, first to last roll centre
};

}  // namespace pdem
