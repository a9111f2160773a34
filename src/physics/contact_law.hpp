// SPDX-License-Identifier: Apache-2.0
// The contact law: normal model, damping, Mindlin tangential spring with Coulomb limit and rolling
// resistance composed at compile time (EDEM conventions: Hertz-Mindlin (no slip) of the EDEM
// Theory Reference Guide, Mindlin & Deresiewicz 1953, Tsuji et al. 1992; equations cited inline).
#pragma once

#include <cmath>

#include "physics/contact.hpp"
#include "physics/jkr.hpp"
#include "physics/pair_params.hpp"
#include "physics/precision.hpp"

namespace pdem {

// The smaller and the larger of two numbers as one compare-and-select each (std::fmin is a library
// call with NaN rules the law does not need; these vectorise, see core/pair_block.hpp).
PDEM_HD inline double lesser(double a, double b) {
  return b < a ? b : a;
}
PDEM_HD inline double greater(double a, double b) {
  return b > a ? b : a;
}
PDEM_HD inline double clamp0(double v) {
  return v > 0.0 ? v : 0.0;
}

// Result of the normal sub-model, before damping.
struct NormalPart {
  bool active = false;  // contact exists (force to apply)
  double force = 0.0;   // elastic/cohesive normal force, + repulsive
  double load = 0.0;    // normal load seen by the Coulomb limit (>= 0)
  double roll = 0.0;    // normal load seen by rolling resistance (>= 0)
  double radius = 0.0;  // the radius of the stiffnesses S_n = 2E*a, S_t = 8G*a
  bool damped = true;   // Tsuji/EDEM normal dashpot applies
};

template <NormalModel NM>
PDEM_HD inline NormalPart normal_part(const ContactGeometry& g, const PairParams& p,
                                      ContactHistory& h) {
  NormalPart out;
  const double d = g.overlap;
  if constexpr (NM == NormalModel::jkr) {
    // JKR: forms when the surfaces touch, holds attractive down to delta_c (EDEM JKR V1 law).
    // delta_c depends on R*, E* and gamma only: computed once, when the contact forms.
    if (!(h.flags & ContactHistory::k_touching)) {
      if (d < 0.0) return out;
      h.flags |= ContactHistory::k_touching;
      // The radii from the levers (a particle partner's lever is R - delta/2, a wall's 0).
      const bool pair = g.inertia_j > 0.0;
      const double reach = p.reach_i * (g.lever_i + (pair ? 0.5 : 1.0) * d) +
                           (pair ? p.reach_j * (g.lever_j + 0.5 * d) : 0.0);
      h.delta_max = p.gamma > 0.0 ? jkr::hold_overlap(g.r_eff, p.e_star, p.gamma, reach) : 0.0;
    }
    if (p.gamma > 0.0 ? d < h.delta_max : d <= 0.0) {
      h = ContactHistory{};
      return out;
    }
    out.active = true;
    if (p.gamma <= 0.0) {  // no cohesion: Hertz
      const double a = std::sqrt(g.r_eff * d);
      out.radius = a;
      out.force = out.load = out.roll = 4.0 / 3.0 * p.e_star * a * d;  // as hertz_mindlin
      return out;
    }
    // a = x^2 from x^4 - cR x - R delta = 0: Halley from the last step's root (one to three
    // steps in a running contact), the closed form for a new contact or a large jump.
    const double c = p.jkr_c;
    const double cr = c * g.r_eff, rd = g.r_eff * d;
    double x = h.root > 0.0f ? jkr::root_halley(h.root, cr, rd) : 0.0;
    if (x == 0.0) x = jkr::root_closed_form(cr, rd);
    h.root = static_cast<float>(x);
    const double a = x * x;
    // The stiffnesses' radius: a (the default), or with jkr_stiffness = "overlap" Hertz's
    // sqrt(R* delta), as EDEM's page has the JKR model's damping and tangential spring "the same
    // calculations as Hertz-Mindlin" (docs/physics.md).
    const double dp = clamp0(d), a_hz = std::sqrt(g.r_eff * dp);
    out.radius = p.stiff_overlap > 0.0 ? a_hz : a;
    // EDEM: friction "depends on the positive repulsive part of the JKR normal force",
    // 4 E* a^3 / (3 R*); at the root a^2 = x^4 = R* (c x + delta), so a^3 / R* = a (c x + delta)
    // without a division (to the root's tolerance: jkr::root_halley).
    const double repulsive = 4.0 / 3.0 * p.e_star * a * (c * x + d);
    // F = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^{3/2}, with 4 sqrt(pi gamma E*) = 2 c E*.
    out.force = repulsive - 2.0 * c * p.e_star * a * x;
    // Friction: the repulsive part (the default), or with jkr_friction_load = "pulloff"
    // |F + 2 F_pulloff| (Thornton 1991, as LAMMPS).
    out.load = p.fric_po > 0.0 ? std::fabs(out.force + p.fric_po * g.r_eff) : repulsive;
    // Rolling resistance: the repulsive part (the default), the net force (elastic and
    // adhesive, not the dashpot) where it pushes, or the Hertz force of the overlap: EDEM's
    // standard rolling friction takes "the normal force", and its JKR model names the repulsive
    // part for sliding friction only (docs/physics.md).
    const double hertz = 4.0 / 3.0 * p.e_star * a_hz * dp;
    out.roll = p.roll_mode > 1.5 ? hertz : p.roll_mode > 0.5 ? clamp0(out.force) : repulsive;
    return out;
  } else {
    if (d <= 0.0) {
      h.flags = 0;
      h.delta_max = 0.0;
      return out;
    }
    h.flags |= ContactHistory::k_touching;
    out.active = true;
    out.radius = std::sqrt(g.r_eff * d);
    if constexpr (NM == NormalModel::hysteretic_spring) {
      // Walton & Braun (1986): load along K1 = 5 R* min(Y), unload/reload along K2 = K1/e^2
      // about the residual overlap delta_0 = delta_max (1 - K1/K2) (EDEM hysteretic spring).
      const double k1 = 5.0 * g.r_eff * p.yield_strength;
      const double k2 = k1 / (p.restitution * p.restitution);
      if (d >= h.delta_max) h.delta_max = d;
      const double d0 = h.delta_max * (1.0 - k1 / k2);
      out.force = greater(0.0, lesser(k1 * d, k2 * (d - d0)));
      out.load = out.roll = out.force;
      out.damped = false;  // dissipation comes from the hysteresis itself
    } else {
      // Hertz (1882): F = 4/3 E* sqrt(R*) delta^{3/2} = 4/3 E* a delta.
      const double hertz = 4.0 / 3.0 * p.e_star * out.radius * d;
      out.force = hertz;
      out.load = out.roll = hertz;
      if constexpr (NM == NormalModel::linear_cohesion) {
        // EDEM linear cohesion: F = -k A over the overlap lens A = pi a^2.
        out.force -= p.cohesion * jkr::k_pi * g.area_sq;
      }
    }
    return out;
  }
}

// Evaluate one contact. dt is the time step (tangential spring increment, rolling-torque cap).
// roll: the contact's EPSD rolling spring torque (N m; read and written by that model only, and
// zeroed with the rest of the memory when the contact ends). Coef: where the coefficients round
// to float (physics/precision.hpp); CoefDouble is the double-precision reference.
template <NormalModel NM, RollingModel RM, class Coef = LawCoef>
PDEM_HD inline ContactResult contact_law(const ContactGeometry& g, const PairParams& p,
                                         ContactHistory& h, Vec3& roll, double dt) {
  ContactResult res;
  const NormalPart np = normal_part<NM>(g, p, h);
  if (!np.active) {
    h.shear = Vec3{};
    if constexpr (RM == RollingModel::epsd) roll = Vec3{};
    return res;
  }
  const Vec3& n = g.n;
  const Vec3 vt = tangential(g.v_contact, n);
  // Dashpots act on the velocity at the time of the force (t + dt), predicted from the half-step
  // velocity and the last force: with the half-step velocity itself the rebound restitution
  // errs to first order in dt (e = 0.05 came out 15 % low at dt = t_c/20, the default step).
  const double vn_d = dot(g.v_damp, n);
  const Vec3 vt_d = tangential(g.v_damp, n);

  // Normal dashpot, EDEM/Tsuji: F_d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n, S_n = 2E* a.
  // Not clamped: the damped force may pull while the bodies overlap, which is what makes the
  // rebound restitution equal e at every speed (Tsuji et al. 1992; EDEM Theory Reference Guide).
  double fn = np.force;
  // sqrt(S_n m*), S_n = 2 E* a: both dashpots scale with it (S_t / S_n is a constant of the pair).
  const double root_sn_m = Coef::sqrt(2.0 * p.e_star * np.radius * g.m_eff);
  if (np.damped) fn -= p.damp_n * root_sn_m * vn_d;

  // Mindlin no-slip tangential spring S_t = 8G* a with history rotated into the current tangent
  // plane (magnitude kept), dashpot as EDEM, Coulomb limit on the total tangential force.
  Vec3 xi = tangential(h.shear, n);
  const double xi2 = norm2(xi);
  if (xi2 > 0.0) xi = xi * std::sqrt(norm2(h.shear) / xi2);
  xi += vt * dt;
  const double st = 8.0 * p.g_star * np.radius;
  const double ct = p.damp_t_n * root_sn_m;
  Vec3 ft = -st * xi - ct * vt_d;
  // Coulomb limit on the elastic (JKR: repulsive) load. The dashpot part of the normal force
  // integrates to zero over an impact, so a contact sliding throughout gets exactly mu times the
  // normal impulse, as rigid-body theory (Chung & Ooi tests 4-8) has it; a limit on the damped
  // total would give 1.16 mu P at e = 0.05 (where the damped total is negative it cannot go
  // below zero).
  const double fcrit = p.mu_s * np.load;
  const double ft2 = norm2(ft);
  if (ft2 > fcrit * fcrit) {
    ft = ft * Coef::quot(fcrit, Coef::sqrt(ft2));
    // Sliding: the spring carries the whole limited force (as LIGGGHTS). Keeping only the
    // limited force minus the dashpot in the spring (LAMMPS) fails with the EDEM dashpot, which
    // grows as sqrt(S_t) while the spring is rescaled as S_t: at the start of a sliding contact
    // the spring then points along the slip and the "friction" pushes the slip on (Chung & Ooi
    // test 6 with e = 0.5 lost 11 % of the Coulomb impulse, a pellet with e = 0.05 81 %).
    // (One division for the three components; the block kernel does the same.)
    xi = st > 0.0 ? -ft * Coef::quot(1.0, st) : Vec3{};
  }
  h.shear = xi;

  res.force_i = n * fn + ft;
  res.normal_force = fn;
  // Tangential force acts at the contact point, -lever_i n from i and +lever_j n from j.
  const Vec3 nxft = cross(n, ft);
  res.torque_i = -g.lever_i * nxft;
  res.torque_j = -g.lever_j * nxft;

  if constexpr (RM == RollingModel::constant_torque) {
    // EDEM standard rolling friction (Sakaguchi et al. 1993): tau_i = -mu_r F_n R_i w_i/|w_i|,
    // with w_i relative to the wall for wall contacts. The contact hands on only the torque's
    // size, mu_r F_n R, for each body; the kick applies the sum over all of a body's contacts
    // against the spin that body would have at the end of the step (physics/rolling.hpp), so
    // that a resting sphere stays at rest while its load can hold it.
    const double tq = p.mu_r * np.roll;
    res.roll_i = tq * g.lever_i;
    res.roll_j = g.inertia_j > 0.0 ? tq * g.lever_j : 0.0;
  } else if constexpr (RM == RollingModel::rvd) {
    // Relative-velocity-dependent variant (Ai et al. 2011, type A): the torque opposes the
    // relative rolling rotation, tau_i = -mu_r F_n R* w_r/|w_r| with w_r = (w_i - w_j) minus twist.
    const Vec3 wr = tangential(g.omega_i - g.omega_j, n);
    const double wr_len = norm(wr);
    if (wr_len > 0.0) {
      const double inertia =
          g.inertia_j > 0.0 ? g.inertia_i * g.inertia_j / (g.inertia_i + g.inertia_j) : g.inertia_i;
      const double t = lesser(p.mu_r * np.roll * g.r_eff, inertia * wr_len / dt);
      const Vec3 tau = wr * (t / wr_len);
      res.torque_i -= tau;
      res.torque_j += tau;
    }
  } else if constexpr (RM == RollingModel::epsd) {
    // Elastic-plastic spring-dashpot (Iwashita & Oda 1998; Ai et al. 2011 type C):
    // k_r = 2.25 S_n mu_r^2 R*^2, spring torque capped at mu_r F_n R*, dashpot
    // eta_r 2 sqrt(I_r k_r) while the spring holds, I_r the pair's rolling inertia.
    const Vec3 wr = tangential(g.omega_i - g.omega_j, n);
    const double sn = 2.0 * p.e_star * np.radius;
    const double kr = 2.25 * sn * p.mu_r * p.mu_r * g.r_eff * g.r_eff;
    Vec3 m = tangential(roll, n) - wr * (kr * dt);
    const double mmax = p.mu_r * np.roll * g.r_eff;
    const double mlen = norm(m);
    Vec3 tau = m;
    if (mlen > mmax) {
      m = mlen > 0.0 ? m * (mmax / mlen) : Vec3{};
      tau = m;
    } else {
      const double ii = g.inertia_i + g.m_eff * g.lever_i * g.lever_i;
      const double ij = g.inertia_j > 0.0 ? g.inertia_j + g.m_eff * g.lever_j * g.lever_j : 0.0;
      const double ir = ij > 0.0 ? ii * ij / (ii + ij) : ii;
      tau -= wr * (p.rolling_damping * 2.0 * std::sqrt(ir * kr));
    }
    roll = m;
    res.torque_i += tau;
    res.torque_j -= tau;
  }
  return res;
}

// The same for the rolling models without a spring (no torque to keep).
template <NormalModel NM, RollingModel RM, class Coef = LawCoef>
PDEM_HD inline ContactResult contact_law(const ContactGeometry& g, const PairParams& p,
                                         ContactHistory& h, double dt) {
  static_assert(RM != RollingModel::epsd, "EPSD keeps a rolling spring: pass its torque");
  Vec3 none;
  return contact_law<NM, RM, Coef>(g, p, h, none, dt);
}

// Calls f.template operator()<NM, RM>() with the case's normal and rolling models as compile-time
// arguments: the law combination is chosen once, outside the contact loops.
template <class F>
void with_contact_models(NormalModel normal, RollingModel rolling, F&& f) {
  auto with_rolling = [&]<NormalModel NM>() {
    switch (rolling) {
      case RollingModel::none:
        return f.template operator()<NM, RollingModel::none>();
      case RollingModel::constant_torque:
        return f.template operator()<NM, RollingModel::constant_torque>();
      case RollingModel::rvd:
        return f.template operator()<NM, RollingModel::rvd>();
      case RollingModel::epsd:
        return f.template operator()<NM, RollingModel::epsd>();
    }
  };
  switch (normal) {
    case NormalModel::hertz_mindlin:
      return with_rolling.template operator()<NormalModel::hertz_mindlin>();
    case NormalModel::jkr:
      return with_rolling.template operator()<NormalModel::jkr>();
    case NormalModel::hysteretic_spring:
      return with_rolling.template operator()<NormalModel::hysteretic_spring>();
    case NormalModel::linear_cohesion:
      return with_rolling.template operator()<NormalModel::linear_cohesion>();
  }
}

}  // namespace pdem
