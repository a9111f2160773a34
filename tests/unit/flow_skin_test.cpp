// SPDX-License-Identifier: Apache-2.0
// The skin tuned to the flow (Model::skin_steps): fast particles get a wider share of the skin,
// so the lists last longer, and still no contact is ever missed. Checked against brute force at
// every step of a fast, dense periodic gas over a floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/neighbour.hpp"
#include "core/step.hpp"
#include "core/wall_contacts.hpp"
#include "geometry/mesh.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

MeshWall far_triangle() {
  const auto path = std::filesystem::temp_directory_path() / "pdem_flow_skin_triangle.stl";
  std::ofstream(path) << "solid t\n facet normal 0 0 1\n  outer loop\n"
                         "   vertex 0.01 0.01 0.29\n   vertex 0.02 0.01 0.29\n"
                         "   vertex 0.01 0.02 0.29\n  endloop\n endfacet\nendsolid t\n";
  MeshWall w = read_stl(path.string(), 1.0, Vec3{});
  w.common.material = 1;
  return w;
}

struct GasRun {
  std::int64_t rebuilds = 0;
  std::int64_t kept = 0;  // steps on which particles had left their shares and the lists held
  std::int64_t pair_contacts = 0;  // overlapping pairs seen over all steps
  std::int64_t wall_contacts = 0;
  std::int64_t missed = 0;  // contacts not in the lists (must stay 0)
  double listed = 0.0;      // pairs in the list, mean over the steps
};

// 400 pellets of 3-10 mm in a 0.12 m periodic square over a floor, thrown at up to 4 m/s: the
// falling feed and the bed of a screen in one box. Every step, every overlapping pair must be in
// the half list and every particle touching the floor must list it. `drift` is added to every
// particle's velocity: the same gas carried along as a whole. `local`: Model::skin_check_local;
// `mesh`: a small triangle far above the gas (with a mesh, a particle past its wall share
// rebuilds).
GasRun run_gas(double skin_steps, Vec3 drift = {}, bool local = true, bool mesh = false) {
  Model m = make_model({pellet_material(), steel_material()},
                       Interaction{0.3, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0});
  m.domain_min = Vec3{0.0, 0.0, -0.01};
  m.domain_max = Vec3{0.12, 0.12, 0.3};
  m.periodic = {true, true, false};
  add_plane(m, {0, 0, 0}, {0, 0, 1}, 1);
  m.gravity = Vec3{0, 0, -9.81};
  m.dt = 2e-5;
  m.skin = 6e-4;
  m.skin_steps = skin_steps;
  m.skin_cap = 2.5e-3;  // a quarter of the largest radius, as a case file sets it
  m.skin_check_local = local;
  if (mesh) m.meshes.push_back(far_triangle());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State s;
  for (int k = 0; k < 400; ++k) {
    const double r = 0.0015 + 0.0035 * u(rng);
    const int layer = k / 36, slot = k % 36;
    const Vec3 x{(slot % 6 + 0.5) * 0.02, (slot / 6 + 0.5) * 0.02, 0.012 + 0.022 * layer};
    const double speed = k % 3 == 0 ? 4.0 : 0.3;  // a third fast, the rest slow
    Vec3 v{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
    v = v * (speed / norm(v)) + drift;
    add_particle(m, s, ParticleInit{0, r, x, v, {}, false, -1});
  }
  initialize(m, s);
  GasRun out;
  const int steps = 1500;
  for (int step_k = 0; step_k < steps; ++step_k) {
    step(m, s);
    out.listed += static_cast<double>(s.pairs.j.size()) / steps;
    if (out.missed > 10) break;  // enough said
    const Particles& p = s.p;
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        const Vec3 d = m.min_image(p.pos[i] - p.pos[j]);
        if (norm(d) >= p.radius[i] + p.radius[j]) continue;
        out.pair_contacts += 1;
        const auto* b = s.pairs.j.data() + s.pairs.begin[i];
        const auto* e = s.pairs.j.data() + s.pairs.begin[i + 1];
        if (std::find(b, e, static_cast<std::uint32_t>(j)) == e) {
          ADD_FAILURE() << "step " << step_k << ": overlapping pair " << p.id[i] << "-" << p.id[j]
                        << " is not in the list";
          out.missed += 1;
        }
      }
      if (p.pos[i].z < p.radius[i]) {
        out.wall_contacts += 1;
        if (s.walls.begin[i + 1] == s.walls.begin[i]) {
          ADD_FAILURE() << "step " << step_k << ": particle " << p.id[i]
                        << " touches the floor unlisted";
          out.missed += 1;
        }
      }
    }
  }
  out.rebuilds = s.rebuilds;
  out.kept = s.lists_kept;
  return out;
}

