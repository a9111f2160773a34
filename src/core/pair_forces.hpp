// SPDX-License-Identifier: Apache-2.0
// Particle-pair forces: each pair of the neighbour list adds its result to its two particles, in
// an order that does not depend on the thread count (core/state.hpp, PairList).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/model.hpp"
#include "core/state.hpp"

namespace pdem {

// How the contacts are evaluated. All give the same bits (tests/unit/pair_block_test.cpp):
// the block kernels gather the pairs in contact into blocks and run the law vectorised across
// them (core/pair_block.hpp), compiled for the baseline x86-64 of the build and, with GCC on
// x86-64, also for x86-64-v3 (AVX2) and x86-64-v4 (AVX-512); `block` is the widest this CPU runs.
// `scalar` runs contact_law() pair by pair, the reference.
enum class PairKernel { block, scalar, block_baseline, block_x86_64_v3, block_x86_64_v4 };

bool pair_kernel_supported(PairKernel kernel);
// The kernel `block` stands for on this CPU, and a name for it (run.json's "pair_kernel").
PairKernel best_pair_kernel();
const char* pair_kernel_name(PairKernel kernel);

// Adds every pair's force and torques to the particles' (which hold the wall forces), except the
// j shares of pairs crossing chunks: those wait for add_deferred_forces(). `per_pair`, when given
// (npair, zeroed), receives each evaluated pair's result (the tests compare kernels with it).
//
// `done`, when given (block kernels only), hears from each thread as its rows finish (RowsDone).
class RowsDone;
void pair_forces(const Model& model, State& state, PairKernel kernel = PairKernel::block,
                 std::vector<ContactResult>* per_pair = nullptr, RowsDone* done = nullptr);

// Told by each thread t of the pair phase's `threads` (in its own parallel region, so calls of
// different threads run at once) when rows finish: after rows(t, first, last), rows first..last
// - 1 and every row before them in thread t's share have added their pairs, so the forces of
// particles first..last - 1 hold every pair but the shares deferred across chunks (no row after
// them names them: rows list only partners after themselves).
class RowsDone {
 public:
  virtual ~RowsDone() = default;
  virtual void begin(int t, int threads) = 0;
  virtual void rows(int t, std::uint32_t first, std::uint32_t last) = 0;
};

// Gravity and the contacts with every wall element but mesh triangles, evaluated in blocks by
// the pair kernel `kernel` (not scalar): sets each particle's force and torque (zero for removed
// particles). core/step.hpp's wall_forces() adds the meshes.
void wall_forces_blocks(const Model& model, State& state, PairKernel kernel = PairKernel::block);

// The wall stage of wall_forces_blocks() for particles handed one at a time, by one thread:
// add(i) adds particle i's contacts with every wall element but mesh triangles to its force and
// torque (which must hold gravity and zero: State::forces_preset), the same bits as the stage;
// the contacts are evaluated in blocks as they fill, the rest at finish(). Several streams may
// run at once on different particles. The first pass of a step uses one per thread (step.cpp).
// WallList::held must match the histories (as the rebuild leaves it: mark_held()).
class WallStream {
 public:
  virtual ~WallStream() = default;
  virtual void add(std::uint32_t i) = 0;
  // Particles first .. last - 1 but those with skip[i - first] set.
  virtual void add_range(std::uint32_t first, std::uint32_t last, const bool* skip) = 0;
  virtual void finish() = 0;
};
// `time`: the time of the particles' positions, for a faceted cylinder's pose (in the first pass
// of a step they are already one step ahead of State::time).
std::unique_ptr<WallStream> make_wall_stream(const Model& model, State& state, double time,
                                             PairKernel kernel = PairKernel::block);

// The j shares of the pairs crossing chunks, each particle's in ascending pair order.
void add_deferred_forces(State& state);

// Those of particle i added to f, t and its rolling limit roll (add_deferred_forces() for one
// particle).
inline void add_deferred_of(const PairList& pl, std::size_t i, Vec3& f, Vec3& t, double& roll) {
  for (std::uint32_t r = pl.cross_begin[i]; r < pl.cross_begin[i + 1]; ++r) {
    const DeferredForce& c = pl.deferred[pl.cross_slot[r]];
    f -= c.force_i;
    t += c.torque_j;
    roll += c.roll_j;
  }
}

// Chunk size, zeroed deferred slots and the cross-chunk index of a freshly built pair list.
void index_pair_chunks(PairList& pairs, std::size_t n);

// PairList::held or WallList::held from the histories, for a list built or edited by hand (the
// rebuild and the force kernels keep them; a kernel given a list whose `held` has the wrong size
// calls this first).
void mark_held(const BigVector<ContactHistory>& history, BigVector<Held>& held);

// Each thread's share of the particles in the phases that go particle by particle (walls,
// pairs, the kicks and the drift): whole chunks, contiguous, of about equal work (pairs, wall
// candidates and particles), the same in every phase so that a particle's data stays in the
// cache of the core that works on it. plan_thread_shares() makes them for `threads` after a
// rebuild; thread_share() gives thread t of `threads` its particles [first, last) of n (an even
// split of the chunks when no plan was made for that many threads; particles inserted since
// the rebuild go to the last thread). Which thread adds up a particle changes no sum.
// Once the fused pair passes have timed the chunks (State::share_timing), the shares divide
// their measured cost evenly instead of the counted work: a thread no longer waits for another
// whose particles (a dense bed against a thin stream) or core are slower. Timing moves which
// thread takes a chunk, never a bit (tests/unit/deferred_kick_test.cpp, MeasuredShares).
// measured = false (Model::engine.measured_shares): the counted work always.
void plan_thread_shares(State& state, int threads, bool measured = true);
struct ParticleShare {
  std::uint32_t first, last;
};
ParticleShare thread_share(const State& state, int t, int threads);

}  // namespace pdem
