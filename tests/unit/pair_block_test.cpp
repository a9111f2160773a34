// SPDX-License-Identifier: Apache-2.0
// The vectorised pair kernels (core/pair_block.hpp), each instruction set this CPU runs, give the
// same bits as the reference, the scalar contact_law() pair by pair, for every normal and rolling
// model, on a crowd of random
// contacts: new, running, breaking and removed ones, kinematic particles, JKR pairs with and
// without cohesion, seeds that need the closed form.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "core/neighbour.hpp"
#include "core/pair_forces.hpp"
#include "core/step.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}
bool same_memory(const ContactHistory& a, const ContactHistory& b) {
  return same_bits(a.shear, b.shear) && same_bits(a.delta_max, b.delta_max) && a.flags == b.flags &&
         a.root == b.root;
}
// Contact k's EPSD rolling springs (the lists' roll arrays, empty under the other models) the
// same in both, and zero in each where its contact has no memory (clear_memory()).
template <class List>
bool same_spring(const List& a, const List& b, std::size_t k) {
  if (a.roll.empty() && b.roll.empty()) return true;
  if (a.roll.size() != a.history.size() || b.roll.size() != b.history.size()) return false;
  const Vec3 zero{};
  return same_bits(a.roll[k], b.roll[k]) && (a.history[k].active() || same_bits(a.roll[k], zero)) &&
         (b.history[k].active() || same_bits(b.roll[k], zero));
}

// The crowds' random draws.
struct Draw {
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> dist{0.0, 1.0};
  explicit Draw(std::uint32_t seed) : rng(seed) {}
  double u() { return dist(rng); }
  Vec3 vec(double s) {
    const double x = s * (2 * u() - 1), y = s * (2 * u() - 1);
    return Vec3{x, y, s * (2 * u() - 1)};
  }
  // A running contact's memory: a spring or none, and a JKR seed near the root of a mid
  // overlap, or none (closed form), or one far off.
  ContactHistory memory(NormalModel nm) {
    ContactHistory h;
    h.flags = ContactHistory::k_touching;
    h.shear = u() < 0.2 ? Vec3{} : vec(2e-4);
    h.delta_max = nm == NormalModel::hysteretic_spring ? 2e-4 * u() : -2e-5 * u();
    const double q = u();
    h.root = q < 0.7 ? static_cast<float>(0.01 + 0.01 * u()) : (q < 0.85 ? 0.0f : 1.0f);
    return h;
  }
};

// `count` pellets at random places in a cube of side `box`: material 1 for about 30 %, radii
// r0 to 2 r0, random velocities and spins, about a fraction `fixed` of them kinematic.
void add_crowd(const Model& m, State& s, Draw& d, int count, double box, double r0, double fixed) {
  for (int k = 0; k < count; ++k) {
    ParticleInit pi;
    pi.material = static_cast<std::uint16_t>(d.u() < 0.3 ? 1 : 0);
    pi.radius = r0 + r0 * d.u();
    pi.pos = Vec3{box * d.u(), box * d.u(), box * d.u()};
    pi.vel = d.vec(0.5);
    pi.omega = d.vec(50.0);
    pi.fixed = d.u() < fixed;
    add_particle(m, s, pi);
  }
}

// The crowds' particle materials: a soft pellet and a stiffer grain (with yield strengths for
// the hysteretic spring); JKR cohesion between them by default.
Model crowd_model(std::vector<Material> extra = {}) {
  Material soft = pellet_material();
  Material stiff = material_from_shear("grain", 2.4e6, 0.3, 2800.0);
  soft.yield_strength = 2e5;
  stiff.yield_strength = 4e5;
  std::vector<Material> mats{soft, stiff};
  mats.insert(mats.end(), extra.begin(), extra.end());
  return make_model(mats, Interaction{0.05, 0.3, 0.1, 1.5, 4e4, 0.3, 1.0});
}

// f(kernel, normal, rolling, seed) for every block kernel this CPU runs and every model
// combination, seeds counting up from seed0; returns the number of kernels.
template <class F>
std::vector<PairKernel> for_every_kernel_and_model(std::uint32_t seed0, F f) {
  const NormalModel normals[] = {NormalModel::hertz_mindlin, NormalModel::jkr,
                                 NormalModel::hysteretic_spring, NormalModel::linear_cohesion};
  const RollingModel rollings[] = {RollingModel::none, RollingModel::constant_torque,
                                   RollingModel::rvd, RollingModel::epsd};
  std::vector<PairKernel> kernels;
  for (PairKernel kernel :
       {PairKernel::block_baseline, PairKernel::block_x86_64_v3, PairKernel::block_x86_64_v4}) {
    if (!pair_kernel_supported(kernel)) continue;
    kernels.push_back(kernel);
    std::uint32_t seed = seed0;
    for (NormalModel nm : normals)
      for (RollingModel rm : rollings) {
        SCOPED_TRACE(testing::Message() << pair_kernel_name(kernel) << ", normal "
                                        << k_normal_names[static_cast<int>(nm)] << ", rolling "
                                        << k_rolling_names[static_cast<int>(rm)]);
        f(kernel, nm, rm, seed++);
      }
  }
  return kernels;
}

