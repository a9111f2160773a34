// SPDX-License-Identifier: Apache-2.0
#include "core/step.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "core/neighbour.hpp"
#include "core/pair_forces.hpp"
#include "core/wall_contacts.hpp"
#include "physics/contact_law.hpp"
#include "physics/rolling.hpp"
#include "scene/insertion.hpp"

// The drift pass eight particles at a time in AVX-512 where GCC can target it per function.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define PDEM_DRIFT_V4 1
#include <immintrin.h>

#include <cstring>
#else
#define PDEM_DRIFT_V4 0
#endif

namespace pdem {
namespace {

struct PhaseTimer {
  State& s;
  Phase ph;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  PhaseTimer(State& st, Phase p) : s(st), ph(p) {}
  ~PhaseTimer() {
    s.phase_seconds[ph] +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

// The scalar wall stage: gravity and every wall contact, or (meshes_only) only the mesh contacts,
// added to what the block stage (wall_forces_blocks) left for the other walls. A particle's mesh
// candidates come after its other walls', so both give the same order of summation.
template <NormalModel NM, RollingModel RM>
void wall_forces_impl(const Model& m, State& s, bool meshes_only) {
  Particles& p = s.p;
  WallList& wl = s.walls;
  const long n = static_cast<long>(p.size());
  const double dt = m.dt;
  const std::uint32_t mesh0 = m.mesh_first(0);
  const double gap = max_attached_gap(m, 0.0) > 0.0 ? m.skin : 0.0;  // JKR keeps attached pairs
  Vec3* record = nullptr;                                            // State::mesh_contact_force
  if (m.record_mesh_forces) {
    s.mesh_contact_force.resize(wl.elem.size());
    record = s.mesh_contact_force.data();
  }
#pragma omp parallel if (n > k_parallel_min)
  {
    std::vector<std::uint32_t> tris;
    std::vector<WallHit> hits;
    std::vector<std::uint8_t> use;
    // Dynamic: wall contacts cluster (the particles are sorted by cell, so a floor or the rolls'
    // contacts sit in one part of the array); each particle's sum is its own, so any schedule
    // gives the same bits.
#pragma omp for schedule(dynamic, 256)
    for (long i = 0; i < n; ++i) {
      std::uint32_t k = wl.begin[i];
      const std::uint32_t end = wl.begin[i + 1];
      if (meshes_only) {
        if (k == end || wl.elem[end - 1] < mesh0 || (p.flags[i] & k_removed)) continue;
        while (wl.elem[k] < mesh0) ++k;
      } else if (p.flags[i] & k_removed) {
        p.force[i] = Vec3{};
        p.torque[i] = Vec3{};
        if constexpr (RM == RollingModel::constant_torque) {
          p.roll_load[i] = 0.0;
          p.roll_spin[i] = Vec3{};
        }
        continue;
      }
      // Velocities predicted at the force's time for the dashpots.
      const Vec3 v_pred = p.vel_pred[i];
      const Vec3 w_pred = p.omega_pred[i];
      Vec3 f = meshes_only ? p.force[i] : m.gravity * p.mass[i];
      Vec3 t = meshes_only ? p.torque[i] : Vec3{};
      double rl = meshes_only ? p.roll_load[i] : 0.0;
      Vec3 spin = meshes_only ? p.roll_spin[i] : Vec3{};
      const double ri = p.radius[i];
      auto apply = [&](const WallHit& hit, const WallCommon& common, std::uint32_t kc) {
        ContactHistory& h = wl.history[kc];
        const double overlap = ri - hit.dist;
        if (overlap < 0.0 && !(k_holds_apart<NM> && h.active())) {
          if (h.flags != 0) clear_memory(wl, kc);  // (a history without flags is zero already)
          wl.held[kc] = Held::no;
          if (record) record[kc] = Vec3{};
          return;
        }
        ContactGeometry g;
        g.n = hit.n;
        g.overlap = overlap;
        g.area_sq = linear_cohesion::wall_lens_sq(ri, hit.dist);
        g.lever_i = clamp0(hit.dist);
        g.r_eff = ri;
        g.m_eff = p.mass[i];
        g.inertia_i = p.inertia[i];
        g.omega_i = p.omega[i];
        g.omega_j = hit.omega;
        const lane::V3<double> nw = lane::of(g.n), v_wall = lane::of(hit.velocity);
        g.v_contact = lane::vec3(
            lane::wall_slip(lane::of(p.vel[i]), lane::of(p.omega[i]), g.lever_i, nw, v_wall));
        g.v_damp =
            lane::vec3(lane::wall_slip(lane::of(v_pred), lane::of(w_pred), g.lever_i, nw, v_wall));
        PairParams pp = m.pair(p.material[i], common.material);
        if (common.frictionless) pp.mu_s = pp.mu_r = 0.0;
        Vec3 none;
        Vec3& roll = RM == RollingModel::epsd ? wl.roll[kc] : none;
        const ContactResult r = contact_law<NM, RM>(g, pp, h, roll, dt);
        wl.held[kc] = h.flags != 0 ? Held::yes : Held::no;
        if (record) record[kc] = r.force_i;
        f += r.force_i;
        t += r.torque_i;
        if constexpr (RM == RollingModel::constant_torque) {
          rl += r.roll_i;
          spin += hit.omega * r.roll_i;
        }
      };
      while (k < end) {
        const std::uint32_t e = wl.elem[k];
        if (e < mesh0) {
          WallCommon common;
          const WallHit hit = element_hit(m, e, p.pos[i], s.time, common);
          apply(hit, common, k);
          ++k;
          continue;
        }
        // All candidate triangles of one mesh together, so shared edges and vertices count once.
        const std::size_t mk = mesh_of(m, e);
        const std::uint32_t first = m.mesh_first(mk), last = m.mesh_first(mk + 1);
        std::uint32_t k2 = k;
        while (k2 < end && wl.elem[k2] < last) ++k2;
        const std::size_t cnt = k2 - k;
        tris.resize(cnt);
        hits.resize(cnt);
        use.resize(cnt);
        for (std::size_t q = 0; q < cnt; ++q) tris[q] = wl.elem[k + q] - first;
        const MeshWall& mesh = m.meshes[mk];
        mesh_hits(mesh, s.mesh_vertices[mk], s.time, p.pos[i], ri + gap, tris, hits, use);
        for (std::size_t q = 0; q < cnt; ++q) {
          if (use[q]) {
            apply(hits[q], mesh.common, k + static_cast<std::uint32_t>(q));
          } else {
            clear_memory(wl, k + q);
            if (record) record[k + q] = Vec3{};
          }
        }
        k = k2;
      }
      p.force[i] = f;
      p.torque[i] = t;
      if constexpr (RM == RollingModel::constant_torque) {
        p.roll_load[i] = rl;
        p.roll_spin[i] = spin;
      }
    }
  }
}

// The wall stage after a first pass that did the analytic walls of the particles within their
// wall shares (State::walls_fused): theirs for the particles past them (few; the indices as a
// rebuild left them), then every particle's mesh contacts, as wall_forces() adds them.
void wall_forces_after_fused(const Model& m, State& s) {
  std::unique_ptr<WallStream> walls = make_wall_stream(m, s, s.time);
  for (const auto& v : s.scratch_past_walls)
    for (const std::uint32_t i : v)
      if (!(s.p.flags[i] & k_removed)) walls->add(i);
  walls->finish();
  if (m.meshes.empty()) return;
  with_contact_models(m.normal, m.rolling, [&]<NormalModel NM, RollingModel RM>() {
    wall_forces_impl<NM, RM>(m, s, true);
  });
}

}  // namespace

void wall_forces(const Model& m, State& s, PairKernel kernel) {
  with_contact_models(m.normal, m.rolling, [&]<NormalModel NM, RollingModel RM>() {
    if (s.walls.held.size() != s.walls.history.size()) mark_held(s.walls.history, s.walls.held);
    if (kernel == PairKernel::scalar) return wall_forces_impl<NM, RM>(m, s, false);
    wall_forces_blocks(m, s, kernel);
    if (!m.meshes.empty()) wall_forces_impl<NM, RM>(m, s, true);
  });
}

namespace {

// Wall forces (with gravity) set each particle's force and torque (the first pass may have
// done most of them: State::walls_fused).
void compute_walls(const Model& m, State& s) {
  {
    PhaseTimer pt(s, k_wall_forces);
    if (s.walls_fused) {
      wall_forces_after_fused(m, s);
      s.walls_in_first_pass += 1;
    } else {
      wall_forces(m, s);
    }
    s.forces_preset = false;
    s.walls_fused = false;
  }
}

// The walls, then the pairs add theirs (core/state.hpp, PairList: chunk by chunk); the pairs
// crossing chunks add their j shares later (add_deferred_forces() or the next first pass).
void compute_contacts(const Model& m, State& s) {
  compute_walls(m, s);
  PhaseTimer pt(s, k_pair_forces);
  pair_forces(m, s);
}

void evaluate_forces(const Model& m, State& s) {
  compute_contacts(m, s);
  PhaseTimer pt(s, k_gather);
  add_deferred_forces(s);
}

// Particle i's constant-torque rolling resistance (the limits its contacts left in roll_load)
// added to its finished torque t, for the kicks that take its spin over `span` from now
// (physics/rolling.hpp); the limits are then used up.
inline void add_rolling(Particles& p, std::size_t i, double roll, Vec3& t, double span) {
  if (!(roll > 0.0)) return;
  t +=
      rolling_resistance(p.omega[i], t, roll, p.roll_spin[i], p.inertia[i], p.inv_inertia[i], span);
  p.roll_load[i] = 0.0;
  p.roll_spin[i] = Vec3{};
}

// In one pass over the particles: their deferred pair shares and the second half-kick with the
// finished force; the torque kept for the next first half includes the rolling resistance over
// both halves.
void second_half_kick(const Model& m, State& s) {
  Particles& p = s.p;
  const PairList& pl = s.pairs;
  const double h = 0.5 * m.dt;
  const long n = static_cast<long>(p.size());
#pragma omp parallel if (n > k_parallel_min)
  {
    const ParticleShare share = thread_share(s, omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t i = share.first; i < share.last; ++i) {
      Vec3 f = p.force[i], t = p.torque[i];
      double roll = p.roll_load[i];
      const bool cross = pl.cross_begin[i] != pl.cross_begin[i + 1];
      if (cross) {
        add_deferred_of(pl, i, f, t, roll);
        p.force[i] = f;
      }
      if (cross || roll > 0.0) {
        add_rolling(p, i, roll, t, m.dt);
        p.torque[i] = t;
      }
      p.vel[i] += f * (h * p.inv_mass[i]);
      p.omega[i] += t * (h * p.inv_inertia[i]);
    }
  }
  s.kick_pending = false;
}

// The forces, then the deferred shares and the second half-kick, or (defer) leave those to the
// next step's first pass (State::kick_pending).
void evaluate_forces_and_kick(const Model& m, State& s, bool defer) {
  compute_contacts(m, s);
  if (defer) {
    s.kick_pending = true;
    return;
  }
  PhaseTimer pt(s, k_gather);
  second_half_kick(m, s);
}

// The same prediction alone (before the first force evaluation).
void predict(const Model& m, State& s) {
  Particles& p = s.p;
  const double h = 0.5 * m.dt;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vel_pred[i] = p.vel[i] + p.force[i] * (h * p.inv_mass[i]);
    p.omega_pred[i] = p.omega[i] + p.torque[i] * (h * p.inv_inertia[i]);
  }
}

// Moves pos by v over one step, wrapped on periodic axes; what takes the particle there: 0
// none, 1 out of the domain, 2 + k sink k.
inline std::uint32_t drift_one(const Model& m, Vec3& pos, const Vec3& v) {
  Vec3 x = pos + v * m.dt;
  bool out = false;
  for (int a = 0; a < 3; ++a) {
    if (m.periodic[a]) {
      const double len = m.period(a);
      if (x[a] < m.domain_min[a])
        x[a] += len;
      else if (x[a] >= m.domain_max[a])
        x[a] -= len;
    } else if (x[a] < m.domain_min[a] || x[a] > m.domain_max[a]) {
      out = true;
    }
  }
  pos = x;
  if (out) return 1u;
  const int k = find_sink(m.sink_index, x);
  return k >= 0 ? 2u + static_cast<std::uint32_t>(k) : 0u;
}

// The particles kick_drift_sense() found taken (scratch_order nonzero), in id order: counted as
// lost or recorded by their sink, then flagged removed and stopped.
void take_sensed(const Model& m, State& s) {
  Particles& p = s.p;
  const auto& where = s.scratch_order;
  std::vector<std::uint32_t> taken;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (where[i]) taken.push_back(static_cast<std::uint32_t>(i));
  std::sort(taken.begin(), taken.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  const double t = s.time + m.dt;
  for (auto i : taken) {
    if (where[i] == 1) {
      s.balance.lost += 1;
      s.balance.lost_kg += p.mass[i];
    } else {
      SinkState& ss = s.sinks[where[i] - 2];
      ss.count += 1;
      ss.kg += p.mass[i];
      ss.records.push_back(
          {t, p.id[i], p.size_class[i], 2.0 * p.radius[i], p.mass[i], p.pos[i], p.flags[i]});
    }
    remove_particle(s, i);
  }
}

#if PDEM_DRIFT_V4
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v4")

// What the drift pass needs besides the particles.
struct DriftPass {
  bool pending, test;
  bool walls;  // the analytic walls follow in the same pass (FirstPass::fuse)
  Vec3 carried;
  std::uint32_t* where;
  const double *lim, *lim_w;
  bool rolling;  // constant-torque rolling resistance to add (add_rolling), over `span`
  double span;
};

// Eight particles' Vec3s, 24 doubles, as three vectors: x y z x y z x y | z x y z x y z x |
// y z x y z x y z. Lane l of vector k holds axis (8k + l) % 3.
inline int axis_of(int k, int l) {
  return (8 * k + l) % 3;
}

// Three such vectors to one per axis (8 x, 8 y, 8 z).
inline void to_columns(__m512d a, __m512d b, __m512d c, __m512d& x, __m512d& y, __m512d& z) {
  const __m512i ix0 = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0);
  const __m512i ix1 = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13);
  const __m512i iy0 = _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0);
  const __m512i iy1 = _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14);
  const __m512i iz0 = _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0);
  const __m512i iz1 = _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15);
  x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, ix0, b), ix1, c);
  y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, iy0, b), iy1, c);
  z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, iz0, b), iz1, c);
}

