// SPDX-License-Identifier: Apache-2.0
// Rolling resistance (EDEM's rolling-friction models; Ai et al. 2011): EDEM's constant torque, the
// relative-velocity-dependent variant and the elastic-plastic spring-dashpot (EPSD), on a sphere
// rolling on a plane.
//
// Closed form for a solid sphere rolling without slip under a resisting torque mu_r F_n L:
// m a = F_t, I alpha = -F_t R_c - mu_r F_n L, a = alpha R_c (R_c the contact lever), so
// a = -mu_r g (L / R_c) / (1 + I / (m R_c^2)). The engine uses L = R_c = R - delta for the
// constant torque (the contact point's distance from the centre) and L = R* = R with R_c = R -
// delta for rvd/epsd; either way a = -(5/7) mu_r g (1 + O(delta/R)) and the stopping distance is
// s = v0^2 / (2 (5/7) mu_r g). A steel ball on steel rests at delta/R = 9e-6, so the lever arm
// changes s by < 1e-5: it does not matter at the 2 % of the check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "physics/pair_params.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

constexpr double k_radius = 0.01;
constexpr double k_g = 9.81;
constexpr double k_mu_r = 0.1;

const char* name_of(RollingModel rm) {
  return k_rolling_names[static_cast<int>(rm)];
}

// A steel ball (material 0) on a steel plane z = 0 (material 1), mu_s = 0.5 (rolls without
// slipping: the friction needed is 2/7 mu_r m g), e = 0.5, gravity (g sin theta, 0, -g cos theta)
// (a slope of angle theta, downhill +x). The ball starts resting at the Hertz overlap of its
// normal load, rolling at v0 along +x.
struct Rolling {
  Model model;
  State state;
  double rest_overlap = 0.0;
};

Rolling rolling_ball(RollingModel rm, double theta, double v0) {
  Interaction in;
  in.restitution = 0.5;
  in.mu_s = 0.5;
  in.mu_r = k_mu_r;
  in.rolling_damping = 0.3;  // epsd only
  const Material steel = steel_material();
  Rolling r{make_model({steel, steel}, in), State{}, 0.0};
  Model& m = r.model;
  m.rolling = rm;
  m.gravity = Vec3{k_g * std::sin(theta), 0, -k_g * std::cos(theta)};
  m.domain_min = Vec3{-1, -1, -1};
  m.domain_max = Vec3{2, 1, 1};
  m.skin = 0.1 * k_radius;
  add_plane(m, {0, 0, 0}, {0, 0, 1}, 1);
  const double mass = sphere_mass(k_radius, steel.density);
  const double e_star = m.pair(0, 1).e_star;
  const double load = mass * k_g * std::cos(theta);
  r.rest_overlap = std::pow(3.0 * load / (4.0 * e_star * std::sqrt(k_radius)), 2.0 / 3.0);
  // Fastest contact oscillation: the tangential spring against the rolling sphere's reduced
  // mass m/3.5, S_t = 8 G* a; 30 steps per period.
  const double a = std::sqrt(k_radius * r.rest_overlap);
  const double st = 8.0 * m.pair(0, 1).g_star * a;
  m.dt = 2.0 * k_pi * std::sqrt(mass / (3.5 * st)) / 30.0;
  add_particle(
      m, r.state,
      {0, k_radius, {0, 0, k_radius - r.rest_overlap}, {v0, 0, 0}, {0, v0 / k_radius, 0}, false});
  initialize(m, r.state);
  return r;
}

// Roll on the level until the ball has stopped; the distance travelled.
double stopping_distance(RollingModel rm, double v0) {
  Rolling r = rolling_ball(rm, 0.0, v0);
  const double t_stop = v0 / (5.0 / 7.0 * k_mu_r * k_g);
  State& s = r.state;
  while (s.time < 1.2 * t_stop) step(r.model, s);
  const std::size_t i = index_of(s, 0);
  EXPECT_LT(std::fabs(s.p.vel[i].x), 1e-3 * v0) << name_of(rm) << ": still moving";
  EXPECT_LT(std::fabs(s.p.omega[i].y) * k_radius, 1e-3 * v0) << name_of(rm) << ": still turning";
  return s.p.pos[i].x;
}

