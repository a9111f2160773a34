// SPDX-License-Identifier: Apache-2.0
#include "core/pair_forces.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>

#include "core/pair_block.hpp"
#include "core/wall_contacts.hpp"
#include "physics/contact_law.hpp"

// Wider versions of the block kernel where GCC can target them per function (x86-64 only).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define PDEM_PAIR_MULTI_ISA 1
#include <immintrin.h>
#else
#define PDEM_PAIR_MULTI_ISA 0
#endif

namespace pdem {
namespace {

// What the pair loop decides for one pair before any contact law runs.
enum class PairCase { apart, cleared, contact };

// The pair's centre distance vector (i - j) and its square; true when the pair is apart (by more
// than rounding) and without memory: nothing to do. A pair without memory has a zero history and a
// zero result already (every path that clears flags zeroes both).
inline bool apart(const Model& m, const Particles& p, bool per, std::uint32_t i, std::uint32_t j,
                  const ContactHistory& h, Vec3& d, double& d2) {
  d = p.pos[i] - p.pos[j];
  if (per) d = m.min_image(d);
  d2 = norm2(d);
  const double reach = p.radius[i] + p.radius[j];
  return h.flags == 0 && d2 > reach * reach * (1.0 + 1e-14);
}

// The scalar reference's decisions before the law runs (gather_block() makes the same ones lane
// by lane for the block kernels): apart (above), separated or removed
// (memory and result cleared), or in contact. For JKR a new contact is marked touching with its
// break overlap here, and one past its break overlap is cleared.
template <NormalModel NM>
PairCase classify(const Model& m, const Particles& p, bool per, std::uint32_t i, std::uint32_t j,
                  ContactHistory& h, Vec3& d, double& d2, double& dist, double& overlap) {
  if (apart(m, p, per, i, j, h, d, d2)) return PairCase::apart;
  const double reach = p.radius[i] + p.radius[j];
  dist = std::sqrt(d2);
  overlap = reach - dist;
  if ((overlap < 0.0 && !(k_holds_apart<NM> && h.active())) ||
      ((p.flags[i] | p.flags[j]) & k_removed))
    return PairCase::cleared;
  if constexpr (NM == NormalModel::jkr) {
    // JKR: forms when the surfaces touch, holds attractive down to delta_c (normal_part<jkr>).
    const PairParams& pp = m.pair(p.material[i], p.material[j]);
    if (!(h.flags & ContactHistory::k_touching)) {
      h.flags |= ContactHistory::k_touching;
      h.delta_max =
          pp.gamma > 0.0
              ? jkr::hold_overlap(p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]),
                                  pp.e_star, pp.gamma,
                                  jkr::reach(pp.reach_i, p.radius[i], pp.reach_j, p.radius[j]))
              : 0.0;
    }
    if (jkr::holds(pp.gamma, overlap, h.delta_max) == 0.0) return PairCase::cleared;
  } else {
    if (overlap <= 0.0) return PairCase::cleared;
    h.flags |= ContactHistory::k_touching;
  }
  return PairCase::contact;
}

// Adds one evaluated pair to its particles: to i, and to j when j is in i's chunk (j < end);
// otherwise j's share waits in the pair's deferred slot (core/state.hpp, PairList). With the
// constant-torque rolling limits (roll_load: Particles::roll_load).
inline void add_pair(Vec3* force, Vec3* torque, double* roll_load, PairList& pl, std::uint32_t i,
                     std::uint32_t j, std::uint32_t k, std::uint32_t end, const Vec3& f,
                     const Vec3& ti, const Vec3& tj, double ri, double rj) {
  force[i] += f;
  torque[i] += ti;
  roll_load[i] += ri;
  if (j < end) {
    force[j] -= f;
    torque[j] += tj;
    roll_load[j] += rj;
  } else {
    pl.slot(i, k) = DeferredForce{f, tj, rj};
  }
}
inline void add_pair(Vec3* force, Vec3* torque, PairList& pl, std::uint32_t i, std::uint32_t j,
                     std::uint32_t k, std::uint32_t end, const Vec3& f, const Vec3& ti,
                     const Vec3& tj) {
  force[i] += f;
  torque[i] += ti;
  if (j < end) {
    force[j] -= f;
    torque[j] += tj;
  } else {
    pl.slot(i, k) = DeferredForce{f, tj};
  }
}

