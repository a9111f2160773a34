// SPDX-License-Identifier: Apache-2.0
// step(defer_kick): the gather and the second half-kick left to the next step's first pass give
// the same bits as step() without it, through everything that happens between two steps: pairs
// crossing chunks (their deferred shares), neighbour rebuilds, a sink taking particles and a
// factory inserting batches. Checked against plain steps on a falling, colliding crowd of 3 000
// pellets, at one and two threads. And the first pass's vector blocks against its scalar body.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <vector>

#include "core/step.hpp"
#include "geometry/mesh.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

Model crowd_model() {
  Model m = make_model({pellet_material(), steel_material()},
                       Interaction{0.3, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0});
  m.domain_min = Vec3{0.0, 0.0, -0.05};
  m.domain_max = Vec3{0.2, 0.2, 0.5};
  m.periodic = {true, true, false};
  add_plane(m, {0, 0, 0}, {0, 0, 1}, 1);
  m.gravity = Vec3{0, 0, -9.81};
  m.dt = 2e-5;
  m.skin = 6e-4;
  m.skin_steps = 15.0;
  m.skin_cap = 2.5e-3;
  // A sink over a quarter of the floor, a factory raining pellets from above every 100 steps.
  m.sinks.push_back(Sink{"corner", {SinkBox{{0.0, 0.0, -0.05}, {0.1, 0.1, 0.006}}}});
  m.sink_index = index_sinks(m.sinks);
  Factory f;
  f.name = "rain";
  f.box_min = Vec3{0.0, 0.0, 0.40};
  f.box_max = Vec3{0.2, 0.2, 0.48};
  f.mass_rate = 20.0;
  f.start = 0.0;
  f.stop = 1.0;
  f.interval = 100 * m.dt;
  f.velocity = Vec3{0.0, 0.0, -2.0};
  f.classes = {SizeClass{0.008, 0.008, 0.008, 0.5}, SizeClass{0.012, 0.012, 0.012, 0.5}};
  f.seed = 5;
  m.classes = f.classes;
  m.factories.push_back(f);
  return m;
}

// The crowd with JKR cohesion (contacts held apart), rolling friction and a spinning roll.
Model cohesive_crowd_model() {
  Model m = crowd_model();
  m.normal = NormalModel::jkr;
  set_pair(m, 0, 0, Interaction{0.3, 0.5, 0.0, 2.0, 0.0, 0.0, 1.0});
  set_pair(m, 0, 1, Interaction{0.3, 0.5, 0.05, 1.0, 0.0, 0.0, 1.0});
  m.rolling = RollingModel::constant_torque;
  m.cylinders.push_back(
      CylinderWall{Vec3{0.1, 0.1, 0.03}, Vec3{1, 0, 0}, 0.012, 0.2, 8.0, WallCommon{1, false}});
  return m;
}

State crowd(const Model& m) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State s;
  for (int k = 0; k < 3000; ++k) {  // a loose lattice, 15 x 15 per layer, 8 mm apart and more
    const double r = 0.003 + 0.002 * u(rng);
    const int layer = k / 225, slot = k % 225;
    const Vec3 x{(slot % 15 + 0.5) * 0.2 / 15, (slot / 15 + 0.5) * 0.2 / 15,
                 0.006 + 0.0115 * layer};
    const Vec3 v{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
    add_particle(m, s, ParticleInit{0, r, x, v * 0.6, {}, false, -1});
  }
  initialize(m, s);
  return s;
}