// Software prefetch of what only the first pass reads, in particle order: the masses and
// inertias, the rebuild positions and skin shares, the flags, and (the walls in the pass) each
// particle's wall candidates and their memory. Like the pair list's (core/pair_block_kernel.inc,
// PairListPrefetch), these streams are more than the hardware prefetchers follow beside the
// pair loop's; at(i), once per eight particles, asks for particles i + 64 .. + 7 (settled bed,
// 4e5, 1 thread: step x1.00-1.05 in quiet pairs, 1e4 x1.00; changes no result).
class FirstPassPrefetch {
 public:
  FirstPassPrefetch(const State& s, const DriftPass& d)
      : p_(s.p), wl_(s.walls), d_(d), last_(s.p.size() - std::min<std::size_t>(s.p.size(), 72)) {}

  __attribute__((always_inline)) void at(std::size_t i) const {
    if (i >= last_) return;  // (nothing past the arrays)
    const std::size_t a = i + 64;
    __builtin_prefetch(p_.mass.data() + a, 0, 3);
    __builtin_prefetch(p_.inv_mass.data() + a, 0, 3);
    __builtin_prefetch(p_.inv_inertia.data() + a, 0, 3);
    __builtin_prefetch(p_.flags.data() + a, 0, 3);
    if (d_.test) {
      __builtin_prefetch(d_.lim + a, 0, 3);
      __builtin_prefetch(d_.lim_w + a, 0, 3);
    }
    __builtin_prefetch(d_.where + a, 1, 3);
    const char* x0 = reinterpret_cast<const char*>(p_.pos_at_rebuild.data() + a);
    for (int q = 0; q < 3; ++q) __builtin_prefetch(x0 + 64 * q, 0, 3);
    if (d_.walls) {
      __builtin_prefetch(wl_.begin.data() + a + 8, 0, 3);
      const std::uint32_t w0 = wl_.begin[a], w1 = wl_.begin[a + 8];
      __builtin_prefetch(wl_.elem.data() + w0, 0, 3);
      __builtin_prefetch(wl_.held.data() + w0, 0, 3);
      const char* h1 = reinterpret_cast<const char*>(wl_.history.data() + w1);
      for (const char* c = reinterpret_cast<const char*>(wl_.history.data() + w0); c < h1; c += 64)
        __builtin_prefetch(c, 1, 3);
    }
  }