void check_stopping(RollingModel rm) {
  for (const double v0 : {0.2, 0.5}) {
    const double expected = v0 * v0 / (2.0 * 5.0 / 7.0 * k_mu_r * k_g);
    const double s = stopping_distance(rm, v0);
    std::printf("%-16s v0 %.1f m/s: stopped after %.6f m, v0^2/(2 (5/7) mu_r g) = %.6f m (%+.1e)\n",
                name_of(rm), v0, s, expected, s / expected - 1.0);
    EXPECT_NEAR(s / expected, 1.0, 0.02) << name_of(rm) << " v0 = " << v0;
  }
}

TEST(rolling_friction, constant_torque_stopping_distance) {
  check_stopping(RollingModel::constant_torque);
}

TEST(rolling_friction, rvd_stopping_distance) {
  check_stopping(RollingModel::rvd);
}

TEST(rolling_friction, epsd_stopping_distance) {
  // Once the rolling spring has reached its limit mu_r F_n R* (after a rotation of
  // mu_r F_n R / k_r = 2 delta / (6.75 mu_r R), 3e-5 rad here), the torque is the same as the
  // constant torque's, so the stopping distance is too.
  check_stopping(RollingModel::epsd);
}

TEST(rolling_friction, no_rolling_resistance_keeps_rolling) {
  // Control: without rolling resistance the ball rolls on at v0, so the stops above are the
  // rolling laws' doing. It starts with omega = v0/R while the contact lever is R - delta, a slip
  // of delta/R = 9e-6 that the damped tangential spring takes up: v drops by 2.5e-6 of v0.
  Rolling r = rolling_ball(RollingModel::none, 0.0, 0.5);
  while (r.state.time < 0.2) step(r.model, r.state);
  const std::size_t i = index_of(r.state, 0);
  EXPECT_NEAR(r.state.p.vel[i].x / 0.5, 1.0, 1e-5);
}

// A ball on a slope needs a rolling torque m g sin(theta) R to stay, and the rolling resistance
// holds up to mu_r F_n R = mu_r m g cos(theta) R: it must stay for tan(theta) < mu_r and roll
// down with a = (5/7) g (sin theta - mu_r cos theta) for tan(theta) > mu_r.
void check_slope(RollingModel rm) {
  {
    const double theta = std::atan(0.5 * k_mu_r);
    Rolling r = rolling_ball(rm, theta, 0.0);
    while (r.state.time < 0.5) step(r.model, r.state);
    const std::size_t i = index_of(r.state, 0);
    // The springs take up the load within microns: the ball moves by the tangential (and EPSD's
    // rolling) spring deflections only (F_t / S_t and M / k_r R, below 1e-6 m here).
    std::printf("%s tan(theta) = mu_r/2: moved %.3e m in 0.5 s, v %.1e m/s\n", name_of(rm),
                r.state.p.pos[i].x, r.state.p.vel[i].x);
    EXPECT_LT(std::fabs(r.state.p.pos[i].x), 1e-6) << name_of(rm);
    EXPECT_LT(std::fabs(r.state.p.vel[i].x), 1e-6) << name_of(rm);
  }
  {
    const double theta = std::atan(2.0 * k_mu_r);
    Rolling r = rolling_ball(rm, theta, 0.0);
    const double t = 0.3;
    while (r.state.time < t) step(r.model, r.state);
    const std::size_t i = index_of(r.state, 0);
    const double a_expected = 5.0 / 7.0 * k_g * (std::sin(theta) - k_mu_r * std::cos(theta));
    const double a = 2.0 * r.state.p.pos[i].x / (r.state.time * r.state.time);
    std::printf("%s tan(theta) = 2 mu_r: a = %.5f m/s^2, (5/7) g (sin - mu_r cos) = %.5f (%+.1e)\n",
                name_of(rm), a, a_expected, a / a_expected - 1.0);
    EXPECT_NEAR(a / a_expected, 1.0, 0.02) << name_of(rm);
  }
}

TEST(rolling_friction, epsd_holds_on_slope_below_mu_r) {
  check_slope(RollingModel::epsd);
}

TEST(rolling_friction, constant_torque_holds_on_slope_below_mu_r) {
  // The constant torque is set-valued at rest (any torque up to mu_r F_n R), which the kick
  // integrates implicitly: the ball must stay, not creep at the one-step spin dt T / I.
  check_slope(RollingModel::constant_torque);
}

