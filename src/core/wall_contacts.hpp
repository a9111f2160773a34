// SPDX-License-Identifier: Apache-2.0
// Wall elements seen by the engine: bounds and distance for the candidate search, travel of
// moving meshes for the rebuild trigger, and the wall-force stage of a particle.
#pragma once

#include "core/model.hpp"
#include "core/state.hpp"

namespace pdem {

// Axis-aligned bounds of wall element e within which every particle of the domain (as a rebuild
// keeps it) that it can reach lies, margins aside; false when there are none (a plane at a slant).
// A plane across an axis: the slab of the domain behind it.
bool element_bounds(const Model& m, const State& s, std::uint32_t e, Vec3& lo, Vec3& hi);

// The hit of x on non-mesh wall element e (e < mesh_first(0)) at time t, with the material and
// friction flag of its wall.
WallHit element_hit(const Model& m, std::uint32_t e, const Vec3& x, double t, WallCommon& common);

// Distance from x to the surface of wall element e (negative: inside a solid); for a faceted
// cylinder, the distance to its exact cylinder (no more than its own).
double element_distance(const Model& m, const State& s, std::uint32_t e, const Vec3& x);

// Largest distance any point of a moving mesh travels between times `from` and `to` (s).
double max_wall_travel(const Model& m, double from, double to);

// Index of the mesh holding wall element e (e >= mesh_first(0)).
std::size_t mesh_of(const Model& m, std::uint32_t e);

// What the particles push on each mesh with (the reaction to the mesh contacts' forces at the
// last wall stage) and how many of their contacts touch it, summed in particle order (so the same
// bits for any thread count). Needs Model::record_mesh_forces; call after finish_step().
struct MeshReaction {
  Vec3 force;                  // N, on the mesh
  std::uint32_t contacts = 0;  // contacts carrying a force
};
std::vector<MeshReaction> mesh_reactions(const Model& m, const State& s);

// Pose every mesh at the state's time.
void pose_meshes(const Model& m, State& s);

}  // namespace pdem
