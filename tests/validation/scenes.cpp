// SPDX-License-Identifier: Apache-2.0
// Scene validation (issue: rolls, meshes, periodic slices, factories): each against geometry,
// kinematics or a counting argument that does not use the engine.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/step.hpp"
#include "io/case_file.hpp"
#include "support/cli.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

constexpr double k_g = 9.81;

CylinderWall roll(const Vec3& center, double radius, double length, double omega,
                  std::uint16_t material) {
  CylinderWall w;
  w.center = center;
  w.axis = Vec3{0.0, 1.0, 0.0};
  w.radius = radius;
  w.half_length = 0.5 * length;
  w.omega = omega;
  w.common.material = material;
  return w;
}

// Pellet and steel (data/materials.toml, Barbabela e Silva 2017), Hertz-Mindlin with friction,
// gravity -z.
Model pellet_on_steel(double mu_s = 0.35, double mu_r = 0.0) {
  Model m = make_model({pellet_material(), steel_material()},
                       Interaction{0.05, mu_s, mu_r, 0.0, 0.0, 0.0, 1.0});
  set_pair(m, 0, 1, Interaction{0.08, mu_s, mu_r, 0.0, 0.0, 0.0, 1.0});
  m.gravity = Vec3{0.0, 0.0, -k_g};
  m.dt = 0.1 * rayleigh_time(m.materials[0], 0.006);
  m.skin = 5e-4;
  m.rolling = mu_r > 0.0 ? RollingModel::constant_torque : RollingModel::none;
  return m;
}

// Settle one sphere of radius r from x0 and return its centre once at rest.
Vec3 settle(const Model& m, double r, const Vec3& x0, double seconds) {
  State s;
  add_particle(m, s, ParticleInit{0, r, x0, Vec3{}, Vec3{}, false, -1});
  initialize(m, s);
  const auto steps = static_cast<long>(seconds / m.dt);
  for (long k = 0; k < steps; ++k) step(m, s);
  EXPECT_LT(norm(s.p.vel[0]), 1e-4) << "not at rest";
  return s.p.pos[0];
}

// A 12 mm pellet resting in a 10 mm gap between two parallel rolls: its centre lies at
// h = sqrt((R + r)^2 - (R + g/2)^2) above the axes' plane, so it sinks by (R + r - h) from the top
// of a roll, a fraction (R + r - h)/(R + r) of the full depth R + r. The source quotes 78.7 % for
// 75 mm rolls and 77.1 % for 63.5 mm rolls. A soft pellet sinks a little further: the two
// Hertz contacts must carry its weight through the wedge, 2 F(delta) sin(alpha) = m g. That
// equilibrium is solved here by bisection (frictionless, so nothing else holds it) and the engine
// must match it within 1e-4 of the full depth (4 um).
TEST(scenes, pellet_between_two_rolls_sits_at_geometric_depth) {
  const double r = 0.006, g = 0.010;
  for (const auto& [diameter, quoted] : {std::pair{0.075, 0.787}, std::pair{0.0635, 0.771}}) {
    Model m = pellet_on_steel(0.0);
    const double R = 0.5 * diameter, xc = R + 0.5 * g;
    m.cylinders.push_back(roll({-xc, 0.0, 0.0}, R, 0.2, 0.0, 1));
    m.cylinders.push_back(roll({xc, 0.0, 0.0}, R, 0.2, 0.0, 1));
    const double h_geo = std::sqrt((R + r) * (R + r) - xc * xc);
    const double depth_geo = (R + r - h_geo) / (R + r);
    EXPECT_NEAR(depth_geo, quoted, 5e-4) << "geometry vs the source's figure";
    // Hertz equilibrium in the wedge (wall contact: R* = r, E* of pellet and steel).
    const double es = m.pair(0, 1).e_star, weight = sphere_mass(r, 3150.0) * k_g;
    double lo = 0.0, hi = h_geo;
    for (int it = 0; it < 200; ++it) {
      const double z = 0.5 * (lo + hi), d = std::hypot(xc, z), delta = R + r - d;
      const double lift =
          2.0 * 4.0 / 3.0 * es * std::sqrt(r) * std::pow(std::max(delta, 0.0), 1.5) * z / d;
      (lift > weight ? lo : hi) = z;
    }
    const Vec3 rest = settle(m, r, Vec3{0.0, 0.0, h_geo + 0.002}, 1.0);
    const double depth = (R + r - rest.z) / (R + r);
    EXPECT_NEAR(depth, (R + r - lo) / (R + r), 1e-4) << "D = " << diameter;
    EXPECT_NEAR(depth, depth_geo, 5e-3) << "the Hertz correction is a small one";
    EXPECT_NEAR(rest.x, 0.0, 1e-6);
  }
}

