// SPDX-License-Identifier: Apache-2.0
// EDEM's standard rolling friction, constant torque (Sakaguchi et al. 1993): per contact the
// limit mu_r F_n R_i, applied by each body against its own spin, integrated implicitly.
//   parameters: mu_r (PairParams::mu_r); the load F_n is the normal part's `roll`
//   contact memory: none (the torque's size only is handed on: ContactResult::roll_i, roll_j)
//   acts: while the normal part does
#pragma once

#include <cmath>

#include "core/vec3.hpp"
#include "physics/lane.hpp"

namespace pdem {

namespace constant_torque {

// A contact's limit on one body, mu_r F_n lever (0 for a rigid partner, inertia 0).
template <class T>
PDEM_HD inline T limit(T mu_r, T load, T lever) {
  return mu_r * load * lever;
}

}  // namespace constant_torque

// EDEM's standard rolling friction gives each body a torque -mu_r F_n R w/|w| per contact
// (Sakaguchi et al. 1993). At w = 0 the law is set-valued: any torque up to mu_r F_n R holds the
// body, as static friction holds a block. Evaluated contact by contact with the spin at the
// force's time, it cannot hold anything: the torque that stops a spin in one step, applied by
// each of a body's contacts, reverses it, and the body chatters at +-dt B/I for ever (three
// pellets stacked on a plate drifted apart at 0.2 mm/s). So the contacts hand on only the
// torque's size and the kick solves, over the whole step `span`, for the torque that the law
// gives at the end of it (backward Euler, as for Coulomb friction in time-stepping schemes):
//
//   I (w' - w) / span = torque + tau,   tau = -B (w' - r)/|w' - r|, or |tau| <= B where w' = r,
//
// with B = sum of mu_r F_n R over the body's contacts and r their reference spin (0 for a
// particle partner, the wall's spin for a wall: `spin` = sum of mu_r F_n R times it, and r =
// spin / B, exact when the contacts share one reference). The solution is
// u = w - r + span torque / I, tau = -min(B / |u|, I / span) u: a spin the other torques would
// leave above span B / I is slowed by B, a smaller one stopped. While the body turns it is the
// explicit law's torque, and a rolling sphere decelerates as before. A kinematic body
// (inv_inertia 0) keeps its spin and reports -B u/|u| with u = w - r.
PDEM_HD inline Vec3 rolling_resistance(const Vec3& omega, const Vec3& torque, double load,
                                       const Vec3& spin, double inertia, double inv_inertia,
                                       double span) {
  if (!(load > 0.0)) return Vec3{};
  const Vec3 u = omega - spin * (1.0 / load) + torque * (span * inv_inertia);
  const double u2 = norm2(u);
  if (!(u2 > 0.0)) return Vec3{};
  const double c = load / std::sqrt(u2);
  const double stop = inertia / span;
  return -u * (inv_inertia > 0.0 && stop < c ? stop : c);
}

}  // namespace pdem
