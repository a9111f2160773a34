// SPDX-License-Identifier: Apache-2.0
#include "analysis/pile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace pdem {

PileAngle measure_pile_angle(std::span<const Vec3> centres, std::span<const double> radii,
                             const PileOptions& o) {
  if (centres.size() != radii.size())
    throw std::invalid_argument("measure_pile_angle: one radius per centre");
  if (o.sectors < 1 || !(o.bin > 0.0) ||
      !(o.flank_low >= 0.0 && o.flank_low < o.flank_high && o.flank_high <= 1.0))
    throw std::invalid_argument("measure_pile_angle: sectors >= 1, bin > 0, 0 <= low < high <= 1");
  PileAngle out;
  double rmax = 0.0;
  for (std::size_t k = 0; k < centres.size(); ++k) {
    if (!(radii[k] > 0.0) || centres[k].z < o.base_z || centres[k].z > o.top_z) continue;
    out.height = std::max(out.height, centres[k].z + radii[k] - o.base_z);
    const double r = std::hypot(centres[k].x - o.centre_x, centres[k].y - o.centre_y);
    rmax = std::max(rmax, r);
    out.toe_radius = std::max(out.toe_radius, r + radii[k]);
  }
  // Each sector's bin is cut along the azimuth into cells about `bin` wide, and the surface is
  // the mean of the cells' highest tops: a bin's maximum over all its spheres would sit higher
  // the more spheres it holds, and an outer bin holds more, which flattens the fitted flank (by
  // 1-2 degrees on the cones of the tests).
  const int nbin = static_cast<int>(rmax / o.bin) + 1;
  const double two_pi = 2.0 * std::numbers::pi;
  const double width = two_pi / o.sectors;  // rad
  std::vector<int> cells(static_cast<std::size_t>(nbin)), first(static_cast<std::size_t>(nbin) + 1);
  for (int b = 0; b < nbin; ++b) {
    cells[b] = std::max(1, static_cast<int>(std::lround((b + 0.5) * o.bin * width / o.bin)));
    first[b + 1] = first[b] + cells[b];
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t per_sector = static_cast<std::size_t>(first[nbin]);
  std::vector<double> top(static_cast<std::size_t>(o.sectors) * per_sector, nan);
  for (std::size_t k = 0; k < centres.size(); ++k) {
    if (!(radii[k] > 0.0) || centres[k].z < o.base_z || centres[k].z > o.top_z) continue;
    const double dx = centres[k].x - o.centre_x, dy = centres[k].y - o.centre_y;
    const double phi = std::atan2(dy, dx) + std::numbers::pi;  // [0, 2 pi]
    const int s = std::min(o.sectors - 1, static_cast<int>(phi / width));
    const int b = std::min(nbin - 1, static_cast<int>(std::hypot(dx, dy) / o.bin));
    const int c = std::min(cells[b] - 1, static_cast<int>((phi - s * width) / width * cells[b]));
    double& t = top[static_cast<std::size_t>(s) * per_sector + first[b] + c];
    const double h = centres[k].z + radii[k] - o.base_z;
    if (!(t >= h)) t = h;
  }
  const double lo = o.flank_low * out.height, hi = o.flank_high * out.height;
  out.sector_deg.assign(static_cast<std::size_t>(o.sectors), nan);
  double sum = 0.0, sum2 = 0.0;
  for (int s = 0; s < o.sectors; ++s) {
    double n = 0.0, sr = 0.0, sh = 0.0, srr = 0.0, srh = 0.0, shh = 0.0;
    double r_above = -1.0, r_below = -1.0, h_above = 0.0, h_below = 0.0;
    for (int b = 0; b < nbin; ++b) {
      double h = 0.0, m = 0.0;
      for (int c = 0; c < cells[b]; ++c) {
        const double t = top[static_cast<std::size_t>(s) * per_sector + first[b] + c];
        if (!std::isnan(t)) h += t, m += 1.0;
      }
      if (m == 0.0) continue;
      h /= m;
      PilePoint p{s, (b + 0.5) * o.bin, h, h >= lo && h <= hi};
      out.surface.push_back(p);
      if (h > hi) r_above = p.r, h_above = h;  // the last bin above the flank
      if (h < lo && r_below < 0.0 && r_above >= 0.0) r_below = p.r, h_below = h;  // first below
      if (!p.flank) continue;
      n += 1.0, sr += p.r, sh += p.h, srr += p.r * p.r, srh += p.r * p.h, shh += p.h * p.h;
    }
    double deg = std::numeric_limits<double>::quiet_NaN();
    if (n >= 3.0) {
      // The flank's principal axis (orthogonal least squares): a line in r and h alike, so that a
      // steep flank is fitted as well as a flat one.
      const double vr = srr / n - (sr / n) * (sr / n), vh = shh / n - (sh / n) * (sh / n);
      const double c = srh / n - (sr / n) * (sh / n);
      const double axis = 0.5 * std::atan2(2.0 * c, vr - vh);  // direction of the major axis
      deg = std::fabs(std::atan(std::tan(axis))) * 180.0 / std::numbers::pi;
    } else if (r_above >= 0.0 && r_below > r_above) {
      // Fewer than three bins on the flank: a face steeper than the bins resolve (a plug that
      // stood when the tube was lifted). The slope across it, from the last bin above the flank
      // to the first below.
      deg = std::atan((h_above - h_below) / (r_below - r_above)) * 180.0 / std::numbers::pi;
    }
    if (std::isnan(deg)) continue;
    out.sector_deg[static_cast<std::size_t>(s)] = deg;
    sum += deg, sum2 += deg * deg;
    out.sectors_fitted += 1;
  }
  if (out.sectors_fitted > 0) {
    const double m = out.sectors_fitted;
    out.angle_deg = sum / m;
    out.spread_deg = m > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / m) / (m - 1))) : 0.0;
  } else {
    out.angle_deg = out.spread_deg = nan;
  }
  return out;
}

}  // namespace pdem