 private:
  const Particles& p_;
  const WallList& wl_;
  const DriftPass& d_;
  std::size_t last_;  // from this i on, particles i + 64 .. + 7 run past the arrays: none
};

// kick_drift_sense()'s loop for particles [first, last): blocks of eight without removed
// particles in vectors, the same operations in the same order as `one` (the scalar body, which
// takes the rest), so the same bits.
template <class One>
void kick_drift_v4(const Model& m, State& s, const DriftPass& d, std::size_t first,
                   std::size_t last, std::vector<std::uint32_t>& past,
                   std::vector<std::uint32_t>& past_w, int& any, int& moved, double& d2max,
                   One&& one) {
  Particles& p = s.p;
  const PairList& pl = s.pairs;
  const SinkIndex& ix = m.sink_index;
  const bool sinks = !ix.bins.empty();
  const __m512d h = _mm512_set1_pd(0.5 * m.dt), dt = _mm512_set1_pd(m.dt);
  const __m512d z_top = _mm512_set1_pd(ix.z_top);
  __m512d lo[3], hi[3], len[3], half[3], mlen[3], mhalf[3], c_ax[3];
  __mmask8 per[3] = {0, 0, 0}, zl[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    alignas(64) double vlo[8], vhi[8], vlen[8];
    for (int l = 0; l < 8; ++l) {
      const int a = axis_of(k, l);
      vlo[l] = m.domain_min[a];
      vhi[l] = m.domain_max[a];
      vlen[l] = m.period(a);
      if (m.periodic[static_cast<std::size_t>(a)]) per[k] |= static_cast<__mmask8>(1u << l);
      if (a == 2) zl[k] |= static_cast<__mmask8>(1u << l);
    }
    lo[k] = _mm512_load_pd(vlo);
    hi[k] = _mm512_load_pd(vhi);
    len[k] = _mm512_load_pd(vlen);
    half[k] = _mm512_mul_pd(_mm512_set1_pd(0.5), len[k]);
    mlen[k] = _mm512_sub_pd(_mm512_setzero_pd(), len[k]);
    mhalf[k] = _mm512_mul_pd(_mm512_set1_pd(-0.5), len[k]);
  }
  c_ax[0] = _mm512_set1_pd(d.carried.x);
  c_ax[1] = _mm512_set1_pd(d.carried.y);
  c_ax[2] = _mm512_set1_pd(d.carried.z);
  // Each particle's factor on its three components.
  const __m512i e0 = _mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2);
  const __m512i e1 = _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5);
  const __m512i e2 = _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7);
  const __m512i ek[3] = {e0, e1, e2};
  __m512d grav[3];
  for (int k = 0; k < 3; ++k) {
    alignas(64) double g[8];
    for (int l = 0; l < 8; ++l) g[l] = m.gravity[axis_of(k, l)];
    grav[k] = _mm512_load_pd(g);
  }
  __m512d vmax = _mm512_set1_pd(d2max);
  const FirstPassPrefetch ahead(s, d);
  std::size_t i = first;
  for (; i + 8 <= last; i += 8) {
    std::uint64_t fl;
    std::memcpy(&fl, p.flags.data() + i, 8);
    if (fl & (0x0101010101010101ull * k_removed)) {  // a removed particle: one by one
      for (std::size_t q = i; q < i + 8; ++q) one(q);
      continue;
    }
    if (d.pending) {  // the shares the pairs crossing chunks left
      const __m256i c0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&pl.cross_begin[i]));
      const __m256i c1 =
          _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&pl.cross_begin[i + 1]));
      unsigned cm = _mm256_cmpneq_epu32_mask(c0, c1);
      while (cm) {
        const std::size_t q = i + static_cast<std::size_t>(__builtin_ctz(cm));
        cm &= cm - 1;
        Vec3 f = p.force[q], tq = p.torque[q];
        add_deferred_of(pl, q, f, tq, p.roll_load[q]);
        p.force[q] = f;
        p.torque[q] = tq;
      }
    }
    if (d.rolling) {  // the rolling resistance, one by one (add_rolling)
      for (std::size_t q = i; q < i + 8; ++q) {
        const double roll = p.roll_load[q];
        if (roll > 0.0) {
          Vec3 tq = p.torque[q];
          add_rolling(p, q, roll, tq, d.span);
          p.torque[q] = tq;
        }
      }
    }
    ahead.at(i);
    double* fp = &p.force[i].x;
    double* tp = &p.torque[i].x;
    double* vp = &p.vel[i].x;
    double* wp = &p.omega[i].x;
    double* vpp = &p.vel_pred[i].x;
    double* wpp = &p.omega_pred[i].x;
    double* xp = &p.pos[i].x;
    const double* x0p = &p.pos_at_rebuild[i].x;
    const __m512d mass = _mm512_loadu_pd(&p.mass[i]);
    const __m512d sm = _mm512_mul_pd(h, _mm512_loadu_pd(&p.inv_mass[i]));
    const __m512d si = _mm512_mul_pd(h, _mm512_loadu_pd(&p.inv_inertia[i]));
    const __m512d smk[3] = {_mm512_permutex2var_pd(sm, e0, sm), _mm512_permutex2var_pd(sm, e1, sm),
                            _mm512_permutex2var_pd(sm, e2, sm)};
    const __m512d sik[3] = {_mm512_permutex2var_pd(si, e0, si), _mm512_permutex2var_pd(si, e1, si),
                            _mm512_permutex2var_pd(si, e2, si)};
    __m512d x[3];
    unsigned out24 = 0, sink24 = 0;
    for (int k = 0; k < 3; ++k) {
      const __m512d dv = _mm512_mul_pd(_mm512_loadu_pd(fp + 8 * k), smk[k]);
      const __m512d dw = _mm512_mul_pd(_mm512_loadu_pd(tp + 8 * k), sik[k]);
      // Used: gravity and no torque, the wall stage's starting values (State::forces_preset).
      _mm512_storeu_pd(fp + 8 * k,
                       _mm512_mul_pd(grav[k], _mm512_permutex2var_pd(mass, ek[k], mass)));
      _mm512_storeu_pd(tp + 8 * k, _mm512_setzero_pd());
      __m512d v = _mm512_loadu_pd(vp + 8 * k), w = _mm512_loadu_pd(wp + 8 * k);
      if (d.pending) {
        v = _mm512_add_pd(v, dv);
        w = _mm512_add_pd(w, dw);
      }
      v = _mm512_add_pd(v, dv);
      w = _mm512_add_pd(w, dw);
      _mm512_storeu_pd(vp + 8 * k, v);
      _mm512_storeu_pd(wp + 8 * k, w);
      _mm512_storeu_pd(vpp + 8 * k, _mm512_add_pd(v, dv));
      _mm512_storeu_pd(wpp + 8 * k, _mm512_add_pd(w, dw));
      // The drift, wrapped on periodic axes (x < min first, else x >= max), out of the domain on
      // the others.
      __m512d xk = _mm512_add_pd(_mm512_loadu_pd(xp + 8 * k), _mm512_mul_pd(v, dt));
      const __mmask8 below = _mm512_mask_cmp_pd_mask(per[k], xk, lo[k], _CMP_LT_OQ);
      const __mmask8 above =
          _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(per[k] & ~below), xk, hi[k], _CMP_GE_OQ);
      xk = _mm512_mask_add_pd(xk, below, xk, len[k]);
      xk = _mm512_mask_sub_pd(xk, above, xk, len[k]);
      const auto np = static_cast<__mmask8>(~per[k]);
      const __mmask8 out = _mm512_mask_cmp_pd_mask(np, xk, lo[k], _CMP_LT_OQ) |
                           _mm512_mask_cmp_pd_mask(np, xk, hi[k], _CMP_GT_OQ);
      out24 |= static_cast<unsigned>(out) << (8 * k);
      // A sink may hold it unless its z is above every sink's top.
      if (sinks)
        sink24 |= static_cast<unsigned>(_mm512_mask_cmp_pd_mask(zl[k], xk, z_top, _CMP_NGT_UQ))
                  << (8 * k);
      _mm512_storeu_pd(xp + 8 * k, xk);
      x[k] = xk;
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(d.where + i), _mm256_setzero_si256());
    const unsigned out8 = _pext_u32(out24 | (out24 >> 1) | (out24 >> 2), 0x249249u);
    unsigned look = out8 | _pext_u32(sink24, 0x924924u);
    while (look) {
      const int l = __builtin_ctz(look);
      look &= look - 1;
      const std::size_t q = i + static_cast<std::size_t>(l);
      std::uint32_t wq = 1u;
      if (!((out8 >> l) & 1u)) {
        const int ks = find_sink(ix, p.pos[q]);
        wq = ks >= 0 ? 2u + static_cast<std::uint32_t>(ks) : 0u;
      }
      d.where[q] = wq;
      any |= wq != 0;
    }
    if (!d.test) continue;
    // The skin test: the move since the rebuild (minimum image on periodic axes), relative to the
    // flow for the pair share, as it is for the wall share.
    __m512d dd[3];
    for (int k = 0; k < 3; ++k) {
      __m512d dk = _mm512_sub_pd(x[k], _mm512_loadu_pd(x0p + 8 * k));
      const __mmask8 big = _mm512_mask_cmp_pd_mask(per[k], dk, half[k], _CMP_GT_OQ);
      const __mmask8 small =
          _mm512_mask_cmp_pd_mask(static_cast<__mmask8>(per[k] & ~big), dk, mhalf[k], _CMP_LT_OQ);
      dk = _mm512_mask_add_pd(dk, big, dk, mlen[k]);
      dd[k] = _mm512_mask_add_pd(dk, small, dk, len[k]);
    }
    __m512d dx, dy, dz;
    to_columns(dd[0], dd[1], dd[2], dx, dy, dz);
    const __m512d ex = _mm512_sub_pd(dx, c_ax[0]), ey = _mm512_sub_pd(dy, c_ax[1]),
                  ez = _mm512_sub_pd(dz, c_ax[2]);
    const __m512d ee = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(ex, ex), _mm512_mul_pd(ey, ey)),
                                     _mm512_mul_pd(ez, ez));
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    vmax = _mm512_mask_max_pd(vmax, 0xff, vmax, ee);  // (the unmasked form warns in GCC 12)
    const __m512d lp = _mm512_loadu_pd(d.lim + i), lw = _mm512_loadu_pd(d.lim_w + i);
    const __mmask8 mp = _mm512_cmp_pd_mask(ee, _mm512_mul_pd(lp, lp), _CMP_GT_OQ);
    const __mmask8 mw = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(lw, lw), _CMP_GT_OQ);
    if (mp | mw) {
      moved = 1;
      for (int l = 0; l < 8; ++l) {
        if ((mp >> l) & 1)
          past.push_back(static_cast<std::uint32_t>(i + static_cast<std::size_t>(l)));
        if ((mw >> l) & 1)
          past_w.push_back(static_cast<std::uint32_t>(i + static_cast<std::size_t>(l)));
      }
    }
  }
  alignas(64) double lanes[8];
  _mm512_store_pd(lanes, vmax);
  for (const double e : lanes) d2max = std::max(d2max, e);
  for (; i < last; ++i) one(i);
}

