// SPDX-License-Identifier: Apache-2.0
// Which force each part of a JKR contact sees ([contact] jkr_friction_load, jkr_rolling_load,
// jkr_stiffness), checked on the contact law itself against values computed here from the JKR
// equations alone: the contact radius a from delta(a) = a^2/R* - sqrt(4 pi gamma a / E*) by
// bisection on the stable branch, the net force F(a) = 4E*a^3/(3R*) - 4 sqrt(pi gamma E*) a^{3/2},
// its repulsive part 4E*a^3/(3R*), Hertz's 4/3 E* sqrt(R*) delta^{3/2}, and the pull-off 3 pi gamma
// R*.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/model.hpp"
#include "physics/contact_law.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

constexpr double k_pi = 3.14159265358979323846;
constexpr double k_r = 6e-3;     // both pellets, m
constexpr double k_gamma = 1.5;  // J/m^2, the calibrated pellet-pellet value
constexpr double k_mu = 0.3;     // sliding friction
constexpr double k_mu_r = 0.1;   // rolling friction

struct Law {
  PairParams p;
  double r_eff = 0.5 * k_r, m_eff = 0.0;
};

Law make_law(const char* roll, const char* friction, const char* stiffness) {
  Law law;
  const Material pellet = pellet_material();
  law.p.restitution = 0.05;
  law.p.mu_s = k_mu;
  law.p.mu_r = k_mu_r;
  law.p.gamma = k_gamma;
  mix_pair(pellet, pellet, law.p);
  law.p.roll_mode = std::string(roll) == "net" ? 1.0 : std::string(roll) == "hertz" ? 2.0 : 0.0;
  law.p.fric_po = std::string(friction) == "pulloff" ? 6.0 * k_pi * k_gamma : 0.0;
  law.p.stiff_overlap = std::string(stiffness) == "overlap" ? 1.0 : 0.0;
  const double m = pellet.density * 4.0 / 3.0 * k_pi * k_r * k_r * k_r;
  law.m_eff = 0.5 * m;
  return law;
}

