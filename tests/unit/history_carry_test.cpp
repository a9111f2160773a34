// SPDX-License-Identifier: Apache-2.0
// Contact memory survives neighbour rebuilds: a sheared contact gives the same forces whether the
// lists are rebuilt every step (particles re-sorted, pair orientation possibly swapped) or never.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/neighbour.hpp"
#include "core/step.hpp"
#include "physics/jkr.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

// Two kinematic pellets pressed together side by side across a cell boundary (x), one sliding
// along y across another cell boundary: when it crosses, the sort at the rebuild puts it after
// the other and the pair's i and j swap. A third pellet rolls on a wall (wall-contact memory and
// the EPSD rolling spring). `rebuild_every_step` forces a rebuild every step; `insert` adds a
// far-off kinematic pellet every 20 steps, as a feed does (the next rebuild then sees more
// particles than its old lists cover).
std::vector<Vec3> run(bool rebuild_every_step, bool swap_order, bool insert = false) {
  Model m = make_model({pellet_material(), steel_material()},
                       Interaction{0.3, 0.5, 0.1, 0.0, 0.0, 0.0, 1.0});
  m.rolling = RollingModel::epsd;
  m.domain_min = Vec3{-0.05, -0.05, -0.05};
  m.domain_max = Vec3{0.05, 0.05, 0.05};
  add_plane(m, {0, 0, -0.04}, {0, 0, 1}, 1);
  m.dt = 1e-5;
  m.skin = 1e-3;  // 7 cells of 14.29 mm per axis: boundaries at +-7.14 mm
  m.gravity = Vec3{0, 0, -9.81};
  const double r = 0.006, b = 0.1 / 7.0 - 0.05 + 0.1 / 7.0 * 3.0;  // boundary at 7.14 mm
  // It crosses after 10 steps, while the contact still sticks (spring 5 um of its 20 um limit):
  // a memory carried with the wrong orientation would then push the wrong way.
  ParticleInit right{0, r, {b + r - 5e-5, b - 5e-6, 0}, {}, {}, true, -1};
  ParticleInit left{0, r, {b - r + 5e-5, b - 5e-6, 0}, {0, 0.05, 0}, {}, true, -1};
  if (swap_order) std::swap(right, left);
  State s;
  add_particle(m, s, right);
  add_particle(m, s, left);
  add_particle(m, s,
               ParticleInit{0, r, {-0.03, 0, -0.04 + r - 1e-5}, {0.1, 0.02, 0}, {}, false, -1});
  initialize(m, s);
  bool swapped = false;
  const bool order0 = index_of(s, 0) < index_of(s, 1);
  std::vector<Vec3> out;  // every step: force and torque of each particle
  for (int k = 0; k < 300; ++k) {
    if (rebuild_every_step) s.needs_rebuild = true;
    if (insert && k % 20 == 10) {
      const double o = 0.002 * (k / 20);
      add_particle(m, s, ParticleInit{0, 0.001, {0.045, 0.045 - o, 0.045}, {}, {}, true, -1});
    }
    step(m, s);
    for (std::uint32_t id = 0; id < 3; ++id) {
      const std::size_t i = index_of(s, id);
      out.push_back(s.p.force[i]);
      out.push_back(s.p.torque[i]);
    }
    if ((index_of(s, 0) < index_of(s, 1)) != order0) swapped = true;
    // The pair scan's flags (PairList::held) say what the memories say, rebuilt or not.
    EXPECT_EQ(s.pairs.held.size(), s.pairs.history.size());
    int held_wrong = 0;
    for (std::size_t q = 0; q < std::min(s.pairs.held.size(), s.pairs.history.size()); ++q)
      held_wrong += (s.pairs.held[q] == Held::yes) != s.pairs.history[q].active() ? 1 : 0;
    EXPECT_EQ(held_wrong, 0) << "step " << k;
  }
  if (rebuild_every_step) {
    EXPECT_TRUE(swapped) << "the pair never swapped order";
  }
  return out;
}