#pragma GCC pop_options
#endif

// In one pass over the particles: the first half-kick, which also predicts the velocities at the
// coming force evaluation's time for the dashpots (half a step on from the half-step velocities
// with the same force); the drift, wrapped on periodic axes; the skin test at the new positions
// (neighbour.hpp; the lists may still hold, lists_hold()). Then the domain and the sinks take the
// particles they hold: lost (left the domain) or collected (centre inside a sink box), recorded in
// id order. True when the neighbour lists must be rebuilt for the particles' moves.
// The first pass's shared setup and its end (FirstPassThread does the particles).
struct FirstPass {
  struct alignas(64) Sums {  // one thread's
    int any = 0, moved = 0;
    double d2max = 0.0;  // the farthest move relative to the flow, squared
  };
  const Model& m;
  State& s;
  Particles& p;
  double h;
  std::uint32_t* where;  // 0: stays, 1: lost, 2 + k: sink k
  bool test;             // the particles have shares (those inserted since the rebuild none)
  const double *lim, *lim_w;
  bool pending;  // the last step's deferred shares and second half-kick come first
  const PairList& pl;
  Vec3 carried;
  bool per;
  bool fuse;  // the analytic walls in this pass (below)
#if PDEM_DRIFT_V4
  bool drift_v4;
#endif
  std::vector<Sums> sums;