template <class T>
bool same_bits(const BigVector<T>& a, const BigVector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Both runs' particles the same to the bit: positions, velocities (half-step and predicted),
// forces, torques, and the order (ids).
void expect_same_particles(const Particles& a, const Particles& b) {
  EXPECT_TRUE(same_bits(a.pos, b.pos));
  EXPECT_TRUE(same_bits(a.vel, b.vel));
  EXPECT_TRUE(same_bits(a.omega, b.omega));
  EXPECT_TRUE(same_bits(a.vel_pred, b.vel_pred));
  EXPECT_TRUE(same_bits(a.force, b.force));
  EXPECT_TRUE(same_bits(a.torque, b.torque));
  EXPECT_TRUE(same_bits(a.id, b.id));
}

TEST(DeferredKick, SameBitsAsPlainSteps) {
  const Model m = crowd_model();
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    State plain = crowd(m), deferred = crowd(m);
    const int steps = 1200;
    std::size_t crossing = 0;  // steps with pairs crossing chunks
    for (int k = 0; k < steps; ++k) {
      step(m, plain);
      crossing += plain.pairs.deferred.empty() ? 0 : 1;
      // Deferred throughout, finished every 250 steps (an output) and at the end.
      step(m, deferred, /*defer_kick=*/true);
      if (k % 250 == 249 || k == steps - 1) {
        finish_step(m, deferred);
        ASSERT_FALSE(deferred.kick_pending);
        ASSERT_TRUE(same_bits(plain.p.vel, deferred.p.vel)) << "step " << k;
      }
    }
    // What happened in between, for the comparison to mean something.
    EXPECT_GT(crossing, static_cast<std::size_t>(steps / 2));
    EXPECT_GT(plain.factories[0].inserted, 100u);
    EXPECT_GT(plain.sinks[0].count, 10u);
    EXPECT_GT(plain.rebuilds, 20);
    EXPECT_EQ(plain.rebuilds, deferred.rebuilds);
    EXPECT_EQ(plain.sinks[0].count, deferred.sinks[0].count);
    expect_same_particles(plain.p, deferred.p);
  }
}

// The first pass in AVX-512 blocks of eight against its scalar body: the same crowd with some
// pellets thrown out through the top (lost), the sink taking others (removed particles in a block:
// the block goes one by one), periodic wraps, pairs crossing chunks, rebuilds: the same bits.
TEST(DriftPass, VectorBlocksGiveTheScalarBits) {
  if (!drift_vector_supported()) GTEST_SKIP() << "no AVX-512 here: both runs would be scalar";
  const Model m = crowd_model();
  Model m_scalar = m;
  m_scalar.engine.vector_drift = false;
  omp_set_num_threads(2);
  State scalar = crowd(m_scalar), vector = crowd(m);
  for (State* s : {&scalar, &vector})
    for (std::size_t k = 0; k < s->p.size(); k += 41) s->p.vel[k].z += 30.0;  // out of the top
  // In step with each other, so that a particle sensed a step late shows.
  for (int step_k = 0; step_k < 1200; ++step_k) {
    step(m_scalar, scalar, /*defer_kick=*/true);
    step(m, vector, /*defer_kick=*/true);
    ASSERT_EQ(scalar.balance.lost, vector.balance.lost) << "step " << step_k;
    ASSERT_EQ(scalar.sinks[0].count, vector.sinks[0].count) << "step " << step_k;
    ASSERT_EQ(scalar.lists_kept, vector.lists_kept) << "step " << step_k;
  }
  finish_step(m_scalar, scalar);
  finish_step(m, vector);
  EXPECT_GT(scalar.balance.lost, 5u);
  EXPECT_GT(scalar.sinks[0].count, 10u);
  EXPECT_EQ(scalar.balance.lost, vector.balance.lost);
  EXPECT_EQ(scalar.sinks[0].count, vector.sinks[0].count);
  EXPECT_EQ(scalar.rebuilds, vector.rebuilds);
  EXPECT_EQ(scalar.lists_kept, vector.lists_kept);
  expect_same_particles(scalar.p, vector.p);
}

