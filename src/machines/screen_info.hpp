// SPDX-License-Identifier: Apache-2.0
// What the roller-screen builder tells the analysis about the screen it built: which sink is
// which stream, how to scale a simulated width to a whole screen and a plant sector.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "core/vec3.hpp"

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

// The indices of kpis.json's "screen" block (per screen: t/h and fractions) in the order a report
// lists them; spill_tph, outflow_tph and the flow of each on-size chute (<chute>_tph) follow them.
inline constexpr std::array<const char*, 17> k_screen_index_keys = {"feed_tph",
                                                                    "undersize_tph",
                                                                    "onsize_tph",
                                                                    "oversize_tph",
                                                                    "loss_to_undersize_tph",
                                                                    "loss_to_oversize_tph",
                                                                    "total_loss_tph",
                                                                    "product_share_in_undersize",
                                                                    "product_share_in_oversize",
                                                                    "return_rate",
                                                                    "undersize_return_rate",
                                                                    "oversize_return_rate",
                                                                    "onsize_contamination_tph",
                                                                    "onsize_contamination_share",
                                                                    "fines_removal_efficiency",
                                                                    "product_screening_efficiency",
                                                                    "global_screening_efficiency"};

// The figures of a stream's size distribution that a plant figure may name as
// <stream>_<figure> (onsize_share_8_16mm, oversize_d50_mm).
inline constexpr std::array<const char*, 5> k_stream_size_figures = {
    "d10_mm", "d50_mm", "d90_mm", "share_8_16mm", "share_9_5_12_5mm"};

// One figure the plant measured or specifies, from the case's optional [screen.plant] table, to
// set beside the simulated one: an index key, or <stream>_<size figure>. A value, a band
// [low, high] or both; NaN where not given. Fractions as fractions (0.115, not 11.5).
struct PlantFigure {
  std::string key;
  double value = std::numeric_limits<double>::quiet_NaN();
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
  std::string note;
};

// An upper deck above the lower one (a double-deck roller screen): what passes its gaps falls
// onto the lower deck; its end drops onto the lower deck (partial) or beyond the lower deck's end
// (complete).
struct UpperDeckInfo {
  bool present = false;
  std::string kind;  // "partial" or "complete"
  double inclination_deg = 0.0;
  double height = 0.0;  // m, from the lower deck's roll tops up to its first roll's top
  double start = 0.0;   // m, along the lower deck from its first roll to under this one's
  std::vector<ScreenSection> sections;
  int rolls = 0;
  double deck_length = 0.0;  // m, first to last roll centre
  // Where a pellet is that has passed between two of its rolls: in its frame (x' downhill from
  // its first roll's top at `origin`, z' out of the deck), x' between the first and the last
  // roll's centres and z' from the largest roll's axis down a quarter of its diameter.
  Vec3 origin{};
  double cos_incl = 1.0, sin_incl = 0.0;
  double x_first = 0.0, x_last = 0.0, max_diameter = 0.0;
};

// A pallet car under the discharge: a floor moving downstream (+x) at the grate's speed between
// side walls (the screen's guides, or the periodic slice), from under the lower deck's last roll
// to its exit, where the bed leaves the domain (the sink "car"). The bed is measured in
// `windows` windows of `window_length` along the car ending `exit_margin` before the exit.
struct CarInfo {
  bool present = false;
  double speed = 0.0;                 // m/s
  double bed_height = 0.0;            // m, nominal (sets the default speed)
  double floor_z = 0.0;               // m, world height of the floor
  double x_start = 0.0, x_end = 0.0;  // m, world x of the floor's ends
  double discharge_x = 0.0;           // m, the last discharging roll's top
  double hold_length = 0.05;   // m, before the exit: the bed there moves with the car (kinematic)
  double hearth_height = 0.0;  // m, a hearth layer laid on the floor (factory "hearth"); 0: none
  int windows = 3;
  double window_length = 0.15, exit_margin = 0.1;
  double window_x0 = 0.0;         // m, the first window's upstream end
  double slab = 0.02;             // m, the layers' height
  double measure_from = 0.0;      // s, the first snapshot measured
  double measure_interval = 0.0;  // s, between the snapshots measured
  double gas_velocity = 1.0, gas_viscosity = 1.81e-5, gas_density = 1.2;  // Ergun
  double sphericity = 1.0, tortuosity_exponent = 0.5;                     // Kozeny-Carman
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
  // The feed belt as built: its head (world x, z; m), `drop` and `head_offset` as given.
  double belt_head_x = 0.0, belt_head_z = 0.0;
  double belt_angle_deg = 0.0, belt_length = 0.0, belt_speed = 0.0;
  double drop = 0.0, head_offset = 0.0;
  UpperDeckInfo upper_deck;
  CarInfo car;
  std::string plant_source;  // where the plant figures come from
  std::vector<PlantFigure> plant;
};

}  // namespace pdem
