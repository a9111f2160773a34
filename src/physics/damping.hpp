// SPDX-License-Identifier: Apache-2.0
// The dashpots of EDEM's Hertz-Mindlin (Tsuji et al. 1992; EDEM Theory Reference Guide): normal
// F_d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n with S_n = 2 E* a, beta = ln e / sqrt(ln^2 e + pi^2);
// tangential -2 sqrt(5/6) beta sqrt(S_t m*) v_t with S_t = 8 G* a (tangential_mindlin.hpp).
//   parameters: the restitution e, mixed into damp_n = -2 sqrt(5/6) beta and damp_t_n =
//               damp_n sqrt(4 G*/E*) (below; both dashpots scale with sqrt(S_n m*))
//   contact memory: none
// The velocities the dashpots see are those predicted at the force's time (ContactGeometry::
// v_damp): with the half-step velocity the rebound restitution errs to first order in dt.
// Functions on one lane (physics/lane.hpp).
#pragma once

#include <algorithm>
#include <cmath>

#include "physics/jkr.hpp"
#include "physics/lane.hpp"
#include "physics/pair_params.hpp"

namespace pdem::dashpot {

// beta = ln e / sqrt(ln^2 e + pi^2) of the pair's restitution e (0 for e >= 1: no damping).
inline double beta(double restitution) {
  const double le = std::log(std::max(restitution, 1e-12));
  return restitution >= 1.0 ? 0.0 : le / std::sqrt(le * le + jkr::k_pi * jkr::k_pi);
}

// The normal coefficient damp_n = -2 sqrt(5/6) beta.
inline double normal_coefficient(double beta) {
  return -k_two_sqrt_5_6 * beta;
}

// The tangential dashpot over sqrt(S_n m*): S_t / S_n = 8 G* a / (2 E* a) = 4 G* / E*, so
// sqrt(S_t m*) = sqrt(S_n m*) sqrt(4 G* / E*); `factor` scales it (1: EDEM's).
inline double tangential_coefficient(double damp_n, double g_star, double e_star, double factor) {
  return damp_n * std::sqrt(4.0 * g_star / e_star) * factor;
}

// sqrt(S_n m*) with S_n = 2 E* a, rounded where Coef says (physics/precision.hpp).
template <class Coef, class T>
PDEM_HD inline T root_sn_m(T e_star, T a, T m_eff) {
  return Coef::sqrt(T(2.0) * e_star * a * m_eff);
}

// The normal force fn with the dashpot's part for the normal velocity vn. Not clamped: the damped
// force may pull while the bodies overlap, which is what makes the rebound restitution equal e at
// every speed (Tsuji et al. 1992).
template <class T>
PDEM_HD inline T normal(T fn, T damp_n, T root_sn_m, T vn) {
  return fn - damp_n * root_sn_m * vn;
}

}  // namespace pdem::dashpot