// The analytic walls done in the first pass (window by window, for the particles within their
// wall shares; the wall stage does the others after the rebuild decision) against the wall stage
// doing them all: the crowd with JKR cohesion (contacts held apart), a spinning roll, a mesh
// triangle the rain falls on (a particle past its wall share then rebuilds the lists), at one and
// two threads: the same bits, step for step.
TEST(FusedWalls, SameBitsAsTheWallStage) {
  Model m = cohesive_crowd_model();
  const auto stl = std::filesystem::temp_directory_path() / "pdem_fused_walls_ramp.stl";
  std::ofstream(stl) << "solid r\n facet normal 0 0 1\n  outer loop\n"
                        "   vertex 0.0 0.1 0.15\n   vertex 0.2 0.1 0.15\n"
                        "   vertex 0.1 0.2 0.2\n  endloop\n endfacet\nendsolid r\n";
  m.meshes.push_back(read_stl(stl.string(), 1.0, Vec3{}));
  m.meshes.back().common.material = 1;
  Model m_stage = m;
  m_stage.engine.fused_walls = false;
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    State stage = crowd(m_stage);
    State fused = crowd(m);
    std::int64_t pending = 0;  // particles left to the wall stage by a fused first pass
    for (int k = 0; k < 1200; ++k) {
      step(m_stage, stage, /*defer_kick=*/true);
      const std::int64_t before = fused.walls_in_first_pass;
      step(m, fused, /*defer_kick=*/true);
      if (fused.walls_in_first_pass > before)
        for (const auto& v : fused.scratch_past_walls)
          pending += static_cast<std::int64_t>(v.size());
      ASSERT_TRUE(same_bits(stage.p.force, fused.p.force)) << "step " << k;
      ASSERT_TRUE(same_bits(stage.walls.held, fused.walls.held)) << "step " << k;
    }
    finish_step(m_stage, stage);
    finish_step(m, fused);
    expect_same_particles(stage.p, fused.p);
    EXPECT_EQ(stage.rebuilds, fused.rebuilds);
    EXPECT_EQ(stage.walls_in_first_pass, 0);
    EXPECT_GT(fused.walls_in_first_pass, 1000) << "threads " << threads;
    EXPECT_GT(pending, 20) << "threads " << threads;
    EXPECT_GT(fused.rebuilds, 20);
    int touching =
        0;  // wall contacts at the end (roll, floor, ramp), for the comparison to mean something
    for (const Held h : fused.walls.held) touching += h == Held::yes ? 1 : 0;
    EXPECT_GT(touching, 30);
  }
}

// The pair forces of a deferred step evaluated in the next step's first pass, each thread's
// particles kicked and drifted window by window as their rows finish (Model::engine.fused_pairs),
// against the pair phase followed by a first pass of its own: the crowd with JKR cohesion, rolling
// friction and a spinning roll, the rain's batches (their steps are not fused), the sink, at one,
// two and three threads (each thread after the first waits for the particles the rows before its
// share name): the same bits after every step, and the fused path taken on most steps.
TEST(FusedPairs, SameBitsAsThePairPhase) {
  const Model m = cohesive_crowd_model();
  Model m_apart = m;
  m_apart.engine.fused_pairs = false;
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    State apart = crowd(m_apart), fused = crowd(m);
    const int steps = 1200;
    for (int k = 0; k < steps; ++k) {
      step(m_apart, apart, /*defer_kick=*/true);
      step(m, fused, /*defer_kick=*/true);
      ASSERT_TRUE(same_bits(apart.p.pos, fused.p.pos)) << "step " << k << " threads " << threads;
      if (k % 300 == 299) {  // an output: both finished
        finish_step(m_apart, apart);
        finish_step(m, fused);
        ASSERT_FALSE(fused.pairs_pending);
        expect_same_particles(apart.p, fused.p);
      }
    }
    finish_step(m_apart, apart);
    finish_step(m, fused);
    expect_same_particles(apart.p, fused.p);
    EXPECT_EQ(apart.rebuilds, fused.rebuilds);
    EXPECT_EQ(apart.lists_kept, fused.lists_kept);
    EXPECT_EQ(apart.sinks[0].count, fused.sinks[0].count);
    EXPECT_GT(fused.sinks[0].count, 0u);
    EXPECT_EQ(apart.pairs_in_first_pass, 0);
    EXPECT_GT(fused.pairs_in_first_pass, steps * 3 / 4) << "threads " << threads;
    EXPECT_GT(fused.rebuilds, 20);
    EXPECT_FALSE(fused.pairs.deferred.empty());  // pairs across chunks
  }
  omp_set_num_threads(2);
}

// The cut between threads where the chunks' costs (ShareTiming::cost) are nearest each even
// fraction of their sum, the first of two equally near: found by looking at every cut.
std::vector<std::uint32_t> nearest_cuts(const std::vector<double>& cost, int threads) {
  std::vector<double> before(cost.size() + 1, 0.0);
  for (std::size_t c = 0; c < cost.size(); ++c) before[c + 1] = before[c] + cost[c];
  std::vector<std::uint32_t> cuts{0};
  for (int t = 1; t < threads; ++t) {
    const double target = before.back() * t / threads;
    std::size_t best = 0;
    for (std::size_t c = 1; c < before.size(); ++c)
      if (std::abs(before[c] - target) < std::abs(before[best] - target)) best = c;
    cuts.push_back(static_cast<std::uint32_t>(best));
  }
  cuts.push_back(static_cast<std::uint32_t>(cost.size()));
  return cuts;
}

