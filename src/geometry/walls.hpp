// SPDX-License-Identifier: Apache-2.0
// Wall shapes and their narrow phases. Each answers the same question for a particle centre x:
// where is the nearest surface point, which way does the surface face, how fast does it move there.
// The contact law sees only that: geometry -> parameters -> law (see ARCHITECTURE.md, "Contact
// physics").
#pragma once

#include <cmath>
#include <cstdint>

#include "core/vec3.hpp"

namespace pdem {

// Nearest point of a wall to a particle centre.
struct WallHit {
  Vec3 n;         // unit normal from the surface towards the centre
  double dist;    // distance from the centre to the surface point along n (negative: centre inside)
  Vec3 velocity;  // velocity of the wall surface at that point
  Vec3 omega;     // angular velocity of the wall (for rolling resistance relative to it)
};

// Properties every wall carries.
struct WallCommon {
  std::uint16_t material = 0;
  bool frictionless = false;  // symmetry wall: normal force only
};

// An infinite plane that pushes particles towards +normal, with a tangential surface velocity.
struct PlaneWall {
  Vec3 point;
  Vec3 normal;  // unit
  std::uint16_t material = 0;
  Vec3 surface_velocity;  // m/s, in the plane (a belt)
  bool frictionless = false;
};

// A finite rectangle (two-sided): centre, unit normal, unit in-plane axis u, half sizes along u and
// v = normal x u. A surface velocity in its plane makes it a conveyor belt.
struct RectWall {
  Vec3 center, normal, u;
  double half_u = 0.0, half_v = 0.0;
  Vec3 surface_velocity;
  WallCommon common;
};

// An axis-aligned box seen from outside (a solid block). A box holding particles inside is built
// as six inward rectangles instead.
struct BoxWall {
  Vec3 min, max;
  WallCommon common;
};

// An exact finite cylinder rotating about its own axis (a roll): curved surface, rim edges and end
// faces, no tessellation. omega > 0 turns it about +axis by the right-hand rule.
//
// With facets = N > 0 it is instead the regular N-sided prism a commercial code meshes a roll as
// (make_cylinder_mesh()'s side and end faces): corners on the radius, the first at angle
// omega t from e1 towards e2 = axis x e1 at time t, flat faces between them. The prism lies
// inside the exact cylinder, so the cylinder's distance is a lower bound of its own (what the
// candidate search uses); the hit needs the time.
struct CylinderWall {
  Vec3 center;  // midpoint of the axis
  Vec3 axis;    // unit
  double radius = 0.0, half_length = 0.0;
  double omega = 0.0;  // rad/s
  WallCommon common;
  int facets = 0;   // 0: exact; N: N flat faces
  Vec3 e1{}, e2{};  // the facets' frame (cylinder_frame()), with axis right-handed
};

// The frame (e1, e2, axis) of make_cylinder_mesh(): e1 from the coordinate axis least aligned with
// the cylinder's axis.
PDEM_HD inline void cylinder_frame(const Vec3& axis, Vec3& e1, Vec3& e2) {
  Vec3 helper{1.0, 0.0, 0.0};
  if (std::fabs(axis.y) < std::fabs(axis.x) && std::fabs(axis.y) <= std::fabs(axis.z))
    helper = {0.0, 1.0, 0.0};
  else if (std::fabs(axis.z) < std::fabs(axis.x) && std::fabs(axis.z) < std::fabs(axis.y))
    helper = {0.0, 0.0, 1.0};
  e1 = normalized(tangential(helper, axis));
  e2 = cross(axis, e1);
}

PDEM_HD inline WallHit hit_plane(const PlaneWall& w, const Vec3& x) {
  return {w.normal, dot(x - w.point, w.normal), w.surface_velocity, Vec3{}};
}

PDEM_HD inline WallHit hit_rect(const RectWall& w, const Vec3& x) {
  const Vec3 v = cross(w.normal, w.u);
  const Vec3 d = x - w.center;
  const double hn = dot(d, w.normal);
  const double du = dot(d, w.u), dv = dot(d, v);
  // Over the face: the face normal on the particle's side, the height above it. (From x - q the
  // normal would carry the rounding of the coordinates divided by the height: any direction at
  // all for a centre within rounding of the face.)
  if (std::fabs(du) <= w.half_u && std::fabs(dv) <= w.half_v)
    return {hn >= 0.0 ? w.normal : -w.normal, std::fabs(hn), w.surface_velocity, Vec3{}};
  // Beyond an edge or a corner: from the nearest boundary point.
  const double su = std::fmax(-w.half_u, std::fmin(w.half_u, du));
  const double sv = std::fmax(-w.half_v, std::fmin(w.half_v, dv));
  const Vec3 r = x - (w.center + w.u * su + v * sv);
  const double len = norm(r);
  return {r / len, len, w.surface_velocity, Vec3{}};
}

PDEM_HD inline WallHit hit_box(const BoxWall& w, const Vec3& x) {
  Vec3 q;
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    q[a] = std::fmax(w.min[a], std::fmin(w.max[a], x[a]));
    if (q[a] != x[a]) inside = false;
  }
  if (!inside) {
    const Vec3 r = x - q;
    const double len = norm(r);
    return {r / len, len, Vec3{}, Vec3{}};
  }
  // Centre inside the solid: push out through the nearest face.
  double best = 1e300;
  Vec3 n;
  for (int a = 0; a < 3; ++a) {
    const double lo = x[a] - w.min[a], hi = w.max[a] - x[a];
    if (lo < best) best = lo, n = Vec3{}, n[a] = -1.0;
    if (hi < best) best = hi, n = Vec3{}, n[a] = 1.0;
  }
  return {n, -best, Vec3{}, Vec3{}};
}