// Counts of what the crowd exercised, so that a kernel that skips work cannot pass unnoticed.
struct Coverage {
  int contacts = 0;  // pairs with a non-zero force
  int pulling = 0;   // normal force negative (JKR pull, or a dashpot pulling)
  int mismatches = 0;
};

void jkr_choices(Model& m, std::uint32_t seed) {
  for (PairParams& pp : m.pairs) {
    pp.roll_mode = static_cast<double>(seed % 3);
    pp.fric_po = seed % 2 == 0 ? 0.0 : 6.0 * 3.141592653589793 * pp.gamma;
    pp.stiff_overlap = seed % 4 < 2 ? 0.0 : 1.0;
  }
}

Coverage compare(NormalModel nm, RollingModel rm, bool periodic, std::uint32_t seed,
                 PairKernel kernel) {
  Model m = crowd_model();
  // Material 1 with itself: no cohesion (JKR lanes on the Hertz path) and other friction.
  set_pair(m, 1, 1, Interaction{0.4, 0.5, 0.05, 0.0, 0.0, 0.1, 1.0});
  // By seed, every JKR load choice: rolling resistance on the repulsive part, the net force or
  // the overlap's Hertz force (jkr_rolling_load), friction on the repulsive part or on
  // |F + 2 F_pulloff| (jkr_friction_load), stiffnesses from a or the overlap (jkr_stiffness).
  jkr_choices(m, seed);
  // Contact spheres at the radius (JKR contacts end at touch) or 1 % past it (they hold to
  // delta_c), by material and seed.
  m.materials[0].contact_radius_factor = seed % 3 == 0 ? 1.0 : 1.01;
  set_pair_reach(m);
  m.normal = nm;
  m.rolling = rm;
  const double box = 0.05;
  m.domain_min = Vec3{0, 0, 0};
  m.domain_max = Vec3{box, box, box};
  m.periodic = {periodic, false, false};
  m.dt = 2e-5;
  m.skin = 1e-3;
  Draw d(seed);
  State s;
  // Packed tight so that most neighbours touch; some particles kinematic, some removed.
  add_crowd(m, s, d, 600, box, 0.003, 0.05);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.force[i] = d.vec(0.05);  // as the wall forces leave them
    s.p.torque[i] = d.vec(1e-5);
    s.p.vel_pred[i] = s.p.vel[i] + d.vec(0.01);
    s.p.omega_pred[i] = s.p.omega[i] + d.vec(1.0);
    // Half the seeds with removed particles (their pairs cleared as the scan finds them), half
    // without.
    if (d.u() < 0.02 && (seed / 2) % 2 == 1) {
      s.p.flags[i] |= k_removed;  // as drift_and_sense() does
      s.removed_pending += 1;
    }
  }
  // Every pair within reach + 1 mm, with random memories.
  PairList& pl = s.pairs;
  const auto n = static_cast<std::uint32_t>(s.p.size());
  pl.begin.assign(n + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    pl.begin[i] = static_cast<std::uint32_t>(pl.j.size());
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const double reach = s.p.radius[i] + s.p.radius[j] + 1e-3;
      if (norm2(m.min_image(s.p.pos[i] - s.p.pos[j])) > reach * reach) continue;
      pl.j.push_back(j);
      pl.row.push_back(i);
      const bool running = d.u() < 0.6;  // or new
      pl.history.push_back(running ? d.memory(nm) : ContactHistory{});
      if (rm == RollingModel::epsd) pl.roll.push_back(running ? d.vec(1e-5) : Vec3{});
    }
  }
  pl.begin[n] = static_cast<std::uint32_t>(pl.j.size());
  index_pair_chunks(pl, n);
  EXPECT_GT(pl.j.size(), 1000u);
  EXPECT_GT(pl.cross_slot.size(), 20u);  // two chunks: some pairs cross
  // Every third seed without the BodyRecords a rebuild leaves (the kernel then reads the
  // particle arrays), the others with them.
  // (The removed ones with the NaN radius the step gives them: mark_removed_body().) Some of
  // those seeds with one material for all (State::bodies_material, as a rebuild sets it).
  if (seed % 3 != 0) {
    for (std::uint32_t i = 0; i < n; ++i)
      s.bodies.push_back({s.p.radius[i], s.p.mass[i], s.p.inv_mass[i], s.p.inertia[i]});
    for (std::uint32_t i = 0; i < n; ++i)
      if (s.p.flags[i] & k_removed) mark_removed_body(s, i);
    if (seed % 4 == 2) {
      for (std::uint32_t i = 0; i < n; ++i) s.p.material[i] = 1;
      s.bodies_material = 1;
    }
  }

  const BigVector<Vec3> force0 = s.p.force, torque0 = s.p.torque;
  State ref = s;
  std::vector<ContactResult> res_ref(pl.j.size()), res(pl.j.size());
  pair_forces(m, ref, PairKernel::scalar, &res_ref);
  add_deferred_forces(ref);
  pair_forces(m, s, kernel, &res);
  add_deferred_forces(s);
  Coverage cov;
  // Each particle's sums: the same bits from both, and (the order aside) what its pairs' results
  // add up to, summed here independently in long double.
  std::vector<std::array<long double, 3>> fsum(n), tsum(n);
  std::vector<double> fscale(n, 0.0), tscale(n, 0.0);
  auto add = [](std::array<long double, 3>& acc, double& scale, const Vec3& v, double sign) {
    for (int a = 0; a < 3; ++a) acc[a] += sign * static_cast<long double>(v[a]);
    scale += std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z);
  };
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
      add(fsum[i], fscale[i], res_ref[k].force_i, 1.0);
      add(fsum[pl.j[k]], fscale[pl.j[k]], res_ref[k].force_i, -1.0);
      add(tsum[i], tscale[i], res_ref[k].torque_i, 1.0);
      add(tsum[pl.j[k]], tscale[pl.j[k]], res_ref[k].torque_j, 1.0);
    }
  int sum_mismatches = 0, sum_wrong = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!same_bits(ref.p.force[i], s.p.force[i]) || !same_bits(ref.p.torque[i], s.p.torque[i]) ||
        !same_bits(ref.p.roll_load[i], s.p.roll_load[i]))
      ++sum_mismatches;
    for (int a = 0; a < 3; ++a) {
      const long double df = ref.p.force[i][a] - force0[i][a] - fsum[i][a];
      const long double dt = ref.p.torque[i][a] - torque0[i][a] - tsum[i][a];
      if (std::fabs(static_cast<double>(df)) > 1e-13 * (fscale[i] + std::fabs(force0[i][a])) ||
          std::fabs(static_cast<double>(dt)) > 1e-13 * (tscale[i] + std::fabs(torque0[i][a])))
        ++sum_wrong;
    }
  }
  EXPECT_EQ(sum_mismatches, 0) << "particles whose force sums differ from the scalar path's";
  EXPECT_EQ(sum_wrong, 0) << "force sums that are not the sums of their pairs' results";
  int held_wrong = 0;  // PairList::held not what the histories say (the scan would skip a pair)
  for (std::size_t k = 0; k < pl.j.size(); ++k) {
    const ContactResult& a = res_ref[k];
    const ContactResult& b = res[k];
    const ContactHistory& ha = ref.pairs.history[k];
    const ContactHistory& hb = s.pairs.history[k];
    const bool result_same = same_bits(a.force_i, b.force_i) && same_bits(a.torque_i, b.torque_i) &&
                             same_bits(a.torque_j, b.torque_j) &&
                             same_bits(a.normal_force, b.normal_force) &&
                             same_bits(a.roll_i, b.roll_i) && same_bits(a.roll_j, b.roll_j);
    const bool memory_same = same_memory(ha, hb) && same_spring(ref.pairs, s.pairs, k);
    held_wrong += (ref.pairs.held[k] == Held::yes) != ha.active() ? 1 : 0;
    held_wrong += (s.pairs.held[k] == Held::yes) != hb.active() ? 1 : 0;
    if (!(result_same && memory_same) && cov.mismatches++ == 0)
      ADD_FAILURE() << "pair " << k << ": force x " << a.force_i.x << " (scalar) vs " << b.force_i.x
                    << " (block), root " << ha.root << " vs " << hb.root;
    if (norm2(a.force_i) > 0.0) ++cov.contacts;
    if (a.normal_force < 0.0) ++cov.pulling;
  }
  EXPECT_EQ(held_wrong, 0);
  return cov;
}

