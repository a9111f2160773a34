// SPDX-License-Identifier: Apache-2.0
// Rebound restitution of green-pellet impacts (the calibrated pellet of data/materials.toml,
// Barbabela e Silva 2017: G = 1.8 MPa, nu = 0.25, rho = 3150 kg/m^3, R = 6 mm) against the pair's
// e, at impact speeds 0.1-5 m/s.
//
// With the EDEM dashpot (EDEM Theory Reference Guide, after Tsuji et al. 1992: beta(e),
// coefficient ~ delta^{1/4}) and the damped force not clamped while the bodies overlap, the
// damped Hertz impact is self-similar, so the rebound restitution is e at every speed (clamping
// would give 0.21 for e = 0.05). The tolerance, 3 %, has to cover the time integration only. That
// error is first order in dt for strong damping (the dashpot sees the half-step velocity): at
// dt = t_c/N, e = 0.05 comes back as
// 0.0326 (N = 10), 0.0423 (20), 0.0464 (50), 0.0481 (100), 0.0491 (200), 0.0496 (500); e = 0.08
// as 0.0637, 0.0716, 0.0763, 0.0784, 0.0790, 0.0796; e = 0.3 and 0.9 are within 1.5 % from N = 10.
// Those figures were for dashpots fed the half-step velocity; they now see the velocity predicted
// at the force's time (v + dt/2 F/m), which makes the error second order: the checks run at
// t_c/200 and at t_c/50.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/scenario.hpp"

namespace pdem::test {
namespace {

constexpr double k_radius = 6e-3;
const double k_restitutions[] = {0.05, 0.08, 0.3, 0.9};
const double k_speeds[] = {0.1, 0.5, 1.0, 2.0, 5.0};

enum class Partner { pellet, steel_plane, fixed_pellet };

// Rebound restitution of a pellet against `partner` at relative impact speed v, dt = t_c / n.
double rebound(Partner partner, double e, double v, double n) {
  Interaction in;
  in.restitution = e;
  in.mu_s = 0.3;  // normal impacts: friction plays no part
  // Material 0 pellet, 1 steel (the calibrated set).
  Model model = make_model({pellet_material(), steel_material()}, in);
  model.skin = 0.1 * k_radius;
  const double mass = sphere_mass(k_radius, model.materials[0].density);
  const bool plane = partner == Partner::steel_plane;
  if (plane) add_plane(model, {0, 0, 0}, {0, 0, 1}, 1);
  const double m_eff = partner == Partner::pellet ? 0.5 * mass : mass;
  const double r_eff = plane ? k_radius : 0.5 * k_radius;
  const HertzImpact h = hertz_impact(model.pair(0, plane ? 1 : 0).e_star, r_eff, m_eff, v);
  model.dt = h.duration / n;
  const double gap = v * model.dt;  // one step's approach
  std::vector<ParticleInit> bodies;
  switch (partner) {
    case Partner::pellet:  // both move at v/2 towards each other
      bodies = {{0, k_radius, {-k_radius - 0.5 * gap, 0, 0}, {0.5 * v, 0, 0}, {}, false},
                {0, k_radius, {k_radius + 0.5 * gap, 0, 0}, {-0.5 * v, 0, 0}, {}, false}};
      break;
    case Partner::steel_plane:
      bodies = {{0, k_radius, {0, 0, k_radius + gap}, {0, 0, -v}, {}, false}};
      break;
    case Partner::fixed_pellet:
      // A kinematic pellet (a fixed layer, as in the source study's drop test) does not yield: the
      // free pellet must rebound with e, i.e. the contact's m* is its own mass, as for a wall.
      bodies = {{0, k_radius, {0, 0, 2.0 * k_radius + gap}, {0, 0, -v}, {}, false},
                {0, k_radius, {0, 0, 0}, {}, {}, true}};
      break;
  }
  const ImpactResult r =
      run_impact(model, bodies, plane ? Target::plane : Target::particle, 20.0 * h.duration);
  EXPECT_TRUE(r.ended) << "e = " << e << " v = " << v;
  if (partner == Partner::fixed_pellet) {
    EXPECT_EQ(r.vel[1].z, 0.0);
  }
  return partner == Partner::pellet ? (r.vel[1].x - r.vel[0].x) / v : r.vel[0].z / v;
}

void check_all(Partner partner, const char* what, double n) {
  for (const double e : k_restitutions) {
    for (const double v : k_speeds) {
      const double e_out = rebound(partner, e, v, n);
      std::printf("%-20s t_c/%.0f  e %.2f  v %.1f m/s  e_out %.5f (%+.2e)\n", what, n, e, v, e_out,
                  e_out / e - 1.0);
      EXPECT_NEAR(e_out / e, 1.0, 0.03) << what << " e = " << e << " v = " << v;
    }
  }
}

TEST(restitution, pellet_on_pellet) {
  check_all(Partner::pellet, "pellet-pellet", 200.0);
}
TEST(restitution, pellet_on_steel_plane) {
  check_all(Partner::steel_plane, "pellet-steel plane", 200.0);
}
TEST(restitution, pellet_on_fixed_pellet) {
  check_all(Partner::fixed_pellet, "pellet-fixed pellet", 200.0);
}

// A coarser step, t_c/50: the dashpots see the velocity predicted at the force's time, so the
// error stays second order (measured: +1.7 % at e = 0.05, +1.0 % at 0.08, +0.8 % at 0.3,
// +0.05 % at 0.9). At the default dt = T_R/4 (t_c/15 for a pellet on steel at 1 m/s) the
// same scheme gives +5.0 %, +5.8 %, +3.2 %, -0.06 % (docs/physics.md).
TEST(restitution, pellet_impacts_at_tc_over_50) {
  check_all(Partner::steel_plane, "pellet-steel plane", 50.0);
  check_all(Partner::pellet, "pellet-pellet", 50.0);
  check_all(Partner::fixed_pellet, "pellet-fixed pellet", 50.0);
}

}  // namespace
}  // namespace pdem::test
