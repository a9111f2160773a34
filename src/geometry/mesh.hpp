// SPDX-License-Identifier: Apache-2.0
// Triangle-mesh walls from STL files, with prescribed motion and a narrow phase that counts a
// particle touching a flat or convex region once, whichever facets, edges and vertices it meets.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "geometry/walls.hpp"

namespace pdem {

// Prescribed motion: translation at constant velocity plus rotation about a fixed axis, between
// `start` and `stop` (before: at rest in its t = 0 pose; after: at rest where it stopped).
struct MeshMotion {
  Vec3 velocity;    // m/s
  Vec3 axis_point;  // a point of the rotation axis at t = 0 (moves with `velocity`)
  Vec3 axis{0.0, 0.0, 1.0};
  double omega = 0.0;                                     // rad/s about +axis, right-hand rule
  double start = 0.0;                                     // s
  double stop = std::numeric_limits<double>::infinity();  // s

  // Time the mesh has moved by t.
  double moved(double t) const { return t <= start ? 0.0 : (t < stop ? t : stop) - start; }
  // Whether it is moving at t.
  bool moving(double t) const { return t >= start && t < stop; }
};

struct MeshWall {
  std::string name;
  std::vector<Vec3> vertices;                           // (nv) welded, pose at t = 0
  std::vector<std::array<std::uint32_t, 3>> triangles;  // (nt) vertex indices
  // Topology for the feature rule, filled by build_topology():
  std::vector<std::array<std::uint32_t, 3>> edge_of;    // (nt) edge index of each triangle side
  std::vector<std::array<std::uint32_t, 2>> edge_tris;  // (ne) the (up to) two triangles of an edge
  std::vector<std::uint32_t> vertex_tri_begin;          // (nv + 1) CSR: triangles around a vertex
  std::vector<std::uint32_t> vertex_tris;               // (sum) triangle indices
  MeshMotion motion;
  double max_radius_from_axis = 0.0;  // m, for the rebuild trigger of rotating meshes
  WallCommon common;
};

// Read an ASCII or binary STL file (detected from its content), weld equal vertices, apply
// scale then the placement (rotation about +z by rotate_z_deg, then translation).
// Throws std::runtime_error naming the file on a malformed file.
MeshWall read_stl(const std::string& path, double scale, const Vec3& translate,
                  double rotate_z_deg = 0.0);

// Edges, their triangles and the triangles around each vertex; call after changing triangles.
void build_topology(MeshWall& mesh);

// Set max_radius_from_axis: the largest distance of a t = 0 vertex from the motion's axis line.
// Call after setting the motion.
void update_motion_bounds(MeshWall& mesh);

// Vertex positions at time t.
void mesh_pose(const MeshWall& mesh, double t, std::vector<Vec3>& vertices_now);

// Distance from x to triangle tri of the posed mesh (for candidate search).
double triangle_distance(const MeshWall& mesh, std::span<const Vec3> vertices_now,
                         std::uint32_t tri, const Vec3& x);

// Narrow phase of one particle (centre x) against its candidate triangles (ascending): hits[k]
// and use[k] for tris[k]. A triangle whose nearest point is an edge or vertex shared with a
// triangle that the particle meets on its face, or already counted through another triangle,
// is not used, so flat and convex regions push once. Hits farther than `reach` are not used.
void mesh_hits(const MeshWall& mesh, std::span<const Vec3> vertices_now, double t, const Vec3& x,
               double reach, std::span<const std::uint32_t> tris, std::span<WallHit> hits,
               std::span<std::uint8_t> use);

// Build a closed cylinder (a roll) as a mesh with `facets` flat sides around, for comparing
// faceted rolls with exact ones (the commercial code builds rolls with 50).
MeshWall make_cylinder_mesh(const Vec3& center, const Vec3& axis, double radius, double length,
                            int facets);

}  // namespace pdem