TEST(PairBlock, SameBitsAsTheScalarLawForEveryModel) {
  const std::vector<PairKernel> kernels = for_every_kernel_and_model(
      1, [](PairKernel kernel, NormalModel nm, RollingModel rm, std::uint32_t seed) {
        const Coverage cov = compare(nm, rm, seed % 2 == 0, seed, kernel);
        EXPECT_EQ(cov.mismatches, 0);
        EXPECT_GT(cov.contacts, 300);
        if (nm == NormalModel::jkr || nm == NormalModel::linear_cohesion) {
          EXPECT_GT(cov.pulling, 20);
        }
      });
  // The kernel every run uses on this machine is among those compared.
  EXPECT_NE(std::find(kernels.begin(), kernels.end(), best_pair_kernel()), kernels.end())
      << pair_kernel_name(best_pair_kernel());
  std::printf("kernels compared with the scalar law: %zu; the run uses %s\n", kernels.size(),
              pair_kernel_name(PairKernel::block));
}

// The wall stage in blocks against the scalar one, on a crowd around a plane (a belt), a
// frictionless plane, a box, a rectangle and two turning rolls: each particle's force and torque
// and every wall contact's memory, bit for bit.
struct WallCoverage {
  int contacts = 0;  // wall contacts on after the step
  int mismatches = 0;
};