// The shares follow the chunks' measured costs (plan_thread_shares()): given costs, the cuts
// fall where the costs divide nearest to evenly (against every cut tried); without them, where
// the counted work (pairs, wall candidates, particles) does.
TEST(MeasuredShares, CutsWhereTheCostsDivideEvenly) {
  const Model m = cohesive_crowd_model();
  State s = crowd(m);
  const PairList& pl = s.pairs;
  const auto n = static_cast<std::uint32_t>(s.p.size());
  const std::uint32_t nchunk = (n + pl.chunk - 1) / pl.chunk;
  ASSERT_GE(nchunk, 5u);
  for (const int threads : {2, 3}) {
    for (const std::vector<double>& cost :
         {std::vector<double>{9, 1, 1, 1, 1, 1}, std::vector<double>{1, 1, 1, 1, 2, 30},
          std::vector<double>{1, 3, 1, 3, 1, 3}}) {
      std::vector<double> c(cost.begin(), cost.end());
      c.resize(nchunk, 1.0);
      s.share_timing.cost = c;
      s.share_timing.passes = 0;  // no new period: the costs as they are
      plan_thread_shares(s, threads);
      EXPECT_EQ(pl.thread_chunks, nearest_cuts(c, threads)) << "threads " << threads;
    }
  }
  plan_thread_shares(s, 2, /*measured=*/false);
  std::vector<double> work(nchunk);
  for (std::uint32_t c = 0; c < nchunk; ++c) {
    const std::uint32_t i0 = c * pl.chunk, i1 = std::min(n, i0 + pl.chunk);
    work[c] = (pl.begin[i1] - pl.begin[i0]) + (s.walls.begin[i1] - s.walls.begin[i0]) + (i1 - i0);
  }
  EXPECT_EQ(pl.thread_chunks, nearest_cuts(work, 2));
}

// Which thread takes which chunks changes no bit: the crowd with cohesion, the rain and the
// sink at two and three threads, the shares cut by costs made up at every rebuild (a different
// chunk dear each time, so that the cuts wander over the chunks), against one thread, after
// every step. The costs are the timings' only way into the run.
TEST(MeasuredShares, AnyCutGivesTheSameBits) {
  const Model m = cohesive_crowd_model();
  omp_set_num_threads(1);
  State ref = crowd(m);
  const int steps = 900;
  std::vector<BigVector<Vec3>> pos;
  for (int k = 0; k < steps; ++k) {
    step(m, ref, /*defer_kick=*/true);
    pos.push_back(ref.p.pos);
  }
  finish_step(m, ref);
  for (const int threads : {2, 3}) {
    omp_set_num_threads(threads);
    State s = crowd(m);
    std::set<std::vector<std::uint32_t>> cuts;
    std::int64_t planned = s.rebuilds;
    for (int k = 0; k < steps; ++k) {
      if (s.rebuilds != planned) {  // a plan was made: note its cuts, make up the next costs
        planned = s.rebuilds;
        cuts.insert(s.pairs.thread_chunks);
      }
      const auto nchunk = static_cast<std::size_t>(s.share_timing.chunk_busy.size());
      std::vector<double> cost(nchunk, 1.0);
      if (nchunk > 0)
        cost[static_cast<std::size_t>(s.rebuilds) % nchunk] = 4.0 * static_cast<double>(nchunk);
      s.share_timing.cost = cost;
      s.share_timing.passes = 0;
      step(m, s, /*defer_kick=*/true);
      ASSERT_TRUE(same_bits(pos[static_cast<std::size_t>(k)], s.p.pos))
          << "step " << k << " threads " << threads << " cuts " << s.pairs.thread_chunks[1] << " "
          << s.pairs.thread_chunks[2] << " n " << s.p.size() << " chunk " << s.pairs.chunk;
    }
    finish_step(m, s);
    expect_same_particles(ref.p, s.p);
    EXPECT_EQ(ref.rebuilds, s.rebuilds);
    EXPECT_GE(cuts.size(), 4u) << "threads " << threads;  // the cuts did wander
    EXPECT_GT(s.pairs_in_first_pass, steps * 3 / 4);
  }
  omp_set_num_threads(2);
}

}  // namespace
}  // namespace pdem::test
