// SPDX-License-Identifier: Apache-2.0
// Mindlin's no-slip tangential spring with a Coulomb limit, as EDEM's Hertz-Mindlin (Mindlin 1949;
// Mindlin & Deresiewicz 1953): S_t = 8 G* a, the dashpot of physics/damping.hpp, the limit
// mu_s times the normal load.
//   parameters: G* (g_star, effective_shear_modulus()), mu_s, damp_t_n (damping.hpp)
//   contact memory: the spring's displacement xi (ContactHistory::shear)
//   acts: while the normal part does
// Functions on one lane (physics/lane.hpp).
#pragma once

#include <cmath>

#include "physics/lane.hpp"

namespace pdem::mindlin {

// The pair's effective shear modulus, G = E / (2 (1 + v)) for each:
// 1/G* = 2 (2 - v1)(1 + v1)/E1 + 2 (2 - v2)(1 + v2)/E2.
inline double effective_shear_modulus(double e1, double v1, double e2, double v2) {
  return 1.0 / (2.0 * (2.0 - v1) * (1.0 + v1) / e1 + 2.0 * (2.0 - v2) * (1.0 + v2) / e2);
}

// The spring's displacement carried into the current tangent plane with its length kept (the
// contact's frame turns with the bodies), plus this step's tangential slip vt dt.
template <class T>
PDEM_HD inline lane::V3<T> displacement(const lane::V3<T>& shear, const lane::V3<T>& n,
                                        const lane::V3<T>& vt, T dt) {
  lane::V3<T> xi = lane::tangential(shear, n);
  const T xi2 = lane::norm2(xi);
  const T keep = std::sqrt(lane::norm2(shear) / (xi2 > T(0) ? xi2 : T(1)));
  xi = lane::select(xi2 > T(0), xi * keep, xi);
  return xi + vt * dt;
}

template <class T>
struct Tangential {
  lane::V3<T> force;  // on i
  lane::V3<T> shear;  // the spring's displacement to keep
};

// The tangential force of spring xi and dashpot (velocity vtd at the force's time), limited to
// mu_s load. Sliding, the spring is set to carry the whole limited force (as LIGGGHTS). Keeping
// only the limited force minus the dashpot in the spring (LAMMPS) fails with the EDEM dashpot,
// which grows as sqrt(S_t) while the spring is rescaled as S_t: at the start of a sliding contact
// the spring then points along the slip and the "friction" pushes the slip on (Chung & Ooi test 6
// with e = 0.5 lost 11 % of the Coulomb impulse, a pellet with e = 0.05 81 %). The limit sees
// the elastic load, not the damped total: the dashpot's part integrates to zero over an impact,
// so a contact sliding throughout gets exactly mu_s times the normal impulse, as rigid-body
// theory (Chung & Ooi tests 4-8) has it. Coef: where the coefficients round
// (physics/precision.hpp).
template <class Coef, class T>
PDEM_HD inline Tangential<T> force(const lane::V3<T>& xi, const lane::V3<T>& vtd, T g_star, T a,
                                   T damp_t_n, T root_sn_m, T mu_s, T load) {
  const T st = T(8.0) * g_star * a;
  const T ct = damp_t_n * root_sn_m;
  lane::V3<T> ft = xi * -st - vtd * ct;
  const T fcrit = mu_s * load;
  const T ft2 = lane::norm2(ft);
  const bool slide = ft2 > fcrit * fcrit;
  const T scale = Coef::quot(fcrit, Coef::sqrt(slide ? ft2 : T(1)));
  ft = lane::select(slide, ft * scale, ft);
  // One division for the three components.
  const T inv_st = Coef::quot(T(1), st > T(0) ? st : T(1));
  const lane::V3<T> reset = lane::select(st > T(0), ft * -inv_st, lane::V3<T>{T(0), T(0), T(0)});
  return {ft, lane::select(slide, reset, xi)};
}

// The torques of a tangential force ft acting at the contact point, lever_i from i's centre
// along -n and lever_j from j's along +n: -lever (n x ft) for each.
template <class T>
struct Torques {
  lane::V3<T> i, j;
};
template <class T>
PDEM_HD inline Torques<T> torques(const lane::V3<T>& n, const lane::V3<T>& ft, T lever_i,
                                  T lever_j) {
  const lane::V3<T> c = lane::cross(n, ft);
  return {c * -lever_i, c * -lever_j};
}

}  // namespace pdem::mindlin
