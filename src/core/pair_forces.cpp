#include "core/pair_forces.hpp"

#include <cmath>

#include "core/pair_block.hpp"
#include "physics/contact_law.hpp"

namespace pdem {
namespace {

inline double clamp0(double v) {
  return v > 0.0 ? v : 0.0;
}

// What the pair loop decides for one pair before any contact law runs.
enum class PairCase { apart, cleared, contact };

// The pair's centre distance and the decisions every kernel shares: apart without memory (nothing
// to do), separated or removed (memory and result cleared), or in contact. For JKR a new contact
// is marked touching with its break overlap here, and one past its break overlap is cleared.
template <NormalModel NM>
PairCase classify(const Model& m, const Particles& p, bool per, std::uint32_t i, std::uint32_t j,
                  ContactHistory& h, Vec3& d, double& d2, double& dist, double& overlap) {
  d = p.pos[i] - p.pos[j];
  if (per) d = m.min_image(d);
  // Apart (by more than rounding) and without memory: nothing to do. A pair without memory
  // has a zero history and a zero result already (every path that clears flags zeroes both).
  d2 = norm2(d);
  const double reach = p.radius[i] + p.radius[j];
  if (h.flags == 0 && d2 > reach * reach * (1.0 + 1e-14)) return PairCase::apart;
  dist = std::sqrt(d2);
  overlap = reach - dist;
  if ((overlap < 0.0 && !(NM == NormalModel::jkr && h.active())) ||
      ((p.flags[i] | p.flags[j]) & k_removed))
    return PairCase::cleared;
  if constexpr (NM == NormalModel::jkr) {
    // JKR: forms when the surfaces touch, holds attractive down to delta_c (normal_part<jkr>).
    const PairParams& pp = m.pair(p.material[i], p.material[j]);
    if (!(h.flags & ContactHistory::k_touching)) {
      h.flags |= ContactHistory::k_touching;
      h.delta_max = pp.gamma > 0.0 ? jkr::break_overlap(
                                         p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]),
                                         pp.e_star, pp.gamma)
                                   : 0.0;
    }
    if (pp.gamma > 0.0 ? overlap < h.delta_max : overlap <= 0.0) return PairCase::cleared;
  } else {
    if (overlap <= 0.0) return PairCase::cleared;
    h.flags |= ContactHistory::k_touching;
  }
  return PairCase::contact;
}