WallCoverage compare_walls(NormalModel nm, RollingModel rm, std::uint32_t seed, PairKernel kernel) {
  Material steel = steel_material();
  steel.yield_strength = 1e9;
  Model m = crowd_model({steel});
  set_pair(m, 1, 2, Interaction{0.4, 0.5, 0.05, 0.0, 0.0, 0.1, 1.0});  // no cohesion
  jkr_choices(m, seed);
  m.normal = nm;
  m.rolling = rm;
  const double box = 0.06;
  m.domain_min = Vec3{0, 0, 0};
  m.domain_max = Vec3{box, box, box};
  m.dt = 2e-5;
  m.skin = 1e-3;
  add_plane(m, Vec3{0, 0, 0}, Vec3{0, 0, 1}, 2);
  m.planes.back().surface_velocity = Vec3{0.4, 0, 0};
  add_plane(m, Vec3{0, 0, 0}, Vec3{1, 0, 0}, 2);
  m.planes.back().frictionless = true;
  m.boxes.push_back(BoxWall{Vec3{0.02, 0.02, 0.0}, Vec3{0.03, 0.03, 0.01}, WallCommon{2, false}});
  RectWall rect;
  rect.center = Vec3{0.03, box, 0.03};
  rect.normal = Vec3{0, -1, 0};
  rect.u = Vec3{1, 0, 0};
  rect.half_u = rect.half_v = 0.03;
  rect.common.material = 2;
  m.rects.push_back(rect);
  for (double y : {0.015, 0.045})
    m.cylinders.push_back(CylinderWall{Vec3{0.03, y, 0.045}, Vec3{1, 0, 0}, 0.008, 0.02,
                                       y < 0.03 ? 8.0 : -8.0, WallCommon{2, false}});
  Draw d(seed);
  State s;
  add_crowd(m, s, d, 1500, box, 0.002, 0.03);
  s.time = 0.0;
  rebuild_neighbours(m, s);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    s.p.vel_pred[i] = s.p.vel[i] + d.vec(0.01);
    s.p.omega_pred[i] = s.p.omega[i] + d.vec(1.0);
    if (d.u() < 0.02) {
      s.p.flags[i] |= k_removed;
      mark_removed_body(s, i);
      s.removed_pending += 1;
    }
  }
  WallList& wl = s.walls;
  EXPECT_EQ(wl.roll.size(), rm == RollingModel::epsd ? wl.history.size() : 0u);
  for (std::size_t k = 0; k < wl.history.size(); ++k) {
    if (d.u() < 0.5) continue;     // a new contact, or none
    wl.history[k] = d.memory(nm);  // running
    if (rm == RollingModel::epsd) wl.roll[k] = d.vec(1e-5);
  }
  mark_held(wl.history, wl.held);  // (edited by hand: the flags follow)
  EXPECT_GT(wl.elem.size(), 300u);
  State ref = s;
  wall_forces(m, ref, PairKernel::scalar);
  wall_forces(m, s, kernel);
  WallCoverage cov;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    if (!same_bits(ref.p.force[i], s.p.force[i]) || !same_bits(ref.p.torque[i], s.p.torque[i]) ||
        !same_bits(ref.p.roll_load[i], s.p.roll_load[i]) ||
        !same_bits(ref.p.roll_spin[i], s.p.roll_spin[i])) {
      if (cov.mismatches++ == 0)
        ADD_FAILURE() << "particle " << i << ": force z " << ref.p.force[i].z << " (scalar) vs "
                      << s.p.force[i].z;
    }
  for (std::size_t k = 0; k < wl.elem.size(); ++k) {
    const ContactHistory &ha = ref.walls.history[k], &hb = wl.history[k];
    if (!(same_memory(ha, hb) && same_spring(ref.walls, wl, k)) && cov.mismatches++ == 0)
      ADD_FAILURE() << "wall contact " << k << ": memory differs";
    // WallList::held says what the memories say (the wall loops read it instead).
    if (((ref.walls.held[k] == Held::yes) != ha.active() ||
         (wl.held[k] == Held::yes) != hb.active()) &&
        cov.mismatches++ == 0)
      ADD_FAILURE() << "wall contact " << k << ": held flag differs from its memory";
    if (ha.flags != 0) ++cov.contacts;
  }
  return cov;
}

