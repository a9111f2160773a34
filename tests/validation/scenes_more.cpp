// SPDX-License-Identifier: Apache-2.0
// Scene validation, continued (issue: rolls, meshes, belts, boxes, symmetry and periodic walls):
// a faceted roll against the exact one, a belt against Coulomb sliding and rolling, boxes and a
// symmetry wall against rigid-body kinematics, a periodic slice against the slice doubled.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/step.hpp"
#include "io/case_file.hpp"
#include "scene/size_distribution.hpp"
#include "support/cli.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

constexpr double k_g = 9.81;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const Vec3& v) {
  return "[" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]";
}

// text with every @NAME@ replaced by its value.
std::string fill(std::string text, const std::vector<std::pair<std::string, std::string>>& subs) {
  for (const auto& [key, value] : subs)
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at))
      text.replace(at, key.size(), value), at += value.size();
  return text;
}

// The calibrated materials of data/materials.toml (Barbabela e Silva 2017) as case-file blocks.
const std::string k_pellet_and_steel = R"(
[[material]]
name = "pellet"
poisson = 0.25
shear_modulus = 1.8e6
density = 3150.0

[[material]]
name = "steel"
poisson = 0.25
shear_modulus = 7.0e10
density = 7800.0
)";

// Static overlap of a sphere of mass m resting on a wall under its weight (Hertz, R* = r).
double resting_overlap(double e_star, double r, double m) {
  return std::pow(3.0 * m * k_g / (4.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
}

// ---------------------------------------------------------------------------------------------
// A roll of N facets against the exact roll.
//
// A pellet dropped on top of a turning roll and left to itself is carried over the top and thrown:
// the top is an unstable equilibrium, so any difference (faceting, but also rounding) grows
// exponentially along the ride, and the velocity at which it leaves differed from the exact
// roll's by 1e-3 to 3e-2 m/s for N = 12 ... 200 in no order. Here the pellet is dropped against
// a frictionless stop (a scraper) just past the top: it then rides the roll steadily, turning on
// it without slipping, and what faceting changes can be predicted.
//
// - Height. The pellet stays at the stop's x and rests on whatever part of the polygon passes
//   under it; rigidly its centre is at the top of the union of the discs of radius r around the
//   polygon's sides. Averaged over one facet passage this lies lower than on the exact roll, by
//   about R (1 - cos(pi/N)) times a constant: a 1/N^2 convergence. zpoly() below computes the
//   rigid average independently (2-D geometry, no engine code).
// - Spin. Rolling without slip, the pellet turns relative to the roll by s / r + 2 pi / N per
//   facet passing (rolling along the side s = 2 R sin(pi/N), then pivoting over its corner by
//   the angle between two sides), while the roll itself turns by 2 pi / N: in the lab the pellet
//   turns by s / r per facet period 2 pi / (N omega), a mean spin of omega N s / (2 pi r) =
//   (omega R / r) sin(pi/N) / (pi/N), the exact roll's omega R / r times sinc(pi/N).

constexpr double k_roll_radius = 0.0375, k_pellet_radius = 0.006, k_roll_rpm = 40.0;
constexpr double k_stop_angle = 20.0 * k_pi / 180.0;  // pellet centre's angle from the top

double roll_omega() {
  return k_roll_rpm * 2.0 * k_pi / 60.0;
}
// Rigid rest position of the pellet centre against the stop on the exact roll.
double stop_x() {
  return (k_roll_radius + k_pellet_radius) * std::sin(k_stop_angle);
}

// Pellet on steel (calibrated set), Hertz-Mindlin, mu = 0.6 (as the roll test in scenes.cpp),
// gravity -z, a frictionless steel stop at x = stop_x() + r over the roll, no roll yet.
Model roll_rig() {
  Model m = make_model({pellet_material(), steel_material()},
                       Interaction{0.05, 0.6, 0.0, 0.0, 0.0, 0.0, 1.0});
  set_pair(m, 0, 1, Interaction{0.08, 0.6, 0.0, 0.0, 0.0, 0.0, 1.0});
  m.gravity = Vec3{0.0, 0.0, -k_g};
  m.dt = 0.1 * rayleigh_time(m.materials[0], k_pellet_radius);
  m.skin = 5e-4;
  RectWall stop;
  stop.center = Vec3{stop_x() + k_pellet_radius, 0.0, 0.05};  // spans z 35-65 mm: clear of the roll
  stop.normal = Vec3{-1.0, 0.0, 0.0};
  stop.u = Vec3{0.0, 0.0, 1.0};
  stop.half_u = 0.015;
  stop.half_v = 0.05;
  stop.common.material = 1;
  stop.common.frictionless = true;
  m.rects.push_back(stop);
  return m;
}

CylinderWall exact_roll() {
  CylinderWall w;
  w.axis = Vec3{0.0, 1.0, 0.0};  // omega > 0: the top moves towards +x, onto the stop
  w.radius = k_roll_radius;
  w.half_length = 0.1;
  w.omega = roll_omega();
  w.common.material = 1;
  return w;
}

MeshWall faceted_roll(int facets) {
  MeshWall mesh = make_cylinder_mesh(Vec3{}, Vec3{0.0, 1.0, 0.0}, k_roll_radius, 0.2, facets);
  mesh.common.material = 1;
  mesh.motion.axis_point = Vec3{};
  mesh.motion.axis = Vec3{0.0, 1.0, 0.0};
  mesh.motion.omega = roll_omega();
  update_motion_bounds(mesh);
  return mesh;
}

struct Ride {
  double spin = 0.0;     // rad/s, mean omega_y
  double height = 0.0;   // m, mean centre height
  double x_dev = 0.0;    // m, largest |x - stop_x()|
  double overlap = 0.0;  // m, mean overlap with the exact roll's surface (R + r - centre radius)
};

// Drop the pellet 1 mm above the roll, 2 mm before the stop, and average over [0.5, 2] s: after
// the landing and spin-up, over exactly one revolution of the roll (1.5 s at 40 rpm), so every
// facet passes the stop equally often and the periodic part of the motion averages out.
Ride ride(const Model& m, const ParticleInit& pellet) {
  State s;
  add_particle(m, s, pellet);
  initialize(m, s);
  const long k0 = std::lround(0.5 / m.dt), k1 = std::lround(2.0 / m.dt);
  Ride r;
  for (long k = 0; k < k1; ++k) {
    step(m, s);
    if (k < k0) continue;
    const Vec3 x = s.p.pos[0];
    r.spin += s.p.omega[0].y;
    r.height += x.z;
    r.overlap += k_roll_radius + k_pellet_radius - std::hypot(x.x, x.z);
    r.x_dev = std::max(r.x_dev, std::fabs(x.x - stop_x()));
  }
  const double n = static_cast<double>(k1 - k0);
  r.spin /= n;
  r.height /= n;
  r.overlap /= n;
  return r;
}

ParticleInit dropped_pellet() {
  const double rc = k_roll_radius + k_pellet_radius;
  ParticleInit p;
  p.radius = k_pellet_radius;
  p.pos = Vec3{stop_x() - 0.002, 0.0, rc * std::cos(k_stop_angle) + 0.001};
  return p;
}

// Rigid height of the pellet centre at x = stop_x() on the N-gon (vertices on the circle, one at
// angle psi from +z): the highest z at which the disc of radius r touches one of the sides.
double zpoly(int facets, double psi) {
  const double R = k_roll_radius, r = k_pellet_radius, xc = stop_x();
  double best = -1e300;
  for (int i = 0; i < facets; ++i) {
    const double a0 = psi + 2.0 * k_pi * i / facets, a1 = psi + 2.0 * k_pi * (i + 1) / facets;
    const double ax = R * std::sin(a0), az = R * std::cos(a0);
    const double bx = R * std::sin(a1), bz = R * std::cos(a1);
    for (const auto& [qx, qz] : {std::pair{ax, az}, std::pair{bx, bz}})  // on a corner
      if (std::fabs(xc - qx) <= r)
        best = std::max(best, qz + std::sqrt(r * r - (xc - qx) * (xc - qx)));
    // On the side: the side moved out by r along its outward normal, cut at x = xc.
    const double nl = std::hypot(ax + bx, az + bz), nx = (ax + bx) / nl, nz = (az + bz) / nl;
    const double px = ax + nx * r, pz = az + nz * r, qx = bx + nx * r, qz = bz + nz * r;
    if ((px - xc) * (qx - xc) <= 0.0 && px != qx)
      best = std::max(best, pz + (xc - px) / (qx - px) * (qz - pz));
  }
  return best;
}

// Rigid mean height on the N-gon minus the height on the circle (midpoint rule over one facet
// passage, 4000 points: converged to 1e-10 m).
double predicted_height_change(int facets) {
  const double rc = k_roll_radius + k_pellet_radius, xc = stop_x();
  const int n = 4000;
  double mean = 0.0;
  for (int q = 0; q < n; ++q) mean += zpoly(facets, (q + 0.5) / n * 2.0 * k_pi / facets);
  return mean / n - std::sqrt(rc * rc - xc * xc);
}

struct FacetResult {
  int facets;
  Ride r;
};

TEST(scenes_more, faceted_roll_converges_to_exact_turning_roll) {
  Model exact = roll_rig();
  exact.cylinders.push_back(exact_roll());
  const Ride e = ride(exact, dropped_pellet());
  // The exact roll drives the pellet without slip: its contact point, a lever r - delta below the
  // centre, moves at the roll's surface speed omega R (0.1 %: the lever is taken from the mean
  // overlap, the elastic tangential creep is smaller still).
  const double surface = roll_omega() * k_roll_radius;
  EXPECT_NEAR(-e.spin * (k_pellet_radius - e.overlap), surface, 1e-3 * surface);
  EXPECT_LT(e.x_dev, 2e-5) << "the pellet must ride at the stop, not leave it";

  std::vector<FacetResult> res;
  for (int facets : {12, 25, 50, 100, 200}) {
    Model m = roll_rig();
    m.meshes.push_back(faceted_roll(facets));
    res.push_back({facets, ride(m, dropped_pellet())});
  }
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  for (const auto& [facets, r] : res) {
    SCOPED_TRACE(std::to_string(facets) + " facets");
    EXPECT_LT(r.x_dev, 2e-5);
    // Height: the rigid prediction within 1 %. What it leaves out is the Hertz overlap's
    // response to the load that oscillates as the facets pass, a second-order effect (measured
    // 0.01-0.3 %, largest at N = 100-200, whose facet frequencies of 67-133 Hz approach the
    // contact's own, about 160 Hz).
    const double dz = r.height - e.height, dz_pred = predicted_height_change(facets);
    EXPECT_NEAR(dz / dz_pred, 1.0, 0.01) << "dz " << dz << " m, rigid prediction " << dz_pred;
    sx += std::log(facets);
    sy += std::log(-dz);
    sxx += std::log(facets) * std::log(facets);
    sxy += std::log(facets) * std::log(-dz);
    // Spin: deficit 1 - sin(pi/N)/(pi/N) = pi^2/(6 N^2) + ... within 10 % of itself plus
    // 2.5e-4. The fixed part is the wall-contact memory: the engine keeps a mesh contact's
    // tangential spring per triangle, so it starts from zero each time the contact moves on to
    // the next triangle (at every vertex and quad diagonal here), a small slip each time. The
    // deficit at N = 100 is 3.4e-4 where 1.6e-4 is predicted; carrying the spring over to the
    // next triangle (an experiment outside the engine) gave 1.5e-4. For N <= 50 the deficit
    // lies 2-5 % below the prediction (the elastic tangential spring lets the pellet lag a
    // little), at N = 200 it is 1.2e-5 above it.
    const double deficit = 1.0 - r.spin / e.spin;
    const double x = k_pi / facets, predicted = 1.0 - std::sin(x) / x;
    EXPECT_NEAR(deficit, predicted, 0.1 * predicted + 2.5e-4) << "spin deficit";
    if (facets == 50) {
      // The commercial code's 50-facet roll: the pellet rides 49 um lower (0.11 % of R + r,
      // three times its Hertz overlap) and turns 0.06 % slower than on the exact roll.
      EXPECT_LT(std::fabs(dz), 6e-5);
      EXPECT_LT(std::fabs(deficit), 1e-3);
    }
  }
  // Convergence order of the height: least-squares slope of log|dz| against log N. The rigid
  // prediction is 2 - O(1/N^2) (R (1 - cos(pi/N)) = pi^2 R / (2 N^2) (1 - pi^2 / (12 N^2) ...)).
  const double n = static_cast<double>(res.size());
  const double order = -(n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(order, 2.0, 0.05);
  // The spin converges as well: from 50 to 200 facets at least 4 times closer (1/N^2 gives 16).
  EXPECT_LT(1.0 - res[4].r.spin / e.spin, 0.25 * (1.0 - res[2].r.spin / e.spin));
}

// The same 50-facet roll as an ASCII STL file in millimetres with its axis along x, placed by
// the case file (scale 0.001, turned 90 degrees about z onto y, translated back onto the origin)
// and turned at 40 rpm about its own axis: the mesh and its motion as make_cylinder_mesh and the
// rig above have them, and the pellet rides it the same way.
TEST(scenes_more, stl_roll_loads_with_its_motion_and_rides_like_the_built_one) {
  const double mm = 1e3;
  MeshWall src = make_cylinder_mesh(Vec3{-100.0, 0.0, 0.0}, Vec3{1.0, 0.0, 0.0}, k_roll_radius * mm,
                                    0.2 * mm, 50);
  std::string stl = "solid roll50\n";
  for (const auto& t : src.triangles) {
    stl += "  facet normal 0 0 0\n    outer loop\n";
    for (auto v : t) {
      const Vec3& p = src.vertices[v];
      stl += "      vertex " + num(p.x) + " " + num(p.y) + " " + num(p.z) + "\n";
    }
    stl += "    endloop\n  endfacet\n";
  }
  stl += "endsolid roll50\n";
  write_test_file("roll50.stl", stl);

  const Model rig = roll_rig();
  const ParticleInit p = dropped_pellet();
  const RectWall& stop = rig.rects[0];
  const std::string head =
      fill(R"([simulation]
duration = 2.0
dt = @DT@
skin = @SKIN@
gravity = [0.0, 0.0, -9.81]

[domain]
min = [-1.0, -1.0, -1.0]
max = [1.0, 1.0, 1.0]
@MATERIALS@
[[interaction]]
pair = ["pellet", "pellet"]
restitution = 0.05
static_friction = 0.6

[[interaction]]
pair = ["pellet", "steel"]
restitution = 0.08
static_friction = 0.6

[[particle]]
material = "pellet"
radius = @RADIUS@
position = @POSITION@

[[wall]]
type = "rectangle"
center = @STOP_CENTER@
normal = [-1.0, 0.0, 0.0]
u_axis = [0.0, 0.0, 1.0]
size = @STOP_SIZE@
frictionless = true
material = "steel"

[[wall]]
type = "mesh"
file = "roll50.stl"
scale = 0.001
rotate_z_deg = 90.0
translate = [0.0, 0.1, 0.0]
rotation_axis = [0.0, 1.0, 0.0]
rotation_point = [0.0, 0.0, 0.0]
material = "steel"
)",
           {{"@DT@", num(rig.dt)},
            {"@SKIN@", num(rig.skin)},
            {"@MATERIALS@", k_pellet_and_steel},
            {"@RADIUS@", num(p.radius)},
            {"@POSITION@", vec(p.pos)},
            {"@STOP_CENTER@", vec(stop.center)},
            {"@STOP_SIZE@", "[" + num(2.0 * stop.half_u) + ", " + num(2.0 * stop.half_v) + "]"}});
  const Case c = load_case(write_test_file("roll.toml", head + "speed_rpm = 40.0\n").string());
  ASSERT_EQ(c.model.meshes.size(), 1u);
  const MeshWall& mesh = c.model.meshes[0];
  EXPECT_EQ(mesh.name, "roll50");
  EXPECT_EQ(mesh.triangles.size(), 200u) << "50 sides of 2 triangles, 2 caps of 50";
  EXPECT_EQ(mesh.vertices.size(), 102u) << "welded: two rings of 50 and the two cap centres";
  EXPECT_EQ(mesh.common.material, 1u);
  EXPECT_EQ(mesh.motion.axis, (Vec3{0.0, 1.0, 0.0}));
  EXPECT_EQ(mesh.motion.axis_point, Vec3{});
  EXPECT_EQ(mesh.motion.velocity, Vec3{});
  EXPECT_NEAR(mesh.motion.omega, roll_omega(), 1e-14);
  EXPECT_NEAR(mesh.max_radius_from_axis, k_roll_radius, 1e-15);
  // Placed where make_cylinder_mesh puts the roll about y: the same vertex set (for an even
  // number of facets the two frames' rings coincide), to rounding.
  const MeshWall built = faceted_roll(50);
  double worst = 0.0;
  for (const Vec3& v : mesh.vertices) {
    double best = 1e300;
    for (const Vec3& b : built.vertices) best = std::min(best, norm(v - b));
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 1e-15) << "vertices of the loaded roll vs make_cylinder_mesh";
  // angular_velocity in rad/s is the same motion.
  const Case c2 = load_case(
      write_test_file("roll_w.toml", head + "angular_velocity = " + num(roll_omega()) + "\n")
          .string());
  EXPECT_EQ(c2.model.meshes[0].motion.omega, roll_omega());

  // The ride through the case: as on the built roll. Not to rounding: the vertices differ in
  // their last bits, which can move a change of the contact from one triangle to the next by a
  // step, and each change restarts the tangential spring (see above); measured 6e-8 in the spin,
  // 1e-12 m in the height.
  ASSERT_EQ(c.particles.size(), 1u);
  const Ride from_case = ride(c.model, c.particles[0]);
  Model m = roll_rig();
  m.meshes.push_back(built);
  const Ride from_code = ride(m, p);
  EXPECT_NEAR(from_case.spin / from_code.spin, 1.0, 1e-6);
  EXPECT_NEAR(from_case.height, from_code.height, 1e-11);
}

// ---------------------------------------------------------------------------------------------
// A conveyor belt. A sphere (radius r, I = 2/5 m r^2, its contact a lever l = r - delta below
// the centre) set down at rest on a belt moving at V slides at first: friction mu m g drives the
// centre (dv/dt = mu g) and spins it up against the rolling torque mu_r l m g
// (d omega/dt = -(mu - mu_r) l m g / I), so the slip of its contact point closes at
// a1 = (mu + (mu - mu_r) k) g with k = m l^2 / I (5/2 for l = r), and sliding ends at
// t1 = V / a1 with v1 = mu g t1. From then on it rolls on the belt without slipping. A flat belt
// translating at constant speed is an inertial frame, in which the sphere keeps rolling
// backwards at V - v1 for ever but for rolling resistance, which decelerates that rolling at
// a2 = mu_r g k / (1 + k) (5/7 mu_r g): v reaches V at T = t1 + (V - v1) / a2. Without rolling
// friction the centre stays at v1 = V / (1 + k) (2/7 V) with the contact point at V: a sphere
// does not take up the belt's speed by friction alone.

struct BeltRun {
  double lever = 0.0;                              // m, r - delta at rest on the belt
  double k = 0.0;                                  // m l^2 / I
  double t1 = -1.0;                                // s, slip below 0.2 % of V
  double t99 = -1.0;                               // s, v_x first at 99 % of V
  double v_min_late = 1e300, v_max_late = -1e300;  // over the last 0.2 s
  double slip_late = 0.0;                          // m/s, largest slip over the last 0.2 s
};

BeltRun run_belt(const Case& c, double seconds) {
  const Model& m = c.model;
  const double V = norm(m.rects.at(0).surface_velocity);
  ParticleInit p = c.particles.at(0);
  // Set down at its resting overlap, so that the load is its weight from the start.
  const double mass = sphere_mass(p.radius, m.materials[p.material].density);
  p.pos.z = p.radius - resting_overlap(m.pair(0, 1).e_star, p.radius, mass);
  BeltRun b;
  b.lever = p.pos.z;
  b.k = mass * b.lever * b.lever / (0.4 * mass * p.radius * p.radius);
  State s;
  add_particle(m, s, p);
  initialize(m, s);
  const long steps = std::lround(seconds / m.dt), late = std::lround((seconds - 0.2) / m.dt);
  for (long k = 0; k < steps; ++k) {
    step(m, s);
    const Vec3 x = s.p.pos[0], v = s.p.vel[0], w = s.p.omega[0];
    const double slip = V - (v.x - x.z * w.y);  // contact point a lever z below the centre
    if (b.t1 < 0.0 && slip < 2e-3 * V) b.t1 = s.time;
    if (b.t99 < 0.0 && v.x >= 0.99 * V) b.t99 = s.time;
    if (k >= late) {
      b.v_min_late = std::min(b.v_min_late, v.x);
      b.v_max_late = std::max(b.v_max_late, v.x);
      b.slip_late = std::max(b.slip_late, std::fabs(slip));
    }
  }
  return b;
}

TEST(scenes_more, belt_brings_a_pellet_to_its_speed_by_sliding_then_rolling) {
  const std::string text = R"([simulation]
duration = 1.2
dt = "auto"
gravity = [0.0, 0.0, -9.81]

[domain]
min = [-0.3, -0.2, -0.05]
max = [1.2, 0.2, 0.2]

[[material]]
name = "pellet"
poisson = 0.25
shear_modulus = 1.8e6
density = 3150.0

[[material]]
name = "rubber"
poisson = 0.25
shear_modulus = 1.0e7
density = 860.0

[[interaction]]
pair = ["pellet", "pellet"]
restitution = 0.05
static_friction = 0.3

[[interaction]]
pair = ["pellet", "rubber"]
restitution = 0.05
static_friction = 0.71
rolling_friction = 0.05

[contact]
rolling = "constant_torque"

[[wall]]
type = "belt"
center = [0.45, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
u_axis = [1.0, 0.0, 0.0]
size = [1.5, 0.3]
speed = 0.36
material = "rubber"

[[particle]]
material = "pellet"
radius = 0.006
position = [0.0, 0.0, 0.006]
)";
  const auto path = write_test_file("belt.toml", text).string();
  const Case c = load_case(path);
  ASSERT_EQ(c.model.rects.size(), 1u);
  const Vec3 belt_v = c.model.rects[0].surface_velocity;
  EXPECT_EQ(belt_v, (Vec3{0.36, 0.0, 0.0})) << "speed along u_axis when no direction is given";
  const double V = 0.36, mu = 0.71, mu_r = 0.05;

  const double dt = c.model.dt;
  {  // with rolling friction: to the belt speed
    const BeltRun b = run_belt(c, 1.2);
    const double t1 = V / ((mu + (mu - mu_r) * b.k) * k_g), v1 = mu * k_g * t1;
    const double a2 = mu_r * k_g * b.k / (1.0 + b.k);
    const double t99 = t1 + (0.99 * V - v1) / a2;
    // Sliding ends at t1 = 15.6 ms: seen at the first step after it (slip falls at 23 m/s^2, so
    // the 0.2 % threshold is crossed 30 us before t1), within one step of 0.21 ms after.
    EXPECT_GE(b.t1, t1 - 1e-4);
    EXPECT_LE(b.t1, t1 + dt + 1e-4);
    // 99 % of V at t99 = 0.724 s (T = 0.734 s), within 0.2 % (1.4 ms, six steps): measured
    // 0.3 ms late. The brief's 1 % would also pass a sphere rolling at 5/7 of the rate.
    EXPECT_NEAR(b.t99, t99, 2e-3 * t99);
    // Then it moves with the belt and does not slip on it. (It keeps rolling forwards on the
    // belt at 0.014 rad/s, 8e-5 m/s, the constant rolling torque flipping every step: 0.02 %.)
    EXPECT_GT(b.v_min_late, V * (1.0 - 1e-3));
    EXPECT_LT(b.v_max_late, V * (1.0 + 1e-3));
    EXPECT_LT(b.slip_late, 1e-3 * V);
  }
  {  // without: the centre stays at 2/7 V, rolling backwards on the belt for ever
    const Case c0 = load_case(path, {"interaction[1].rolling_friction=0.0"});
    const BeltRun b = run_belt(c0, 0.6);
    const double t1 = V / (mu * (1.0 + b.k) * k_g), v1 = V / (1.0 + b.k);
    EXPECT_GE(b.t1, t1 - 1e-4);
    EXPECT_LE(b.t1, t1 + dt + 1e-4);
    // v1 = 0.10326 m/s, 0.4 % above 2/7 V for the lever's sake; held within 1e-4 of itself.
    EXPECT_NEAR(b.v_min_late, v1, 1e-4 * v1);
    EXPECT_NEAR(b.v_max_late, v1, 1e-4 * v1);
    EXPECT_LT(b.slip_late, 1e-3 * V);
  }
}

// ---------------------------------------------------------------------------------------------
// Boxes and the symmetry wall.

// Forty pellets shut in a steel box (inside = true, six inward rectangles) and shaken for a
// second: in the box's frame shaking is a time-dependent gravity, here up to 3 g along each axis
// at 5-9 Hz. None may leave the box: every centre stays more than r/2 inside every face (the
// deepest overlaps at these speeds are below 1 mm) and none is lost from the domain.
TEST(scenes_more, box_holds_shaken_pellets_inside) {
  std::string text = R"([simulation]
duration = 1.0
dt = "auto"

[domain]
min = [-0.2, -0.2, -0.2]
max = [0.3, 0.3, 0.3]
)" + k_pellet_and_steel +
                     R"(
[[interaction]]
pair = ["pellet", "pellet"]
restitution = 0.3
static_friction = 0.3

[[interaction]]
pair = ["pellet", "steel"]
restitution = 0.5
static_friction = 0.3

[[wall]]
type = "box"
min = [0.0, 0.0, 0.0]
max = [0.1, 0.08, 0.06]
inside = true
material = "steel"
)";
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 40; ++i) {  // a 5 x 4 x 2 lattice, 20 mm apart, random velocities
    const Vec3 x{0.01 + 0.02 * (i % 5), 0.01 + 0.02 * ((i / 5) % 4), 0.015 + 0.03 * (i / 20)};
    text += "\n[[particle]]\nmaterial = \"pellet\"\nradius = 0.006\nposition = " + vec(x) +
            "\nvelocity = " + vec(Vec3{u(rng), u(rng), u(rng)}) + "\n";
  }
  Case c = load_case(write_test_file("box.toml", text).string());
  ASSERT_EQ(c.model.rects.size(), 6u) << "a box with particles inside is six rectangles";
  ASSERT_TRUE(c.model.boxes.empty());
  const Vec3 lo{0.0, 0.0, 0.0}, hi{0.1, 0.08, 0.06}, mid = (lo + hi) * 0.5;
  for (const RectWall& w : c.model.rects)
    EXPECT_GT(dot(mid - w.center, w.normal), 0.0) << "every face must face the inside";
  Model& m = c.model;
  State s;
  for (const auto& p : c.particles) add_particle(m, s, p);
  initialize(m, s);
  const double r = 0.006, a = 3.0 * k_g;
  double deepest = 1e300, fastest = 0.0;
  const long steps = std::lround(m.duration / m.dt);
  for (long k = 0; k < steps; ++k) {
    const double t = s.time;
    m.gravity = Vec3{a * std::sin(2.0 * k_pi * 7.0 * t), a * std::sin(2.0 * k_pi * 5.0 * t + 1.0),
                     -k_g + a * std::sin(2.0 * k_pi * 9.0 * t + 2.0)};
    step(m, s);
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      for (int d = 0; d < 3; ++d)
        deepest = std::min({deepest, s.p.pos[i][d] - lo[d], hi[d] - s.p.pos[i][d]});
      fastest = std::max(fastest, norm(s.p.vel[i]));
    }
  }
  EXPECT_EQ(s.balance.lost, 0u);
  EXPECT_EQ(particles_in_domain(s), 40u);
  EXPECT_GT(deepest, 0.5 * r) << "a centre came within r/2 of a face";
  EXPECT_GT(fastest, 0.5) << "the shaking must throw the pellets about";
}

