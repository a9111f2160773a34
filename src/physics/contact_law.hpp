// SPDX-License-Identifier: Apache-2.0
// The contact law of one contact, the scalar reference: the case's normal model, the dashpots,
// Mindlin's tangential spring with its Coulomb limit and the rolling resistance, composed at
// compile time from the sub-models, each in its own header (EDEM conventions: Hertz-Mindlin (no
// slip) of the EDEM Theory Reference Guide):
//   normal      physics/normal_hertz.hpp, normal_hysteretic.hpp, jkr.hpp (Hertz-Mindlin with
//               JKR), cohesion_linear.hpp (on Hertz)
//   dashpots    physics/damping.hpp
//   tangential  physics/tangential_mindlin.hpp
//   rolling     physics/rolling.hpp (constant torque), rolling_rvd.hpp, rolling_epsd.hpp
// The block kernels (core/pair_block_kernel.inc) call the same sub-model functions lane by lane
// (physics/lane.hpp), so the law has one source and both give the same bits.
#pragma once

#include <cmath>

#include "physics/cohesion_linear.hpp"
#include "physics/contact.hpp"
#include "physics/damping.hpp"
#include "physics/jkr.hpp"
#include "physics/lane.hpp"
#include "physics/normal_hertz.hpp"
#include "physics/normal_hysteretic.hpp"
#include "physics/pair_params.hpp"
#include "physics/precision.hpp"
#include "physics/rolling.hpp"
#include "physics/rolling_epsd.hpp"
#include "physics/rolling_rvd.hpp"
#include "physics/tangential_mindlin.hpp"

namespace pdem {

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
    // JKR: forms when the surfaces touch, holds while jkr::holds() (attractive down to delta_c,
    // EDEM's JKR). delta_c depends on R*, E* and gamma only: computed once, when it forms.
    if (!(h.flags & ContactHistory::k_touching)) {
      if (d < 0.0) return out;
      h.flags |= ContactHistory::k_touching;
      // The radii from the levers (a particle partner's lever is R - delta/2, a wall's 0).
      const bool pair = g.inertia_j > 0.0;
      const double r_j = pair ? g.lever_j + 0.5 * d : 0.0;
      const double reach =
          jkr::reach(p.reach_i, g.lever_i + (pair ? 0.5 : 1.0) * d, p.reach_j, r_j);
      h.delta_max = p.gamma > 0.0 ? jkr::hold_overlap(g.r_eff, p.e_star, p.gamma, reach) : 0.0;
    }
    if (jkr::holds(p.gamma, d, h.delta_max) == 0.0) {
      h = ContactHistory{};
      return out;
    }
    out.active = true;
    double x = 0.0, a = 0.0;
    if (p.gamma > 0.0) {
      // a = x^2 from x^4 - cR x - R delta = 0: Halley from the last step's root (one to three
      // steps in a running contact), the closed form for a new contact or a large jump.
      const double cr = p.jkr_c * g.r_eff, rd = g.r_eff * d;
      x = h.root > 0.0f ? jkr::root_halley(h.root, cr, rd) : 0.0;
      if (x == 0.0) x = jkr::root_closed_form(cr, rd);
      h.root = static_cast<float>(x);
      a = x * x;
    } else {  // no cohesion: Hertz (c = 0)
      a = hertz::radius(g.r_eff, d);
    }
    const jkr::Normal<double> jn =
        jkr::normal(p.e_star, p.jkr_c, x, a, d, g.r_eff, p.fric_po, p.roll_mode, p.stiff_overlap);
    out.force = jn.force;
    out.load = jn.load;
    out.roll = jn.roll;
    out.radius = jn.radius;
    return out;
  } else {
    if (d <= 0.0) {
      h.flags = 0;
      h.delta_max = 0.0;
      return out;
    }
    h.flags |= ContactHistory::k_touching;
    out.active = true;
    out.radius = hertz::radius(g.r_eff, d);
    if constexpr (NM == NormalModel::hysteretic_spring) {
      out.force = hysteretic::force(g.r_eff, p.yield_strength, p.restitution, d, h.delta_max);
      out.load = out.roll = out.force;
      out.damped = false;  // dissipation comes from the hysteresis itself
    } else {
      const double f = hertz::force(p.e_star, out.radius, d);
      out.force = f;
      out.load = out.roll = f;
      if constexpr (NM == NormalModel::linear_cohesion)
        out.force -= linear_cohesion::attraction(p.cohesion, g.area_sq);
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
  const lane::V3<double> n = lane::of(g.n);
  const lane::V3<double> vt = lane::tangential(lane::of(g.v_contact), n);
  // The dashpots act on the velocity at the time of the force (t + dt), predicted from the
  // half-step velocity and the last force (physics/damping.hpp).
  const lane::V3<double> vd = lane::of(g.v_damp);
  const double vn_d = lane::dot(vd, n);
  const lane::V3<double> vt_d = lane::tangential(vd, n);

  double fn = np.force;
  // sqrt(S_n m*): both dashpots scale with it (S_t / S_n is a constant of the pair).
  const double root_sn_m = dashpot::root_sn_m<Coef>(p.e_star, np.radius, g.m_eff);
  if (np.damped) fn = dashpot::normal(fn, p.damp_n, root_sn_m, vn_d);

  const lane::V3<double> xi = mindlin::displacement(lane::of(h.shear), n, vt, dt);
  const mindlin::Tangential<double> t =
      mindlin::force<Coef>(xi, vt_d, p.g_star, np.radius, p.damp_t_n, root_sn_m, p.mu_s, np.load);
  h.shear = lane::vec3(t.shear);

  res.force_i = lane::vec3(n * fn + t.force);
  res.normal_force = fn;
  mindlin::Torques<double> tq = mindlin::torques(n, t.force, g.lever_i, g.lever_j);

  if constexpr (RM == RollingModel::constant_torque) {
    // The contact hands on only the torque's size for each body; the kick applies the sum over
    // all of a body's contacts against the spin that body would have at the end of the step
    // (physics/rolling.hpp), so that a resting sphere stays at rest while its load can hold it.
    res.roll_i = constant_torque::limit(p.mu_r, np.roll, g.lever_i);
    res.roll_j = g.inertia_j > 0.0 ? constant_torque::limit(p.mu_r, np.roll, g.lever_j) : 0.0;
  } else if constexpr (RM == RollingModel::rvd) {
    rvd::apply(lane::of(g.omega_i), lane::of(g.omega_j), n, p.mu_r, np.roll, g.r_eff, g.inertia_i,
               g.inertia_j, dt, tq.i, tq.j);
  } else if constexpr (RM == RollingModel::epsd) {
    lane::V3<double> m = lane::of(roll);
    epsd::apply(lane::of(g.omega_i), lane::of(g.omega_j), n, p.e_star, np.radius, p.mu_r, np.roll,
                g.r_eff, p.rolling_damping, g.m_eff, g.lever_i, g.lever_j, g.inertia_i, g.inertia_j,
                dt, m, tq.i, tq.j);
    roll = lane::vec3(m);
  }
  res.torque_i = lane::vec3(tq.i);
  res.torque_j = lane::vec3(tq.j);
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
