// SPDX-License-Identifier: Apache-2.0
// Hertz's normal contact (Hertz 1882; Johnson 1985, Contact Mechanics, ch. 4), the normal part of
// EDEM's Hertz-Mindlin (no slip): F = 4/3 E* sqrt(R*) delta^{3/2} = 4/3 E* a delta, a = sqrt(R*
// delta).
//   parameters: E* (PairParams::e_star, effective_modulus())
//   contact memory: none
//   acts: only while the bodies overlap (delta > 0)
// The contact radius a also sets the stiffnesses of the dashpots and of Mindlin's tangential
// spring (physics/damping.hpp, tangential_mindlin.hpp). Functions on one lane (physics/lane.hpp).
#pragma once

#include <cmath>

#include "physics/lane.hpp"

namespace pdem::hertz {

// The pair's effective modulus: 1/E* = (1 - v1^2)/E1 + (1 - v2^2)/E2.
inline double effective_modulus(double e1, double v1, double e2, double v2) {
  return 1.0 / ((1.0 - v1 * v1) / e1 + (1.0 - v2 * v2) / e2);
}

// The contact radius a = sqrt(R* delta).
template <class T>
PDEM_HD inline T radius(T r_eff, T overlap) {
  return std::sqrt(r_eff * overlap);
}

// The elastic normal force 4/3 E* a delta.
template <class T>
PDEM_HD inline T force(T e_star, T a, T overlap) {
  return T(4.0 / 3.0) * e_star * a * overlap;
}

}  // namespace pdem::hertz