// A steel block (a box with inside = false) turns pellets away: frictionless, each leaves along
// the normal of what it hit (face, edge or corner) at e = 0.5 of its approach speed.
TEST(scenes_more, box_seen_from_outside_deflects_pellets) {
  const std::string text = R"([simulation]
duration = 0.05
dt = 2.0e-5
gravity = [0.0, 0.0, 0.0]

[domain]
min = [-0.2, -0.2, -0.2]
max = [0.3, 0.3, 0.3]
)" + k_pellet_and_steel + R"(
[[interaction]]
pair = ["pellet", "pellet"]
restitution = 0.5

[[interaction]]
pair = ["pellet", "steel"]
restitution = 0.5

[[wall]]
type = "box"
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.1]
inside = false
material = "steel"
)";
  const double s3 = 1.0 / std::sqrt(3.0), s2 = 1.0 / std::sqrt(2.0);
  const Vec3 face_n{-1.0, 0.0, 0.0}, edge_n{s2, s2, 0.0}, corner_n{s3, s3, s3};
  struct Shot {
    Vec3 target, n;
  };
  const Shot shots[] = {{{0.0, 0.05, 0.05}, face_n},  // face x = 0
                        {{0.1, 0.1, 0.03}, edge_n},   // the edge x = y = 0.1
                        {{0.1, 0.1, 0.1}, corner_n}};
  std::string parts;
  for (const Shot& sh : shots)  // 8 mm out along the normal, flying in at 1 m/s
    parts += "\n[[particle]]\nmaterial = \"pellet\"\nradius = 0.006\nposition = " +
             vec(sh.target + sh.n * 0.008) + "\nvelocity = " + vec(-sh.n) + "\n";
  const Case c = load_case(write_test_file("block.toml", text + parts).string());
  ASSERT_EQ(c.model.boxes.size(), 1u) << "a box seen from outside is one solid block";
  ASSERT_TRUE(c.model.rects.empty());
  State s;
  for (const auto& p : c.particles) add_particle(c.model, s, p);
  initialize(c.model, s);
  const long steps = std::lround(c.model.duration / c.model.dt);
  for (long k = 0; k < steps; ++k) step(c.model, s);
  for (std::uint32_t id = 0; id < 3; ++id) {
    SCOPED_TRACE("shot " + std::to_string(id));
    const Vec3 v = s.p.vel[index_of(s, id)];
    // Direction exact to rounding (normal force only, no friction); speed e = 0.5 within 2 %.
    // The 1 m/s impact lasts 1.6 ms, 80 steps of 20 us, where the rebound speed is within
    // 0.5 % of e. (At dt = "auto", 0.21 ms, it lasts 8 steps and came out 0.46-0.51 as dt
    // moved by 5 %: the step falls differently on the short contact.)
    EXPECT_GT(dot(normalized(v), shots[id].n), 1.0 - 1e-12);
    EXPECT_NEAR(norm(v), 0.5, 0.01);
  }
}

