// SPDX-License-Identifier: Apache-2.0
// The sinks' look-up (index_sinks, find_sink) against brute force: the first sink in model order
// whose box holds the point, or -1. Boxes as a screen lays them out (one per gap along x, tops
// on a slope, one sink with two boxes, two overlapping ones) and points all around them, on
// their faces too, so that the bins' edges and their early outs (the highest top overall and
// each bin's own) are crossed.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "scene/feed.hpp"

namespace pdem {
namespace {

int brute_sink(const std::vector<Sink>& sinks, const Vec3& x) {
  for (std::size_t k = 0; k < sinks.size(); ++k)
    for (const SinkBox& b : sinks[k].boxes)
      if (x.x >= b.min.x && x.x <= b.max.x && x.y >= b.min.y && x.y <= b.max.y && x.z >= b.min.z &&
          x.z <= b.max.z)
        return static_cast<int>(k);
  return -1;
}

TEST(SinkIndex, FindsTheFirstSinkHoldingThePointAsBruteForce) {
  std::vector<Sink> sinks;
  for (int g = 0; g < 12; ++g) {  // one box per gap, 84 mm apart, tops falling 22 mm per gap
    const double x0 = 0.084 * g, top = 0.30 - 0.022 * g;
    sinks.push_back(
        {"gap" + std::to_string(g), {SinkBox{{x0, 0.0, -0.5}, {x0 + 0.084, 0.3, top}}}});
  }
  sinks[3].boxes.push_back(SinkBox{{1.2, 0.0, -0.5}, {1.3, 0.3, 0.1}});  // a second box
  sinks.push_back({"overlap", {SinkBox{{0.30, 0.1, -0.2}, {0.45, 0.2, 0.35}}}});
  const SinkIndex ix = index_sinks(sinks);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(-0.1, 1.4), uy(-0.05, 0.35), uz(-0.6, 0.45);
  std::uniform_int_distribution<int> pick(0, 9);
  int held = 0, mismatches = 0;
  for (int k = 0; k < 200000; ++k) {
    Vec3 x{ux(rng), uy(rng), uz(rng)};
    // One point in ten on a face or an edge of a box (ties on the bounds).
    if (pick(rng) == 0) {
      const Sink& s = sinks[static_cast<std::size_t>(k) % sinks.size()];
      const SinkBox& b = s.boxes[static_cast<std::size_t>(k / 7) % s.boxes.size()];
      x.x = (k & 1) ? b.min.x : b.max.x;
      if (k & 2) x.z = b.max.z;
    }
    const int want = brute_sink(sinks, x);
    held += want >= 0 ? 1 : 0;
    if (find_sink(ix, x) != want) {
      if (++mismatches <= 5)
        ADD_FAILURE() << "point " << k << ": " << find_sink(ix, x) << " != " << want;
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(held, 20000);   // the sample reaches into the boxes
  EXPECT_LT(held, 180000);  // and around them
}

}  // namespace
}  // namespace pdem
