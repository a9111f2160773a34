// SPDX-License-Identifier: Apache-2.0
// JKR cohesion as EDEM writes it (Hertz-Mindlin with JKR, EDEM Theory Reference Guide; Johnson,
// Kendall & Roberts 1971): force and overlap as functions of the contact radius a.
//   parameters: the surface energy gamma (PairParams::gamma) with E* and R*; derived c =
//               sqrt(4 pi gamma / E*) (jkr_c); the contact radii's reach past the surfaces
//               (reach_i, reach_j); the loads friction and rolling see (fric_po, roll_mode) and the
//               stiffnesses' radius (stiff_overlap), each a case key ([contact], docs/physics.md)
//   contact memory: touching (ContactHistory::k_touching), the break overlap delta_c
//               (delta_max) and the last root (root)
//   acts: from touch while it holds (holds()): with gamma > 0 down to the break overlap, past
//               touch (the pair list and wall lists keep such pairs, max_attached_gap())
//
// F(a) = -4 sqrt(pi g E) a^{3/2} + 4 E a^3 / (3 R),   delta(a) = a^2 / R - sqrt(4 pi g a / E)
// with g the surface energy per surface (work of adhesion 2g), E = E*, R = R*.
// With these equations a slow separation pulls at most 3 pi g R (not the 1.5 pi g R EDEM's guide
// also prints); see docs/physics.md.
#pragma once

#include <cmath>

#include "core/vec3.hpp"
#include "physics/lane.hpp"