// A pair cleared this step hands nothing on; its deferred slot (if it crosses) goes back to zero.
inline void clear_pair(PairList& pl, std::uint32_t i, std::uint32_t j, std::uint32_t k,
                       std::uint32_t end, std::vector<ContactResult>* out) {
  clear_memory(pl, k);
  if (j >= end) pl.slot(i, k) = DeferredForce{};
  if (out) (*out)[k] = ContactResult{};
}

// The reference: the geometry of each pair, then contact_law(), chunk by chunk.
template <NormalModel NM, RollingModel RM>
void pair_forces_scalar(const Model& m, State& s, std::vector<ContactResult>* out) {
  Particles& p = s.p;
  PairList& pl = s.pairs;
  const auto n = static_cast<std::uint32_t>(p.size());
  const double dt = m.dt;
  const bool per = m.any_periodic();
  const long nchunk = (n + pl.chunk - 1) / pl.chunk;
#pragma omp parallel for schedule(dynamic, 1) if (n > k_parallel_min)
  for (long c = 0; c < nchunk; ++c) {
    const auto i0 = static_cast<std::uint32_t>(c) * pl.chunk;
    const std::uint32_t i1 = std::min(n, i0 + pl.chunk);
    for (std::uint32_t i = i0; i < i1; ++i)
      for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
        const std::uint32_t j = pl.j[k];
        ContactHistory& h = pl.history[k];
        Vec3 d;
        double d2 = 0.0, dist = 0.0, overlap = 0.0;
        const PairCase pc = classify<NM>(m, p, per, i, j, h, d, d2, dist, overlap);
        if (pc == PairCase::apart) continue;
        if (pc == PairCase::cleared) {
          clear_pair(pl, i, j, k, i1, out);
          continue;
        }
        const double ri = p.radius[i], rj = p.radius[j];
        ContactGeometry g;
        const double inv_dist = 1.0 / dist;
        g.n = d * inv_dist;
        g.overlap = overlap;
        if constexpr (NM == NormalModel::linear_cohesion)
          g.area_sq = linear_cohesion::lens_sq(d2, inv_dist, ri, rj);
        g.lever_i = clamp0(ri - 0.5 * overlap);
        g.lever_j = clamp0(rj - 0.5 * overlap);
        g.r_eff = ri * rj / (ri + rj);
        // A kinematic particle (inv_mass 0) does not yield, like a wall: 1/m* = 1/m_i + 1/m_j
        // with 1/m = 0 for it (the mass mean only when both are kinematic; no force moves them).
        const double inv_m = p.inv_mass[i] + p.inv_mass[j];
        g.m_eff = inv_m > 0.0 ? LawCoef::quot(1.0, inv_m)
                              : p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
        g.inertia_i = p.inertia[i];
        g.inertia_j = p.inertia[j];
        g.omega_i = p.omega[i];
        g.omega_j = p.omega[j];
        const lane::V3<double> nrm = lane::of(g.n);
        g.v_contact =
            lane::vec3(lane::slip(lane::of(p.vel[i]), lane::of(p.omega[i]), g.lever_i,
                                  lane::of(p.vel[j]), lane::of(p.omega[j]), g.lever_j, nrm));
        g.v_damp = lane::vec3(lane::slip(lane::of(p.vel_pred[i]), lane::of(p.omega_pred[i]),
                                         g.lever_i, lane::of(p.vel_pred[j]),
                                         lane::of(p.omega_pred[j]), g.lever_j, nrm));
        Vec3 none;
        Vec3& roll = RM == RollingModel::epsd ? pl.roll[k] : none;
        const ContactResult r =
            contact_law<NM, RM>(g, m.pair(p.material[i], p.material[j]), h, roll, dt);
        pl.held[k] = h.flags != 0 ? Held::yes : Held::no;
        if (out) (*out)[k] = r;
        if constexpr (RM == RollingModel::constant_torque)
          add_pair(p.force.data(), p.torque.data(), p.roll_load.data(), pl, i, j, k, i1, r.force_i,
                   r.torque_i, r.torque_j, r.roll_i, r.roll_j);
        else
          add_pair(p.force.data(), p.torque.data(), pl, i, j, k, i1, r.force_i, r.torque_i,
                   r.torque_j);
      }
  }
}