// [[wall]] type = "symmetry" is a plane without friction or rolling resistance whatever the
// interaction says: a pellet resting on it under gravity, sliding and spinning about all three
// axes, keeps its tangential velocity and its spin. On a plain plane of the same material
// (mu = 0.5, mu_r = 0.1) both change within the same time.
TEST(scenes_more, symmetry_wall_has_no_friction) {
  const std::string text = R"([simulation]
duration = 0.3
dt = "auto"

[domain]
min = [-0.5, -0.5, -0.1]
max = [0.5, 0.5, 0.1]
)" + k_pellet_and_steel + R"(
[[interaction]]
pair = ["pellet", "pellet"]
restitution = 0.3

[[interaction]]
pair = ["pellet", "steel"]
restitution = 0.3
static_friction = 0.5
rolling_friction = 0.1

[contact]
rolling = "constant_torque"

[[wall]]
type = "symmetry"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"

[[particle]]
material = "pellet"
radius = 0.006
position = [0.0, 0.0, 0.00599]
velocity = [0.3, 0.2, 0.0]
angular_velocity = [5.0, -3.0, 8.0]
)";
  const auto path = write_test_file("symmetry.toml", text).string();
  auto run = [](const Case& c, Vec3& v, Vec3& w, double& z) {
    State s;
    add_particle(c.model, s, c.particles.at(0));
    initialize(c.model, s);
    for (long k = 0; k < std::lround(c.model.duration / c.model.dt); ++k) step(c.model, s);
    v = s.p.vel[0];
    w = s.p.omega[0];
    z = s.p.pos[0].z;
  };
  const Case sym = load_case(path);
  ASSERT_EQ(sym.model.planes.size(), 1u);
  EXPECT_TRUE(sym.model.planes[0].frictionless);
  Vec3 v, w;
  double z;
  run(sym, v, w, z);
  EXPECT_LT(z, 0.006) << "it must be pressed on the wall";
  // No tangential force and no torque at all: equal to rounding.
  EXPECT_NEAR(v.x, 0.3, 1e-14);
  EXPECT_NEAR(v.y, 0.2, 1e-14);
  EXPECT_NEAR(norm(w - Vec3{5.0, -3.0, 8.0}), 0.0, 1e-12);

  const Case plain = load_case(path, {"wall[0].type=plane"});
  EXPECT_FALSE(plain.model.planes[0].frictionless);
  run(plain, v, w, z);
  EXPECT_GT(norm(Vec3{v.x - 0.3, v.y - 0.2, 0.0}), 0.05) << "friction acts on a plain plane";
  EXPECT_GT(norm(w - Vec3{5.0, -3.0, 8.0}), 1.0);
}