// The reference: the geometry of each pair, then contact_law().
template <NormalModel NM, RollingModel RM>
void pair_forces_scalar(const Model& m, State& s) {
  const Particles& p = s.p;
  PairList& pl = s.pairs;
  const long n = static_cast<long>(p.size());
  const double dt = m.dt, hdt = 0.5 * m.dt;
  const bool per = m.any_periodic();
#pragma omp parallel for schedule(dynamic, 512) if (n > k_parallel_min)
  for (long il = 0; il < n; ++il) {
    const auto i = static_cast<std::uint32_t>(il);
    for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
      const std::uint32_t j = pl.j[k];
      ContactHistory& h = pl.history[k];
      Vec3 d;
      double d2 = 0.0, dist = 0.0, overlap = 0.0;
      const PairCase c = classify<NM>(m, p, per, i, j, h, d, d2, dist, overlap);
      if (c == PairCase::apart) continue;
      if (c == PairCase::cleared) {
        h = ContactHistory{};
        pl.result[k] = ContactResult{};
        continue;
      }
      const double ri = p.radius[i], rj = p.radius[j];
      ContactGeometry g;
      const double inv_dist = 1.0 / dist;
      g.n = d * inv_dist;
      g.overlap = overlap;
      if constexpr (NM == NormalModel::linear_cohesion) {
        // Overlap lens: distance of its plane from i's centre, then its radius squared.
        const double xl = (d2 + ri * ri - rj * rj) * (0.5 * inv_dist);
        g.area_sq = clamp0(ri * ri - xl * xl);
      }
      g.lever_i = clamp0(ri - 0.5 * overlap);
      g.lever_j = clamp0(rj - 0.5 * overlap);
      g.r_eff = ri * rj / (ri + rj);
      // A kinematic particle (inv_mass 0) does not yield, like a wall: 1/m* = 1/m_i + 1/m_j
      // with 1/m = 0 for it (the mass mean only when both are kinematic; no force moves them).
      const double inv_m = p.inv_mass[i] + p.inv_mass[j];
      g.m_eff = inv_m > 0.0 ? 1.0 / inv_m : p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
      g.inertia_i = p.inertia[i];
      g.inertia_j = p.inertia[j];
      g.omega_i = p.omega[i];
      g.omega_j = p.omega[j];
      g.v_contact = (p.vel[i] - cross(p.omega[i], g.n) * g.lever_i) -
                    (p.vel[j] + cross(p.omega[j], g.n) * g.lever_j);
      const Vec3 vi = p.vel[i] + p.force[i] * (hdt * p.inv_mass[i]);
      const Vec3 vj = p.vel[j] + p.force[j] * (hdt * p.inv_mass[j]);
      const Vec3 wi = p.omega[i] + p.torque[i] * (hdt * p.inv_inertia[i]);
      const Vec3 wj = p.omega[j] + p.torque[j] * (hdt * p.inv_inertia[j]);
      g.v_damp = (vi - cross(wi, g.n) * g.lever_i) - (vj + cross(wj, g.n) * g.lever_j);
      pl.result[k] = contact_law<NM, RM>(g, m.pair(p.material[i], p.material[j]), h, dt);
    }
  }
}

inline void put3(double (&dst)[3][k_block_lanes], int l, const Vec3& v) {
  dst[0][l] = v.x;
  dst[1][l] = v.y;
  dst[2][l] = v.z;
}
inline Vec3 get3(const double (&src)[3][k_block_lanes], int l) {
  return {src[0][l], src[1][l], src[2][l]};
}