// The half list is exactly the pairs within reach: i < j with a gap below h_i + h_j (the
// shares after the rebuild), whatever path the candidate scan takes (vector or scalar, cells
// joined along the fastest axis, periodic images by cell or by pair). Brute force over every
// pair with the minimum image; pairs within 1e-9 of the cut may go either way (rounding).
// Rows ascending, no pair twice. Periodic widths of 0.12 m (8 cells) and 0.03 m (2 cells: the
// minimum image per pair).
void expect_list_is_pairs_within_reach(double width_y) {
  Model m = make_model({pellet_material(), steel_material()},
                       Interaction{0.3, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0});
  m.domain_min = Vec3{0.0, 0.0, -0.01};
  m.domain_max = Vec3{0.12, width_y, 0.1};
  m.periodic = {true, true, false};
  m.dt = 2e-5;
  m.skin = 6e-4;
  m.skin_steps = 15.0;
  m.skin_cap = 2.5e-3;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State s;
  for (int k = 0; k < 600; ++k) {
    const double r = 0.0015 + 0.0035 * u(rng);
    const Vec3 x{0.12 * u(rng), width_y * u(rng), 0.03 * u(rng)};
    const Vec3 v{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};  // shares of every size
    add_particle(m, s, ParticleInit{0, r, x, v * (k % 4 == 0 ? 6.0 : 0.4), {}, false, -1});
  }
  initialize(m, s);
  rebuild_neighbours(m, s);
  const Particles& p = s.p;
  const std::size_t n = p.size();
  ASSERT_EQ(s.skin_half.size(), n);
  std::size_t listed = 0, within = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto* b = s.pairs.j.data() + s.pairs.begin[i];
    const auto* e = s.pairs.j.data() + s.pairs.begin[i + 1];
    for (const auto* q = b; q + 1 < e; ++q) ASSERT_LT(*q, *(q + 1)) << "row " << i;
    for (std::size_t j = i + 1; j < n; ++j) {
      const double d = norm(m.min_image(p.pos[i] - p.pos[j]));
      const double cut = p.radius[i] + s.skin_half[i] + p.radius[j] + s.skin_half[j];
      const bool in_list = std::binary_search(b, e, static_cast<std::uint32_t>(j));
      if (d < cut * (1.0 - 1e-9)) {
        within += 1;
        EXPECT_TRUE(in_list) << "pair " << i << "-" << j << " within reach, not listed";
      } else if (d > cut * (1.0 + 1e-9)) {
        EXPECT_FALSE(in_list) << "pair " << i << "-" << j << " out of reach, listed";
      }
      listed += in_list ? 1 : 0;
    }
  }
  EXPECT_EQ(listed, s.pairs.j.size());  // every entry a pair i < j
  EXPECT_GT(within, 300u);              // a crowd, not a few pairs
}

TEST(FlowSkin, ListIsThePairsWithinReach) {
  expect_list_is_pairs_within_reach(0.12);
  expect_list_is_pairs_within_reach(0.03);
}