// ---------------------------------------------------------------------------------------------
// A periodic slice of a dense flow down a rough incline, and the same slice doubled.
//
// Gravity is tilted by 26 degrees about y; the slice is periodic along the flow (x, 10 d) and
// across it (y, W = 5 d), d = 12 mm. Its base is a random layer of fixed 12 mm pellets on a plane
// (random sequential placement until no more fit: 35), and about six layers of pellets
// (344, radii uniform in 4.5-7.5 mm: that much spread keeps the layers from ordering) flow on it:
// Hertz-Mindlin, mu = 0.4, EDEM rolling friction 0.02, restitution 0.3, the pellet's own
// stiffness (G = 1.8 MPa, dt = 0.16 ms; a stiffer pellet only costs steps). The doubled slice is
// the same slice twice across the flow, base tiled, twice the pellets (the same radii twice) at
// independent random places: the same system, so its per-width statistics (mean flow velocity,
// mass flow per width) must agree with the slice's within sampling error, if the contacts across
// the periodic boundaries are right.
//
// Both start at rest from a loose random fill. After 2 s (collapse, then the flow gets going) the
// statistics are averaged over 6 s. So thin and small a layer is slow to settle: its mean velocity
// wanders on a time scale of 0.3-0.6 s (integrated autocorrelation time) and both runs still
// speed up by some 40 % across the window (0.2 -> 0.3 m/s in 1 s batches). The error comes from
// batch means of each run over 1 s batches, standard error = sd(batch means) / sqrt(6); the
// common rise enters the spread of each run's batches, so the combined error is on the safe side
// (here about 2.5 times the error of the batch-by-batch difference of the two runs). In trials
// with 0.5 s batches and +-10 % radii, 2 of 7 slice/double pairs differed by more than 3 combined
// errors; with these settings 5 of 5 stayed within 1.7 (this one: 0.46). With the periodic
// distance, or the neighbour cells, not wrapped across y (experiments in the engine, outside this
// tree) the test failed at 15 and 14 combined errors.
//
// Cost: 344 + 688 pellets for 8 s, 50 000 steps; the two runs go side by side on one thread each
// (about 6 s and 12 s of CPU).