  FirstPass(const Model& model, State& state)
      : m(model), s(state), p(state.p), h(0.5 * model.dt), pl(state.pairs) {
    auto& w = s.scratch_order;
    w.resize(p.size());
    where = w.data();
    test = s.skin_half.size() == p.size() && s.wall_half.size() == p.size();
    lim = s.skin_half.data();
    lim_w = s.wall_half.data();
    pending = s.kick_pending;
    const double t_next = static_cast<double>(s.step + 1) * m.dt;  // s.time after this step
    carried = s.skin_frame_velocity * (t_next - s.rebuild_time);
    per = m.any_periodic();
    const auto nthr = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
    s.scratch_past.resize(nthr);
    s.scratch_past_walls.resize(nthr);
    for (auto& v : s.scratch_past) v.clear();
    for (auto& v : s.scratch_past_walls) v.clear();
    sums.assign(nthr, Sums{});
#if PDEM_DRIFT_V4
    drift_v4 = drift_vector_supported() && m.engine.vector_drift;
#endif
    // The analytic walls in this pass, window by window right after the drift, while the
    // particles' data are in the cache: exact for every particle still within its wall share
    // (its lists hold every element it can touch, rebuilt or not); those past it wait for the
    // wall stage (State::walls_fused). Not on steps that rebuild anyway or without shares.
    const WallList& wl = s.walls;
    fuse = m.engine.fused_walls && test && !s.needs_rebuild && wl.begin.size() == p.size() + 1 &&
           wl.held.size() == wl.history.size();
  }

