// SPDX-License-Identifier: Apache-2.0
// Relative-velocity-dependent rolling resistance (Ai et al. 2011, type A; Zhou et al. 1999): the
// torque opposes the pair's relative rolling, tau_i = -mu_r F_n R* w_r/|w_r|, w_r = w_i - w_j less
// its twist about n, capped at what stops w_r in one step.
//   parameters: mu_r (PairParams::mu_r); the load F_n is the normal part's `roll`
//   contact memory: none
//   acts: while the normal part does
// Functions on one lane (physics/lane.hpp).
#pragma once

#include <cmath>

#include "physics/lane.hpp"

namespace pdem::rvd {

// Adds the torque to the torques ti (on i) and tj (on j); nothing where the pair does not roll.
// ii, ij: the bodies' moments of inertia (ij 0 for a wall).
template <class T>
PDEM_HD inline void apply(const lane::V3<T>& wi, const lane::V3<T>& wj, const lane::V3<T>& n,
                          T mu_r, T load, T r_eff, T ii, T ij, T dt, lane::V3<T>& ti,
                          lane::V3<T>& tj) {
  const lane::V3<T> wr = lane::tangential(wi - wj, n);
  const T wr_len = std::sqrt(lane::norm2(wr));
  const T inertia = ij > T(0) ? ii * ij / (ii + (ij > T(0) ? ij : T(1))) : ii;
  const T t = lesser(mu_r * load * r_eff, inertia * wr_len / dt);
  const T f = t / (wr_len > T(0) ? wr_len : T(1));
  const bool on = wr_len > T(0);
  const lane::V3<T> tau = wr * f;
  ti = lane::select(on, ti - tau, ti);
  tj = lane::select(on, tj + tau, tj);
}

}  // namespace pdem::rvd
