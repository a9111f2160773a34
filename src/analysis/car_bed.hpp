// SPDX-License-Identifier: Apache-2.0
// The bed a roller feeder lays on the travelling grate's pallet car, measured from a run's particle
// snapshots: voidage, pellet size and permeability by height, with confidence bands from several
// measuring windows along the car.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "analysis/bed.hpp"
#include "core/vec3.hpp"

namespace pdem {

// Where and how the car's bed is measured (run.json's screen.car).
struct CarBedSpec {
  double floor_z = 0.0;               // m
  double window_x0 = 0.0;             // m, the first window's upstream end
  double window_length = 0.15;        // m
  int windows = 3;                    // along the car, contiguous
  double y_min = 0.0, y_max = 0.0;    // m, the simulated width
  bool periodic_y = false;            // a periodic slice: spheres across y_min/y_max count twice
  double measure_from = 0.0;          // s
  double measure_interval = 0.0;      // s, the least time between two snapshots measured
  double surface_voidage = 0.6;       // the bed ends below the first layer this loose
  double x_start = 0.0, x_end = 0.0;  // m, the car's floor (for the section drawn)
  BedOptions bed;                     // slab, gas, sphericity, tortuosity (window set per use)
};

// One window of one snapshot.
struct CarBedWindow {
  double time = 0.0, x_min = 0.0, x_max = 0.0;
  double bed_height = 0.0;  // m, floor to the top of the last layer below surface_voidage
  BedAnalysis layered;      // every layer from the floor to the highest pellet's top
  BedAnalysis bed;          // the bed alone (floor to bed_height) as one window
};

// Spheres of a periodic slice as the window sees them: each one within its radius of y_min or
// y_max also as its image one width across (so a window spanning the width holds all of it).
void add_periodic_images(std::vector<Vec3>& centres, std::vector<double>& radii, double y_min,
                         double y_max);

// The windows of one snapshot, every layer `spec.bed.slab` high from the floor up to `top`.
std::vector<CarBedWindow> measure_car_bed(std::span<const Vec3> centres,
                                          std::span<const double> radii, double time, double top,
                                          const CarBedSpec& spec);

// The run folder's car bed: reads run.json's screen.car and particles.csv, measures every snapshot
// from measure_from on (at least measure_interval apart), writes bed.json and bed_profile.csv
// (the mean of the windows by height, with 95 % intervals) and bed_section.csv (the last
// snapshot's pellets on the car cut by the plane across the middle of the width: x, z, the cut
// circle's radius and the pellet's diameter, for the report's side view), and returns the
// summary kpis.json
// carries as "bed". Throws std::runtime_error when the run has no car or no snapshot to measure.
// `steady_from` (s): where the screen's outflow became steady; the snapshots measured start no
// earlier (the bed in the windows was then laid by a steady discharge), unless none is left.
nlohmann::json car_bed(const std::filesystem::path& run_dir, double steady_from = 0.0);

}  // namespace pdem