// Pairs in contact gathered into blocks, the law vectorised over each block.
template <NormalModel NM, RollingModel RM>
void pair_forces_block(const Model& m, State& s) {
  const Particles& p = s.p;
  PairList& pl = s.pairs;
  const long n = static_cast<long>(p.size());
  const double dt = m.dt, hdt = 0.5 * m.dt;
  const bool per = m.any_periodic();
#pragma omp parallel if (n > k_parallel_min)
  {
    PairBlock b;
    auto flush = [&] {
      evaluate_pair_block<NM, RM>(b, dt, hdt);
      for (int l = 0; l < b.count; ++l) {
        const std::uint32_t k = b.pair[l];
        ContactResult& r = pl.result[k];
        r.force_i = get3(b.force, l);
        r.torque_i = get3(b.torque_i, l);
        r.torque_j = get3(b.torque_j, l);
        r.normal_force = b.normal_force[l];
        ContactHistory& h = pl.history[k];
        h.shear = get3(b.shear, l);
        if constexpr (RM == RollingModel::epsd) h.roll = get3(b.roll, l);
        if constexpr (NM == NormalModel::hysteretic_spring) h.delta_max = b.delta_max[l];
        if constexpr (NM == NormalModel::jkr) h.root = static_cast<float>(b.root[l]);
      }
      b.count = 0;
    };
#pragma omp for schedule(dynamic, 512) nowait
    for (long il = 0; il < n; ++il) {
      const auto i = static_cast<std::uint32_t>(il);
      for (std::uint32_t k = pl.begin[i]; k < pl.begin[i + 1]; ++k) {
        const std::uint32_t j = pl.j[k];
        ContactHistory& h = pl.history[k];
        Vec3 d;
        double d2 = 0.0, dist = 0.0, overlap = 0.0;
        const PairCase c = classify<NM>(m, p, per, i, j, h, d, d2, dist, overlap);
        if (c == PairCase::apart) continue;
        if (c == PairCase::cleared) {
          h = ContactHistory{};
          pl.result[k] = ContactResult{};
          continue;
        }
        const int l = b.count;
        b.pair[l] = k;
        b.dx[l] = d.x;
        b.dy[l] = d.y;
        b.dz[l] = d.z;
        b.d2[l] = d2;
        b.dist[l] = dist;
        b.overlap[l] = overlap;
        b.ri[l] = p.radius[i];
        b.rj[l] = p.radius[j];
        b.mass_i[l] = p.mass[i];
        b.mass_j[l] = p.mass[j];
        b.inv_m_i[l] = p.inv_mass[i];
        b.inv_m_j[l] = p.inv_mass[j];
        b.in_i[l] = p.inertia[i];
        b.in_j[l] = p.inertia[j];
        b.inv_in_i[l] = p.inv_inertia[i];
        b.inv_in_j[l] = p.inv_inertia[j];
        put3(b.vi, l, p.vel[i]);
        put3(b.vj, l, p.vel[j]);
        put3(b.wi, l, p.omega[i]);
        put3(b.wj, l, p.omega[j]);
        put3(b.fi, l, p.force[i]);
        put3(b.fj, l, p.force[j]);
        put3(b.ti, l, p.torque[i]);
        put3(b.tj, l, p.torque[j]);
        put3(b.shear, l, h.shear);
        if constexpr (RM == RollingModel::epsd) put3(b.roll, l, h.roll);
        b.delta_max[l] = h.delta_max;
        b.root[l] = h.root;
        const PairParams& pp = m.pair(p.material[i], p.material[j]);
        b.e_star[l] = pp.e_star;
        b.g_star[l] = pp.g_star;
        b.mu_s[l] = pp.mu_s;
        b.mu_r[l] = pp.mu_r;
        b.gamma[l] = pp.gamma;
        b.jkr_c[l] = pp.jkr_c;
        b.damp_n[l] = pp.damp_n;
        b.damp_t_n[l] = pp.damp_t_n;
        b.restitution[l] = pp.restitution;
        b.yield[l] = pp.yield_strength;
        b.cohesion[l] = pp.cohesion;
        b.rolling_damping[l] = pp.rolling_damping;
        if (++b.count == k_block_lanes) flush();
      }
    }
    if (b.count > 0) flush();
  }
}

template <NormalModel NM, RollingModel RM>
void run_kernel(const Model& m, State& s, PairKernel kernel) {
  if (kernel == PairKernel::scalar)
    pair_forces_scalar<NM, RM>(m, s);
  else
    pair_forces_block<NM, RM>(m, s);
}

template <NormalModel NM>
void run_rolling(const Model& m, State& s, PairKernel kernel) {
  switch (m.rolling) {
    case RollingModel::none:
      return run_kernel<NM, RollingModel::none>(m, s, kernel);
    case RollingModel::constant_torque:
      return run_kernel<NM, RollingModel::constant_torque>(m, s, kernel);
    case RollingModel::rvd:
      return run_kernel<NM, RollingModel::rvd>(m, s, kernel);
    case RollingModel::epsd:
      return run_kernel<NM, RollingModel::epsd>(m, s, kernel);
  }
}

}  // namespace

void pair_forces(const Model& m, State& s, PairKernel kernel) {
  switch (m.normal) {
    case NormalModel::hertz_mindlin:
      return run_rolling<NormalModel::hertz_mindlin>(m, s, kernel);
    case NormalModel::jkr:
      return run_rolling<NormalModel::jkr>(m, s, kernel);
    case NormalModel::hysteretic_spring:
      return run_rolling<NormalModel::hysteretic_spring>(m, s, kernel);
    case NormalModel::linear_cohesion:
      return run_rolling<NormalModel::linear_cohesion>(m, s, kernel);
  }
}

}  // namespace pdem