constexpr double k_flow_d = 0.012;  // m, base pellet diameter and mean flowing diameter

struct SliceStats {
  double u = 0.0, u_se = 0.0;  // m/s, mean x velocity of the flowing mass and its standard error
  double q = 0.0, q_se = 0.0;  // kg/(m s), mass flow per width: sum m v_x / (L_x W)
  double mass_per_area = 0.0;  // kg/m^2 of flowing pellets
  std::uint64_t lost = 0;
  double seconds = 0.0;  // wall time of the run
};

// Random sequential placement of non-overlapping discs (centres at least d apart, periodic in x
// and y) until 20 000 places in a row have failed: a layer that no further disc fits into.
std::vector<Vec3> bumpy_base(double lx, double wy, std::mt19937_64& rng) {
  std::vector<Vec3> base;
  for (int fails = 0; fails < 20000;) {
    const Vec3 x{lx * uniform_open01(rng), wy * uniform_open01(rng), 0.0};
    bool ok = true;
    for (const Vec3& b : base) {
      double dx = x.x - b.x, dy = x.y - b.y;
      dx -= lx * std::round(dx / lx);
      dy -= wy * std::round(dy / wy);
      if (dx * dx + dy * dy < k_flow_d * k_flow_d) ok = false;
    }
    if (ok) {
      base.push_back(x);
      fails = 0;
    } else {
      ++fails;
    }
  }
  return base;
}

