// SPDX-License-Identifier: Apache-2.0
// Wall narrow phases (hit_plane, hit_rect, hit_box, hit_cylinder) against brute force: every
// surface is sampled densely and the nearest sample stands in for the nearest surface point.
// With a covering radius c (every surface point lies within c of a sample) the true distance d of
// a point x obeys d_bf - c <= d <= d_bf, where d_bf is the distance to the nearest sample. The
// engine's answer is checked against that and against independent, analytic membership tests.
#include "geometry/walls.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/step.hpp"
#include "geometry/mesh.hpp"
#include "support/scenario.hpp"

namespace pdem::test {
namespace {

// Sample spacing: small against the shapes (30-80 mm) so the bounds below are tight, large
// enough that the whole file runs in about a second.
constexpr double k_h = 6e-4;  // m
// Covering radius of the samplings below: along both directions of a patch the nearest node is
// within k_h / 2, so within k_h (triangle inequality, also for the polar end disks).
constexpr double k_cover = k_h;
// Round-off allowance for the analytic tests (coordinates of order 0.1 m).
constexpr double k_eps = 1e-12;

struct Samples {
  std::vector<Vec3> pts;
};

// A parallelogram patch centre +- hu u +- hv v, edges included, node spacing <= k_h.
void sample_patch(Samples& s, const Vec3& c, const Vec3& u, const Vec3& v, double hu, double hv) {
  const int nu = static_cast<int>(std::ceil(2.0 * hu / k_h)),
            nv = static_cast<int>(std::ceil(2.0 * hv / k_h));
  for (int a = 0; a <= nu; ++a)
    for (int b = 0; b <= nv; ++b)
      s.pts.push_back(c + u * (-hu + 2.0 * hu * a / nu) + v * (-hv + 2.0 * hv * b / nv));
}

// A disk of radius R about c in the plane of unit e1, e2: rings Delta r <= k_h apart, nodes on
// each ring <= k_h apart along the arc.
void sample_disk(Samples& s, const Vec3& c, const Vec3& e1, const Vec3& e2, double radius) {
  const int nr = static_cast<int>(std::ceil(radius / k_h));
  s.pts.push_back(c);
  for (int k = 1; k <= nr; ++k) {
    const double rk = radius * k / nr;
    const int na = static_cast<int>(std::ceil(2.0 * k_pi * rk / k_h));
    for (int a = 0; a < na; ++a) {
      const double phi = 2.0 * k_pi * a / na;
      s.pts.push_back(c + (e1 * std::cos(phi) + e2 * std::sin(phi)) * rk);
    }
  }
}

// Nearest sample to x and the spread of the near-minimal samples: the largest distance from the
// nearest sample to any sample within d_bf + k_cover of x. The engine's nearest surface point q
// has a sample within k_cover, and that sample is within d_bf + k_cover of x, so
// |q - q_bf| <= spread + k_cover, whether or not the nearest point is unique.
struct Nearest {
  double dist = 1e300;
  Vec3 q;
  double spread = 0.0;
};

Nearest brute_nearest(const Samples& s, const Vec3& x) {
  Nearest r;
  double best2 = 1e300;
  for (const Vec3& p : s.pts) {
    const double dx = p.x - x.x;
    if (dx * dx >= best2) continue;
    const double d2 = norm2(p - x);
    if (d2 < best2) best2 = d2, r.q = p;
  }
  r.dist = std::sqrt(best2);
  const double lim = r.dist + k_cover, lim2 = lim * lim;
  for (const Vec3& p : s.pts) {
    const double dx = p.x - x.x;
    if (dx * dx > lim2 || norm2(p - x) > lim2) continue;
    r.spread = std::max(r.spread, norm(p - r.q));
  }
  return r;
}

double nearest_sample_distance(const Samples& s, const Vec3& q) {
  return brute_nearest(s, q).dist;
}

// Right-handed unit frame (e1, e2) perpendicular to the unit vector a.
void frame(const Vec3& a, Vec3& e1, Vec3& e2) {
  const Vec3 t = std::fabs(a.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
  e1 = normalized(tangential(t, a));
  e2 = cross(a, e1);
}

// What every narrow phase must satisfy at x, given the brute-force nearest sample, whether x is
// inside the solid (dist < 0 expected) and an analytic "is q on the surface" test.
void check_hit(const WallHit& hit, const Vec3& x, const Samples& s, bool inside,
               const std::function<bool(const Vec3&)>& on_surface, const std::string& where) {
  SCOPED_TRACE(where);
  ASSERT_NEAR(norm(hit.n), 1.0, 1e-12) << "normal is not a unit vector";
  const Nearest bf = brute_nearest(s, x);
  // Distance: the true distance lies in [d_bf - c, d_bf].
  EXPECT_LE(std::fabs(hit.dist), bf.dist + k_eps);
  EXPECT_GE(std::fabs(hit.dist), bf.dist - k_cover - k_eps);
  if (std::fabs(hit.dist) > k_eps) {
    EXPECT_EQ(hit.dist < 0.0, inside) << "sign of the distance";
  }
  // The implied contact point x - n dist is a surface point: analytically, and by brute force
  // (within the covering radius of a sample). With the distance above it is a nearest point,
  // so the normal points from the nearest surface point towards the centre (or, inside the
  // solid, from the centre out through the nearest surface point).
  const Vec3 q = x - hit.n * hit.dist;
  EXPECT_TRUE(on_surface(q)) << "x - n dist = (" << q.x << ", " << q.y << ", " << q.z
                             << ") is not on the surface";
  EXPECT_LE(nearest_sample_distance(s, q), k_cover + k_eps);
  // Normal direction against the brute-force point: the engine's point lies within
  // spread + c of q_bf, so the angle between n and +-(x - q_bf) has sine <= (spread + c) / d.
  const double err = bf.spread + k_cover;
  if (bf.dist > 4.0 * err) {
    const Vec3 dir = (x - bf.q) / bf.dist * (inside ? -1.0 : 1.0);
    EXPECT_GE(dot(hit.n, dir), std::sqrt(1.0 - (err / (bf.dist - err)) * (err / (bf.dist - err))))
        << "normal direction against the brute-force nearest point";
  }
}

std::mt19937_64& rng() {
  static std::mt19937_64 g(20240611);
  return g;
}
double uniform(double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng());
}
Vec3 random_offset(double max_len) {  // uniform in a ball
  for (;;) {
    const Vec3 v{uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)};
    if (norm2(v) <= 1.0) return v * max_len;
  }
}
Vec3 random_in(const Vec3& lo, const Vec3& hi) {
  return {uniform(lo.x, hi.x), uniform(lo.y, hi.y), uniform(lo.z, hi.z)};
}

constexpr int k_points = 1200;  // per kind of point and shape

TEST(walls, plane_matches_brute_force) {
  PlaneWall w;
  w.point = Vec3{0.01, -0.02, 0.03};
  w.normal = normalized(Vec3{1.0, -2.0, 2.0});
  w.surface_velocity = tangential(Vec3{0.3, 0.1, -0.2}, w.normal);
  Vec3 e1, e2;
  frame(w.normal, e1, e2);
  // Test points project within 30 mm of the point and lie within 30 mm of the plane, so their
  // nearest point lies in the sampled 90 mm square.
  Samples s;
  sample_patch(s, w.point, e1, e2, 0.045, 0.045);
  auto on = [&](const Vec3& q) { return std::fabs(dot(q - w.point, w.normal)) <= k_eps; };
  for (int k = 0; k < k_points; ++k) {
    const Vec3 x = w.point + e1 * uniform(-0.03, 0.03) + e2 * uniform(-0.03, 0.03) +
                   w.normal * uniform(-0.03, 0.03);
    const WallHit hit = hit_plane(w, x);
    const bool below = dot(x - w.point, w.normal) < 0.0;
    check_hit(hit, x, s, below, on, "plane point " + std::to_string(k));
    EXPECT_EQ(hit.velocity, w.surface_velocity);
    EXPECT_EQ(hit.omega, Vec3{});
    // One-sided: the normal is the plane's whichever side the centre is on.
    EXPECT_EQ(hit.n, w.normal);
  }
}

RectWall tilted_rect() {
  RectWall w;
  w.center = Vec3{0.01, -0.02, 0.03};
  w.normal = normalized(Vec3{0.2, -0.3, 1.0});
  w.u = normalized(tangential(Vec3{1.0, 0.4, 0.0}, w.normal));
  w.half_u = 0.04;
  w.half_v = 0.025;
  w.surface_velocity = w.u * 0.36;
  return w;
}

TEST(walls, rectangle_matches_brute_force_near_faces_edges_and_corners) {
  const RectWall w = tilted_rect();
  const Vec3 v = cross(w.normal, w.u);
  Samples s;
  sample_patch(s, w.center, w.u, v, w.half_u, w.half_v);
  auto on = [&](const Vec3& q) {
    const Vec3 d = q - w.center;
    return std::fabs(dot(d, w.normal)) <= k_eps && std::fabs(dot(d, w.u)) <= w.half_u + k_eps &&
           std::fabs(dot(d, v)) <= w.half_v + k_eps;
  };
  for (int k = 0; k < 2 * k_points; ++k) {
    Vec3 x;
    if (k % 2 == 0) {  // anywhere around it, both sides
      x = w.center + w.u * uniform(-0.06, 0.06) + v * uniform(-0.045, 0.045) +
          w.normal * uniform(-0.02, 0.02);
    } else {  // within 4 mm of a point of its boundary: an edge, or a corner (one in four)
      auto sign = [] { return uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0; };
      double su = sign(), sv = sign();
      if (k % 8 == 3) {
        // corner: both at +-1
      } else if (k % 4 == 1) {
        su = uniform(-1.0, 1.0);  // along a u edge
      } else {
        sv = uniform(-1.0, 1.0);  // along a v edge
      }
      x = w.center + w.u * (su * w.half_u) + v * (sv * w.half_v) + random_offset(0.004);
    }
    const WallHit hit = hit_rect(w, x);
    check_hit(hit, x, s, false, on, "rectangle point " + std::to_string(k));
    EXPECT_GE(hit.dist, 0.0) << "a rectangle has no inside";
    EXPECT_EQ(hit.velocity, w.surface_velocity);
  }
}

// Two-sided: over the face the normal is the face normal on the centre's side, the distance the
// height above or below it, also within a nanometre of the face.
TEST(walls, rectangle_pushes_from_both_sides) {
  const RectWall w = tilted_rect();
  const Vec3 v = cross(w.normal, w.u);
  for (double h : {0.005, -0.005, 1e-9, -1e-9}) {
    const Vec3 x = w.center + w.u * 0.013 - v * 0.007 + w.normal * h;
    const WallHit hit = hit_rect(w, x);
    EXPECT_NEAR(hit.dist, std::fabs(h), 1e-15);
    EXPECT_NEAR(norm(hit.n - w.normal * (h > 0 ? 1.0 : -1.0)), 0.0, 1e-12) << "h = " << h;
  }
  // A centre on the face (up to the rounding of its coordinates): either face normal, exactly.
  const WallHit on = hit_rect(w, w.center + w.u * 0.013);
  EXPECT_NEAR(on.dist, 0.0, 1e-17);
  EXPECT_NEAR(std::fabs(dot(on.n, w.normal)), 1.0, 1e-15);

  // The same in motion: a pellet flying at the rectangle from either side bounces back to that
  // side (restitution 0.5 against the normal speed 0.5 m/s: it leaves at about 0.25 m/s).
  for (double side : {1.0, -1.0}) {
    Model m = make_model({pellet_material()}, Interaction{0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0});
    m.dt = 0.1 * rayleigh_time(m.materials[0], 0.006);
    m.rects.push_back(w);
    m.rects.back().surface_velocity = Vec3{};
    State st;
    add_particle(m, st,
                 ParticleInit{0, 0.006, w.center + w.normal * (side * 0.0065),
                              w.normal * (-side * 0.5), Vec3{}, false, -1});
    initialize(m, st);
    for (long k = 0; k < static_cast<long>(0.02 / m.dt); ++k) step(m, st);
    const double vn = dot(st.p.vel[0], w.normal) * side;
    EXPECT_NEAR(vn, 0.25, 0.02) << "side " << side;
    EXPECT_GT(dot(st.p.pos[0] - w.center, w.normal) * side, 0.006) << "side " << side;
  }
}

TEST(walls, box_matches_brute_force_inside_outside_edges_and_corners) {
  BoxWall w;
  w.min = Vec3{-0.03, -0.02, -0.015};
  w.max = Vec3{0.05, 0.03, 0.025};
  const Vec3 mid = (w.min + w.max) * 0.5, half = (w.max - w.min) * 0.5;
  Samples s;
  for (int a = 0; a < 3; ++a) {
    const int ua = (a + 1) % 3, va = (a + 2) % 3;
    Vec3 u, v;
    u[ua] = 1.0;
    v[va] = 1.0;
    for (double sg : {-1.0, 1.0}) {
      Vec3 c = mid;
      c[a] += sg * half[a];
      sample_patch(s, c, u, v, half[ua], half[va]);
    }
  }
  auto inside_box = [&](const Vec3& x, double tol) {
    for (int a = 0; a < 3; ++a)
      if (x[a] < w.min[a] - tol || x[a] > w.max[a] + tol) return false;
    return true;
  };
  auto on = [&](const Vec3& q) {
    if (!inside_box(q, k_eps)) return false;
    for (int a = 0; a < 3; ++a)
      if (std::fabs(q[a] - w.min[a]) <= k_eps || std::fabs(q[a] - w.max[a]) <= k_eps) return true;
    return false;
  };
  for (int k = 0; k < 2 * k_points; ++k) {
    Vec3 x;
    if (k % 2 == 0) {  // around and inside it
      x = random_in(w.min - Vec3{0.015, 0.015, 0.015}, w.max + Vec3{0.015, 0.015, 0.015});
    } else {  // within 4 mm of a point on an edge (or of a corner, one in four)
      Vec3 p;
      const int along = static_cast<int>(uniform(0.0, 3.0));
      for (int a = 0; a < 3; ++a)
        p[a] = (a == along && k % 8 != 1) ? uniform(w.min[a], w.max[a])
                                          : (uniform(0.0, 1.0) < 0.5 ? w.min[a] : w.max[a]);
      x = p + random_offset(0.004);
    }
    const WallHit hit = hit_box(w, x);
    const bool in = inside_box(x, 0.0);
    check_hit(hit, x, s, in, on, "box point " + std::to_string(k));
    EXPECT_EQ(hit.velocity, Vec3{});
  }
}

CylinderWall tilted_roll(double omega) {
  CylinderWall w;
  w.center = Vec3{0.01, 0.02, -0.01};
  w.axis = normalized(Vec3{1.0, -2.0, 2.0});
  w.radius = 0.03;
  w.half_length = 0.045;
  w.omega = omega;
  return w;
}

TEST(walls, cylinder_matches_brute_force_and_moves_as_omega_cross_r) {
  const CylinderWall w = tilted_roll(-7.5);
  Vec3 e1, e2;
  frame(w.axis, e1, e2);
  Samples s;
  {  // mantle: rings <= k_h apart along the axis, nodes <= k_h apart along each ring
    const int nh = static_cast<int>(std::ceil(2.0 * w.half_length / k_h));
    const int na = static_cast<int>(std::ceil(2.0 * k_pi * w.radius / k_h));
    for (int b = 0; b <= nh; ++b)
      for (int a = 0; a < na; ++a) {
        const double phi = 2.0 * k_pi * a / na;
        s.pts.push_back(w.center + w.axis * (-w.half_length + 2.0 * w.half_length * b / nh) +
                        (e1 * std::cos(phi) + e2 * std::sin(phi)) * w.radius);
      }
  }
  sample_disk(s, w.center + w.axis * w.half_length, e1, e2, w.radius);
  sample_disk(s, w.center - w.axis * w.half_length, e1, e2, w.radius);
  auto coords = [&](const Vec3& x, double& h, double& rho) {
    const Vec3 d = x - w.center;
    h = dot(d, w.axis);
    rho = norm(tangential(d, w.axis));
  };
  auto on = [&](const Vec3& q) {
    double h, rho;
    coords(q, h, rho);
    const double tol = 1e-11;  // rho from a square root of ~1e-3 m^2
    return (std::fabs(h) <= w.half_length + tol && std::fabs(rho - w.radius) <= tol) ||
           (std::fabs(std::fabs(h) - w.half_length) <= tol && rho <= w.radius + tol);
  };
  const Vec3 spin = w.axis * w.omega;
  for (int k = 0; k < 2 * k_points; ++k) {
    Vec3 x;
    const double phi = uniform(0.0, 2.0 * k_pi);
    const Vec3 radial = e1 * std::cos(phi) + e2 * std::sin(phi);
    if (k % 2 == 0) {  // around and inside it
      x = w.center + w.axis * uniform(-0.06, 0.06) + radial * uniform(0.0, 0.045);
    } else if (k % 6 != 5) {  // within 4 mm of a rim edge
      x = w.center + w.axis * (uniform(0.0, 1.0) < 0.5 ? -w.half_length : w.half_length) +
          radial * w.radius + random_offset(0.004);
    } else {  // near the axis: end-face centres and the inside
      x = w.center + w.axis * uniform(-0.05, 0.05) + random_offset(0.004);
    }
    double h, rho;
    coords(x, h, rho);
    const bool in = std::fabs(h) < w.half_length && rho < w.radius;
    const WallHit hit = hit_cylinder(w, x, 0.0);
    const std::string where = "cylinder point " + std::to_string(k);
    check_hit(hit, x, s, in, on, where);
    SCOPED_TRACE(where);
    // Surface velocity: omega x r at the contact point, r from the axis; brute force bounds it
    // through |q - q_bf| <= spread + c.
    const Vec3 q = x - hit.n * hit.dist;
    EXPECT_NEAR(norm(hit.velocity - cross(spin, q - w.center)), 0.0, 1e-12);
    const Nearest bf = brute_nearest(s, x);
    EXPECT_LE(norm(hit.velocity - cross(spin, bf.q - w.center)),
              std::fabs(w.omega) * (bf.spread + k_cover) + 1e-12);
    // A surface of revolution turning about its axis slides along itself: no normal speed.
    EXPECT_NEAR(dot(hit.velocity, hit.n), 0.0, 1e-12);
    EXPECT_EQ(hit.omega, spin);
  }
}

// omega > 0 turns the roll about +axis by the right-hand rule: about +z, the point at +x moves
// towards +y at omega R.
TEST(walls, cylinder_turns_by_the_right_hand_rule) {
  CylinderWall w;
  w.axis = Vec3{0.0, 0.0, 1.0};
  w.radius = 0.05;
  w.half_length = 0.1;
  w.omega = 2.0;
  const WallHit hit = hit_cylinder(w, Vec3{0.06, 0.0, 0.03}, 0.0);
  EXPECT_NEAR(hit.dist, 0.01, 1e-15);
  EXPECT_NEAR(norm(hit.velocity - Vec3{0.0, 0.1, 0.0}), 0.0, 1e-15);
}

// A centre exactly on the axis inside a long roll is nearer the curved surface (R) than the end
// faces: the distance is -R whichever radial direction is chosen.
TEST(walls, cylinder_centre_on_its_axis) {
  const CylinderWall w = tilted_roll(3.0);
  for (double h : {0.0, 0.01, -0.03}) {
    const WallHit hit = hit_cylinder(w, w.center + w.axis * h, 0.0);
    const double expected = -std::min(w.radius, w.half_length - std::fabs(h));
    EXPECT_NEAR(hit.dist, expected, 1e-15) << "h = " << h;
    EXPECT_NEAR(norm(hit.n), 1.0, 1e-12);
  }
}

// The wall kernel's shortcut: clear_of_mantle() may say "clear" only where the whole hit leaves
// the sphere clear (r below the distance, to the bit), and it must say so for points in front of
// the mantle, or it saves nothing. Points around the roll, some beyond its ends; radii up to
// a quarter of the roll's.
TEST(walls, cylinder_mantle_shortcut_agrees_with_the_whole_hit) {
  const CylinderWall w = tilted_roll(2.0);
  Vec3 e1, e2;
  frame(w.axis, e1, e2);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> along(-1.3 * w.half_length, 1.3 * w.half_length);
  std::uniform_real_distribution<double> out(0.0, 2.0 * w.radius);
  std::uniform_real_distribution<double> turn(0.0, 2.0 * k_pi);
  std::uniform_real_distribution<double> size(0.0, 0.25 * w.radius);
  int clear = 0, in_front_clear = 0;
  for (int k = 0; k < 20000; ++k) {
    const double h = along(rng), rho = out(rng), phi = turn(rng), r = size(rng);
    const Vec3 x = w.center + w.axis * h + (e1 * std::cos(phi) + e2 * std::sin(phi)) * rho;
    const WallHit hit = hit_cylinder(w, x, 0.0);
    const bool says = clear_of_mantle(w, x, r);
    if (says) {
      EXPECT_TRUE(r - hit.dist < 0.0) << "point " << k;
      clear += 1;
    }
    // In front of the mantle, with a gap (margin far above rounding): clear by the shortcut.
    if (std::fabs(h) < 0.99 * w.half_length && rho > (w.radius + r) * (1.0 + 1e-9)) {
      EXPECT_TRUE(says) << "point " << k;
      in_front_clear += 1;
    }
  }
  EXPECT_GT(in_front_clear, 1000);  // the sample reaches the case that matters
  EXPECT_GE(clear, in_front_clear);
}

TEST(walls, faceted_cylinder_is_the_mesh_a_commercial_code_builds) {
  // The exact N-sided prism against make_cylinder_mesh() with the same N, both turning: for
  // points all around it (over faces, past corners, beyond the ends and rims, inside), at
  // several times, the nearest surface point, its normal and the surface's velocity must agree
  // to rounding with the mesh's narrow phase (its single hit: the roll is convex).
  const Vec3 axis = normalized(Vec3{0.2, 1.0, -0.1});
  CylinderWall w{Vec3{0.1, -0.05, 0.02}, axis, 0.0375, 0.05, 8.37758, WallCommon{}};
  w.facets = 50;
  cylinder_frame(w.axis, w.e1, w.e2);
  MeshWall mesh = make_cylinder_mesh(w.center, w.axis, w.radius, 2.0 * w.half_length, 50);
  mesh.motion.axis_point = w.center;
  mesh.motion.axis = w.axis;
  mesh.motion.omega = w.omega;
  update_motion_bounds(mesh);
  std::vector<std::uint32_t> all(mesh.triangles.size());
  for (std::uint32_t k = 0; k < all.size(); ++k) all[k] = k;
  std::vector<WallHit> hits(all.size());
  std::vector<std::uint8_t> use(all.size());
  std::vector<Vec3> verts;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ang(0.0, 6.283185307179586), rad(0.0, 0.045),
      along(-0.06, 0.06), when(0.0, 3.0);
  int outside = 0, ends = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const double t = when(rng);
    mesh_pose(mesh, t, verts);
    const double a = ang(rng), r = rad(rng), h = along(rng);
    const Vec3 x = w.center + w.axis * h + (w.e1 * std::cos(a) + w.e2 * std::sin(a)) * r;
    const WallHit got = hit_prism(w, x, t);
    if (got.dist < 0.0) continue;  // the mesh is a surface: it has no inside to compare with
    mesh_hits(mesh, verts, t, x, 1.0, all, hits, use);
    int used = 0;
    WallHit want{};
    double best = 1e300;
    for (std::size_t k = 0; k < all.size(); ++k)
      if (use[k] && hits[k].dist < best) best = hits[k].dist, want = hits[k], used += 1;
    ASSERT_GE(used, 1);
    ++outside;
    ends += std::fabs(h) > w.half_length;
    EXPECT_NEAR(got.dist, want.dist, 1e-12) << "t " << t << " h " << h << " r " << r;
    EXPECT_NEAR(norm(got.n - want.n), 0.0, 1e-9) << "t " << t << " h " << h << " r " << r;
    EXPECT_NEAR(norm(got.velocity - want.velocity), 0.0, 1e-12);
    EXPECT_NEAR(norm(got.omega - w.axis * w.omega), 0.0, 1e-15);
  }
  EXPECT_GT(outside, 1000);
  EXPECT_GT(ends, 300);
  // Inside the solid, 10 mm out from the axis towards the first face's middle at t = 0: out
  // through that face, the apothem less 10 mm away.
  const double half_step = 3.141592653589793 / 50.0;
  const Vec3 towards = w.e1 * std::cos(half_step) + w.e2 * std::sin(half_step);
  const WallHit in = hit_prism(w, w.center + towards * 0.01, 0.0);
  EXPECT_NEAR(in.dist, 0.01 - w.radius * std::cos(half_step), 1e-15);
  EXPECT_NEAR(norm(in.n - towards), 0.0, 1e-15);
  // The exact cylinder's distance bounds the prism's from below (the candidate search's use).
  CylinderWall exact = w;
  exact.facets = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double a = ang(rng), r = rad(rng), h = along(rng);
    const Vec3 x = w.center + w.axis * h + (w.e1 * std::cos(a) + w.e2 * std::sin(a)) * r;
    EXPECT_LE(hit_cylinder(exact, x, 0.0).dist, hit_prism(w, x, 0.7).dist + 1e-15);
  }
}

}  // namespace
}  // namespace pdem::test
