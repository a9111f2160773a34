// SPDX-License-Identifier: Apache-2.0
// Energy conservation of elastic collisions, the Hertz rest overlap under gravity, and the
// Walton-Braun hysteretic spring's restitution (Walton & Braun 1986).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/scenario.hpp"

namespace pdem::test {
namespace {

constexpr double k_radius = 6e-3;

TEST(energy_and_rest, elastic_collisions_conserve_kinetic_energy) {
  // e = 1 (no dashpot) and mu = 0 (no tangential force): the contact force is conservative, so
  // the kinetic energy after the contact equals the one before. Velocity Verlet is symplectic:
  // its energy error over one contact is O((dt/t_c)^2) and does not drift; at dt = t_c/100 it is
  // ~1e-6 here, so 1e-4 (the brief's bound) tests the force law, not the integrator.
  struct Case {
    std::string name;
    bool plane;
    double r0, r1;       // radii of particle 0 and 1 (r1 unused against the plane)
    std::uint16_t mat1;  // material of particle 1 (or of the plane)
    Vec3 v0, v1;         // velocities
    double offset;       // impact parameter, as a fraction of r0 + r1 (0: head-on)
  };
  const Case cases[] = {
      {"pellet-pellet head-on", false, k_radius, k_radius, 0, {0.5, 0, 0}, {-0.5, 0, 0}, 0.0},
      {"pellet-pellet oblique", false, k_radius, k_radius, 0, {1.0, 0, 0}, {}, 0.5},
      {"pellet-steel ball oblique", false, k_radius, 9e-3, 1, {2.0, 0.3, 0}, {-0.5, 0, 0}, 0.3},
      {"pellet-steel plane 45 deg", true, k_radius, 0, 1, {1.0, 0.2, -1.0}, {}, 0.0},
      {"pellet-steel plane normal", true, k_radius, 0, 1, {0, 0, -5.0}, {}, 0.0},
  };
  Interaction in;  // restitution 1, mu 0
  for (const Case& c : cases) {
    Model model = make_model({pellet_material(), steel_material()}, in);
    model.skin = 0.1 * k_radius;
    const double m0 = sphere_mass(c.r0, model.materials[0].density);
    std::vector<ParticleInit> bodies;
    double t_c = 0.0;
    if (c.plane) {
      add_plane(model, {0, 0, 0}, {0, 0, 1}, c.mat1);
      t_c = hertz_impact(model.pair(0, c.mat1).e_star, c.r0, m0, -c.v0.z).duration;
      model.dt = t_c / 100.0;
      bodies = {{0, c.r0, {0, 0, c.r0 - c.v0.z * model.dt}, c.v0, {}, false}};
    } else {
      const double m1 = sphere_mass(c.r1, model.materials[c.mat1].density);
      const double vrel = c.v0.x - c.v1.x;
      t_c = hertz_impact(model.pair(0, c.mat1).e_star, c.r0 * c.r1 / (c.r0 + c.r1),
                         m0 * m1 / (m0 + m1), vrel)
                .duration;
      model.dt = t_c / 100.0;
      // Particle 1 at the origin; particle 0 on the -x side, offset along y, one step apart.
      const double sum = c.r0 + c.r1, b = c.offset * sum;
      const double x = std::sqrt(sum * sum - b * b) + vrel * model.dt;
      bodies = {{0, c.r0, {-x, b, 0}, c.v0, {}, false}, {c.mat1, c.r1, {}, c.v1, {}, false}};
    }
    const ImpactResult r =
        run_impact(model, bodies, c.plane ? Target::plane : Target::particle, 50.0 * t_c);
    ASSERT_TRUE(r.ended) << c.name;
    const double rel = r.ke_after / r.ke_before - 1.0;
    std::printf("%-28s KE before %.6e J after %.6e J (%+.1e)\n", c.name.c_str(), r.ke_before,
                r.ke_after, rel);
    EXPECT_LT(std::fabs(rel), 1e-4) << c.name;
  }
}

TEST(energy_and_rest, sphere_rests_at_hertz_overlap) {
  // A sphere released touching a plane (or a fixed sphere) under gravity, damped (e = 0.3),
  // settles where F_n = m g: delta = (3 m g / (4 E* sqrt(R*)))^{2/3}. Statics do not depend on
  // dt; after 40 periods of the contact oscillation (damping ratio 0.36) the remaining amplitude
  // is < 1e-30 of delta, so 0.5 % is met with a wide margin by a correct force law.
  struct Case {
    std::string name;
    Material ball;
    Material support;  // of the plane, or of the fixed sphere (same radius) when on_plane = false
    bool on_plane;
    double radius;
  };
  const Case cases[] = {
      {"pellet on steel plane", pellet_material(), steel_material(), true, k_radius},
      {"pellet on fixed pellet", pellet_material(), pellet_material(), false, k_radius},
      {"glass ball on rigid plane", make_material("glass", 48e9, 0.20, 2800.0),
       rigid_material(0.20), true, 0.01},
  };
  const double g = 9.81;
  for (const Case& c : cases) {
    Interaction in;
    in.restitution = 0.3;
    in.mu_s = 0.3;
    Model model = make_model({c.ball, c.support}, in);
    model.gravity = Vec3{0, 0, -g};
    model.skin = 0.1 * c.radius;
    const double mass = sphere_mass(c.radius, c.ball.density);
    const double r_eff = c.on_plane ? c.radius : 0.5 * c.radius;
    const double e_star = model.pair(0, 1).e_star;
    const double delta = std::pow(3.0 * mass * g / (4.0 * e_star * std::sqrt(r_eff)), 2.0 / 3.0);
    // Small-oscillation period about the rest point: stiffness dF/d delta = 1.5 m g / delta.
    const double period = 2.0 * k_pi * std::sqrt(mass / (1.5 * mass * g / delta));
    model.dt = period / 100.0;
    std::vector<ParticleInit> bodies;
    if (c.on_plane) {
      add_plane(model, {0, 0, 0}, {0, 0, 1}, 1);
      bodies = {{0, c.radius, {0, 0, c.radius}, {}, {}, false}};
    } else {
      bodies = {{0, c.radius, {0, 0, 2.0 * c.radius}, {}, {}, false},
                {1, c.radius, {}, {}, {}, true}};
    }
    State s;
    for (const ParticleInit& b : bodies) add_particle(model, s, b);
    initialize(model, s);
    while (s.time < 40.0 * period) step(model, s);
    const std::size_t i = index_of(s, 0);
    const double z_contact = c.on_plane ? 0.0 : c.radius;  // plane, or the fixed sphere's top
    const double overlap = c.radius - (s.p.pos[i].z - z_contact);
    std::printf("%-26s rest overlap %.6e m, Hertz %.6e m (%+.1e), |v| %.1e m/s\n", c.name.c_str(),
                overlap, delta, overlap / delta - 1.0, norm(s.p.vel[i]));
    EXPECT_NEAR(overlap / delta, 1.0, 0.005) << c.name;
    EXPECT_LT(norm(s.p.vel[i]), 1e-6 * delta / period) << c.name;
  }
}

TEST(energy_and_rest, hysteretic_spring_restitution) {
  // Walton & Braun: loading along K1 = 5 R* min(Y1, Y2), unloading along K2 = K1/e^2 from
  // delta_max to delta_0 = delta_max (1 - e^2): the elastic energy returned is e^2 of the work
  // done, so e_out = e at every speed, and delta_max = v sqrt(m*/K1). Linear springs without a
  // dashpot: the only error is the step in which the branch changes, O(dt/t_c) = 0.5 % at
  // dt = t_c/200, inside the brief's 3 %. Yield strength 0.1 MPa (an assumed pellet value).
  const double yield = 1e5;
  Material pellet = pellet_material();
  pellet.yield_strength = yield;
  for (const bool plane : {false, true}) {
    for (const double e : {0.05, 0.08, 0.3, 0.5, 0.9}) {
      Interaction in;
      in.restitution = e;
      Model model = make_model({pellet, steel_material()}, in);
      model.normal = NormalModel::hysteretic_spring;
      model.skin = 0.1 * k_radius;
      // Steel's yield strength is 0 in steel_material(): give it a large one so min(Y) = pellet's
      // (with 0 the pair would have no stiffness at all).
      model.materials[1].yield_strength = 1e9;
      set_pair(model, 0, 1, in);
      ASSERT_EQ(model.pair(0, 1).yield_strength, yield);
      const double mass = sphere_mass(k_radius, pellet.density);
      const double m_eff = plane ? mass : 0.5 * mass;
      const double r_eff = plane ? k_radius : 0.5 * k_radius;
      const double k1 = 5.0 * r_eff * yield;
      const double t_c = 0.5 * k_pi * std::sqrt(m_eff / k1) * (1.0 + e);
      model.dt = t_c / 200.0;
      if (plane) add_plane(model, {0, 0, 0}, {0, 0, 1}, 1);
      for (const double v : {0.1, 1.0, 5.0}) {
        std::vector<ParticleInit> bodies;
        if (plane) {
          bodies = {{0, k_radius, {0, 0, k_radius + v * model.dt}, {0, 0, -v}, {}, false}};
        } else {
          const double x = k_radius + 0.5 * v * model.dt;
          bodies = {{0, k_radius, {-x, 0, 0}, {0.5 * v, 0, 0}, {}, false},
                    {0, k_radius, {x, 0, 0}, {-0.5 * v, 0, 0}, {}, false}};
        }
        const ImpactResult r =
            run_impact(model, bodies, plane ? Target::plane : Target::particle, 20.0 * t_c);
        ASSERT_TRUE(r.ended);
        const double e_out = plane ? r.vel[0].z / v : (r.vel[1].x - r.vel[0].x) / v;
        const double dmax = v * std::sqrt(m_eff / k1);
        std::printf("hysteretic %-6s e %.2f v %.1f  e_out %.5f (%+.1e)  delta_max %.4e (%+.1e)\n",
                    plane ? "plane" : "pair", e, v, e_out, e_out / e - 1.0, r.max_overlap,
                    r.max_overlap / dmax - 1.0);
        EXPECT_NEAR(e_out / e, 1.0, 0.03) << "e = " << e << " v = " << v;
        EXPECT_NEAR(r.max_overlap / dmax, 1.0, 0.01) << "e = " << e << " v = " << v;
      }
    }
  }
}

}  // namespace
}  // namespace pdem::test