  // After every particle's pass: the sensed particles taken, and whether the lists must be
  // rebuilt for the particles' moves.
  bool end() {
    int any = 0, moved = 0;
    double d2max = 0.0;
    for (const Sums& t : sums) {
      any |= t.any;
      moved |= t.moved;
      d2max = std::max(d2max, t.d2max);
    }
    s.walls_fused = fuse;
    s.kick_pending = false;
    s.forces_preset = true;
    if (any) take_sensed(m, s);
    if (!test) return true;
    if (!moved) return false;
    if (m.skin_check_local && lists_hold(m, s, carried, std::sqrt(d2max))) {
      s.lists_kept += 1;
      return false;
    }
    return true;
  }
};

// One thread's part of the first pass: the particles of the ranges it is handed (each in
// ascending order, no particle twice), then done().
class FirstPassThread {
 public:
  FirstPassThread(FirstPass& fp, int thread)
      : fp_(fp),
        thread_(static_cast<std::size_t>(thread)),
        past_(fp.s.scratch_past[thread_]),
        past_w_(fp.s.scratch_past_walls[thread_]),
        walls_(fp.fuse ? make_wall_stream(fp.m, fp.s, static_cast<double>(fp.s.step + 1) * fp.m.dt)
                       : nullptr) {}

  void range(std::size_t first, std::size_t last) {
    if (!walls_) {
      drift(first, last);
      return;
    }
    constexpr std::size_t k_window = 512;  // particles (~200 kB of their arrays: within L2)
    std::array<bool, k_window> skip{};
    const Particles& p = fp_.p;
    for (std::size_t w0 = first; w0 < last; w0 += k_window) {
      const std::size_t w1 = std::min<std::size_t>(last, w0 + k_window);
      const std::size_t seen = past_w_.size();
      drift(w0, w1);
      for (std::size_t i = w0; i < w1; ++i)
        skip[i - w0] = fp_.where[i] != 0 || (p.flags[i] & k_removed) != 0;
      for (std::size_t q = seen; q < past_w_.size(); ++q) skip[past_w_[q] - w0] = true;
      walls_->add_range(static_cast<std::uint32_t>(w0), static_cast<std::uint32_t>(w1),
                        skip.data());
    }
  }

  void done() {
    if (walls_) walls_->finish();
    FirstPass::Sums& t = fp_.sums[thread_];
    t.any |= any_;
    t.moved |= moved_;
    t.d2max = std::max(t.d2max, d2max_);
  }

 private:
  void one(std::size_t i) {
    const FirstPass& f = fp_;
    const Model& m = f.m;
    Particles& p = f.p;
    const double h = f.h;
    Vec3 force = p.force[i], t = p.torque[i];
    // (Only the constant torque fills the limits: the other models' stay 0.)
    double roll = m.rolling == RollingModel::constant_torque ? p.roll_load[i] : 0.0;
    if (f.pending && f.pl.cross_begin[i] != f.pl.cross_begin[i + 1])
      add_deferred_of(f.pl, i, force, t, roll);
    // Over both halves after a deferred kick, else (the first step) over the first.
    add_rolling(p, i, roll, t, f.pending ? 2.0 * h : h);
    const Vec3 dv = force * (h * p.inv_mass[i]);
    const Vec3 dw = t * (h * p.inv_inertia[i]);
    // Used: the wall stage's starting values from here on (State::forces_preset).
    p.force[i] = (p.flags[i] & k_removed) ? Vec3{} : m.gravity * p.mass[i];
    p.torque[i] = Vec3{};
    Vec3 v = p.vel[i], w = p.omega[i];
    if (f.pending) v += dv, w += dw;  // the last step's second half
    v += dv;
    w += dw;
    p.vel[i] = v;
    p.omega[i] = w;
    p.vel_pred[i] = v + dv;
    p.omega_pred[i] = w + dw;
    f.where[i] = 0;
    if (!(p.flags[i] & k_removed)) f.where[i] = drift_one(m, p.pos[i], v);
    any_ |= f.where[i] != 0;
    if (f.test) {
      Vec3 d = p.pos[i] - p.pos_at_rebuild[i];
      if (f.per) d = m.min_image(d);
      const double e2 = norm2(d - f.carried);
      d2max_ = std::max(d2max_, e2);
      if (e2 > f.lim[i] * f.lim[i]) {
        moved_ = 1;
        past_.push_back(static_cast<std::uint32_t>(i));
      }
      if (norm2(d) > f.lim_w[i] * f.lim_w[i]) {
        moved_ = 1;
        past_w_.push_back(static_cast<std::uint32_t>(i));
      }
    }
  }

