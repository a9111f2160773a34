// SPDX-License-Identifier: Apache-2.0
// What every narrow phase hands the contact law, what the law keeps per contact, what it returns.
#pragma once

#include <cstdint>

#include "core/vec3.hpp"

namespace pdem {

// Geometry and kinematics of one contact, the same for sphere-sphere and sphere-wall
// (the law never knows what it touched).
struct ContactGeometry {
  Vec3 n;                  // unit normal, from body j (or the wall) towards particle i
  double overlap = 0.0;    // delta_n > 0 in contact; negative: a gap (JKR keeps attached pairs)
  double area_sq = 0.0;    // squared radius of the geometric overlap lens (linear cohesion)
  double lever_i = 0.0;    // distance from the centre of i to the contact point
  double lever_j = 0.0;    // same for j (0 for walls)
  double r_eff = 0.0;      // R*
  double m_eff = 0.0;      // m*
  double inertia_i = 0.0;  // moment of inertia of i
  double inertia_j = 0.0;  // of j (0 for walls: rigid)
  Vec3 v_contact;          // velocity of i's surface minus j's surface at the contact point
                           // (half-step velocities: they advance the tangential spring)
  Vec3 v_damp;             // the same from velocities predicted at the force's time (dashpots)
  Vec3 omega_i;            // angular velocity of i
  Vec3 omega_j;            // angular velocity of j, or of the wall
};

// Per-contact memory, carried across neighbour rebuilds by particle ids: 40 bytes. The EPSD
// rolling model's spring torque is kept beside it, in the lists' own `roll` arrays (PairList,
// WallList), which only that model allocates: the pair loop moves each touching pair's history
// in and out of memory every step, and the other rolling models have no use for those 24 bytes.
struct ContactHistory {
  Vec3 shear;              // tangential spring displacement (m)
  double delta_max = 0.0;  // hysteretic spring: largest overlap; JKR: break overlap delta_c
                           // (a function of R*, E*, gamma only: computed once, when it forms)
  std::uint32_t flags = 0;
  float root = 0.0f;  // JKR: sqrt(a) of the last solve, where the next one starts (0: closed form)

  static constexpr std::uint32_t k_touching = 1u;  // surfaces met; JKR holds it until delta_c
  PDEM_HD bool active() const { return flags != 0; }
};
static_assert(sizeof(ContactHistory) == 40, "the pair loop's memory traffic assumes 40 bytes");

// What the law returns: force on i (j gets the opposite) and the torques on each body.
struct ContactResult {
  Vec3 force_i;
  Vec3 torque_i;
  Vec3 torque_j;
  double normal_force = 0.0;  // signed normal force on i along n (+ repulsive), for sensors
  // Constant-torque rolling resistance: the largest torque it may exert on i and on j,
  // mu_r F_n l (N m). It is applied in the kick, over all of a body's contacts at once
  // (physics/rolling.hpp), not here: 0 for the other rolling models.
  double roll_i = 0.0;
  double roll_j = 0.0;
};

}  // namespace pdem
