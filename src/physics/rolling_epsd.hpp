// SPDX-License-Identifier: Apache-2.0
// Elastic-plastic spring-dashpot rolling resistance (Iwashita & Oda 1998; Ai et al. 2011, type C):
// a rolling spring k_r = 2.25 S_n mu_r^2 R*^2 (S_n = 2 E* a), its torque capped at mu_r F_n R*, a
// dashpot eta_r 2 sqrt(I_r k_r) while the spring holds, I_r the pair's rolling inertia about the
// contact point.
//   parameters: mu_r, the damping ratio eta_r (PairParams::rolling_damping); the load F_n is the
//               normal part's `roll`
//   contact memory: the spring's torque (the lists' `roll` arrays, PairList / WallList)
//   acts: while the normal part does
// Functions on one lane (physics/lane.hpp).
#pragma once

#include <cmath>

#include "physics/lane.hpp"

namespace pdem::epsd {

// Advances the spring torque m (kept per contact) and adds its torque to ti (on i) and tj (on j).
// a: the stiffnesses' radius; m_eff, lever_i, lever_j, ii, ij (0 for a wall): the pair's reduced
// mass, levers and moments of inertia.
template <class T>
PDEM_HD inline void apply(const lane::V3<T>& wi, const lane::V3<T>& wj, const lane::V3<T>& n,
                          T e_star, T a, T mu_r, T load, T r_eff, T eta_r, T m_eff, T lever_i,
                          T lever_j, T ii, T ij, T dt, lane::V3<T>& m, lane::V3<T>& ti,
                          lane::V3<T>& tj) {
  const lane::V3<T> wr = lane::tangential(wi - wj, n);
  const T sn = T(2.0) * e_star * a;
  const T kr = T(2.25) * sn * mu_r * mu_r * r_eff * r_eff;
  lane::V3<T> mk = lane::tangential(m, n) - wr * (kr * dt);
  const T mmax = mu_r * load * r_eff;
  const T mlen = std::sqrt(lane::norm2(mk));
  const bool yield = mlen > mmax;
  const T ms = mmax / (yield ? mlen : T(1));
  const T ri = ii + m_eff * lever_i * lever_i;
  const T rj = ij > T(0) ? ij + m_eff * lever_j * lever_j : T(0);
  const T ir = rj > T(0) ? ri * rj / (ri + rj) : ri;
  const T cd = eta_r * T(2.0) * std::sqrt(ir * kr);
  mk = lane::select(yield, mk * ms, mk);
  const lane::V3<T> tau = lane::select(yield, mk, mk - wr * cd);
  m = mk;
  ti = ti + tau;
  tj = tj - tau;
}

}  // namespace pdem::epsd
