// SPDX-License-Identifier: Apache-2.0
// Hertz-Mindlin with JKR cohesion (as EDEM documents it) against its closed forms (Johnson,
// Kendall & Roberts 1971, Proc. R. Soc. Lond. A 324, 301-313; EDEM's JKR documentation; gamma the
// energy per surface):
// zero-load contact radius a_0 = (9 pi gamma R*^2 / E*)^{1/3}, force -8/3 pi gamma R* when the
// surfaces touch, largest pull 3 pi gamma R* in a slow displacement-controlled separation, and the
// break at delta_c (pdem::jkr::break_overlap), plus the a(delta) solver itself.
#include "physics/jkr.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/scenario.hpp"

namespace pdem::test {
namespace {

constexpr double k_radius = 6e-3;

// The JKR pairs of the calibrated set in data/materials.toml (Barbabela e Silva 2017):
// pellet-pellet (1.5 J/m^2, and 2.7 for wet feed) and pellet-steel (0.5 J/m^2, a wall contact
// with R* = R).
struct JkrCase {
  const char* name;
  double gamma;
  bool wall;
};
const JkrCase k_cases[] = {{"pellet-pellet", 1.5, false},
                           {"pellet-pellet wet", 2.7, false},
                           {"pellet-steel wall", 0.5, true}};

// Material 0 pellet, 1 steel; every pair JKR with `gamma`, restitution e.
Model jkr_model(double gamma, double e) {
  Interaction in;
  in.restitution = e;
  in.mu_s = 0.3;
  in.gamma = gamma;
  // Contact spheres 1 % larger than the pellets (100 um here, against |delta_c| of a few um), so
  // that the contacts follow JKR's law all the way down to delta_c (jkr_model_edem_default: at
  // the physical radius).
  Material pellet = pellet_material();
  pellet.contact_radius_factor = 1.01;
  Model m = make_model({pellet, steel_material()}, in);
  m.normal = NormalModel::jkr;
  m.skin = 0.1 * k_radius;
  return m;
}

double length_unit(double gamma, double r, double e) {  // u = (gamma^2 R* / E*^2)^{1/3}
  return std::cbrt(gamma * gamma * r / (e * e));
}

// Two pellets (ids 0, 1) along x with overlap `delta`, or one pellet at overlap `delta` with
// a steel plane z = 0 (added to the model).
std::vector<ParticleInit> place(Model& model, const JkrCase& c, double delta, bool fixed) {
  if (c.wall) {
    add_plane(model, {0, 0, 0}, {0, 0, 1}, 1);
    return {{0, k_radius, {0, 0, k_radius - delta}, {}, {}, fixed}};
  }
  const double x = k_radius - 0.5 * delta;
  return {{0, k_radius, {-x, 0, 0}, {}, {}, fixed}, {0, k_radius, {x, 0, 0}, {}, {}, fixed}};
}

// Overlap and normal force (+ repulsive) on particle 0 of such a set-up.
struct Probe {
  double overlap, force;
};
Probe probe(const State& s, bool wall) {
  const std::size_t i = index_of(s, 0);
  if (wall) {
    return {k_radius - s.p.pos[i].z, s.p.force[i].z};
  }
  const std::size_t j = index_of(s, 1);
  const Vec3 d = s.p.pos[i] - s.p.pos[j];
  return {2.0 * k_radius - norm(d), dot(s.p.force[i], d / norm(d))};
}

// The contact between particle 0 and its partner stepped until it breaks (no force): the
// largest pull on the way, where it was, the last attached overlap and the first detached probe.
struct Separation {
  double min_force = 0.0, min_at = 0.0, last_attached = 0.0;
  Probe detached{};
};
Separation separate(const Model& model, State& s, bool wall) {
  Separation out;
  for (int guard = 0; guard < 10'000'000; ++guard) {
    step(model, s);
    out.detached = probe(s, wall);
    if (out.detached.force == 0.0) break;
    out.last_attached = out.detached.overlap;
    if (out.detached.force < out.min_force) {
      out.min_force = out.detached.force;
      out.min_at = out.detached.overlap;
    }
  }
  return out;
}

TEST(jkr, contact_radius_round_trip) {
  // a -> delta(a) -> a(delta) on the stable branch, and delta -> a -> delta(a), for the calibrated
  // pairs and two extreme ones; relative 1e-9 in a, 1e-9 u in delta. The stable branch starts at
  // a_min = (pi gamma R^2 / (4 E))^{1/3} (d delta/d a = 0, delta_min = -2.5538 u), where the
  // inversion is ill-conditioned; the break at delta_c = -2.5449 u keeps a >= 1.083 a_min.
  struct Params {
    double r, e, g;
  };
  const Params sets[] = {{3e-3, 2.4e6, 1.5},
                         {6e-3, 4.8e6, 0.5},
                         {3e-3, 2.4e6, 2.7},
                         {1e-5, 1e11, 1e-3},
                         {0.1, 1e6, 50.0}};
  for (const Params& p : sets) {
    const double u = length_unit(p.g, p.r, p.e);
    const double a_min = std::cbrt(jkr::k_pi * p.g * p.r * p.r / (4.0 * p.e));
    const double a_0 = std::cbrt(9.0 * jkr::k_pi * p.g * p.r * p.r / p.e);
    const double delta_c = jkr::break_overlap(p.r, p.e, p.g);
    // delta_c = -2.5449 u lies above the displacement-controlled minimum -2.5538 u.
    EXPECT_NEAR(delta_c / u, -2.5449, 1e-3);
    EXPECT_GT(delta_c, jkr::overlap_at(a_min, p.r, p.e, p.g));
    EXPECT_NEAR(jkr::overlap_at(a_min, p.r, p.e, p.g) / u, -2.5538, 1e-3);
    // The zero-load point: delta_0 = a_0^2 / (3 R*) = 3.0937 u, F(a_0) = 0.
    EXPECT_NEAR(jkr::overlap_at(a_0, p.r, p.e, p.g) / u, 3.0937, 1e-3);
    EXPECT_NEAR(jkr::force_at(a_0, p.r, p.e, p.g), 0.0, 1e-12 * jkr::k_pi * p.g * p.r);
    double worst_a = 0.0, worst_d = 0.0;
    for (double a = 1.083 * a_min; a < 1e3 * a_0; a *= 1.01) {
      const double d = jkr::overlap_at(a, p.r, p.e, p.g);
      const double back = jkr::contact_radius(d, p.r, p.e, p.g);
      worst_a = std::fmax(worst_a, std::fabs(back / a - 1.0));
      EXPECT_NEAR(back / a, 1.0, 1e-9) << "a/a_0 = " << a / a_0;
    }
    for (double d = delta_c; d < 1e6 * u; d = d < u ? d + 0.01 * u : d * 1.01) {
      const double a = jkr::contact_radius(d, p.r, p.e, p.g);
      EXPECT_GT(a, a_min) << "delta/u = " << d / u;  // stable branch
      const double back = jkr::overlap_at(a, p.r, p.e, p.g);
      worst_d = std::fmax(worst_d, std::fabs(back - d) / std::fmax(u, std::fabs(d)));
      EXPECT_NEAR(back, d, 1e-9 * std::fmax(u, std::fabs(d))) << "delta/u = " << d / u;
    }
    std::printf(
        "round trip R %.0e E %.0e gamma %.0e: worst |da|/a %.1e, |d delta|/max(u,|delta|) "
        "%.1e\n",
        p.r, p.e, p.g, worst_a, worst_d);
  }
  // No cohesion: Hertz, a = sqrt(R delta).
  EXPECT_DOUBLE_EQ(jkr::contact_radius(1e-6, 3e-3, 2.4e6, 0.0), std::sqrt(3e-3 * 1e-6));
  EXPECT_EQ(jkr::contact_radius(-1e-6, 3e-3, 2.4e6, 0.0), 0.0);
}

TEST(jkr, warm_started_root_matches_closed_form) {
  // The law solves x^4 - cR x - R delta = 0 (a = x^2) by Halley's method from the previous
  // step's root (kept as a float), the closed form only for a new contact or when Halley has
  // not converged in k_halley_max steps. Walk delta up from delta_c to 1e4 u and back down in
  // steps of h max(u, |delta|): the closed form must agree with a long-double reference to 1e-14
  // relative (rounding), the warm start to 1e-10 (jkr.hpp: C dx^3 after a last step of at most
  // 1e-4 x), and converge unaided for steps up to 0.1.
  struct Params {
    double r, e, g;
  };
  const Params sets[] = {
      {3e-3, 2.4e6, 1.5}, {6e-3, 4.8e6, 0.5}, {1e-5, 1e11, 1e-3}, {0.1, 1e6, 50.0}};
  for (const Params& p : sets) {
    const double u = length_unit(p.g, p.r, p.e);
    const double cr = std::sqrt(4.0 * jkr::k_pi * p.g / p.e) * p.r;
    const double delta_c = jkr::break_overlap(p.r, p.e, p.g);
    for (const double h : {1e-4, 1e-2, 0.1}) {
      double worst_warm = 0.0, worst_closed = 0.0;
      int fallbacks = 0, solves = 0;
      float seed = 0.0f;
      for (int down = 0; down < 2; ++down) {
        for (double d = down ? 1e4 * u : delta_c; down ? d >= delta_c : d < 1e4 * u;
             d += (down ? -h : h) * std::fmax(u, std::fabs(d))) {
          const double rd = p.r * d;
          const double closed = jkr::root_closed_form(cr, rd);
          double warm = seed > 0.0f ? jkr::root_halley(seed, cr, rd) : 0.0;
          if (warm == 0.0) {
            ++fallbacks;
            warm = closed;
          }
          long double ref = closed;  // Newton in long double: the reference root
          for (int it = 0; it < 8; ++it)
            ref -= (ref * ref * ref * ref - cr * ref - rd) / (4.0L * ref * ref * ref - cr);
          worst_warm = std::fmax(worst_warm, static_cast<double>(std::fabs(warm / ref - 1.0L)));
          worst_closed =
              std::fmax(worst_closed, static_cast<double>(std::fabs(closed / ref - 1.0L)));
          seed = static_cast<float>(warm);
          ++solves;
        }
      }
      std::printf(
          "warm start R %.2g E %.2g gamma %.2g step %.0e: %d solves, %d closed-form, "
          "worst relative error warm %.1e, closed form %.1e\n",
          p.r, p.e, p.g, h, solves, fallbacks, worst_warm, worst_closed);
      // The warm start stops after a step of at most 1e-4 x, which leaves C dx^3 (jkr.hpp); the
      // closed form is polished to rounding.
      EXPECT_LT(worst_warm, 1e-10);
      EXPECT_LT(worst_closed, 1e-14);
      EXPECT_LE(fallbacks, 2) << "Halley from the last root must converge for steps up to 0.1";
    }
  }
}

TEST(jkr, force_when_surfaces_touch) {
  // At delta = 0: F = -8/3 pi gamma R*. Evaluated at delta = 1e-9 u, which changes F by ~1e-9:
  // at delta = 0 exactly the narrow phase (step.cpp: overlap <= 0 and no attached history) skips
  // the pair before the law sees it, so bodies placed exactly touching do not attach.
  for (const JkrCase& c : k_cases) {
    Model model = jkr_model(c.gamma, 1.0);
    model.dt = 1e-6;
    const double r_eff = c.wall ? k_radius : 0.5 * k_radius;
    const double u = length_unit(c.gamma, r_eff, model.pair(0, c.wall ? 1 : 0).e_star);
    State s;
    for (const ParticleInit& b : place(model, c, 1e-9 * u, true)) add_particle(model, s, b);
    initialize(model, s);
    const Probe pr = probe(s, c.wall);
    ASSERT_GT(pr.overlap, 0.0) << c.name;
    ASSERT_LT(pr.overlap, 2e-9 * u) << c.name;
    const double expected = -8.0 / 3.0 * jkr::k_pi * c.gamma * r_eff;
    std::printf("%-18s F(0) = %.6e N, -8/3 pi gamma R* = %.6e N\n", c.name, pr.force, expected);
    EXPECT_NEAR(pr.force / expected, 1.0, 1e-6) << c.name;
  }
}

TEST(jkr, zero_load_contact_radius) {
  // Two free pellets (or a pellet and the steel plane) released at rest just touching (1e-9 u), no
  // gravity, damped (e = 0.3): they are pulled in and settle where the JKR force vanishes. The
  // contact radius there must be a_0 = (9 pi gamma R*^2 / E*)^{1/3} (1 %; reached to ~1e-6).
  for (const JkrCase& c : k_cases) {
    Model model = jkr_model(c.gamma, 0.3);
    const double r_eff = c.wall ? k_radius : 0.5 * k_radius;
    const double e_star = model.pair(0, c.wall ? 1 : 0).e_star;
    const double a0 = std::cbrt(9.0 * jkr::k_pi * c.gamma * r_eff * r_eff / e_star);
    // Period of small oscillations about the equilibrium, from the stiffness there
    // dF/d delta = (dF/da) / (d delta/da) at a_0.
    const double mass = sphere_mass(k_radius, model.materials[0].density);
    const double m_eff = c.wall ? mass : 0.5 * mass;
    const double h = 1e-6 * a0;
    const double k = (jkr::force_at(a0 + h, r_eff, e_star, c.gamma) -
                      jkr::force_at(a0 - h, r_eff, e_star, c.gamma)) /
                     (jkr::overlap_at(a0 + h, r_eff, e_star, c.gamma) -
                      jkr::overlap_at(a0 - h, r_eff, e_star, c.gamma));
    const double period = 2.0 * jkr::k_pi * std::sqrt(m_eff / k);
    model.dt = period / 200.0;
    State s;
    const double u = length_unit(c.gamma, r_eff, e_star);
    for (const ParticleInit& b : place(model, c, 1e-9 * u, false)) add_particle(model, s, b);
    initialize(model, s);
    while (s.time < 60.0 * period) step(model, s);
    const Probe pr = probe(s, c.wall);
    const double a = jkr::contact_radius(pr.overlap, r_eff, e_star, c.gamma);
    std::printf(
        "%-18s settled: delta %.6e m (a_0^2/(3R*) %.6e), a %.6e m (a_0 %.6e, %+.1e), "
        "F %.1e N\n",
        c.name, pr.overlap, a0 * a0 / (3.0 * r_eff), a, a0, a / a0 - 1.0, pr.force);
    EXPECT_NEAR(a / a0, 1.0, 0.01) << c.name;
    EXPECT_NEAR(pr.overlap / (a0 * a0 / (3.0 * r_eff)), 1.0, 0.01) << c.name;
  }
}

TEST(jkr, displacement_controlled_separation) {
  // Kinematic bodies (fixed: they keep their velocities), no damping (e = 1). Particle 0 starts
  // |delta_c| + 1 um clear of its partner and approaches at constant speed: no force until the
  // surfaces touch (approach/separation hysteresis), then the contact forms at delta = 0 with
  // -8/3 pi gamma R*. At the zero-load overlap it turns back and pulls away at the same speed:
  // the largest pull must be 3 pi gamma R* (1 %, at a^3 = 2.25 pi gamma R*^2/E*,
  // delta = -1.228 u), and the contact must break when the overlap drops below delta_c: the last
  // attached step at delta >= delta_c and within one step's displacement of it, the first
  // detached one below delta_c. The step moves u/2000, so the force minimum is sampled to 1e-6.
  for (const JkrCase& c : k_cases) {
    Model model = jkr_model(c.gamma, 1.0);
    const double r_eff = c.wall ? k_radius : 0.5 * k_radius;
    const double e_star = model.pair(0, c.wall ? 1 : 0).e_star;
    const double u = length_unit(c.gamma, r_eff, e_star);
    const double delta_c = jkr::break_overlap(r_eff, e_star, c.gamma);
    const double delta_0 = 3.0937 * u;
    const double speed = 1e-3;  // m/s; immaterial for kinematic bodies without damping
    model.dt = u / 2000.0 / speed;
    const double start = delta_c - 1e-6;
    State s;
    auto bodies = place(model, c, start, true);
    // Only particle 0 moves: towards the partner (-z onto the plane, +x towards particle 1).
    const Vec3 towards = c.wall ? Vec3{0, 0, -1} : Vec3{1, 0, 0};
    bodies[0].vel = towards * speed;
    for (const ParticleInit& b : bodies) add_particle(model, s, b);
    initialize(model, s);
    ASSERT_NEAR(probe(s, c.wall).overlap, start, 1e-12);
    // Approach.
    double first_touch_force = 0.0, first_touch_overlap = 0.0;
    for (;;) {
      step(model, s);
      const Probe pr = probe(s, c.wall);
      if (pr.overlap < 0.0) {
        ASSERT_EQ(pr.force, 0.0) << c.name << " pulled at a gap " << pr.overlap << " on approach";
      } else if (first_touch_force == 0.0) {
        first_touch_force = pr.force;
        first_touch_overlap = pr.overlap;
      }
      if (pr.overlap >= delta_0) break;
    }
    // Jump-in at delta = 0 (sampled at most one step, u/2000, later: the force has slope ~E*a).
    const double f_touch = -8.0 / 3.0 * jkr::k_pi * c.gamma * r_eff;
    EXPECT_NEAR(first_touch_force / f_touch, 1.0, 2e-3)
        << c.name << " first touch at delta = " << first_touch_overlap;
    // Separation.
    s.p.vel[index_of(s, 0)] = -towards * speed;
    const Separation sep = separate(model, s, c.wall);
    const double min_force = sep.min_force, min_at = sep.min_at, last_attached = sep.last_attached;
    const Probe pr = sep.detached;
    const double pull = 3.0 * jkr::k_pi * c.gamma * r_eff;
    const double step_len = speed * model.dt;
    std::printf(
        "%-18s largest pull %.6e N at delta %.4f u (3 pi gamma R* = %.6e N, %+.1e); "
        "broke between %.5f u and %.5f u (delta_c = %.5f u)\n",
        c.name, -min_force, min_at / u, pull, -min_force / pull - 1.0, last_attached / u,
        pr.overlap / u, delta_c / u);
    EXPECT_NEAR(-min_force / pull, 1.0, 0.01) << c.name;
    EXPECT_NEAR(min_at / u, -1.2277, 0.01) << c.name;
    EXPECT_GE(last_attached, delta_c) << c.name << ": broke early";
    EXPECT_LT(last_attached - delta_c, step_len * 1.0001) << c.name << ": broke late";
    EXPECT_LT(pr.overlap, delta_c) << c.name;
  }
}

TEST(jkr, contact_radius_bounds_how_far_past_touch_a_contact_holds) {
  // EDEM keeps a contact while the contact spheres overlap: with the contact radius equal to the
  // physical radius (its default, contact_radius_factor = 1) a JKR contact ends at touch, and the
  // largest pull in a slow separation is the force there, 8/3 pi gamma R*; contact spheres that
  // reach half of |delta_c| past each surface pair end it at -|delta_c| / 2. The same kinematic
  // approach and separation as above.
  for (const JkrCase& c : k_cases) {
    for (const double part : {0.0, 0.5}) {
      Model model = jkr_model(c.gamma, 1.0);
      const double r_eff = c.wall ? k_radius : 0.5 * k_radius;
      const double e_star = model.pair(0, c.wall ? 1 : 0).e_star;
      const double u = length_unit(c.gamma, r_eff, e_star);
      const double delta_c = jkr::break_overlap(r_eff, e_star, c.gamma);
      // reach = (f - 1) R per particle: a pellet pair has two, the plane none.
      const double reach = -part * delta_c;
      model.materials[0].contact_radius_factor = 1.0 + reach / (c.wall ? k_radius : 2 * k_radius);
      set_pair_reach(model);
      const double speed = 1e-3;
      model.dt = u / 2000.0 / speed;
      State s;
      auto bodies = place(model, c, 0.5 * u, true);
      const Vec3 towards = c.wall ? Vec3{0, 0, -1} : Vec3{1, 0, 0};
      bodies[0].vel = -towards * speed;  // separating from an overlap of u/2
      for (const ParticleInit& b : bodies) add_particle(model, s, b);
      initialize(model, s);
      const Separation sep = separate(model, s, c.wall);
      const double min_force = sep.min_force, last_attached = sep.last_attached;
      const double end = -reach, step_len = speed * model.dt;
      std::printf(
          "%-18s contact spheres %.2f |delta_c| past: broke at %.5f u (expected %.5f u), "
          "largest pull %.6e N\n",
          c.name, part, last_attached / u, end / u, -min_force);
      EXPECT_GE(last_attached, end) << c.name;
      EXPECT_LT(last_attached - end, step_len * 1.0001) << c.name;
      if (part == 0.0) {
        EXPECT_NEAR(-min_force / (8.0 / 3.0 * jkr::k_pi * c.gamma * r_eff), 1.0, 2e-3) << c.name;
      }
    }
  }
}

}  // namespace
}  // namespace pdem::test
