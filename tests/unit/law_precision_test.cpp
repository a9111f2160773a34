// SPDX-License-Identifier: Apache-2.0
// The contact law with its coefficients rounded to float (physics/precision.hpp, the default)
// against the same law in double (CoefDouble), from the same inputs: every output within the
// error the rounding allows, and an impact's restitution and sliding impulse unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/model.hpp"
#include "physics/contact_law.hpp"

namespace pdem::test {
namespace {

// Green pellet on pellet (data/materials.toml, Barbabela e Silva 2017): E = 4.5 MPa, nu 0.25,
// e 0.05, mu 0.30, mu_r 0.10, gamma 1.5 J/m^2.
PairParams pellet_pair(double gamma) {
  Material pel;
  pel.poisson = 0.25;
  pel.shear_modulus = 1.8e6;
  pel.youngs_modulus = 2.0 * pel.shear_modulus * (1.0 + pel.poisson);
  pel.density = 3150.0;
  PairParams p;
  p.restitution = 0.05;
  p.mu_s = 0.30;
  p.mu_r = 0.10;
  p.gamma = gamma;
  mix_pair(pel, pel, p);
  return p;
}

double mag(const Vec3& v) {
  return std::sqrt(norm2(v));
}

// The rounding error allowed: each output goes through at most six float roundings of 2^-24
// (two conversions in, the square root, the quotient, the conversion out, and the coefficient
// it scales), so 6 * 2^-24 = 3.6e-7 of the largest term it enters; 1e-6 leaves room and still
// fails by three orders of magnitude if geometry were rounded to float (an overlap of 1e-5 m
// at 5 mm radii would err by 3e-4 of itself).
constexpr double k_tol = 1e-6;

template <NormalModel NM, RollingModel RM>
void same_within_rounding(std::uint32_t seed, double gamma) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto vec = [&](double s) {
    return Vec3{s * (2 * u(rng) - 1), s * (2 * u(rng) - 1), s * (2 * u(rng) - 1)};
  };
  const PairParams pp = pellet_pair(gamma);
  const double dt = 2e-5;
  int slides = 0, contacts = 0;
  for (int k = 0; k < 20000; ++k) {
    ContactGeometry g;
    const Vec3 n = vec(1.0);
    g.n = n * (1.0 / mag(n));
    const double ri = 0.004 + 0.004 * u(rng), rj = 0.004 + 0.004 * u(rng);
    g.overlap = 2e-4 * u(rng) - 2e-5;
    g.r_eff = ri * rj / (ri + rj);
    const double mi = 3150.0 * 4.18879 * ri * ri * ri, mj = 3150.0 * 4.18879 * rj * rj * rj;
    g.m_eff = mi * mj / (mi + mj);
    g.lever_i = ri - 0.5 * g.overlap;
    g.lever_j = rj - 0.5 * g.overlap;
    g.inertia_i = 0.4 * mi * ri * ri;
    g.inertia_j = 0.4 * mj * rj * rj;
    g.omega_i = vec(u(rng) < 0.1 ? 1e-12 : 20.0);
    g.omega_j = vec(20.0);
    g.v_contact = vec(0.05);
    g.v_damp = g.v_contact + vec(0.01);
    ContactHistory h;
    if (u(rng) < 0.8) {
      h.flags = ContactHistory::k_touching;
      h.shear = vec(u(rng) < 0.5 ? 1e-6 : 2e-5);  // some within the Coulomb limit, some past it
      h.delta_max = NM == NormalModel::jkr && gamma > 0.0
                        ? jkr::break_overlap(g.r_eff, pp.e_star, pp.gamma)
                        : 0.0;
      if (NM == NormalModel::jkr && gamma > 0.0)
        h.root = static_cast<float>(
            std::sqrt(jkr::contact_radius(std::max(g.overlap, 0.0), g.r_eff, pp.e_star, gamma)));
    }
    ContactHistory hs = h, hd = h;
    const ContactResult rs = contact_law<NM, RM, CoefSingle>(g, pp, hs, dt);
    const ContactResult rd = contact_law<NM, RM, CoefDouble>(g, pp, hd, dt);
    const double f = mag(rd.force_i);
    if (f == 0.0) {
      EXPECT_EQ(mag(rs.force_i), 0.0) << "contact " << k;
      continue;
    }
    ++contacts;
    // The Coulomb limit was reached: |F_t| = mu times the elastic load.
    ContactHistory hn = h;
    const double load = normal_part<NM>(g, pp, hn).load, fl = pp.mu_s * load;
    // Torques: the tangential force's and the rolling torque's, which may cancel; the error is
    // the rounding of each, so it is measured against the sum of their sizes.
    const double t = (f + pp.mu_r * load) * (g.lever_i + g.lever_j);
    slides += mag(rd.force_i - g.n * rd.normal_force) >= (1.0 - 1e-9) * fl ? 1 : 0;
    ASSERT_LE(mag(rs.force_i - rd.force_i), k_tol * f) << "contact " << k;
    ASSERT_LE(std::fabs(rs.normal_force - rd.normal_force), k_tol * f) << "contact " << k;
    ASSERT_LE(mag(rs.torque_i - rd.torque_i), k_tol * t) << "contact " << k;
    ASSERT_LE(mag(rs.torque_j - rd.torque_j), k_tol * t) << "contact " << k;
    ASSERT_LE(mag(hs.shear - hd.shear), k_tol * mag(hd.shear) + 1e-30) << "contact " << k;
    ASSERT_EQ(hs.root, hd.root) << "contact " << k;  // JKR's root stays in double
  }
  // The draws cover both sides of the Coulomb limit.
  EXPECT_GT(contacts, 10000);
  EXPECT_GT(slides, contacts / 10);
  EXPECT_LT(slides, contacts - contacts / 10);
}

TEST(LawPrecision, JkrWithRollingFrictionWithinRounding) {
  same_within_rounding<NormalModel::jkr, RollingModel::constant_torque>(11, 1.5);
}
TEST(LawPrecision, HertzMindlinWithinRounding) {
  same_within_rounding<NormalModel::hertz_mindlin, RollingModel::constant_torque>(12, 0.0);
  same_within_rounding<NormalModel::hertz_mindlin, RollingModel::none>(13, 0.0);
}

// A 5 mm pellet dropped on a rigid plate at 1 m/s, 30 degrees off the normal, spinning: the
// engine's velocity Verlet (half-step velocities, dashpots on the predicted velocity) with each
// law keeping its own memory. Normal and tangential restitution of the two within 1e-6.
template <class Coef>
void impact(double& e_n, double& v_t_out, double& w_out) {
  const PairParams pp = pellet_pair(0.0);
  const double r = 0.005, m = 3150.0 * 4.18879 * r * r * r, inertia = 0.4 * m * r * r;
  const double dt = 1e-6;
  Vec3 x{0.0, 0.0, r + 1e-6}, v{0.5, 0.0, -0.8660254037844386}, w{0.0, 30.0, 0.0};
  Vec3 f{}, tq{};
  ContactHistory h;
  for (int s = 0; s < 200000; ++s) {
    v += f * (0.5 * dt / m);
    w += tq * (0.5 * dt / inertia);
    const Vec3 vp = v + f * (0.5 * dt / m), wp = w + tq * (0.5 * dt / inertia);
    x += v * dt;
    f = tq = Vec3{};
    ContactGeometry g;
    g.n = Vec3{0.0, 0.0, 1.0};
    g.overlap = r - x.z;
    g.r_eff = r;
    g.m_eff = m;
    g.lever_i = std::max(0.0, x.z);
    g.inertia_i = inertia;
    g.omega_i = w;
    g.v_contact = v - cross(w, g.n) * g.lever_i;
    g.v_damp = vp - cross(wp, g.n) * g.lever_i;
    if (g.overlap > 0.0) {
      const ContactResult c =
          contact_law<NormalModel::hertz_mindlin, RollingModel::constant_torque, Coef>(g, pp, h,
                                                                                       dt);
      f = c.force_i;
      tq = c.torque_i;
    } else {
      h = ContactHistory{};
      if (s > 1000) break;  // it has left the plate
    }
    v += f * (0.5 * dt / m);
    w += tq * (0.5 * dt / inertia);
  }
  e_n = v.z / 0.8660254037844386;
  v_t_out = v.x;
  w_out = w.y;
}

TEST(LawPrecision, ImpactReboundSameWithinRounding) {
  double es, vs, ws, ed, vd, wd;
  impact<CoefSingle>(es, vs, ws);
  impact<CoefDouble>(ed, vd, wd);
  EXPECT_GT(ed, 0.0);  // it rebounded
  EXPECT_NEAR(es, ed, 1e-6 * ed);
  EXPECT_NEAR(vs, vd, 1e-6 * 0.5);
  EXPECT_NEAR(ws, wd, 1e-6 * 30.0);
  char text[64];
  std::snprintf(text, sizeof text, "%.9f", ed);
  RecordProperty("restitution_double", text);
  std::snprintf(text, sizeof text, "%.3e", es - ed);
  RecordProperty("restitution_mixed_minus_double", text);
}

}  // namespace
}  // namespace pdem::test