void pair_forces_scalar_all(const Model& m, State& s, std::vector<ContactResult>* out) {
  with_contact_models(m.normal, m.rolling, [&]<NormalModel NM, RollingModel RM>() {
    pair_forces_scalar<NM, RM>(m, s, out);
  });
}

}  // namespace
}  // namespace pdem

// The block kernel once per instruction set. Everything above is compiled for the baseline and
// inlined into each version; only the kernel's own code gets the wider vectors.
#define PDEM_PAIR_ISA isa_baseline
#define PDEM_PAIR_AVX2 0
#define PDEM_PAIR_AVX512 0
#include "core/pair_block_kernel.inc"
#undef PDEM_PAIR_ISA
#undef PDEM_PAIR_AVX2
#undef PDEM_PAIR_AVX512
#if PDEM_PAIR_MULTI_ISA
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v3")
#define PDEM_PAIR_ISA isa_v3
#define PDEM_PAIR_AVX2 1
#define PDEM_PAIR_AVX512 0
#include "core/pair_block_kernel.inc"
#undef PDEM_PAIR_ISA
#undef PDEM_PAIR_AVX2
#undef PDEM_PAIR_AVX512
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v4")
#define PDEM_PAIR_ISA isa_v4
#define PDEM_PAIR_AVX2 1
#define PDEM_PAIR_AVX512 1
#include "core/pair_block_kernel.inc"
#undef PDEM_PAIR_ISA
#undef PDEM_PAIR_AVX2
#undef PDEM_PAIR_AVX512
#pragma GCC pop_options
#endif

