// SPDX-License-Identifier: Apache-2.0
// Particle-pair contacts evaluated in blocks of lanes, so that the compiler vectorises the contact
// law across contacts instead of waiting on each contact's chain of square roots and divisions.
//
// The block computes exactly what the scalar reference in core/pair_forces.cpp (classify(), the
// pair's ContactGeometry, contact_law<NM, RM>()) computes for one pair, operation for operation
// (no contraction into FMA: -ffp-contract=off), so its results are the same bits;
// tests/unit/pair_block_test.cpp checks that for every model combination. Branches become selects
// over values computed in every lane (where a lane would divide by zero the result is not
// selected: -fno-trapping-math). The JKR root keeps the scalar law's Halley iteration lane by lane
// (a lane stops at the step where the scalar one stops); the rare lanes that need the closed form
// get it one by one.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/state.hpp"

namespace pdem {

inline constexpr int k_block_lanes = 16;
// The pair loop's vector scan (AVX-512) appends up to 8 lanes at a time: the arrays it fills
// have room for a block and one more group; lanes past the block wait for the next one.
inline constexpr int k_fill_lanes = k_block_lanes + 8;

// One block: inputs gathered per lane, outputs written back by the caller. The kernel that runs
// over it is core/pair_block_kernel.inc.
struct PairBlock {
  int count = 0;
  // From the pair loop: the pair, its particles, its pair-table entry, the centre distance
  // vector (i - j) and its square. The rest is gathered by the kernel.
  alignas(64) std::uint32_t pair[k_fill_lanes];  // index into the pair list
  alignas(64) std::uint32_t i[k_fill_lanes], j[k_fill_lanes], param[k_block_lanes];
  alignas(64) double dx[k_fill_lanes], dy[k_fill_lanes], dz[k_fill_lanes];
  alignas(64) double d2[k_fill_lanes];
  alignas(64) double dist[k_block_lanes], overlap[k_block_lanes];
  // 1 where the contact is on (0: it separated or broke: memory and result cleared); 1 where the
  // surfaces have met (the contact memory's k_touching).
  alignas(64) double active[k_block_lanes], touching[k_block_lanes];
  // Both particles.
  alignas(64) double ri[k_block_lanes], rj[k_block_lanes];
  alignas(64) double mass_i[k_block_lanes], mass_j[k_block_lanes];
  alignas(64) double inv_m_i[k_block_lanes], inv_m_j[k_block_lanes];
  alignas(64) double in_i[k_block_lanes], in_j[k_block_lanes];  // moments of inertia
  alignas(64) double vi[3][k_block_lanes], vj[3][k_block_lanes];
  alignas(64) double wi[3][k_block_lanes], wj[3][k_block_lanes];
  alignas(64) double pvi[3][k_block_lanes], pvj[3][k_block_lanes];  // predicted (dashpots)
  alignas(64) double pwi[3][k_block_lanes], pwj[3][k_block_lanes];
  // Contact memory (in and out).
  alignas(64) double shear[3][k_block_lanes], roll[3][k_block_lanes];
  alignas(64) double delta_max[k_block_lanes], root[k_block_lanes];
  // Pair parameters.
  alignas(64) double e_star[k_block_lanes], g_star[k_block_lanes], mu_s[k_block_lanes];
  alignas(64) double mu_r[k_block_lanes], gamma[k_block_lanes], jkr_c[k_block_lanes];
  alignas(64) double damp_n[k_block_lanes], damp_t_n[k_block_lanes];
  alignas(64) double restitution[k_block_lanes], yield[k_block_lanes];
  alignas(64) double cohesion[k_block_lanes], rolling_damping[k_block_lanes];
  // Outputs.
  alignas(64) double force[3][k_block_lanes], torque_i[3][k_block_lanes];
  alignas(64) double torque_j[3][k_block_lanes], normal_force[k_block_lanes];
  alignas(64) double roll_i[k_block_lanes], roll_j[k_block_lanes];  // constant torque's limits
  // Scratch between the passes.
  alignas(64) double nx[k_block_lanes], ny[k_block_lanes], nz[k_block_lanes];
  alignas(64) double lever_i[k_block_lanes], lever_j[k_block_lanes], r_eff[k_block_lanes];
  alignas(64) double m_eff[k_block_lanes], radius[k_block_lanes], load[k_block_lanes];
  alignas(64) double rload[k_block_lanes];      // the load rolling resistance sees
  alignas(64) double roll_mode[k_block_lanes];  // PairParams::roll_mode
  alignas(64) double fric_po[k_block_lanes], stiff_ov[k_block_lanes];  // PairParams
  alignas(64) double reach_i[k_block_lanes], reach_j[k_block_lanes];   // PairParams::reach_*
  alignas(64) double fnorm[k_block_lanes], state[k_block_lanes];
  alignas(64) double xi[3][k_block_lanes], vtd[3][k_block_lanes];  // spring, damping velocity
  alignas(64) double rsm[k_block_lanes];
  alignas(
      64) double fric[k_block_lanes];  // walls: 1 where the wall is frictionless // sqrt(S_n m*)
};

}  // namespace pdem