// a(delta) on JKR's stable branch, by bisection (independent of the law's Halley/Ferrari solver).
double jkr_radius(double delta, double r, double e, double gamma) {
  auto d_of = [&](double a) { return a * a / r - std::sqrt(4.0 * k_pi * gamma * a / e); };
  double lo = std::cbrt(k_pi * gamma * r * r / (4.0 * e));  // where d(delta)/da = 0
  double hi = 1e-2;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (d_of(mid) < delta ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct Evaluated {
  ContactResult res;
  double a = 0.0, net = 0.0, repulsive = 0.0, hertz = 0.0;
};

// The contact at overlap delta, evaluated once from a fresh memory, with a tangential velocity
// vt along x (the spring's first step, no tangential dashpot velocity unless given), a normal
// dashpot velocity vn, and i spinning about y.
Evaluated evaluate(const Law& law, double delta, double vt, double vt_damp, double vn) {
  ContactGeometry g;
  g.n = {0, 0, 1};
  g.overlap = delta;
  g.r_eff = law.r_eff;
  g.m_eff = law.m_eff;
  g.lever_i = g.lever_j = k_r - 0.5 * delta;
  g.inertia_i = g.inertia_j = 0.4 * 2.0 * law.m_eff * k_r * k_r;
  g.v_contact = {vt, 0, 0};
  g.v_damp = {vt_damp, 0, vn};
  g.omega_i = {0, 1.0, 0};
  ContactHistory h;
  Vec3 roll;
  Evaluated out;
  out.res = contact_law<NormalModel::jkr, RollingModel::constant_torque>(g, law.p, h, roll, 1e-6);
  const double e = law.p.e_star, r = law.r_eff;
  out.a = jkr_radius(delta, r, e, k_gamma);
  out.repulsive = 4.0 * e * std::pow(out.a, 3) / (3.0 * r);
  out.net = out.repulsive - 4.0 * std::sqrt(k_pi * k_gamma * e) * std::pow(out.a, 1.5);
  out.hertz = delta > 0.0 ? 4.0 / 3.0 * e * std::sqrt(r) * std::pow(delta, 1.5) : 0.0;
  return out;
}

// The overlaps: light (a JKR contact near zero net load: its zero-load overlap is
// a0^2/(3R*), about 0.5 um here) and loaded (a few times the weight of a pellet).
const double k_overlaps[] = {0.6e-6, 5e-6, 40e-6};

TEST(jkr_loads, sliding_friction_sees_the_repulsive_part_or_the_pulloff_form) {
  for (const double delta : k_overlaps) {
    // A slip of 1 mm in the step (1000 m/s for 1 us): the Coulomb limit holds the whole force.
    const Evaluated rep =
        evaluate(make_law("repulsive", "repulsive", "contact_radius"), delta, 1e3, 0.0, 0.0);
    EXPECT_NEAR(rep.res.normal_force, rep.net, 1e-6 * rep.repulsive) << delta;
    EXPECT_NEAR(std::fabs(rep.res.force_i.x), k_mu * rep.repulsive, 1e-5 * k_mu * rep.repulsive)
        << delta;
    const Evaluated po =
        evaluate(make_law("repulsive", "pulloff", "contact_radius"), delta, 1e3, 0.0, 0.0);
    // |F + 2 F_pulloff|, F_pulloff = 3 pi gamma R*.
    const double limit = k_mu * std::fabs(po.net + 2.0 * 3.0 * k_pi * k_gamma * (0.5 * k_r));
    EXPECT_NEAR(std::fabs(po.res.force_i.x), limit, 1e-5 * limit) << delta;
    // At light load the pull-off form is about half the repulsive part (6 against 12 pi gamma R*
    // at zero net load).
    if (delta < 1e-6) {
      EXPECT_LT(std::fabs(po.res.force_i.x), 0.7 * std::fabs(rep.res.force_i.x));
    }
  }
}

TEST(jkr_loads, rolling_resistance_sees_the_repulsive_part_the_net_force_or_hertz) {
  for (const double delta : k_overlaps) {
    const double lever = k_r - 0.5 * delta;
    const Evaluated rep =
        evaluate(make_law("repulsive", "repulsive", "contact_radius"), delta, 0.0, 0.0, 0.0);
    EXPECT_NEAR(rep.res.roll_i, k_mu_r * rep.repulsive * lever, 1e-6 * rep.res.roll_i) << delta;
    const Evaluated net =
        evaluate(make_law("net", "repulsive", "contact_radius"), delta, 0.0, 0.0, 0.0);
    const double want_net = k_mu_r * std::max(0.0, net.net) * lever;
    EXPECT_NEAR(net.res.roll_i, want_net, 1e-5 * rep.res.roll_i) << delta;
    const Evaluated hz =
        evaluate(make_law("hertz", "repulsive", "contact_radius"), delta, 0.0, 0.0, 0.0);
    EXPECT_NEAR(hz.res.roll_i, k_mu_r * hz.hertz * lever, 1e-6 * k_mu_r * hz.hertz * lever)
        << delta;
    // Hertz's force of the overlap lies below the repulsive part (the adhesion widens a).
    EXPECT_LT(hz.res.roll_i, rep.res.roll_i) << delta;
  }
  // Attached in a gap (the contact holds past touch with larger contact spheres): Hertz's force
  // is zero there, and so is the rolling resistance.
  Law law = make_law("hertz", "repulsive", "contact_radius");
  law.p.reach_i = law.p.reach_j = 0.01;
  ContactGeometry g;
  g.n = {0, 0, 1};
  g.overlap = 0.0;
  g.r_eff = law.r_eff;
  g.m_eff = law.m_eff;
  g.lever_i = g.lever_j = k_r;
  g.inertia_i = g.inertia_j = 1e-9;
  ContactHistory h;
  Vec3 roll;
  (void)contact_law<NormalModel::jkr, RollingModel::constant_torque>(g, law.p, h, roll, 1e-6);
  g.overlap = -1e-7;
  const ContactResult r =
      contact_law<NormalModel::jkr, RollingModel::constant_torque>(g, law.p, h, roll, 1e-6);
  EXPECT_LT(r.normal_force, 0.0);  // still attached, pulling
  EXPECT_EQ(r.roll_i, 0.0);
}

TEST(jkr_loads, stiffness_from_the_contact_radius_or_from_the_overlap) {
  const double dt = 1e-6, vt = 1e-3, vn = 1e-3;
  for (const double delta : k_overlaps) {
    for (const char* mode : {"contact_radius", "overlap"}) {
      const Law law = make_law("repulsive", "repulsive", mode);
      const bool overlap = std::string(mode) == "overlap";
      // The spring's first step: F_t = -S_t vt dt with S_t = 8 G* a_s, no slip at this speed.
      const Evaluated ev = evaluate(law, delta, vt, 0.0, 0.0);
      const double a_s = overlap ? std::sqrt(law.r_eff * delta) : ev.a;
      const double st = 8.0 * law.p.g_star * a_s;
      EXPECT_NEAR(ev.res.force_i.x, -st * vt * dt, 1e-5 * st * vt * dt) << mode << " " << delta;
      // The normal dashpot: -2 sqrt(5/6) beta sqrt(S_n m*) v_n with S_n = 2 E* a_s.
      const Evaluated damped = evaluate(law, delta, 0.0, 0.0, vn);
      const double c =
          -k_two_sqrt_5_6 * law.p.beta * std::sqrt(2.0 * law.p.e_star * a_s * law.m_eff);
      EXPECT_NEAR(damped.res.normal_force - ev.res.normal_force, -c * vn, 1e-5 * c * vn)
          << mode << " " << delta;
    }
  }
}

}  // namespace
}  // namespace pdem::test
