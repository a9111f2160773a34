// SPDX-License-Identifier: Apache-2.0
// step(): advance a State by one time step of its Model, deterministically for any thread count.
#pragma once

#include "core/model.hpp"
#include "core/pair_forces.hpp"
#include "core/state.hpp"

namespace pdem {

// Build the neighbour lists and evaluate forces so that the first step can half-kick.
void initialize(const Model& model, State& state);

// One velocity-Verlet step: half-kick and drift, rebuild when needed, pair and wall forces,
// gather, second half-kick. With defer_kick the gather and the second half-kick wait for the next
// step's first pass, which does them with the same force and the same bits (one pass over the
// particles fewer): until then (State::kick_pending) velocities lack half a kick and forces the
// pairs' shares across chunks, so call step() again or finish_step() before reading them. The
// runner (io/runner.cpp) defers only a step after which no output reads the state.
void step(const Model& model, State& state, bool defer_kick = false);

// The deferred gather and second half-kick of the last step(), if any: the state as step()
// without defer_kick leaves it.
void finish_step(const Model& model, State& state);

// Whether this CPU runs the first pass of step() eight particles at a time in AVX-512 (the same
// operations as the scalar body; Model::engine says which paths a run takes).
bool drift_vector_supported();

// Gravity and the wall forces: each particle's force and torque set to them (the pairs add
// theirs after). `scalar` runs contact_law() contact by contact (the reference); the block
// kernels give the same bits (tests/unit/pair_block_test.cpp).
void wall_forces(const Model& model, State& state, PairKernel kernel = PairKernel::block);

// Add a particle at the end of the arrays (rebuild follows before the next force evaluation).
struct ParticleInit {
  std::uint16_t material = 0;
  double radius = 0.0;
  Vec3 pos, vel, omega;
  bool fixed = false;
  std::int32_t size_class = -1;
};
std::uint32_t add_particle(const Model& model, State& state, const ParticleInit& init);

// Particles still in the domain (those collected or lost this rebuild period excluded).
std::size_t particles_in_domain(const State& state);

// Kinetic energy (translational + rotational) of all particles, summed in index order.
double kinetic_energy(const State& state);

// Bytes the state holds in its arrays (capacities: particles, lists, grid, scratch), without the
// sinks' records of collected particles: the engine's memory for this many particles.
std::size_t engine_bytes(const State& state);

}  // namespace pdem