  void drift(std::size_t first, std::size_t last) {
#if PDEM_DRIFT_V4
    if (fp_.drift_v4) {
      const DriftPass dp{fp_.pending,
                         fp_.test,
                         fp_.fuse,
                         fp_.carried,
                         fp_.where,
                         fp_.lim,
                         fp_.lim_w,
                         fp_.m.rolling == RollingModel::constant_torque,
                         fp_.pending ? 2.0 * fp_.h : fp_.h};
      kick_drift_v4(fp_.m, fp_.s, dp, first, last, past_, past_w_, any_, moved_, d2max_,
                    [this](std::size_t i) { one(i); });
      return;
    }
#endif
    for (std::size_t i = first; i < last; ++i) one(i);
  }

  FirstPass& fp_;
  std::size_t thread_;
  std::vector<std::uint32_t>& past_;
  std::vector<std::uint32_t>& past_w_;
  std::unique_ptr<WallStream> walls_;
  int any_ = 0, moved_ = 0;
  double d2max_ = 0.0;
};

bool kick_drift_sense(const Model& m, State& s) {
  FirstPass fp(m, s);
  const long n = static_cast<long>(s.p.size());
#pragma omp parallel if (n > k_parallel_min)
  {
    const int t = omp_get_thread_num();
    const ParticleShare share = thread_share(s, t, omp_get_num_threads());
    FirstPassThread pass(fp, t);
    pass.range(share.first, share.last);
    pass.done();
  }
  return fp.end();
}

// The last step's pair forces (State::pairs_pending) and this step's first pass in one: each
// thread hands the first pass its particles as their rows finish (RowsDone), all but those that
// rows of the threads before it name (up to the reach of the chunks before its share: their
// forces are not whole until those threads are done), which follow after the pair phase.
bool pairs_and_first_pass(const Model& m, State& s) {
  FirstPass fp(m, s);
  class Hand final : public RowsDone {
   public:
    Hand(FirstPass& fp, State& s) : fp_(fp), s_(s), timing_(s.share_timing) {
      threads_.resize(std::max<std::size_t>(1, fp.sums.size()));
      wait_.resize(threads_.size());
      stamp_.resize(threads_.size());
      busy_.assign(threads_.size(), 0.0);
      rest_.assign(threads_.size(), 0.0);
    }
    void begin(int t, int threads) override {
      const auto ut = static_cast<std::size_t>(t);
      const ParticleShare share = thread_share(s_, t, threads);
      const PairList& pl = s_.pairs;
      std::uint32_t from = share.first;
      if (share.first > 0 && share.first % pl.chunk == 0) {
        const std::size_t c = share.first / pl.chunk - 1;
        if (c < pl.chunk_reach.size()) from = std::max(from, pl.chunk_reach[c]);
      } else if (share.first > 0) {
        from = share.last;  // (not at a chunk boundary: none handed early)
      }
      wait_[ut] = {share.first, std::min(from, share.last), share.last};
      threads_[ut].emplace(fp_, t);
      stamp_[ut] = Clock::now();
    }
    void rows(int t, std::uint32_t first, std::uint32_t last) override {
      const auto ut = static_cast<std::size_t>(t);
      const std::uint32_t lo = std::max(first, wait_[ut].from);
      if (lo < last) threads_[ut]->range(lo, last);
      // The window's rows (since the last lap) and its particles' first pass, to its chunk.
      const Clock::time_point now = Clock::now();
      const double dt = std::chrono::duration<double>(now - stamp_[ut]).count();
      stamp_[ut] = now;
      busy_[ut] += dt;
      std::vector<double>& chunks = timing_.chunk_busy;
      if (!chunks.empty())
        chunks[std::min<std::size_t>(first / s_.pairs.chunk, chunks.size() - 1)] += dt;
    }
    // After the pair phase: the particles that waited, and the ones past the listed rows
    // (inserted since the rebuild, which have none).
    void rest(int t) {
      const auto ut = static_cast<std::size_t>(t);
      if (!threads_[ut]) return;
      stamp_[ut] = Clock::now();
      threads_[ut]->range(wait_[ut].first, wait_[ut].from);
      const auto n_listed = static_cast<std::uint32_t>(s_.pairs.begin.size() - 1);
      const std::uint32_t tail = std::max(wait_[ut].from, n_listed);
      if (tail < wait_[ut].last) threads_[ut]->range(tail, wait_[ut].last);
      threads_[ut]->done();
      threads_[ut].reset();
      // (Not to the chunks: this part runs after every thread's rows, so the rows alone are
      // what the shares must divide evenly.)
      rest_[ut] = std::chrono::duration<double>(Clock::now() - stamp_[ut]).count();
    }
    // The pass's timings to State::share_timing (plan_thread_shares()).
    void book() {
      ShareTiming& st = timing_;
      st.passes += 1;
      const std::size_t nt = busy_.size();
      if (st.busy_total.size() != nt) st.busy_total.assign(nt, 0.0);
      double slowest = 0.0, slowest_rest = 0.0;  // each part ends when its slowest thread does
      for (std::size_t t = 0; t < nt; ++t) {
        st.busy_total[t] += busy_[t] + rest_[t];
        slowest = std::max(slowest, busy_[t]);
        slowest_rest = std::max(slowest_rest, rest_[t]);
      }
      st.slowest_total += slowest + slowest_rest;
    }

   private:
    using Clock = std::chrono::steady_clock;
    struct Wait {
      std::uint32_t first, from, last;
    };
    FirstPass& fp_;
    const State& s_;
    ShareTiming& timing_;  // (each thread writes its own chunks' entries)
    std::vector<std::optional<FirstPassThread>> threads_;
    std::vector<Wait> wait_;
    std::vector<Clock::time_point> stamp_;
    std::vector<double> busy_, rest_;  // s, each thread's rows and its part after them
  } hand(fp, s);
  pair_forces(m, s, PairKernel::block, nullptr, &hand);
  s.pairs_pending = false;
  s.pairs_in_first_pass += 1;
  const long n = static_cast<long>(s.p.size());
#pragma omp parallel if (n > k_parallel_min)
  hand.rest(omp_get_thread_num());
  hand.book();
  return fp.end();
}

}  // namespace