// True when a sphere of radius r centred at x is clear of the curved surface, which is nearest:
// what hit_round() would find (the same operations up to its distance) without the rest of
// its work. False says nothing: the caller takes the whole hit. (A faceted cylinder lies inside
// its exact one: clear of that, clear of it.)
PDEM_HD inline bool clear_of_mantle(const CylinderWall& w, const Vec3& x, double r) {
  const Vec3 d = x - w.center;
  const double h = dot(d, w.axis);
  const double rl = norm(d - w.axis * h);
  return std::fabs(h) <= w.half_length && rl >= w.radius && r - (rl - w.radius) < 0.0;
}

// The hit of a finite cylinder-like solid (a round or a faceted roll) from its cross-section: x
// lies h along the axis, and in the plane across it the profile's nearest boundary point is
// `boundary` (from the axis), `outside` from x (< 0 inside the profile), with the outward normal
// `face_n` there when x is over a face (`over_face`; else the boundary point is a corner, or the
// round profile's point itself). Then the curved (or faceted) surface, the end faces, the rims, or
// for a centre inside the solid the nearer of the profile and the end.
PDEM_HD inline WallHit hit_from_section(const CylinderWall& w, const Vec3& x, double h,
                                        const Vec3& rho, const Vec3& boundary, double outside,
                                        const Vec3& face_n, bool over_face) {
  const double ah = std::fabs(h);
  const double sh = h >= 0.0 ? 1.0 : -1.0;
  WallHit hit;
  Vec3 q;                                       // nearest surface point
  if (ah <= w.half_length && outside >= 0.0) {  // the curved surface, a face or a corner line
    q = w.center + w.axis * h + boundary;
    if (over_face) {  // the face's normal (exact, as for a rectangle)
      hit.n = face_n;
      hit.dist = outside;
    } else {
      const Vec3 r = x - q;
      hit.dist = norm(r);
      hit.n = r / hit.dist;
    }
  } else if (ah > w.half_length && outside <= 0.0) {  // end face
    q = w.center + w.axis * (sh * w.half_length) + rho;
    hit.n = w.axis * sh;
    hit.dist = ah - w.half_length;
  } else if (ah > w.half_length) {  // rim: the end profile's boundary
    q = w.center + w.axis * (sh * w.half_length) + boundary;
    const Vec3 r = x - q;
    hit.dist = norm(r);
    hit.n = r / hit.dist;
  } else {  // centre inside the solid: out through the nearer of the profile and the end face
    const double to_side = -outside, to_end = w.half_length - ah;
    if (to_side <= to_end) {
      q = w.center + w.axis * h + boundary;
      hit.n = face_n;
      hit.dist = -to_side;
    } else {
      q = w.center + w.axis * (sh * w.half_length) + rho;
      hit.n = w.axis * sh;
      hit.dist = -to_end;
    }
  }
  const Vec3 spin = w.axis * w.omega;
  hit.velocity = cross(spin, q - w.center);
  hit.omega = spin;
  return hit;
}

// The hit of the exact cylinder of w (its facets, if any, left out: the round one holds the
// faceted one, so its distance is a lower bound of the faceted one's).
PDEM_HD inline WallHit hit_round(const CylinderWall& w, const Vec3& x) {
  const Vec3 d = x - w.center;
  const double h = dot(d, w.axis);
  const Vec3 rho = d - w.axis * h;
  const double rl = norm(rho);
  // A centre on the axis has no radial direction of its own: any perpendicular one will do (the
  // curved surface is R away in all of them).
  const Vec3 er =
      rl > 0.0
          ? rho / rl
          : normalized(tangential(
                std::fabs(w.axis.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0}, w.axis));
  return hit_from_section(w, x, h, rho, er * w.radius, rl - w.radius, er, true);
}

// The hit of a faceted cylinder (facets > 0) at time t: in the plane across the axis the nearest
// point of the regular polygon, on the face of the sector the centre lies in or at its corner.
// (Inside the polygon the centre lies over that face, so the face's point is the nearest.)
PDEM_HD inline WallHit hit_prism(const CylinderWall& w, const Vec3& x, double t) {
  constexpr double k_two_pi = 6.283185307179586;
  const Vec3 d = x - w.center;
  const double h = dot(d, w.axis);
  const Vec3 rho = d - w.axis * h;
  const double step = k_two_pi / static_cast<double>(w.facets);
  // The sector: faces centred at omega t + (k + 1/2) step.
  const double turn = w.omega * t;
  const double psi = std::atan2(dot(rho, w.e2), dot(rho, w.e1)) - turn;
  const double mid = turn + (std::floor(psi / step) + 0.5) * step;
  const Vec3 nk = w.e1 * std::cos(mid) + w.e2 * std::sin(mid);  // the face's outward normal
  const Vec3 tk = cross(w.axis, nk);
  const double apothem = w.radius * std::cos(0.5 * step), half = w.radius * std::sin(0.5 * step);
  const double u = dot(rho, tk);
  const Vec3 boundary = nk * apothem + tk * std::fmax(-half, std::fmin(half, u));
  return hit_from_section(w, x, h, rho, boundary, dot(rho, nk) - apothem, nk, std::fabs(u) <= half);
}

// t: the time, for a faceted cylinder's pose (an exact one looks the same at every angle).
PDEM_HD inline WallHit hit_cylinder(const CylinderWall& w, const Vec3& x, double t) {
  return w.facets > 0 ? hit_prism(w, x, t) : hit_round(w, x);
}

}  // namespace pdem