// Each particle's wall candidates are exactly the elements within reach, r_i + w_i + skin / 2
// (its wall share after the rebuild), in ascending element order, whichever way the rebuild finds
// them: planes across an axis through the cells of the slab behind them (a floor with particles
// under it too, a guide facing down the y axis with particles behind it: behind a plane its
// distance is negative, so all of them are candidates), a plane at a slant by testing every
// particle, a rectangle and a roll through their boxes. Brute force over every particle and
// element; within 1e-9 of the cut either way.
TEST(FlowSkin, WallCandidatesAreTheElementsWithinReach) {
  Model m = make_model({pellet_material(), steel_material()},
                       Interaction{0.3, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0});
  m.domain_min = Vec3{0.0, 0.0, -0.06};
  m.domain_max = Vec3{0.15, 0.12, 0.1};
  m.periodic = {true, false, false};
  m.dt = 2e-5;
  m.skin = 6e-4;
  m.skin_steps = 15.0;
  m.skin_cap = 2.5e-3;
  add_plane(m, {0, 0, 0}, {0, 0, 1}, 1);         // a floor, particles below it as well
  add_plane(m, {0, 0.08, 0}, {0, -1, 0}, 1);     // a guide, facing down y
  add_plane(m, {0, 0.02, 0}, {0, 0.6, 0.8}, 1);  // at a slant
  RectWall plate;
  plate.center = Vec3{0.07, 0.06, 0.05};
  plate.normal = Vec3{0, 0, 1};
  plate.u = Vec3{1, 0, 0};
  plate.half_u = 0.03;
  plate.half_v = 0.02;
  plate.common = WallCommon{1, false};
  m.rects.push_back(plate);
  m.cylinders.push_back(
      CylinderWall{Vec3{0.075, 0.06, 0.03}, Vec3{1, 0, 0}, 0.01, 0.075, 8.0, WallCommon{1, false}});
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State s;
  for (int k = 0; k < 3000; ++k) {
    const double r = 0.0015 + 0.0035 * u(rng);
    const Vec3 x{0.15 * u(rng), 0.12 * u(rng), -0.06 + 0.16 * u(rng)};
    const Vec3 v{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};  // shares of every size
    add_particle(m, s, ParticleInit{0, r, x, v * (k % 4 == 0 ? 6.0 : 0.4), {}, false, -1});
  }
  initialize(m, s);
  rebuild_neighbours(m, s);
  const Particles& p = s.p;
  const WallList& wl = s.walls;
  const std::uint32_t ne = m.wall_elements();
  ASSERT_EQ(ne, 5u);
  ASSERT_EQ(s.wall_half.size(), p.size());
  std::vector<std::size_t> per_element(ne, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto* b = wl.elem.data() + wl.begin[i];
    const auto* e = wl.elem.data() + wl.begin[i + 1];
    for (const auto* q = b; q + 1 < e; ++q) ASSERT_LT(*q, *(q + 1)) << "particle " << i;
    for (std::uint32_t el = 0; el < ne; ++el) {
      const double d = element_distance(m, s, el, p.pos[i]);
      const double cut = p.radius[i] + s.wall_half[i] + 0.5 * m.skin;
      const bool listed = std::binary_search(b, e, el);
      if (d < cut - 1e-9) {
        EXPECT_TRUE(listed) << "particle " << i << " element " << el << " within reach";
        per_element[el] += 1;
      } else if (d > cut + 1e-9) {
        EXPECT_FALSE(listed) << "particle " << i << " element " << el << " out of reach";
      }
    }
  }
  for (std::uint32_t el = 0; el < ne; ++el) EXPECT_GT(per_element[el], 20u) << "element " << el;
}

TEST(FlowSkin, NoContactMissedAndFewerRebuilds) {
  const GasRun fixed = run_gas(0.0);
  const GasRun tuned = run_gas(15.0);
  // The check must have seen contacts of both kinds to mean anything.
  EXPECT_GT(fixed.pair_contacts, 1000);
  EXPECT_GT(tuned.pair_contacts, 1000);
  EXPECT_GT(tuned.wall_contacts, 1000);
  EXPECT_EQ(fixed.missed, 0);
  EXPECT_EQ(tuned.missed, 0);
  // A fixed half skin of 0.3 mm lasts 3-4 steps at 4 m/s (80 um per step); a fast particle's
  // share of 15 steps of travel, capped at 2.5 mm, lasts about 15: at least twice fewer rebuilds.
  EXPECT_LT(2 * tuned.rebuilds, fixed.rebuilds)
      << "tuned " << tuned.rebuilds << " fixed " << fixed.rebuilds;
}

// When particles have left their shares, the lists often still hold: the cells around each such
// particle hold no unlisted partner it touches (lists_hold()). The same gas with and without that
// look: no contact missed by either (checked against brute force at every step, the floor too),
// and the look spares rebuilds. With a mesh in the model too (there a particle past its wall
// share rebuilds, so at skin_steps 0, where both shares are skin / 2, the look spares nothing).
TEST(FlowSkin, LocalCheckSparesRebuildsAndMissesNothing) {
  for (const double steps : {0.0, 15.0})
    for (const bool mesh : {false, true}) {
      const GasRun global = run_gas(steps, {}, false, mesh);
      const GasRun local = run_gas(steps, {}, true, mesh);
      EXPECT_GT(local.pair_contacts, 1000);
      EXPECT_GT(local.wall_contacts, 1000);
      EXPECT_EQ(global.missed, 0);
      EXPECT_EQ(local.missed, 0);
      EXPECT_EQ(global.kept, 0);
      if (!mesh || steps > 0.0) {
        EXPECT_GT(local.kept, 0);
        EXPECT_LT(local.rebuilds, global.rebuilds) << "skin_steps " << steps << " mesh " << mesh;
      }
      std::printf("skin_steps %g%s: rebuilds global %lld local %lld (lists kept on %lld steps)\n",
                  steps, mesh ? ", a mesh" : "", static_cast<long long>(global.rebuilds),
                  static_cast<long long>(local.rebuilds), static_cast<long long>(local.kept));
    }
}

