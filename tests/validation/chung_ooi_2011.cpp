// SPDX-License-Identifier: Apache-2.0
// Chung & Ooi (2011) benchmark tests of single-contact DEM force laws (Granular Matter 13:643-656,
// doi 10.1007/s10035-011-0277-0), with the set-ups and analytic values of the paper's tables and
// figures. What each test checks and why its tolerance is what it is:
// tests/validation/chung_ooi_2011/README.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/scenario.hpp"

namespace pdem::test {
namespace {

constexpr double k_deg = k_pi / 180.0;

struct NamedMaterial {
  const char* name;
  double youngs, poisson, density;
};

// Test 1 and 2: elastic normal impact; the contact duration, the largest overlap and the largest
// force are checked against Hertz within 1 %. dt = t_c / 1000 and the start and end of contact
// are interpolated between steps, so the discretisation error is ~1e-5 of t_c: the 1 % of the
// paper's comparison is not used up by the integrator.
struct NormalCase {
  NamedMaterial mat;
  double radius;
  double speed;  // of each sphere (test 1) or of the sphere (test 2)
};

void check_hertz(const ImpactResult& r, const HertzImpact& h, const std::string& what) {
  ASSERT_TRUE(r.ended) << what;
  std::printf("%-26s t_c %.4e s (%+.2e)  delta_max %.4e m (%+.2e)  F_max %.4e N (%+.2e)\n",
              what.c_str(), r.duration(), r.duration() / h.duration - 1.0, r.max_overlap,
              r.max_overlap / h.delta_max - 1.0, r.max_force, r.max_force / h.force_max - 1.0);
  EXPECT_NEAR(r.duration() / h.duration, 1.0, 0.01) << what;
  EXPECT_NEAR(r.max_overlap / h.delta_max, 1.0, 0.01) << what;
  EXPECT_NEAR(r.max_force / h.force_max, 1.0, 0.01) << what;
}

TEST(chung_ooi_2011, test1_normal_impact_two_spheres) {
  // Reference values of Chung & Ooi (2011) (Hertz): delta_max, F_max, t_c.
  struct Row {
    NormalCase c;
    double delta_max, force_max, duration;
  };
  const Row rows[] = {
      {{{"glass", 48e9, 0.20, 2800.0}, 0.010, 10.0}, 274.1e-6, 10.70e3, 40.3e-6},
      {{{"limestone", 20e9, 0.25, 2500.0}, 0.010, 10.0}, 368.3e-6, 7.108e3, 54.2e-6},
  };
  for (const Row& row : rows) {
    const NormalCase& c = row.c;
    const Material m = make_material(c.mat.name, c.mat.youngs, c.mat.poisson, c.mat.density);
    Model model = make_model({m}, Interaction{});
    const double e_star = m.youngs_modulus / (2.0 * (1.0 - m.poisson * m.poisson));
    const double mass = sphere_mass(c.radius, m.density);
    const HertzImpact h = hertz_impact(e_star, 0.5 * c.radius, 0.5 * mass, 2.0 * c.speed);
    // The closed forms of the support code agree with the reference table (to its 4 digits).
    EXPECT_NEAR(h.delta_max / row.delta_max, 1.0, 1e-3) << c.mat.name;
    EXPECT_NEAR(h.force_max / row.force_max, 1.0, 1e-3) << c.mat.name;
    EXPECT_NEAR(h.duration / row.duration, 1.0, 2e-3) << c.mat.name;
    model.dt = h.duration / 1000.0;
    model.skin = 0.1 * c.radius;
    const double gap = 4.0 * c.speed * model.dt;
    const double x = c.radius + 0.5 * gap;
    const ImpactResult r = run_impact(model,
                                      {{0, c.radius, {-x, 0, 0}, {c.speed, 0, 0}, {}, false},
                                       {0, c.radius, {x, 0, 0}, {-c.speed, 0, 0}, {}, false}},
                                      Target::particle, 10.0 * h.duration);
    check_hertz(r, h, std::string("test1 ") + c.mat.name);
    // Elastic: each sphere leaves at its impact speed, reversed.
    EXPECT_NEAR(r.vel[0].x / -c.speed, 1.0, 1e-3) << c.mat.name;
    EXPECT_NEAR(r.vel[1].x / c.speed, 1.0, 1e-3) << c.mat.name;
  }
}

TEST(chung_ooi_2011, test2_normal_impact_sphere_rigid_plane) {
  struct Row {
    NormalCase c;
    double delta_max, force_max, duration;
  };
  const Row rows[] = {
      {{{"aluminium alloy", 70e9, 0.30, 2699.0}, 0.10, 0.2}, 49.72e-6, 11.37e3, 731.7e-6},
      {{{"magnesium alloy", 40e9, 0.35, 1800.0}, 0.10, 0.2}, 52.12e-6, 7.233e3, 767.1e-6},
  };
  for (const Row& row : rows) {
    const NormalCase& c = row.c;
    const Material m = make_material(c.mat.name, c.mat.youngs, c.mat.poisson, c.mat.density);
    Model model = make_model({m, rigid_material(c.mat.poisson)}, Interaction{});
    add_plane(model, {0, 0, 0}, {0, 0, 1}, 1);
    // Rigid plane: E* = E / (1 - nu^2) (Hertz theory, Johnson 1985).
    const double e_star = m.youngs_modulus / (1.0 - m.poisson * m.poisson);
    EXPECT_NEAR(model.pair(0, 1).e_star / e_star, 1.0, 1e-8);
    const double mass = sphere_mass(c.radius, m.density);
    const HertzImpact h = hertz_impact(e_star, c.radius, mass, c.speed);
    EXPECT_NEAR(h.delta_max / row.delta_max, 1.0, 1e-3) << c.mat.name;
    EXPECT_NEAR(h.force_max / row.force_max, 1.0, 1e-3) << c.mat.name;
    EXPECT_NEAR(h.duration / row.duration, 1.0, 2e-3) << c.mat.name;
    model.dt = h.duration / 1000.0;
    model.skin = 0.1 * c.radius;
    const double z = c.radius + 2.0 * c.speed * model.dt;
    const ImpactResult r =
        run_impact(model, {{0, c.radius, {0, 0, z}, {0, 0, -c.speed}, {}, false}}, Target::plane,
                   10.0 * h.duration);
    check_hertz(r, h, std::string("test2 ") + c.mat.name);
    EXPECT_NEAR(r.vel[0].z / c.speed, 1.0, 1e-3) << c.mat.name;
  }
}

// Sphere onto a rigid plane z = 0 with velocity (V_t, 0, -V_n) and spin (0, omega_y, 0); what
// came back, in Chung & Ooi's terms: the contact point's tangential velocity is
// V_ct = v_x - R omega_y, and their spin omega = -omega_y (negative when the rebound spin opposes
// rolling in the direction of V_t).
struct Oblique {
  double vt = 0.0, vn = 0.0, omega = 0.0, vct = 0.0;
};

struct PlaneImpactSetup {
  NamedMaterial mat;
  double radius, restitution, mu;
};

Oblique plane_impact(const PlaneImpactSetup& su, double vt, double vn, double omega_y) {
  const Material m = make_material(su.mat.name, su.mat.youngs, su.mat.poisson, su.mat.density);
  Interaction in;
  in.restitution = su.restitution;
  in.mu_s = su.mu;
  Model model = make_model({m, rigid_material(su.mat.poisson)}, in);
  add_plane(model, {0, 0, 0}, {0, 0, 1}, 1);
  const double mass = sphere_mass(su.radius, m.density);
  const HertzImpact h = hertz_impact(model.pair(0, 1).e_star, su.radius, mass, vn);
  model.dt = h.duration / 500.0;
  model.skin = 0.1 * su.radius;
  const double z = su.radius + 2.0 * vn * model.dt;
  const ImpactResult r =
      run_impact(model, {{0, su.radius, {0, 0, z}, {vt, 0, -vn}, {0, omega_y, 0}, false}},
                 Target::plane, 20.0 * h.duration);
  EXPECT_TRUE(r.ended) << su.mat.name;
  Oblique o;
  o.vt = r.vel[0].x;
  o.vn = r.vel[0].z;
  o.omega = -r.omega[0].y;
  o.vct = r.vel[0].x - su.radius * r.omega[0].y;
  return o;
}

// Linear interpolation in a digitised curve (x ascending).
double interpolate(const std::vector<std::pair<double, double>>& curve, double x) {
  if (x <= curve.front().first) return curve.front().second;
  for (std::size_t k = 1; k < curve.size(); ++k) {
    if (x <= curve[k].first) {
      const auto& [x0, y0] = curve[k - 1];
      const auto& [x1, y1] = curve[k];
      return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
    }
  }
  return curve.back().second;
}

TEST(chung_ooi_2011, test3_restitution_sphere_plane) {
  // e_out = e_in: the EDEM dashpot with beta(e) and no clamping of the damped force gives the
  // restitution exactly in the continuum limit (EDEM Theory Reference Guide; Tsuji et al. 1992);
  // 1 % leaves room for the dt = t_c/500 integration only. e_in = 0 is not in the engine's range
  // (beta(0) = -1 is a critically damped contact that never returns), so the smallest value is 0.1.
  const PlaneImpactSetup setups[] = {
      {{"aluminium oxide", 380e9, 0.23, 4000.0}, 2.5e-3, 1.0, 0.0},
      {{"cast iron", 100e9, 0.25, 7000.0}, 2.5e-3, 1.0, 0.0},
  };
  for (PlaneImpactSetup su : setups) {
    for (const double e : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}) {
      su.restitution = e;
      const Oblique o = plane_impact(su, 0.0, 3.9, 0.0);
      const double e_out = o.vn / 3.9;
      std::printf("test3 %-16s e_in %.2f e_out %.5f (%+.2e)\n", su.mat.name, e, e_out,
                  e_out / e - 1.0);
      EXPECT_NEAR(e_out / e, 1.0, 0.01) << su.mat.name << " e = " << e;
    }
  }
}

TEST(chung_ooi_2011, test4_oblique_impact) {
  // |V| = 3.9 m/s at angle theta from the normal, omega_0 = 0, e = 0.98, mu = 0.092.
  // Chung & Ooi's DEM curves (digitised from the paper's figures): tangential COR, rebound spin
  // (rad/s), rebound angle of the contact point (deg), against theta (deg). The aluminium alloy's
  // own points are digitised up to 20 deg; beyond 25 deg its curves coincide with the oxide's.
  using Curve = std::vector<std::pair<double, double>>;
  const Curve oxide_et = {{5.2, 0.948},  {10.2, 0.687}, {15.0, 0.624}, {20.1, 0.616}, {25.0, 0.634},
                          {30.1, 0.684}, {35.0, 0.737}, {40.0, 0.781}, {50, 0.845},   {60, 0.893}};
  const Curve alloy_et = {{5.1, 0.899},  {10, 0.671},   {15.1, 0.613}, {20.1, 0.609}, {25.0, 0.634},
                          {30.1, 0.684}, {35.0, 0.737}, {40.0, 0.781}, {50, 0.845},   {60, 0.893}};
  const Curve oxide_omega = {{5, -19},   {10, -213}, {15, -378}, {20, -511}, {25, -599},
                             {30, -617}, {35, -582}, {40, -545}, {50, -457}, {60, -357}};
  const Curve alloy_omega = {{5, -35},   {10, -224}, {15, -390}, {20, -519}, {25, -599},
                             {30, -617}, {35, -582}, {40, -545}, {50, -457}, {60, -357}};
  const Curve angle_curve = {{4.9, 3.76},   {10.0, -1.56}, {14.9, -5.54}, {20.0, -7.54},
                             {25.0, -7.54}, {29.9, -3.55}, {35.0, 3.43},  {39.9, 11.57},
                             {49.8, 29.35}, {60.0, 47.79}};
  struct Setup {
    PlaneImpactSetup impact;
    const Curve& et;
    const Curve& omega;
  };
  const Setup setups[] = {
      {{{"aluminium oxide", 380e9, 0.23, 4000.0}, 2.5e-3, 0.98, 0.092}, oxide_et, oxide_omega},
      {{{"aluminium alloy", 70e9, 0.33, 2700.0}, 2.5e-3, 0.98, 0.092}, alloy_et, alloy_omega},
  };
  const double v = 3.9;
  for (const Setup& setup : setups) {
    const PlaneImpactSetup& su = setup.impact;
    const double e = su.restitution, mu = su.mu;
    // The Coulomb limit acts on the elastic load, whose impulse is the whole normal impulse
    // (the dashpot's integrates to zero): the tangential impulse is exactly mu P.
    const double kappa = 1.0;
    for (const double theta :
         {5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 50.0, 60.0, 70.0, 80.0, 85.0}) {
      const double vt = v * std::sin(theta * k_deg), vn = v * std::cos(theta * k_deg);
      const Oblique o = plane_impact(su, vt, vn, 0.0);
      const double et = o.vt / vt;
      const double angle = std::atan2(o.vct, o.vn) / k_deg;
      const std::string what = std::string(su.mat.name) + " theta = " + std::to_string(theta);
      std::printf("test4 %-16s theta %4.1f  e_t %.4f  omega %8.2f rad/s  theta' %7.3f deg",
                  su.mat.name, theta, et, o.omega, angle);
      if (theta >= 40.0) {
        // Gross sliding throughout (tan theta > 3.5 mu (1 + e), theta > 32.5 deg): rigid-body
        // Coulomb impact with tangential impulse mu m (1 + e) V_n (the lever arm R - delta
        // lowers the spin by ~0.3 %).
        const double jt = mu * kappa * (1.0 + e) * vn;  // per unit mass
        const double et_cf = 1.0 - jt / vt;
        const double omega_cf = -2.5 * jt / su.radius;
        const double angle_cf = std::atan((vt - 3.5 * jt) / (e * vn)) / k_deg;
        std::printf("  | closed form %+.1e %+.1e %+.1e", et / et_cf - 1.0, o.omega / omega_cf - 1.0,
                    angle / angle_cf - 1.0);
        EXPECT_NEAR(et / et_cf, 1.0, 0.02) << what;
        EXPECT_NEAR(o.omega / omega_cf, 1.0, 0.02) << what;
        EXPECT_NEAR(angle / angle_cf, 1.0, 0.02) << what;
      }
      if (theta <= 60.0) {
        // Below ~32 deg the contact sticks for part of the impact and the result depends on the
        // tangential stiffness law; the reference is Chung & Ooi's own DEM curve for Hertz-
        // Mindlin (no slip). Tolerances: the curves are digitised from printed figures (about
        // +-0.01 in e_t, +-10 rad/s, +-0.5 deg at their scales) and the result in the stick
        // range depends on details the paper leaves open (how the tangential spring is rotated
        // and capped: the sliding reset alone moves e_t at 5 deg by 0.015). We allow e_t +-0.03,
        // omega +-25 rad/s, angle +-1.5 deg, about 5 % of each curve's range.
        const double d_et = et - interpolate(setup.et, theta);
        const double d_omega = o.omega - interpolate(setup.omega, theta);
        const double d_angle = angle - interpolate(angle_curve, theta);
        std::printf("  | paper %+.3f %+6.1f %+.2f", d_et, d_omega, d_angle);
        EXPECT_NEAR(d_et, 0.0, 0.03) << what;
        EXPECT_NEAR(d_omega, 0.0, 25.0) << what;
        EXPECT_NEAR(d_angle, 0.0, 1.5) << what;
      }
      std::printf("\n");
    }
  }
}

TEST(chung_ooi_2011, test5_oblique_impact_constant_normal_speed) {
  // V_n = 5 m/s, e = 1, mu = 0.3, R = 10 um. In gross sliding (V_t / (mu V_n) well above 7: the
  // contact point slides until the end) V'_ct / (mu V'_n) = V_t / (mu V_n) - 7 and
  // R omega' / (mu V_n) = -5. Elastic contact: no damping, kappa = 1.
  // Lever arm: the engine applies the tangential force at the contact plane, R - delta from the
  // centre, so the spin is smaller by the force-weighted mean overlap over R; for an elastic Hertz
  // impact <delta>_F = B(7/5, 1/2) / 2 delta_max = 0.8176 delta_max. That is 0.5 % for steel but
  // 2.2 % for polyethylene, whose overlap reaches 2.7 % of R here, so the closed form below keeps
  // it: R omega' / (mu V_n) = -5 (1 - 0.8176 delta_max / R).
  const PlaneImpactSetup setups[] = {
      {{"steel", 208e9, 0.30, 7850.0}, 1e-5, 1.0, 0.3},
      {{"polyethylene", 1e9, 0.40, 1400.0}, 1e-5, 1.0, 0.3},
  };
  const double vn = 5.0;
  const double mean_overlap = std::tgamma(1.4) * std::tgamma(0.5) / std::tgamma(1.9) / 2.0;
  for (const PlaneImpactSetup& su : setups) {
    const double e_star = su.mat.youngs / (1.0 - su.mat.poisson * su.mat.poisson);
    const HertzImpact h =
        hertz_impact(e_star, su.radius, sphere_mass(su.radius, su.mat.density), vn);
    const double omega_cf = -5.0 * (1.0 - mean_overlap * h.delta_max / su.radius);
    for (const double psi : {10.0, 13.0, 20.0, 30.0, 46.0}) {
      const double mu = su.mu;
      const Oblique o = plane_impact(su, psi * mu * vn, vn, 0.0);
      const double vct_n = o.vct / (mu * o.vn);
      const double omega_n = su.radius * o.omega / (mu * vn);
      const double vct_cf = psi - 2.0 + omega_cf;
      std::printf(
          "test5 %-16s Vt/(mu Vn) %5.1f  V'ct/(mu V'n) %8.4f (cf %8.4f, lever R: %5.1f)  "
          "R w'/(mu Vn) %8.4f (cf %7.4f, lever R: -5)\n",
          su.mat.name, psi, vct_n, vct_cf, psi - 7.0, omega_n, omega_cf);
      const std::string what = std::string(su.mat.name) + " psi = " + std::to_string(psi);
      EXPECT_NEAR(vct_n / vct_cf, 1.0, 0.02) << what;
      EXPECT_NEAR(omega_n / omega_cf, 1.0, 0.02) << what;
      EXPECT_NEAR(o.vn / vn, 1.0, 1e-3) << what;
    }
  }
}

// Test 6 and 8: beta = -V'_ct / V_ct against chi = 3.5 mu (1 + e) V_n / V_ct; in gross sliding
// (chi < 1) the closed form is beta = chi - 1 and tan theta' = (tan theta - 3.5 mu (1 + e)) / e
// with tan theta = V_ct / V_n: the Coulomb limit acts on the elastic load, so the tangential
// impulse is exactly mu times the normal impulse, as in Chung & Ooi's closed form. Tolerance 2 % on
// beta and tan theta' for chi <= 0.6: the elastic tangential compliance rounds the corner at chi =
// 1 (the paper's curve leaves the closed form by 0.014 at chi = 0.77) but is below 0.3 % at chi =
// 0.6 in our runs.
constexpr double k_test6_e = 0.5, k_test6_mu = 0.4;
const double k_sliding_chis[] = {0.1, 0.2, 0.3, 0.45, 0.6};

void check_sliding(const std::string& what, double chi, double vct, double vn, double vct_out,
                   double vn_out) {
  const double kappa = 1.0;
  const double b = -vct_out / vct;
  const double b_cf = kappa * chi - 1.0;
  const double tan_out = vct_out / vn_out;
  const double tan_cf = (vct / vn - 3.5 * k_test6_mu * kappa * (1.0 + k_test6_e)) / k_test6_e;
  std::printf("%-34s chi %.2f  beta %.5f (cf %.5f, %+.2e)  tan' %.4f (cf %.4f)\n", what.c_str(),
              chi, b, b_cf, b / b_cf - 1.0, tan_out, tan_cf);
  EXPECT_NEAR(b / b_cf, 1.0, 0.02) << what << " chi = " << chi;
  EXPECT_NEAR(tan_out / tan_cf, 1.0, 0.02) << what << " chi = " << chi;
  EXPECT_NEAR(vn_out / vn, k_test6_e, 0.01 * k_test6_e) << what << " chi = " << chi;
}

TEST(chung_ooi_2011, test6_spinning_sphere_on_plane) {
  // R = 0.1 m, V_n = 0.2 m/s, no tangential velocity, spin omega_0 giving a contact-point speed
  // V_ct = -omega_0 R (here omega_y = -V_ct / R); e = 0.5, mu = 0.4.
  const PlaneImpactSetup setups[] = {
      {{"aluminium alloy", 70e9, 0.33, 2700.0}, 0.1, k_test6_e, k_test6_mu},
      {{"nylon", 2.5e9, 0.40, 1000.0}, 0.1, k_test6_e, k_test6_mu},
  };
  const double vn = 0.2;
  for (const PlaneImpactSetup& su : setups) {
    for (const double chi : k_sliding_chis) {
      const double vct = 3.5 * su.mu * (1.0 + su.restitution) * vn / chi;
      const Oblique o = plane_impact(su, 0.0, vn, -vct / su.radius);
      check_sliding(std::string("test6 ") + su.mat.name, chi, vct, vn, o.vct, o.vn);
    }
  }
}

TEST(chung_ooi_2011, test7_two_spheres_opposite_spin) {
  // Identical spheres at +-0.2 m/s spinning +omega and -omega about the same axis: the contact
  // points move together, so no tangential force arises: V'_t = 0 and omega' = omega.
  const NamedMaterial mats[] = {{"aluminium alloy", 70e9, 0.33, 2700.0},
                                {"copper", 120e9, 0.35, 8900.0}};
  const double radius = 0.1, v = 0.2;
  for (const NamedMaterial& nm : mats) {
    const Material m = make_material(nm.name, nm.youngs, nm.poisson, nm.density);
    Interaction in;
    in.restitution = 0.5;
    in.mu_s = 0.4;
    Model model = make_model({m}, in);
    const double mass = sphere_mass(radius, m.density);
    const HertzImpact h = hertz_impact(model.pair(0, 0).e_star, 0.5 * radius, 0.5 * mass, 2 * v);
    model.dt = h.duration / 500.0;
    model.skin = 0.1 * radius;
    for (const double theta : {5.0, 25.0, 45.0, 65.0, 85.0}) {
      const double w = v / radius * std::tan(theta * k_deg);  // 0.175 ... 22.9 rad/s
      const double x = radius + 2.0 * v * model.dt;
      const ImpactResult r = run_impact(model,
                                        {{0, radius, {-x, 0, 0}, {v, 0, 0}, {0, w, 0}, false},
                                         {0, radius, {x, 0, 0}, {-v, 0, 0}, {0, -w, 0}, false}},
                                        Target::particle, 20.0 * h.duration);
      ASSERT_TRUE(r.ended);
      const std::string what = std::string(nm.name) + " omega = " + std::to_string(w);
      for (int k = 0; k < 2; ++k) {
        const double sign = k == 0 ? 1.0 : -1.0;
        EXPECT_LT(std::hypot(r.vel[k].y, r.vel[k].z), 1e-9 * v) << what;
        EXPECT_NEAR(r.omega[k].y / (sign * w), 1.0, 1e-9) << what;
        EXPECT_NEAR(r.vel[k].x / (-sign * 0.5 * v), 1.0, 0.01) << what;  // e = 0.5
      }
    }
  }
}

TEST(chung_ooi_2011, test8_spinning_sphere_on_large_sphere) {
  // A sphere of R = 0.1 m (V_n = 0.2 m/s, spin only) hits a sphere of R = 0.5 m at rest, same
  // material; "case A": the large sphere 1000x as dense and as stiff (nearly a rigid immovable
  // curved wall), "case B": 1000x as dense only. The gross-sliding closed form is the same as for
  // test 6 for any masses (a solid sphere's contact point takes 3.5 J_t / m* of relative speed
  // from a tangential impulse J_t), with V_ct, V_n the relative velocities.
  const NamedMaterial mats[] = {{"aluminium alloy", 70e9, 0.33, 2700.0},
                                {"nylon", 2.5e9, 0.40, 1000.0}};
  const double r1 = 0.1, r2 = 0.5, vn = 0.2;
  for (const NamedMaterial& nm : mats) {
    for (const bool case_a : {true, false}) {
      const Material small = make_material(nm.name, nm.youngs, nm.poisson, nm.density);
      const Material large = make_material("large", nm.youngs * (case_a ? 1000.0 : 1.0), nm.poisson,
                                           nm.density * 1000.0);
      Interaction in;
      in.restitution = k_test6_e;
      in.mu_s = k_test6_mu;
      Model model = make_model({small, large}, in);
      const double m1 = sphere_mass(r1, small.density), m2 = sphere_mass(r2, large.density);
      const HertzImpact h =
          hertz_impact(model.pair(0, 1).e_star, r1 * r2 / (r1 + r2), m1 * m2 / (m1 + m2), vn);
      model.dt = h.duration / 500.0;
      model.skin = 0.1 * r1;
      for (const double chi : k_sliding_chis) {
        const double vct = 3.5 * k_test6_mu * (1.0 + k_test6_e) * vn / chi;
        // Small sphere above, moving down onto the large one; n = +z from 2 to 1. Its contact
        // point is at -r1 z: velocity v - r1 (omega x z) => x-component v_x - r1 omega_y.
        const double z = r1 + r2 + 2.0 * vn * model.dt;
        const ImpactResult r =
            run_impact(model,
                       {{0, r1, {0, 0, z}, {0, 0, -vn}, {0, -vct / r1, 0}, false},
                        {1, r2, {0, 0, 0}, {}, {}, false}},
                       Target::particle, 20.0 * h.duration);
        ASSERT_TRUE(r.ended);
        const double vct_out = (r.vel[0].x - r1 * r.omega[0].y) - (r.vel[1].x + r2 * r.omega[1].y);
        const double vn_out = r.vel[0].z - r.vel[1].z;
        check_sliding(std::string("test8 ") + nm.name + (case_a ? " case A" : " case B"), chi, vct,
                      vn, vct_out, vn_out);
      }
    }
  }
}

}  // namespace
}  // namespace pdem::test
