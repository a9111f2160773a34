// SPDX-License-Identifier: Apache-2.0
// EDEM's hysteretic spring (Walton & Braun 1986): loading along K1 = 5 R* min(Y1, Y2), unloading
// and reloading along K2 = K1 / e^2 about the residual overlap delta_0 = delta_max (1 - K1/K2).
//   parameters: the yield strengths (PairParams::yield_strength, the smaller of the pair's) and
//               the restitution e (PairParams::restitution)
//   contact memory: the largest overlap delta_max (ContactHistory::delta_max)
//   acts: only while the bodies overlap; it is not damped (the hysteresis dissipates)
// Functions on one lane (physics/lane.hpp).
#pragma once

#include "physics/lane.hpp"

namespace pdem::hysteretic {

// The pair's yield strength: the weaker material's.
inline double pair_yield(double y1, double y2) {
  return y1 < y2 ? y1 : y2;
}

// The normal force at overlap d, raising the contact's delta_max to d where d passes it.
template <class T>
PDEM_HD inline T force(T r_eff, T yield, T restitution, T d, T& delta_max) {
  const T k1 = T(5.0) * r_eff * yield;
  const T k2 = k1 / (restitution * restitution);
  delta_max = d >= delta_max ? d : delta_max;
  const T d0 = delta_max * (T(1.0) - k1 / k2);
  return greater(T(0.0), lesser(k1 * d, k2 * (d - d0)));
}

}  // namespace pdem::hysteretic
