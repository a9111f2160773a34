// SPDX-License-Identifier: Apache-2.0
#include "core/model.hpp"

#include <algorithm>
#include <cmath>

#include "physics/damping.hpp"
#include "physics/jkr.hpp"
#include "physics/normal_hertz.hpp"
#include "physics/normal_hysteretic.hpp"
#include "physics/tangential_mindlin.hpp"

namespace pdem {

// Each sub-model's header says how it mixes a pair (Hertz theory, Johnson 1985, Contact
// Mechanics, and EDEM's Hertz-Mindlin (no slip)).
void mix_pair(const Material& a, const Material& b, PairParams& p) {
  p.e_star = hertz::effective_modulus(a.youngs_modulus, a.poisson, b.youngs_modulus, b.poisson);
  p.g_star =
      mindlin::effective_shear_modulus(a.youngs_modulus, a.poisson, b.youngs_modulus, b.poisson);
  p.beta = dashpot::beta(p.restitution);
  p.yield_strength = hysteretic::pair_yield(a.yield_strength, b.yield_strength);
  p.jkr_c = jkr::overlap_law_c(p.gamma, p.e_star);
  p.damp_n = dashpot::normal_coefficient(p.beta);
  p.damp_t_n = dashpot::tangential_coefficient(p.damp_n, p.g_star, p.e_star, p.tangential_damping);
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