namespace pdem::jkr {

inline constexpr double k_pi = 3.14159265358979323846;

PDEM_HD inline double overlap_at(double a, double r, double e, double g) {
  return a * a / r - std::sqrt(4.0 * k_pi * g * a / e);
}

PDEM_HD inline double force_at(double a, double r, double e, double g) {
  return -4.0 * std::sqrt(k_pi * g * e) * a * std::sqrt(a) + 4.0 * e * a * a * a / (3.0 * r);
}

// Contact radius at which EDEM breaks the contact: a_c = [9 pi g R^2/(2E) (3/4 - 1/sqrt 2)]^{1/3}.
PDEM_HD inline double break_radius(double r, double e, double g) {
  return std::cbrt(9.0 * k_pi * g * r * r / (2.0 * e) * (0.75 - 1.0 / std::sqrt(2.0)));
}

// Overlap (negative: a gap) below which an attached contact breaks, delta_c = delta(a_c).
PDEM_HD inline double break_overlap(double r, double e, double g) {
  return overlap_at(break_radius(r, e, g), r, e, g);
}

// The same where the contact spheres reach only `reach` (m) past the surfaces: EDEM keeps a
// contact while the contact radii overlap, so it ends at max(delta_c, -reach) (with the contact
// radius equal to the physical radius, EDEM's default, at touch).
PDEM_HD inline double hold_overlap(double r, double e, double g, double reach) {
  const double dc = break_overlap(r, e, g);
  return dc > -reach ? dc : -reach;
}

// c = sqrt(4 pi gamma / E*) of the overlap law x^4 - c R* x - R* delta = 0 (0 without cohesion).
inline double overlap_law_c(double gamma, double e_star) {
  return gamma > 0.0 ? std::sqrt(4.0 * k_pi * gamma / e_star) : 0.0;
}

// How far past touch the contact spheres reach, m: r_i and r_j the radii, reach_i and reach_j the
// fractions PairParams holds (a wall contributes nothing: call with r_j = 0).
template <class T>
PDEM_HD inline T reach(T reach_i, T r_i, T reach_j, T r_j) {
  return reach_i * r_i + reach_j * r_j;
}

// 1 where a formed contact holds at overlap d, else 0 (as 0/1 arithmetic, which vectorises):
// with cohesion (gamma > 0) while d is not below its break overlap delta_c; without, while the
// bodies overlap.
template <class T>
PDEM_HD inline T holds(T gamma, T d, T delta_c) {
  const T coh = gamma > T(0) ? T(1) : T(0);
  const T below = d < delta_c ? T(1) : T(0);
  const T apart = d <= T(0) ? T(1) : T(0);
  return T(1) - (coh * below + (T(1) - coh) * apart);
}

// The normal part of a contact at overlap d from its root x = sqrt(a), a = x^2; a lane without
// cohesion passes c = 0 and Hertz's a = sqrt(R* d), and gets Hertz's force.
template <class T>
struct Normal {
  T force;   // F = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^{3/2}, + repulsive
  T load;    // what the Coulomb limit sees
  T roll;    // what rolling resistance sees
  T radius;  // the stiffnesses' radius (S_n = 2 E* radius)
};
template <class T>
PDEM_HD inline Normal<T> normal(T e, T c, T x, T a, T d, T r_eff, T fric_po, T roll_mode,
                                T stiff_ov) {
  // EDEM: friction "depends on the positive repulsive part of the JKR normal force",
  // 4 E* a^3 / (3 R*); at the root a^2 = x^4 = R* (c x + delta), so a^3 / R* = a (c x + delta)
  // without a division (to the root's tolerance: root_halley).
  const T repulsive = T(4.0 / 3.0) * e * a * (c * x + d);
  Normal<T> out;
  // 4 sqrt(pi gamma E*) = 2 c E*.
  out.force = repulsive - T(2.0) * c * e * a * x;
  // Friction: the repulsive part (fric_po 0, the default), or |F + fric_po R*| (Thornton 1991,
  // twice the pull-off, as LAMMPS).
  out.load = fric_po > T(0) ? std::fabs(out.force + fric_po * r_eff) : repulsive;
  // Rolling resistance (roll_mode): the Hertz force of the overlap (2, the default), the net force
  // where it pushes (1) or the repulsive part (0): EDEM's standard rolling friction takes "the
  // normal force", and its JKR model names the repulsive part for sliding friction only.
  const T dp = clamp0(d), a_hz = std::sqrt(r_eff * dp);
  out.roll = roll_mode > T(1.5)   ? T(4.0 / 3.0) * e * a_hz * dp
             : roll_mode > T(0.5) ? clamp0(out.force)
                                  : repulsive;
  // The stiffnesses' radius: Hertz's sqrt(R* delta) (stiff_ov 1, the default: EDEM's page has the
  // JKR model's damping and tangential spring "the same calculations as Hertz-Mindlin"), or a.
  out.radius = stiff_ov > T(0) ? a_hz : a;
  return out;
}

// Stable-branch root x = sqrt(a) of the overlap law x^4 - cR x - R delta = 0 (c = sqrt(4 pi g / E),
// cr = cR, rd = R delta) in closed form: Ferrari's method (resolvent cubic m^3 + R delta m -
// c^2 R^2 / 8 = 0), polished by two Newton steps. Valid for delta above the displacement-
// controlled minimum -2.554 (g^2 R/E^2)^{1/3}, which lies below break_overlap.
PDEM_HD inline double root_closed_form(double cr, double rd) {
  const double p = rd;  // resolvent cubic m^3 + p m + q = 0
  const double q = -cr * cr / 8.0;
  const double disc = q * q / 4.0 + p * p * p / 27.0;
  double m;
  if (disc >= 0.0) {
    const double s = std::sqrt(disc);
    m = std::cbrt(-q / 2.0 + s) + std::cbrt(-q / 2.0 - s);
  } else {  // three real roots (p < 0): take the largest, trigonometric form
    const double t = std::sqrt(-p / 3.0);
    const double arg = std::fmin(1.0, std::fmax(-1.0, (-q / 2.0) / (t * t * t)));
    m = 2.0 * t * std::cos(std::acos(arg) / 3.0);
  }
  const double s2m = std::sqrt(2.0 * m);
  double x = 0.5 * (s2m + std::sqrt(std::fmax(0.0, -2.0 * m + 2.0 * cr / s2m)));
  for (int it = 0; it < 2; ++it) {  // Newton polish on x^4 - cR x - R delta
    const double f = x * x * x * x - cr * x - p;
    const double df = 4.0 * x * x * x - cr;
    if (df > 0.0) x -= f / df;
  }
  return x;
}

// Steps allowed from a warm start before the closed form takes over.
inline constexpr int k_halley_max = 6;
// A step of at most this fraction of x ends the iteration (root_halley()).
inline constexpr double k_halley_stop = 1e-4;

// The same root by Halley's method from `seed` (> 0), the previous step's root of the same
// contact: x -= f f' / (f'^2 - f f''/2) with f = x^4 - cR x - R delta, f' = 4x^3 - cR and
// f'' = 12x^2: one division per step, as in Newton's, but the error cubes at each step
// (e' = C e^3, C = (f''/2f')^2 - f'''/6f' ~ 1.25 / x^2 on most of the branch, larger near the
// break) where Newton's only squares, so a contact whose overlap moved by a few percent since
// the last step converges in two steps instead of three. The quartic is convex and increasing
// on the whole stable branch (x^3 > cR/4, where every root lies). A step that moved x by
// dx <= 1e-4 x leaves ~1e-12 x (tests/validation/jkr.cpp: at most a few 1e-11 x), and the force
// is stationary in a at the pull-off: it stops there.
// Returns 0 when it has not converged in k_halley_max steps or the seed is off the stable branch
// (f' <= 0, or the denominator <= 0 far from the root): take root_closed_form then.
template <class T>
struct HalleyStep {
  T x;         // the next iterate
  bool valid;  // f' > 0 and the denominator > 0: on the stable branch (else x is not to be used)
  bool done;   // the step moved x by at most k_halley_stop of it
};
template <class T>
PDEM_HD inline HalleyStep<T> halley_step(T x, T cr, T rd) {
  const T x2 = x * x;
  const T df = T(4.0) * x2 * x - cr;
  const T f = x2 * x2 - cr * x - rd;
  const T den = df * df - T(6.0) * x2 * f;
  const T dx = f * df / den;
  const T xn = x - dx;
  return {xn, df > T(0) && den > T(0), std::fabs(dx) <= T(k_halley_stop) * xn};
}
PDEM_HD inline double root_halley(double seed, double cr, double rd) {
  double x = seed;
  for (int it = 0; it < k_halley_max; ++it) {
    const HalleyStep<double> st = halley_step(x, cr, rd);
    if (!st.valid) return 0.0;
    x = st.x;
    if (st.done) return x;
  }
  return 0.0;
}

// Stable-branch contact radius for overlap delta (see root_closed_form for its range).
PDEM_HD inline double contact_radius(double delta, double r, double e, double g) {
  if (g <= 0.0) return delta > 0.0 ? std::sqrt(r * delta) : 0.0;
  const double x = root_closed_form(std::sqrt(4.0 * k_pi * g / e) * r, r * delta);
  return x * x;
}

}  // namespace pdem::jkr
