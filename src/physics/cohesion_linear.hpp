// SPDX-License-Identifier: Apache-2.0
// EDEM's linear cohesion on top of Hertz-Mindlin: an attraction F = k A over the overlap lens,
// A = pi a_l^2 its area (EDEM Theory Reference Guide, "Linear Cohesion").
//   parameters: the cohesion energy density k (PairParams::cohesion, J/m^3)
//   contact memory: none
//   acts: only while the bodies overlap (the lens has no area otherwise)
// Functions on one lane (physics/lane.hpp).
#pragma once

#include "physics/jkr.hpp"
#include "physics/lane.hpp"

namespace pdem::linear_cohesion {

// The lens' squared radius for two spheres d2 = |x_i - x_j|^2 apart: the lens plane lies
// (d2 + r_i^2 - r_j^2) / 2d from i's centre.
template <class T>
PDEM_HD inline T lens_sq(T d2, T inv_dist, T r_i, T r_j) {
  const T xl = (d2 + r_i * r_i - r_j * r_j) * (T(0.5) * inv_dist);
  return clamp0(r_i * r_i - xl * xl);
}

// The same for a sphere whose centre lies `dist` from a plane wall.
template <class T>
PDEM_HD inline T wall_lens_sq(T r_i, T dist) {
  return clamp0(r_i * r_i - dist * dist);
}

// The attraction's size k pi a_l^2 (subtracted from the Hertz force).
template <class T>
PDEM_HD inline T attraction(T k, T lens_sq) {
  return k * T(jkr::k_pi) * lens_sq;
}

}  // namespace pdem::linear_cohesion