// A pellet dropped on top of a roll turning at 80 rpm: friction brings its contact point to the
// roll's surface speed and it rolls on the roll without slipping (contact point velocity = roll
// surface velocity, within 2 % of the surface speed), is carried over the top and leaves the roll
// moving downstream.
TEST(scenes, pellet_is_carried_and_thrown_by_a_turning_roll) {
  Model m = pellet_on_steel(0.6, 0.0);
  const double R = 0.0375, r = 0.006, omega = 80.0 * 2.0 * k_pi / 60.0;  // y x z = x: tops move +x
  m.cylinders.push_back(roll({0.0, 0.0, 0.0}, R, 0.2, omega, 1));
  State s;
  add_particle(m, s,
               ParticleInit{0, r, Vec3{-0.004, 0.0, R + r + 0.001}, Vec3{}, Vec3{}, false, -1});
  initialize(m, s);
  const double v_surface = std::fabs(omega) * R;
  int riding = 0;
  double worst = 0.0;
  bool left = false;
  Vec3 v_leave;
  for (long k = 0; k < static_cast<long>(0.5 / m.dt); ++k) {
    step(m, s);
    const Vec3 x = s.p.pos[0], v = s.p.vel[0], w = s.p.omega[0];
    const Vec3 rho{x.x, 0.0, x.z};
    const double dist = norm(rho);
    const Vec3 n = rho / dist;
    const bool touching = dist < R + r;
    if (touching) {
      // Contact point of the pellet and of the roll, both at R from the axis.
      const Vec3 vp = v - cross(w, n) * (r - 0.5 * (R + r - dist));
      const Vec3 vr = cross(Vec3{0.0, omega, 0.0}, n * R);
      const double slip = norm(tangential(vp - vr, n));
      // After the landing's slip phase and before the normal load fades on the far side (the
      // pellet leaves the roll near 50 deg from the top, slipping for its last few degrees).
      const double angle = std::atan2(x.x, x.z) * 180.0 / k_pi;
      if (s.time > 0.03 && angle < 40.0) {
        worst = std::max(worst, slip);
        ++riding;
      }
    } else if (riding > 0 && !left) {
      left = true;
      v_leave = v;
    }
  }
  ASSERT_GT(riding, 50) << "the pellet never rode the roll";
  EXPECT_LT(worst, 0.02 * v_surface) << "contact point slips while riding";
  ASSERT_TRUE(left) << "the pellet was not thrown";
  EXPECT_GT(v_leave.x, 0.5 * v_surface) << "thrown downstream at a fraction of the surface speed";
}

// A pellet resting on the top facet of a static roll made of N flat facets (vertices on the
// circle) sits R (1 - cos(pi/N)) lower than on the exact cylinder: faceting costs O(1/N^2) and
// vanishes as the facets are refined. Checked against that closed form within 1 um.
TEST(scenes, faceted_roll_converges_to_exact_cylinder) {
  const double R = 0.0375, r = 0.006;
  Model exact = pellet_on_steel(0.6, 0.3);
  exact.cylinders.push_back(roll({0.0, 0.0, 0.0}, R, 0.2, 0.0, 1));
  const double z_exact = settle(exact, r, Vec3{0.0, 0.0, R + r + 5e-4}, 0.3).z;
  double prev_err = 1.0;
  for (int facets : {12, 24, 50, 100}) {
    Model m = pellet_on_steel(0.6, 0.3);
    MeshWall mesh = make_cylinder_mesh(Vec3{}, Vec3{0.0, 1.0, 0.0}, R, 0.2, facets);
    mesh.common.material = 1;
    // Turn the prism so that a facet's middle faces +z: find the highest midpoint of two
    // neighbouring rim vertices (ring at y = +L/2) and rotate the vertices about y onto +z.
    const double side = 2.0 * R * std::sin(k_pi / facets);
    double phi = 0.0, best_z = -1e9;
    for (std::size_t a = 0; a < mesh.vertices.size(); ++a)
      for (std::size_t b = a + 1; b < mesh.vertices.size(); ++b) {
        const Vec3 &va = mesh.vertices[a], &vb = mesh.vertices[b];
        if (std::fabs(va.y - 0.1) > 1e-9 || std::fabs(vb.y - 0.1) > 1e-9) continue;
        if (norm(Vec3{va.x, 0, va.z}) < 0.5 * R || norm(Vec3{vb.x, 0, vb.z}) < 0.5 * R) continue;
        if (norm(va - vb) > 1.001 * side) continue;
        const Vec3 mid = (va + vb) * 0.5;
        if (mid.z > best_z) best_z = mid.z, phi = std::atan2(mid.x, mid.z);
      }
    for (auto& v : mesh.vertices) {  // rotate about y by -phi: that facet's middle to +z
      const double c = std::cos(phi), sn = std::sin(phi);
      v = Vec3{c * v.x - sn * v.z, v.y, sn * v.x + c * v.z};
    }
    update_motion_bounds(mesh);
    m.meshes.push_back(mesh);
    const double z = settle(m, r, Vec3{0.0, 0.0, R + r + 5e-4}, 0.3).z;
    const double predicted = z_exact - R * (1.0 - std::cos(k_pi / facets));
    EXPECT_NEAR(z, predicted, 1e-6) << facets << " facets";
    const double err = std::fabs(z - z_exact);
    EXPECT_LT(err, prev_err) << "refining facets must bring the pellet closer to the exact roll";
    prev_err = err;
  }
}

}  // namespace
}  // namespace pdem::test