std::uint32_t add_particle(const Model& model, State& s, const ParticleInit& in) {
  Particles& p = s.p;
  const std::size_t k = p.size();
  p.resize(k + 1);
  const Material& mat = model.materials[in.material];
  const double mass = 4.0 / 3.0 * jkr::k_pi * in.radius * in.radius * in.radius * mat.density;
  p.id[k] = s.next_id++;
  p.material[k] = in.material;
  p.flags[k] = in.fixed ? k_fixed : 0;
  p.size_class[k] = in.size_class;
  p.radius[k] = in.radius;
  p.mass[k] = mass;
  p.inertia[k] = 0.4 * mass * in.radius * in.radius;
  p.inv_mass[k] = in.fixed ? 0.0 : 1.0 / mass;
  p.inv_inertia[k] = in.fixed ? 0.0 : 1.0 / p.inertia[k];
  p.pos[k] = in.pos;
  p.vel[k] = in.vel;
  p.omega[k] = in.omega;
  p.force[k] = Vec3{};
  p.torque[k] = Vec3{};
  p.roll_load[k] = 0.0;
  p.roll_spin[k] = Vec3{};
  p.pos_at_rebuild[k] = in.pos;
  s.balance.inserted += 1;
  s.balance.inserted_kg += mass;
  s.needs_rebuild = true;
  return p.id[k];
}

void initialize(const Model& m, State& s) {
  start_factories(m, s);
  if (s.sinks.size() != m.sinks.size()) s.sinks.assign(m.sinks.size(), SinkState{});
  pose_meshes(m, s);
  run_factories(m, s);
  {
    PhaseTimer pt(s, k_rebuild);
    rebuild_neighbours(m, s);
  }
  predict(m, s);
  evaluate_forces(m, s);
}

void step(const Model& m, State& s, bool defer_kick) {
  bool moved = false;
  if (s.pairs_pending) {
    PhaseTimer pt(s, k_pair_forces);
    moved = pairs_and_first_pass(m, s);
  } else {
    PhaseTimer pt(s, k_integrate);
    moved = kick_drift_sense(m, s);
  }
  s.step += 1;
  s.time = static_cast<double>(s.step) * m.dt;
  pose_meshes(m, s);
  {
    PhaseTimer pt(s, k_rebuild);
    if (s.needs_rebuild || moved || lists_outdated(m, s)) rebuild_neighbours(m, s);
  }
  // A factory's new particles must not get the deferred half-kick: none deferred before them.
  bool due = false;
  for (std::size_t f = 0; f < m.factories.size(); ++f)
    due = due || factory_due(m, m.factories[f], s.factories[f], s.time);
  if (defer_kick && !due && m.engine.fused_pairs) {
    // The walls now, the pairs in the next step's first pass (pairs_and_first_pass()).
    compute_walls(m, s);
    s.pairs_pending = true;
    s.kick_pending = true;
  } else {
    evaluate_forces_and_kick(m, s, defer_kick && !due);
  }
  {
    PhaseTimer pt(s, k_integrate);
    run_factories(m, s);
  }
}

bool drift_vector_supported() {
#if PDEM_DRIFT_V4
  static const bool v4 = __builtin_cpu_supports("x86-64-v4");
  return v4;
#else
  return false;
#endif
}

void finish_step(const Model& m, State& s) {
  if (s.pairs_pending) {
    PhaseTimer pt(s, k_pair_forces);
    pair_forces(m, s);
    s.pairs_pending = false;
  }
  if (!s.kick_pending) return;
  PhaseTimer pt(s, k_gather);
  second_half_kick(m, s);
}

std::size_t particles_in_domain(const State& s) {
  return s.p.size() - s.removed_pending;
}

namespace {
template <class T, class A>
std::size_t bytes_of(const std::vector<T, A>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t engine_bytes(const State& s) {
  std::size_t b = 0;
#define PDEM_BYTES(type, name, comment) b += bytes_of(s.p.name);
  PDEM_PARTICLE_FIELDS(PDEM_BYTES)
#undef PDEM_BYTES
  b += s.p.spare_bytes() + bytes_of(s.bodies);
  const PairList& pl = s.pairs;
  b += bytes_of(pl.begin) + bytes_of(pl.j) + bytes_of(pl.row) + bytes_of(pl.history) +
       bytes_of(pl.held) + bytes_of(pl.deferred) + bytes_of(pl.cross_begin) +
       bytes_of(pl.cross_slot) + bytes_of(pl.cross_off) + bytes_of(pl.roll);
  b += bytes_of(s.walls.begin) + bytes_of(s.walls.elem) + bytes_of(s.walls.history) +
       bytes_of(s.walls.held) + bytes_of(s.walls.roll);
  b += bytes_of(s.grid.first) + bytes_of(s.grid.last) + bytes_of(s.grid.occupied);
  b += bytes_of(s.scratch_new_index) + bytes_of(s.scratch_order) + bytes_of(s.scratch_sort) +
       bytes_of(s.scratch_spheres.x) + bytes_of(s.scratch_spheres.y) +
       bytes_of(s.scratch_spheres.z) + bytes_of(s.scratch_spheres.r) + bytes_of(s.skin_half) +
       bytes_of(s.wall_half) + bytes_of(s.scratch_skin);
  for (const auto& row : s.scratch_rows) b += bytes_of(row);
  for (const auto& c : s.scratch_wall_cands) b += bytes_of(c);
  const OldLists& o = s.old_lists;
  b += bytes_of(o.pair_begin) + bytes_of(o.pair_j) + bytes_of(o.pair_history) +
       bytes_of(o.wall_begin) + bytes_of(o.wall_elem) + bytes_of(o.wall_history) +
       bytes_of(o.pair_roll) + bytes_of(o.wall_roll);
  for (const auto& mv : s.mesh_vertices) b += bytes_of(mv);
  return b;
}

double kinetic_energy(const State& s) {
  const Particles& p = s.p;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * norm2(p.vel[i]) + 0.5 * p.inertia[i] * norm2(p.omega[i]);
  return e;
}

}  // namespace pdem
