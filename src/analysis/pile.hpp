// SPDX-License-Identifier: Apache-2.0
// The angle of repose of a pile of spheres on a plate: its surface by azimuth and radius, and a
// straight line fitted to each flank.
#pragma once

#include <limits>
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace pdem {

struct PileOptions {
  double centre_x = 0.0, centre_y = 0.0;  // m, the pile's axis (the lifted cylinder's)
  double base_z = 0.0;                    // m, the plate
  // m: spheres whose centres lie above are not part of the pile (those still held by the lifted
  // tube, above its lower rim)
  double top_z = std::numeric_limits<double>::infinity();
  int sectors = 8;     // azimuth sectors, each fitted on its own
  double bin = 0.015;  // m, radial bin of the surface profile
  // The flank: the bins whose surface lies between these fractions of the pile's height above
  // the plate (the top and the toe, which the lift and the first layer round off, left out).
  double flank_low = 0.3, flank_high = 0.8;
};

// One bin of the surface: radius of its middle and the highest sphere top in it.
struct PilePoint {
  int sector = 0;
  double r = 0.0, h = 0.0;  // m
  bool flank = false;       // used in the fit
};

struct PileAngle {
  double angle_deg = 0.0;   // mean of the sectors' angles
  double spread_deg = 0.0;  // their standard deviation
  int sectors_fitted = 0;
  std::vector<double> sector_deg;  // (sectors) NaN where a sector has fewer than 3 flank bins
  double height = 0.0;             // m, the highest sphere top above the plate
  double toe_radius = 0.0;         // m, the farthest sphere edge from the axis
  std::vector<PilePoint> surface;  // every non-empty bin, sector by sector, outwards
};

// The surface of each sector is the highest top z + R of the spheres whose centres fall in each
// radial bin; its flank bins (PileOptions) get an orthogonal least-squares line (the angle of its
// principal axis), or, where fewer than three bins lie on the flank (a face steeper than the bins
// resolve), the slope from the last bin above the flank to the first below it.
// Spheres below the plate or without a radius are ignored. Throws std::invalid_argument on
// spans of different lengths or options out of range.
PileAngle measure_pile_angle(std::span<const Vec3> centres, std::span<const double> radii,
                             const PileOptions& options = {});

}  // namespace pdem
