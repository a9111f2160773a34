// SPDX-License-Identifier: Apache-2.0
#include "core/wall_contacts.hpp"

#include <algorithm>
#include <cmath>

namespace pdem {

std::size_t mesh_of(const Model& m, std::uint32_t e) {
  std::size_t k = 0;
  while (k + 1 < m.meshes.size() && e >= m.mesh_first(k + 1)) ++k;
  return k;
}

std::vector<MeshReaction> mesh_reactions(const Model& m, const State& s) {
  std::vector<MeshReaction> out(m.meshes.size());
  const WallList& wl = s.walls;
  if (!m.record_mesh_forces || s.mesh_contact_force.size() != wl.elem.size()) return out;
  const std::uint32_t mesh0 = m.mesh_first(0);
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    if (s.p.flags[i] & k_removed) continue;
    for (std::uint32_t k = wl.begin[i]; k < wl.begin[i + 1]; ++k) {
      const std::uint32_t e = wl.elem[k];
      if (e < mesh0) continue;
      const Vec3& f = s.mesh_contact_force[k];
      if (f == Vec3{}) continue;
      MeshReaction& r = out[mesh_of(m, e)];
      r.force -= f;
      r.contacts += 1;
    }
  }
  return out;
}

bool element_bounds(const Model& m, const State& s, std::uint32_t e, Vec3& lo, Vec3& hi) {
  if (e < m.rect0()) {
    // A plane across an axis (a side guide): the part of the domain from it backwards, where
    // its distance is below any reach (behind it the distance is negative).
    const PlaneWall& w = m.planes[e];
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      if (std::fabs(w.normal[a]) != 1.0 || w.normal[b] != 0.0 || w.normal[c] != 0.0) continue;
      lo = m.domain_min;
      hi = m.domain_max;
      if (w.normal[a] > 0.0)
        hi[a] = std::max(lo[a], w.point[a]);
      else
        lo[a] = std::min(hi[a], w.point[a]);
      return true;
    }
    return false;
  }
  if (e < m.box0()) {
    const RectWall& w = m.rects[e - m.rect0()];
    const Vec3 v = cross(w.normal, w.u);
    for (int a = 0; a < 3; ++a) {
      const double ext = std::fabs(w.u[a]) * w.half_u + std::fabs(v[a]) * w.half_v;
      lo[a] = w.center[a] - ext;
      hi[a] = w.center[a] + ext;
    }
    return true;
  }
  if (e < m.cyl0()) {
    lo = m.boxes[e - m.box0()].min;
    hi = m.boxes[e - m.box0()].max;
    return true;
  }
  if (e < m.mesh_first(0)) {
    const CylinderWall& w = m.cylinders[e - m.cyl0()];
    for (int a = 0; a < 3; ++a) {
      const double ext = std::fabs(w.axis[a]) * w.half_length +
                         w.radius * std::sqrt(std::max(0.0, 1.0 - w.axis[a] * w.axis[a]));
      lo[a] = w.center[a] - ext;
      hi[a] = w.center[a] + ext;
    }
    return true;
  }
  const std::size_t k = mesh_of(m, e);
  const auto& tri = m.meshes[k].triangles[e - m.mesh_first(k)];
  const auto& v = s.mesh_vertices[k];
  lo = hi = v[tri[0]];
  for (int c = 1; c < 3; ++c)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], v[tri[c]][a]);
      hi[a] = std::max(hi[a], v[tri[c]][a]);
    }
  return true;
}

// The wall hit of a non-mesh element, with the material and friction flag of its wall.
WallHit element_hit(const Model& m, std::uint32_t e, const Vec3& x, double t, WallCommon& common) {
  if (e < m.rect0()) {
    const PlaneWall& w = m.planes[e];
    common.material = w.material;
    common.frictionless = w.frictionless;
    return hit_plane(w, x);
  }
  if (e < m.box0()) {
    common = m.rects[e - m.rect0()].common;
    return hit_rect(m.rects[e - m.rect0()], x);
  }
  if (e < m.cyl0()) {
    common = m.boxes[e - m.box0()].common;
    return hit_box(m.boxes[e - m.box0()], x);
  }
  common = m.cylinders[e - m.cyl0()].common;
  return hit_cylinder(m.cylinders[e - m.cyl0()], x, t);
}

double element_distance(const Model& m, const State& s, std::uint32_t e, const Vec3& x) {
  if (e < m.rect0()) return hit_plane(m.planes[e], x).dist;
  if (e < m.box0()) return hit_rect(m.rects[e - m.rect0()], x).dist;
  if (e < m.cyl0()) return hit_box(m.boxes[e - m.box0()], x).dist;
  // (A faceted cylinder: the distance to its round one, a lower bound of its own.)
  if (e < m.mesh_first(0)) return hit_round(m.cylinders[e - m.cyl0()], x).dist;
  const std::size_t k = mesh_of(m, e);
  return triangle_distance(m.meshes[k], s.mesh_vertices[k], e - m.mesh_first(k), x);
}

double max_wall_travel(const Model& m, double from, double to) {
  double d = 0.0;
  for (const auto& mesh : m.meshes) {
    const double elapsed = mesh.motion.moved(to) - mesh.motion.moved(from);
    d = std::max(d, elapsed * (norm(mesh.motion.velocity) +
                               std::fabs(mesh.motion.omega) * mesh.max_radius_from_axis));
  }
  return d;
}

void pose_meshes(const Model& m, State& s) {
  s.mesh_vertices.resize(m.meshes.size());
  for (std::size_t k = 0; k < m.meshes.size(); ++k) {
    const auto& mo = m.meshes[k].motion;
    if (mo.omega == 0.0 && mo.velocity == Vec3{} && !s.mesh_vertices[k].empty()) continue;
    mesh_pose(m.meshes[k], s.time, s.mesh_vertices[k]);
  }
}

}  // namespace pdem