SliceStats run_slice(double lx, double wy, int copies, const std::vector<Vec3>& base,
                     const std::vector<double>& radii, std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  Model m = make_model({pellet_material()}, Interaction{0.3, 0.4, 0.02, 0.0, 0.0, 0.0, 1.0});
  m.rolling = RollingModel::constant_torque;
  const double tilt = 26.0 * k_pi / 180.0;
  m.gravity = Vec3{k_g * std::sin(tilt), 0.0, -k_g * std::cos(tilt)};
  const double width = wy * copies, rb = 0.5 * k_flow_d;
  m.domain_min = Vec3{0.0, 0.0, -0.02};
  m.domain_max = Vec3{lx, width, 0.3};
  m.periodic = {true, true, false};
  double rmin = rb, volume = 0.0;
  for (double r : radii) rmin = std::min(rmin, r), volume += copies * 4.0 / 3.0 * k_pi * r * r * r;
  m.dt = 0.25 * rayleigh_time(m.materials[0], rmin);  // the case files' dt = "auto"
  m.skin = rmin;  // fewer rebuilds than 0.2 r; the pair list grows less than it saves
  add_plane(m, Vec3{0.0, 0.0, -rb}, Vec3{0.0, 0.0, 1.0}, 0);  // under the holes of the base
  State s;
  for (int c = 0; c < copies; ++c)
    for (const Vec3& b : base)
      add_particle(m, s, ParticleInit{0, rb, b + Vec3{0.0, wy * c, 0.0}, Vec3{}, Vec3{}, true, -1});
  // Loose random fill at solid fraction 0.3 above the base.
  std::mt19937_64 rng(seed);
  const double fill = volume / (0.3 * lx * width);
  std::vector<std::pair<Vec3, double>> placed;
  for (int c = 0; c < copies; ++c)
    for (double r : radii)
      for (;;) {
        const Vec3 x{lx * uniform_open01(rng), width * uniform_open01(rng),
                     2.0 * rb + r + fill * uniform_open01(rng)};
        bool ok = true;
        for (const auto& [q, rq] : placed)
          if (norm2(m.min_image(x - q)) < (r + rq) * (r + rq)) ok = false;
        if (!ok) continue;
        placed.emplace_back(x, r);
        add_particle(m, s, ParticleInit{0, r, x, Vec3{}, Vec3{}, false, -1});
        break;
      }
  initialize(m, s);
  // Five seconds to start: the layer starts from rest, held by its rolling resistance until it
  // yields, and reaches 0.25-0.3 m/s about 4 s later (with 2 s the first batches were still
  // accelerating from 0.1-0.2 m/s).
  const long transient = std::lround(5.0 / m.dt), window = std::lround(6.0 / m.dt);
  constexpr int k_batches = 6, k_every = 10;
  double bu[k_batches] = {}, bq[k_batches] = {};
  long bn[k_batches] = {};
  double mass = 0.0;
  for (long k = 0; k < transient + window; ++k) {
    step(m, s);
    if (k < transient || (k - transient) % k_every != 0) continue;
    double mv = 0.0;
    mass = 0.0;
    for (std::size_t i = 0; i < s.p.size(); ++i)
      if (!(s.p.flags[i] & (k_fixed | k_removed)))
        mv += s.p.mass[i] * s.p.vel[i].x, mass += s.p.mass[i];
    const int b = static_cast<int>((k - transient) * k_batches / window);
    bu[b] += mv / mass;
    bq[b] += mv / (lx * width);
    bn[b] += 1;
  }
  SliceStats st;
  for (int b = 0; b < k_batches; ++b) {
    bu[b] /= static_cast<double>(bn[b]);
    bq[b] /= static_cast<double>(bn[b]);
    st.u += bu[b] / k_batches;
    st.q += bq[b] / k_batches;
  }
  for (int b = 0; b < k_batches; ++b) {
    st.u_se += (bu[b] - st.u) * (bu[b] - st.u) / ((k_batches - 1) * k_batches);
    st.q_se += (bq[b] - st.q) * (bq[b] - st.q) / ((k_batches - 1) * k_batches);
  }
  st.u_se = std::sqrt(st.u_se);
  st.q_se = std::sqrt(st.q_se);
  st.mass_per_area = mass / (lx * width);
  st.lost = s.balance.lost;
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

TEST(scenes_more, periodic_slice_and_doubled_slice_flow_alike) {
  const double lx = 10.0 * k_flow_d, wy = 5.0 * k_flow_d;
  std::mt19937_64 rng(2);
  const std::vector<Vec3> base = bumpy_base(lx, wy, rng);
  std::vector<double> radii(344);
  for (double& r : radii) r = 0.5 * k_flow_d * (0.75 + 0.5 * uniform_open01(rng));
  // Two realisations of each width (other placements), two runs side by side, one thread each
  // (results do not depend on the thread count).
  SliceStats one_a, one_b, two_a, two_b;
  const int threads = omp_get_max_threads();
  std::thread other([&] {
    omp_set_num_threads(1);
    two_a = run_slice(lx, wy, 2, base, radii, 12);
    two_b = run_slice(lx, wy, 2, base, radii, 14);
  });
  omp_set_num_threads(1);
  one_a = run_slice(lx, wy, 1, base, radii, 11);
  one_b = run_slice(lx, wy, 1, base, radii, 13);
  other.join();
  omp_set_num_threads(threads);

  EXPECT_EQ(one_a.lost + one_b.lost + two_a.lost + two_b.lost, 0u);
  EXPECT_NEAR(two_a.mass_per_area, one_a.mass_per_area, 1e-9 * one_a.mass_per_area);
  // Flowing, well above the error (a layer that stopped or barely creeps fails here).
  const double scale = std::sqrt(k_g * k_flow_d);  // 0.34 m/s
  for (const SliceStats* st : {&one_a, &one_b, &two_a, &two_b}) {
    EXPECT_GT(st->u, 0.3 * scale);
    EXPECT_GT(st->u, 10.0 * st->u_se);
  }
  // Per-width statistics agree within three standard errors of the difference of the two
  // widths' means. The six batch means of one run are correlated: over twelve pairs of runs
  // (placement seeds 13 to 24, 2026-12-15) the difference u_double - u_slice scattered with a
  // standard deviation of 0.054 m/s, twice the 0.027 m/s its batch-means errors claimed (a test at
  // three of those failed one time in eight). So each width's error is twice its batch-means error,
  // over the square root of its two realisations.
  auto mean2 = [](double a, double b) { return 0.5 * (a + b); };
  // The mean of two has the error hypot(a, b) / 2; twice that is hypot(a, b).
  auto err2 = [](double a, double b) { return std::hypot(a, b); };
  const double u1 = mean2(one_a.u, one_b.u), u2 = mean2(two_a.u, two_b.u);
  const double q1 = mean2(one_a.q, one_b.q), q2 = mean2(two_a.q, two_b.q);
  const double u1_se = err2(one_a.u_se, one_b.u_se), u2_se = err2(two_a.u_se, two_b.u_se);
  const double q1_se = err2(one_a.q_se, one_b.q_se), q2_se = err2(two_a.q_se, two_b.q_se);
  EXPECT_LT(std::fabs(u2 - u1), 3.0 * std::hypot(u1_se, u2_se))
      << "mean velocity " << u1 << " +- " << u1_se << " vs " << u2 << " +- " << u2_se;
  EXPECT_LT(std::fabs(q2 - q1), 3.0 * std::hypot(q1_se, q2_se))
      << "mass flow per width " << q1 << " +- " << q1_se << " vs " << q2 << " +- " << q2_se;
  RecordProperty("u_slice", std::to_string(u1) + " +- " + std::to_string(u1_se));
  RecordProperty("u_double", std::to_string(u2) + " +- " + std::to_string(u2_se));
}

}  // namespace
}  // namespace pdem::test