namespace pdem::test {
namespace {

// A factory feeding the plant distribution (36 classes, 5.9-20 mm) at 0.5 kg/s for 10 s into a
// sink below it. Over the run it must deliver the target mass within 1 % and every class's mass
// within 0.5 % of the feed mass of its share of the curve; the particle balance is exact.
TEST(scenes, factory_delivers_mass_rate_and_size_distribution) {
  const std::string text = std::string(R"([simulation]
duration = 10.0
dt = "auto"
seed = 7
[domain]
min = [-0.2, -0.2, -0.5]
max = [0.2, 0.2, 0.3]
[[material]]
name = "pellet"
poisson = 0.25
shear_modulus = 1.8e6
density = 3150.0
[[interaction]]
pair = ["pellet", "pellet"]
restitution = 0.05
static_friction = 0.3
[[factory]]
name = "feed"
material = "pellet"
box_min = [-0.1, -0.1, 0.1]
box_max = [0.1, 0.1, 0.25]
mass_rate = 0.5
velocity = [0.0, 0.0, -1.0]
size_distribution = { cumulative_csv = ")") +
                           PDEM_SOURCE_DIR +
                           R"(/data/feed_psd_plant.csv", classes = 36, min_diameter_mm = 5.9 }
[[sink]]
name = "bin"
box_min = [-0.2, -0.2, -0.5]
box_max = [0.2, 0.2, -0.3]
)";
  const Case c = load_case(write_test_file("factory.toml", text).string());
  ASSERT_EQ(c.model.factories.size(), 1u);
  const auto& classes = c.model.factories[0].classes;
  ASSERT_EQ(classes.size(), 36u);
  State s;
  initialize(c.model, s);
  const auto steps = static_cast<long>(std::ceil(c.model.duration / c.model.dt - 1e-9));
  for (long k = 0; k < steps; ++k) step(c.model, s);
  const FactoryState& fs = s.factories[0];
  EXPECT_NEAR(fs.inserted_kg, 5.0, 0.01 * 5.0) << "delivered mass over 10 s";
  // Every class against the curve: class mass fraction = passing(upper) - passing(lower).
  double worst = 0.0;
  for (std::size_t k = 0; k < classes.size(); ++k)
    worst = std::max(worst, std::fabs(fs.class_kg[k] - classes[k].mass_fraction * fs.inserted_kg));
  EXPECT_LT(worst, 0.005 * fs.inserted_kg) << "worst class deviation " << worst << " kg";
  // The curve itself (plant feed): 87.4 % passes 16 mm, 38.8 % passes 12.5 mm, cut to 5.9-20 mm
  // and renormalised. The curve passes 0.6 % at 5 mm and 1.0 % at 6.3 mm, so whatever monotone
  // interpolation reads it, P(5.9 mm) lies between them and the cut curve passes
  // (P(d) - P(5.9)) / (100 - P(5.9)) at d. The mass inserted in the classes wholly below d, and
  // that plus the class holding d, must bracket it (within the sampling's 0.5 %).
  for (const auto& [d, passing] : {std::pair{0.016, 87.4}, std::pair{0.0125, 38.8}}) {
    double below = 0.0, holding = 0.0;
    for (std::size_t k = 0; k < classes.size(); ++k) {
      if (classes[k].upper <= d) below += fs.class_kg[k];
      if (classes[k].lower < d && classes[k].upper > d) holding = fs.class_kg[k];
    }
    const double lo = (passing - 1.0) / (100.0 - 1.0), hi = (passing - 0.6) / (100.0 - 0.6);
    EXPECT_LE(below / fs.inserted_kg, hi + 0.005) << "passing " << d;
    EXPECT_GE((below + holding) / fs.inserted_kg, lo - 0.005) << "passing " << d;
    EXPECT_GT(holding, 0.0) << "a class holds " << d;
  }
  // Exact balance in count and mass.
  std::uint64_t in_domain = 0;
  double in_kg = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    if (!(s.p.flags[i] & k_removed)) ++in_domain, in_kg += s.p.mass[i];
  EXPECT_EQ(s.balance.inserted, in_domain + s.balance.lost + s.sinks[0].count);
  EXPECT_NEAR(s.balance.inserted_kg, in_kg + s.balance.lost_kg + s.sinks[0].kg, 1e-9);
  EXPECT_GT(s.sinks[0].count, 1000u);
}

}  // namespace
}  // namespace pdem::test