TEST(HistoryCarry, ForcesDoNotDependOnRebuilds) {
  for (bool swap : {false, true}) {
    const auto ref = run(false, swap);
    const auto reb = run(true, swap);
    ASSERT_GT(std::abs(ref[ref.size() - 6].y), 1e-3) << "the pair must carry a tangential force";
    for (std::size_t k = 0; k < ref.size(); ++k) {
      const double scale = norm(ref[k]) + 1e-12;
      ASSERT_LT(norm(ref[k] - reb[k]) / scale, 1e-9)
          << "step " << k / 6 << " entry " << k % 6 << " swap " << swap;
    }
  }
}

// The memories survive a rebuild after particles were inserted (they were all dropped then).
TEST(HistoryCarry, ForcesDoNotDependOnInsertions) {
  const auto ref = run(false, false);
  const auto ins = run(false, false, true);
  ASSERT_GT(std::abs(ref[ref.size() - 6].y), 1e-3) << "the pair must carry a tangential force";
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const double scale = norm(ref[k]) + 1e-12;
    ASSERT_LT(norm(ref[k] - ins[k]) / scale, 1e-9) << "step " << k / 6 << " entry " << k % 6;
  }
}

// A JKR pair pulled apart holds (attracts) below contact down to its break overlap; the lists
// rebuilt at every step must keep evaluating it there, as lists never rebuilt do (the pair scan
// keeps a pair that is apart only while PairList::held says it has memory).
TEST(HistoryCarry, HeldJkrPairPullsAcrossRebuilds) {
  auto pull = [](bool rebuild_every_step) {
    // Contact spheres 1 % past the pellets, so that the pair holds past touch down to delta_c.
    Material pellet = pellet_material();
    pellet.contact_radius_factor = 1.01;
    Model m = make_model({pellet}, Interaction{0.3, 0.5, 0.0, 5.0, 0.0, 0.0, 1.0});
    m.normal = NormalModel::jkr;
    m.domain_min = Vec3{-0.05, -0.05, -0.05};
    m.domain_max = Vec3{0.05, 0.05, 0.05};
    m.dt = 1e-6;
    m.skin = 1e-3;
    const double r = 0.006;
    const PairParams& pp = m.pair(0, 0);
    const double delta_c = jkr::break_overlap(0.5 * r, pp.e_star, pp.gamma);  // < 0
    // From 2 um of overlap to half the break overlap in 300 steps, the left pellet moving away.
    const double v = (2e-6 - 0.5 * delta_c) / (300 * m.dt);
    State s;
    add_particle(m, s, ParticleInit{0, r, {r - 1e-6, 0, 0}, {}, {}, true, -1});
    add_particle(m, s, ParticleInit{0, r, {-r + 1e-6, 0, 0}, {-v, 0, 0}, {}, true, -1});
    initialize(m, s);
    std::vector<double> fx;  // every step: the force on particle 0 along x
    int pulled_apart = 0;    // steps with the surfaces apart and the pair attracting
    for (int k = 0; k < 300; ++k) {
      if (rebuild_every_step) s.needs_rebuild = true;
      step(m, s);
      const double f = s.p.force[index_of(s, 0)].x;
      const double gap = norm(s.p.pos[0] - s.p.pos[1]) - 2 * r;
      if (gap > 0.0 && f < 0.0) ++pulled_apart;
      fx.push_back(f);
    }
    EXPECT_GT(pulled_apart, 50) << "rebuild every step " << rebuild_every_step;
    return fx;
  };
  const std::vector<double> ref = pull(false), reb = pull(true);
  ASSERT_EQ(ref.size(), reb.size());
  for (std::size_t k = 0; k < ref.size(); ++k)
    ASSERT_LT(std::abs(ref[k] - reb[k]), 1e-9 * std::abs(ref[k]) + 1e-12) << "step " << k;
}

}  // namespace
}  // namespace pdem::test