TEST(PairBlock, WallsSameBitsAsTheScalarLawForEveryModel) {
  const std::vector<PairKernel> kernels = for_every_kernel_and_model(
      100, [](PairKernel kernel, NormalModel nm, RollingModel rm, std::uint32_t seed) {
        const WallCoverage cov = compare_walls(nm, rm, seed, kernel);
        EXPECT_EQ(cov.mismatches, 0);
        EXPECT_GT(cov.contacts, 100);
      });
  EXPECT_NE(std::find(kernels.begin(), kernels.end(), best_pair_kernel()), kernels.end())
      << pair_kernel_name(best_pair_kernel());
}

// The threads' shares (thread_share()): every particle in exactly one, in whole chunks and in
// order, the inserted ones in the last; planned shares of about equal work (pairs + wall
// candidates + particles: within one chunk's work of an equal split), and an even split of the
// chunks for a thread count no plan was made for.
TEST(ThreadShares, EveryParticleOnceInWholeChunksOfEqualWork) {
  std::mt19937 gen(7);
  for (const std::uint32_t n : {100u, 5000u, 40000u}) {
    State s;
    const std::uint32_t inserted = 13;
    s.p.resize(n + inserted);
    PairList& pl = s.pairs;
    WallList& wl = s.walls;
    pl.begin.assign(n + 1, 0);
    wl.begin.assign(n + 1, 0);
    // Dense and sparse stretches, as a bed under a falling feed.
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto rows = static_cast<std::uint32_t>((i / 700) % 3 == 0 ? gen() % 12 : gen() % 2);
      pl.begin[i + 1] = pl.begin[i] + rows;
      wl.begin[i + 1] = wl.begin[i] + (i % 5 == 0 ? 1 : 0);
    }
    pl.chunk = pair_chunk_size(n);
    const std::uint32_t nchunk = (n + pl.chunk - 1) / pl.chunk;
    auto work = [&](std::uint32_t i) { return double(pl.begin[i]) + wl.begin[i] + i; };
    double chunk_max = 0.0;
    for (std::uint32_t c = 0; c < nchunk; ++c)
      chunk_max = std::max(chunk_max, work(std::min(n, (c + 1) * pl.chunk)) - work(c * pl.chunk));
    for (const int threads : {1, 2, 3, 4, 7}) {
      for (const bool planned : {true, false}) {
        pl.thread_chunks.clear();
        if (planned) plan_thread_shares(s, threads);
        std::uint32_t next = 0;
        for (int t = 0; t < threads; ++t) {
          const ParticleShare sh = thread_share(s, t, threads);
          EXPECT_EQ(sh.first, next) << "n " << n << " threads " << threads << " t " << t;
          EXPECT_LE(sh.first, sh.last);
          if (t + 1 < threads) {
            EXPECT_TRUE(sh.last % pl.chunk == 0 || sh.last == n) << "share ends inside a chunk";
            const double share_work = work(std::min(sh.last, n)) - work(sh.first);
            const double even = work(n) / threads;
            if (planned) {
              EXPECT_LE(std::fabs(share_work - even), chunk_max) << "n " << n << " t " << t;
            } else {
              const std::uint32_t c1 =
                  nchunk * static_cast<std::uint32_t>(t + 1) / static_cast<std::uint32_t>(threads);
              EXPECT_EQ(sh.last, std::min(n, c1 * pl.chunk));
            }
          }
          next = sh.last;
        }
        EXPECT_EQ(next, n + inserted) << "the last share ends at the last particle";
      }
    }
  }
}

}  // namespace
}  // namespace pdem::test