// lists_hold() itself, on three pellets at rest (shares of skin / 2 = 0.3 mm): A touches C
// (listed) and is 1 mm from B (unlisted). A moved past its share toward B stays clear of it: the
// lists hold; moved into B: they do not; moved into C, whose pair is listed: they hold; moved
// farther than two cells: they do not (a particle out of the cells looked at could reach it).
TEST(FlowSkin, ListsHoldExactlyWhileNoUnlistedPairTouches) {
  Model m = make_model({pellet_material()}, Interaction{0.3, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0});
  m.domain_min = Vec3{0.0, 0.0, 0.0};
  m.domain_max = Vec3{0.3, 0.3, 0.3};
  m.gravity = Vec3{};
  m.dt = 2e-5;
  m.skin = 6e-4;
  const double r = 0.005;
  const Vec3 xa{0.15, 0.15, 0.15};
  State s;
  add_particle(m, s, ParticleInit{0, r, xa, {}, {}, false, -1});                             // A
  add_particle(m, s, ParticleInit{0, r, xa + Vec3{2 * r + 1e-3, 0, 0}, {}, {}, false, -1});  // B
  add_particle(m, s, ParticleInit{0, r, xa - Vec3{2 * r - 1e-5, 0, 0}, {}, {}, false, -1});  // C
  initialize(m, s);
  ASSERT_EQ(s.pairs.j.size(), 1u);  // A-C only
  const std::uint32_t a = static_cast<std::uint32_t>(index_of(s, 0));
  s.scratch_past.assign(1, {a});
  s.scratch_past_walls.assign(1, {});
  auto hold_after = [&](const Vec3& move) {
    s.p.pos[a] = xa + move;
    return lists_hold(m, s, Vec3{}, norm(move));
  };
  EXPECT_TRUE(hold_after({6e-4, 0, 0}));      // 0.4 mm from B
  EXPECT_FALSE(hold_after({1.05e-3, 0, 0}));  // into B by 0.05 mm
  EXPECT_TRUE(hold_after({-6e-4, 0, 0}));     // deeper into C
  EXPECT_TRUE(hold_after({0, 5e-3, 0}));      // 5 mm aside
  const double cell = 1.0 / s.grid.inv_cell[0];
  EXPECT_FALSE(hold_after({0, 0.8 * cell, 0}));  // 0.8 cells: then 2r + 1.6 cells > 2 cells
  s.p.pos[a] = xa;
}

// The pair shares are sized on each particle's speed relative to the mean flow and checked
// against the rebuild position carried along by it: the same gas moving as a whole at 2.2 m/s
// misses no contact, lists about as many pairs as at rest and rebuilds them about as often. Shares
// sized on the absolute speed would give every slow particle ~0.7 mm instead of 0.3 mm and list far
// more.
TEST(FlowSkin, ConveyedGasKeepsItsListsShort) {
  const GasRun still = run_gas(30.0);
  const GasRun carried = run_gas(30.0, Vec3{2.0, 1.0, 0.0});
  EXPECT_GT(carried.pair_contacts, 1000);
  EXPECT_GT(carried.wall_contacts, 1000);
  EXPECT_EQ(carried.missed, 0);
  EXPECT_EQ(still.missed, 0);
  EXPECT_LT(carried.listed, 1.15 * still.listed)
      << "carried " << carried.listed << " still " << still.listed;
  // And the lists last about as long: checked in the flow's frame, the drift does not count.
  EXPECT_LT(carried.rebuilds, 1.3 * static_cast<double>(still.rebuilds))
      << "carried " << carried.rebuilds << " still " << still.rebuilds;
}

}  // namespace
}  // namespace pdem::test
