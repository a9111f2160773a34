// SPDX-License-Identifier: Apache-2.0
#include "core/model.hpp"

#include <algorithm>
#include <cmath>

#include "physics/jkr.hpp"

namespace pdem {

void mix_pair(const Material& a, const Material& b, PairParams& p) {
  // Hertz theory (Johnson 1985, Contact Mechanics) and EDEM's Hertz-Mindlin (no slip):
  // 1/E* = (1-v1^2)/E1 + (1-v2^2)/E2, 1/G* = 2(2-v1)(1+v1)/E1 + 2(2-v2)(1+v2)/E2.
  p.e_star = 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngs_modulus +
                    (1.0 - b.poisson * b.poisson) / b.youngs_modulus);
  p.g_star = 1.0 / (2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / a.youngs_modulus +
                    2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / b.youngs_modulus);
  const double le = std::log(std::max(p.restitution, 1e-12));
  p.beta = p.restitution >= 1.0 ? 0.0 : le / std::sqrt(le * le + jkr::k_pi * jkr::k_pi);
  p.yield_strength = std::min(a.yield_strength, b.yield_strength);
  p.jkr_c = p.gamma > 0.0 ? std::sqrt(4.0 * jkr::k_pi * p.gamma / p.e_star) : 0.0;
  p.damp_n = -k_two_sqrt_5_6 * p.beta;
  // S_t / S_n = 8 G* a / (2 E* a) = 4 G* / E*, so sqrt(S_t m*) = sqrt(S_n m*) sqrt(4 G* / E*).
  p.damp_t_n = p.damp_n * std::sqrt(4.0 * p.g_star / p.e_star) * p.tangential_damping;
}

double rayleigh_time(const Material& m, double radius) {
  return jkr::k_pi * radius * std::sqrt(m.density / m.shear_modulus) /
         (0.1631 * m.poisson + 0.8766);
}

void set_pair_reach(Model& model) {
  const std::size_t n = model.nmat();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      PairParams& p = model.pairs[a * n + b];
      p.reach_i = model.materials[a].contact_radius_factor - 1.0;
      p.reach_j = model.materials[b].contact_radius_factor - 1.0;
    }
}

double max_attached_gap(const Model& model, double max_radius) {
  if (model.normal != NormalModel::jkr) return 0.0;
  double gap = 0.0;
  for (const auto& p : model.pairs) {
    if (p.gamma <= 0.0) continue;
    // R* is largest for a wall contact (R* = R); |delta_c| grows as R*^{1/3}.
    gap = std::max(gap, -jkr::break_overlap(max_radius, p.e_star, p.gamma));
  }
  return gap;
}

}  // namespace pdem
