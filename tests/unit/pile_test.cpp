// SPDX-License-Identifier: Apache-2.0
// The angle-of-repose measurement against piles of known slope: a cone of spheres on a lattice.
#include "analysis/pile.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace pdem {
namespace {

// Spheres of radius r in columns on a square grid of spacing 2r, each column stacked from its
// own random height in [r, 3r) (so that the columns' tops dither the lattice's steps, as a random
// packing would), every sphere wholly inside the cone of base radius rb and slope `deg` standing
// on z = 0 (apex on the axis x = 0.1, y = -0.2): the highest spheres follow the cone's flank.
struct Cloud {
  std::vector<Vec3> c;
  std::vector<double> r;
};
Cloud cone(double deg, double rb, double r, unsigned seed) {
  Cloud out;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> jitter(-0.1 * r, 0.1 * r), phase(0.0, 2.0 * r);
  const double tan_a = std::tan(deg * std::numbers::pi / 180.0);
  const double cos_a = std::cos(deg * std::numbers::pi / 180.0);
  const double a = 2.0 * r;
  const int n = static_cast<int>(rb / a) + 1;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const double z0 = r + phase(gen);
      for (int k = 0; k * a < rb * tan_a; ++k) {
        const Vec3 x{i * a + jitter(gen), j * a + jitter(gen), z0 + k * a};
        const double rr = std::hypot(x.x, x.y);
        // Inside: the centre at least r below the flank (measured along its normal).
        if ((rb - rr) * tan_a - x.z < r / cos_a) continue;
        out.c.push_back(x + Vec3{0.1, -0.2, 0.0});
        out.r.push_back(r);
      }
    }
  return out;
}

TEST(PileAngle, ReturnsTheSlopeOfAConeOfSpheres) {
  PileOptions o;
  o.centre_x = 0.1;
  o.centre_y = -0.2;
  for (const double deg : {15.0, 27.0, 35.0}) {
    // At least 0.1 m (ten layers) high: a flatter pile is more toe than flank.
    const double rb = std::max(0.25, 0.1 / std::tan(deg * std::numbers::pi / 180.0));
    const Cloud p = cone(deg, rb, 0.005, 3);
    const PileAngle a = measure_pile_angle(p.c, p.r, o);
    std::printf("cone of %.0f deg, %zu spheres: %.2f +- %.2f deg over %d sectors\n", deg,
                p.c.size(), a.angle_deg, a.spread_deg, a.sectors_fitted);
    EXPECT_EQ(a.sectors_fitted, 8);
    // The lattice steps the surface by up to a sphere (10 mm) over 15 mm bins: within 1 degree.
    EXPECT_NEAR(a.angle_deg, deg, 1.0);
    EXPECT_LT(a.spread_deg, 1.5);
    EXPECT_NEAR(a.height, rb * std::tan(deg * std::numbers::pi / 180.0), 0.015);
  }
}

TEST(PileAngle, AOneSidedPileIsSeenBySector) {
  // Half a cone (x > 0 only): the sectors facing +x see its slope, the others nothing to fit.
  const Cloud full = cone(30.0, 0.2, 0.005, 5);
  Cloud half;
  for (std::size_t k = 0; k < full.c.size(); ++k)
    if (full.c[k].x - 0.1 > 0.03) half.c.push_back(full.c[k]), half.r.push_back(full.r[k]);
  PileOptions o;
  o.centre_x = 0.1;
  o.centre_y = -0.2;
  o.sectors = 4;  // sector s spans azimuths (s - 2) 90 .. (s - 1) 90 degrees: x > 0 is 1 and 2
  const PileAngle a = measure_pile_angle(half.c, half.r, o);
  EXPECT_TRUE(std::isnan(a.sector_deg[0]) && std::isnan(a.sector_deg[3]));
  EXPECT_NEAR(a.sector_deg[1], 30.0, 1.5);
  EXPECT_NEAR(a.sector_deg[2], 30.0, 1.5);
  EXPECT_EQ(a.sectors_fitted, 2);
}

TEST(PileAngle, SpheresAboveTheTubesRimAreNotThePiles) {
  // Three spheres still stuck inside the lifted tube, 0.3 m up: left out by top_z, the angle is
  // the cone's; counted, they set the height and the flank band, and the fit goes wrong.
  Cloud p = cone(27.0, 0.25, 0.005, 3);
  for (int k = 0; k < 3; ++k) {
    p.c.push_back({0.1 + 0.09 * std::cos(2.0 * k), -0.2 + 0.09 * std::sin(2.0 * k), 0.3});
    p.r.push_back(0.005);
  }
  PileOptions o;
  o.centre_x = 0.1;
  o.centre_y = -0.2;
  const PileAngle with = measure_pile_angle(p.c, p.r, o);
  o.top_z = 0.25;
  const PileAngle without = measure_pile_angle(p.c, p.r, o);
  EXPECT_NEAR(without.angle_deg, 27.0, 1.0);
  EXPECT_NEAR(without.height, 0.25 * std::tan(27.0 * std::numbers::pi / 180.0), 0.015);
  EXPECT_GT(with.height, 0.3);
}

TEST(PileAngle, RejectsMismatchedInputAndBadOptions) {
  const std::vector<Vec3> c{{0, 0, 0.01}};
  const std::vector<double> r{0.01, 0.02};
  EXPECT_THROW(measure_pile_angle(c, r), std::invalid_argument);
  PileOptions o;
  o.flank_low = 0.9;
  EXPECT_THROW(measure_pile_angle(c, std::span<const double>(r.data(), 1), o),
               std::invalid_argument);
}

}  // namespace
}  // namespace pdem