namespace pdem {

bool pair_kernel_supported(PairKernel kernel) {
  switch (kernel) {
    case PairKernel::block:
    case PairKernel::scalar:
    case PairKernel::block_baseline:
      return true;
#if PDEM_PAIR_MULTI_ISA
    case PairKernel::block_x86_64_v3:
      return __builtin_cpu_supports("x86-64-v3");
    case PairKernel::block_x86_64_v4:
      return __builtin_cpu_supports("x86-64-v4");
#else
    case PairKernel::block_x86_64_v3:
    case PairKernel::block_x86_64_v4:
      return false;
#endif
  }
  return false;
}

PairKernel best_pair_kernel() {
  // Decided once: the CPU does not change under a running program.
  static const PairKernel best =
      pair_kernel_supported(PairKernel::block_x86_64_v4)   ? PairKernel::block_x86_64_v4
      : pair_kernel_supported(PairKernel::block_x86_64_v3) ? PairKernel::block_x86_64_v3
                                                           : PairKernel::block_baseline;
  return best;
}

const char* pair_kernel_name(PairKernel kernel) {
  switch (kernel) {
    case PairKernel::block:
      return pair_kernel_name(best_pair_kernel());
    case PairKernel::scalar:
      return "scalar";
    case PairKernel::block_baseline:
      return "block (baseline)";
    case PairKernel::block_x86_64_v3:
      return "block (x86-64-v3)";
    case PairKernel::block_x86_64_v4:
      return "block (x86-64-v4)";
  }
  return "?";
}

namespace {

// Calls f with the block kernels of `kernel`'s instruction set (a struct of static functions).
template <class F>
void with_block_kernels(PairKernel kernel, F&& f) {
  if (kernel == PairKernel::block) kernel = best_pair_kernel();
  switch (kernel) {
#if PDEM_PAIR_MULTI_ISA
    case PairKernel::block_x86_64_v4:
      return f(isa_v4::BlockKernels{});
    case PairKernel::block_x86_64_v3:
      return f(isa_v3::BlockKernels{});
#endif
    default:
      return f(isa_baseline::BlockKernels{});
  }
}

}  // namespace

void mark_held(const BigVector<ContactHistory>& history, BigVector<Held>& held) {
  held.resize(history.size());
  for (std::size_t k = 0; k < history.size(); ++k)
    held[k] = history[k].flags != 0 ? Held::yes : Held::no;
}

void pair_forces(const Model& m, State& s, PairKernel kernel, std::vector<ContactResult>* out,
                 RowsDone* done) {
  if (s.pairs.held.size() != s.pairs.history.size()) mark_held(s.pairs.history, s.pairs.held);
  if (kernel == PairKernel::scalar) return pair_forces_scalar_all(m, s, out);
  with_block_kernels(kernel, [&](auto k) { k.pairs(m, s, out, done); });
}

std::unique_ptr<WallStream> make_wall_stream(const Model& m, State& s, double time,
                                             PairKernel kernel) {
  std::unique_ptr<WallStream> out;
  with_block_kernels(kernel, [&](auto k) { out = k.wall_stream(m, s, time); });
  return out;
}

void wall_forces_blocks(const Model& m, State& s, PairKernel kernel) {
  if (s.walls.held.size() != s.walls.history.size()) mark_held(s.walls.history, s.walls.held);
  with_block_kernels(kernel, [&](auto k) { k.walls(m, s); });
}

void index_pair_chunks(PairList& pl, std::size_t n) {
  pl.chunk = pair_chunk_size(n);
  pl.cross_begin.assign(n + 1, 0);
  pl.cross_off.resize(n);
  const auto nu = static_cast<std::uint32_t>(n);
  // Rows ascend in j: a row's cross pairs are its tail from the first j past the chunk's end.
  BigVector<std::uint32_t>& tail = pl.cross_slot;  // first cross pair of each row, for now
  tail.resize(n);
  std::uint32_t slots = 0;
  pl.chunk_reach.clear();
  std::uint32_t reach = 0;
  for (std::uint32_t i0 = 0; i0 < nu; i0 += pl.chunk) {
    const std::uint32_t end = std::min(nu, i0 + pl.chunk);
    for (std::uint32_t i = i0; i < end; ++i) {
      if (pl.begin[i + 1] > pl.begin[i]) reach = std::max(reach, pl.j[pl.begin[i + 1] - 1] + 1);
      std::uint32_t k = pl.begin[i + 1];
      while (k > pl.begin[i] && pl.j[k - 1] >= end) --k;
      tail[i] = k;
      pl.cross_off[i] = slots - k;  // modulo 2^32: k + cross_off[i] is the slot
      slots += pl.begin[i + 1] - k;
      for (std::uint32_t q = k; q < pl.begin[i + 1]; ++q) pl.cross_begin[pl.j[q] + 1] += 1;
    }
    pl.chunk_reach.push_back(reach);
  }
  pl.deferred.assign(slots, DeferredForce{});
  for (std::size_t i = 0; i < n; ++i) pl.cross_begin[i + 1] += pl.cross_begin[i];
  std::vector<std::uint32_t> fill(pl.cross_begin.begin(), pl.cross_begin.end() - 1);
  BigVector<std::uint32_t> cross(pl.cross_begin[n]);
  for (std::uint32_t i = 0; i < nu; ++i)
    for (std::uint32_t k = tail[i]; k < pl.begin[i + 1]; ++k)
      cross[fill[pl.j[k]]++] = k + pl.cross_off[i];
  pl.cross_slot.swap(cross);
}

void plan_thread_shares(State& s, int threads, bool measured) {
  PairList& pl = s.pairs;
  const auto n = static_cast<std::uint32_t>(pl.begin.empty() ? 0 : pl.begin.size() - 1);
  const std::uint32_t nchunk = (n + pl.chunk - 1) / pl.chunk;
  const WallList& wl = s.walls;
  const bool walls = wl.begin.size() == pl.begin.size();
  const auto tu = static_cast<std::uint32_t>(std::max(1, threads));
  ShareTiming& st = s.share_timing;
  // Each chunk's cost: the time the threads took on it per fused pass (ShareTiming), an
  // exponential mean over the periods between rebuilds (one noisy period, a core slowed by a
  // neighbour, moves it by a third of its error). A rebuild moves few particles from one chunk
  // to another (the order is by cell, as before; only those collected and inserted since shift
  // it), so chunk c's time is taken for the new chunk c. Without timings (the first plan, another
  // chunk count, not `measured`): the work counted, pairs, wall candidates and
  // particles.
  const bool timed = measured && tu > 1 && st.passes > 0 && st.chunk_busy.size() == nchunk &&
                     st.cost.size() == nchunk;
  if (timed) {
    constexpr double k_gain = 1.0 / 3.0;
    const double per_pass = 1.0 / static_cast<double>(st.passes);
    for (std::uint32_t c = 0; c < nchunk; ++c)
      st.cost[c] += k_gain * (st.chunk_busy[c] * per_pass - st.cost[c]);
  } else if (st.cost.size() != nchunk || !measured) {
    st.cost.assign(nchunk, 0.0);
  }
  bool have_cost = measured && tu > 1;
  for (std::uint32_t c = 0; c < nchunk && have_cost; ++c) have_cost = st.cost[c] > 0.0;
  std::vector<double> before(nchunk + 1, 0.0);  // cost of the chunks before chunk c
  for (std::uint32_t c = 0; c < nchunk; ++c) {
    double w = st.cost[c];
    if (!have_cost) {
      const std::uint32_t i0 = c * pl.chunk, i1 = std::min(n, i0 + pl.chunk);
      w = static_cast<double>(pl.begin[i1] - pl.begin[i0]) +
          (walls ? static_cast<double>(wl.begin[i1] - wl.begin[i0]) : 0.0) + (i1 - i0);
    }
    before[c + 1] = before[c] + w;
  }
  const double total = before[nchunk];
  pl.thread_chunks.assign(tu + 1, nchunk);
  pl.thread_chunks[0] = 0;
  std::uint32_t c = 0;
  for (std::uint32_t t = 1; t < tu; ++t) {
    const double target = total * t / tu;
    while (c < nchunk && before[c + 1] <= target) ++c;
    // The boundary nearer the target of the two around it.
    if (c < nchunk && target - before[c] > before[c + 1] - target) ++c;
    pl.thread_chunks[t] = c;
  }
  st.chunk_busy.assign(nchunk, 0.0);
  st.passes = 0;
}

ParticleShare thread_share(const State& s, int t, int threads) {
  const PairList& pl = s.pairs;
  const auto n = static_cast<std::uint32_t>(s.p.size());
  const auto n_listed = static_cast<std::uint32_t>(pl.begin.empty() ? 0 : pl.begin.size() - 1);
  const std::uint32_t nchunk = (n_listed + pl.chunk - 1) / pl.chunk;
  const auto tu = static_cast<std::uint32_t>(threads), ti = static_cast<std::uint32_t>(t);
  std::uint32_t c0 = 0, c1 = 0;
  if (pl.thread_chunks.size() == tu + 1) {
    c0 = pl.thread_chunks[ti];
    c1 = pl.thread_chunks[ti + 1];
  } else {
    c0 = nchunk * ti / tu;
    c1 = nchunk * (ti + 1) / tu;
  }
  const std::uint32_t first = std::min(n_listed, c0 * pl.chunk);
  const std::uint32_t last = ti + 1 == tu ? n : std::min(n_listed, c1 * pl.chunk);
  return {first, std::max(first, last)};
}

void add_deferred_forces(State& s) {
  Particles& p = s.p;
  const PairList& pl = s.pairs;
  const long n = static_cast<long>(p.size());
#pragma omp parallel for schedule(static) if (n > k_parallel_min)
  for (long i = 0; i < n; ++i) {
    if (pl.cross_begin[i] == pl.cross_begin[i + 1]) continue;
    Vec3 f = p.force[i], t = p.torque[i];
    add_deferred_of(pl, static_cast<std::size_t>(i), f, t, p.roll_load[i]);
    p.force[i] = f;
    p.torque[i] = t;
  }
}

}  // namespace pdem