// Three 12 mm pellets stacked on a steel plate, two side by side touching and one on top in the
// groove between them (the source's pellet-pellet and pellet-steel friction and rolling friction,
// no cohesion), at the default time step, 25 % of the Rayleigh time. The top pellet pushes
// each base pellet with m g / sqrt(3), outwards and down at 30 degrees from the vertical, at
// height R (1 + cos 30) and R sin 30 inwards of its contact with the plate: about that contact a
// torque of (1.866 / (2 sqrt 3) - 0.5 / 2) m g R = 0.29 m g R, against a rolling resistance of
// up to mu_r (1.5 m g) R = 0.375 m g R at the plate alone. Statics says the stack stands. It must
// come to rest and stay there; before the kick integrated the constant torque, the base pellets
// chattered at +-0.16 rad/s and drifted apart at 0.2 mm/s.
struct Stack {
  double gap_1s = 0.0, gap_2s = 0.0;  // the base pellets' gap at 1 s and 2 s (m)
  double vmax = 0.0, wmax = 0.0;      // the largest speed and spin at 2 s
};

Stack three_pellet_stack(RollingModel rm) {
  const Material pellet = pellet_material(), steel = steel_material();
  Interaction pp;
  pp.restitution = 0.05;
  pp.mu_s = 0.30;
  pp.mu_r = 0.10;
  pp.rolling_damping = 0.3;  // epsd only
  Model m = make_model({pellet, steel}, pp);
  Interaction ps = pp;
  ps.restitution = 0.08;
  ps.mu_s = 0.35;
  ps.mu_r = 0.25;
  set_pair(m, 0, 1, ps);
  m.rolling = rm;
  m.gravity = Vec3{0, 0, -k_g};
  m.domain_min = Vec3{-0.05, -0.05, -0.01};
  m.domain_max = Vec3{0.05, 0.05, 0.05};
  const double r = 0.006;
  m.skin = 0.2 * r;
  // 25 % of the Rayleigh time pi R sqrt(rho / G) / (0.1631 nu + 0.8766).
  m.dt = 0.25 * k_pi * r * std::sqrt(pellet.density / pellet.shear_modulus) /
         (0.1631 * pellet.poisson + 0.8766);
  add_plane(m, {0, 0, 0}, {0, 0, 1}, 1);
  State s;
  add_particle(m, s, {0, r, {-r, 0, r}, {}, {}, false});
  add_particle(m, s, {0, r, {r, 0, r}, {}, {}, false});
  add_particle(m, s, {0, r, {0, 0, r + 2.0 * r * std::sqrt(0.75)}, {}, {}, false});
  initialize(m, s);
  auto gap = [&] { return s.p.pos[index_of(s, 1)].x - s.p.pos[index_of(s, 0)].x - 2.0 * r; };
  Stack out;
  while (s.time < 1.0) step(m, s);
  out.gap_1s = gap();
  while (s.time < 2.0) step(m, s);
  finish_step(m, s);
  out.gap_2s = gap();
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    out.vmax = std::max(out.vmax, norm(s.p.vel[i]));
    out.wmax = std::max(out.wmax, norm(s.p.omega[i]));
  }
  std::printf(
      "%-16s stack: gap %.4e m at 1 s, %.4e m at 2 s; max speed %.1e m/s, spin %.1e rad/s\n",
      name_of(rm), out.gap_1s, out.gap_2s, out.vmax, out.wmax);
  return out;
}

void check_stack_rests(RollingModel rm) {
  const Stack st = three_pellet_stack(rm);
  // At rest: no pellet faster than 1 um/s (the drift was 200 um/s), the gap still within 10 nm
  // over the last second (it grew by 0.2 mm a second).
  EXPECT_LT(st.vmax, 1e-6) << name_of(rm);
  EXPECT_LT(st.wmax * 0.006, 1e-6) << name_of(rm);
  EXPECT_LT(std::fabs(st.gap_2s - st.gap_1s), 1e-8) << name_of(rm);
}

TEST(rolling_friction, three_pellet_stack_rests_without_rolling_resistance) {
  check_stack_rests(RollingModel::none);
}

TEST(rolling_friction, three_pellet_stack_rests_constant_torque) {
  check_stack_rests(RollingModel::constant_torque);
}

TEST(rolling_friction, three_pellet_stack_rests_epsd) {
  check_stack_rests(RollingModel::epsd);
}

}  // namespace
}  // namespace pdem::test
