// SPDX-License-Identifier: Apache-2.0
// State: everything that evolves during a run. A State plus its Model is a complete checkpoint.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/particles.hpp"
#include "physics/contact.hpp"
#include "scene/feed.hpp"

namespace pdem {

// Below this many particles the parallel loops run on one thread: thread start-up would cost more
// than the work (and results do not depend on it either way).
inline constexpr long k_parallel_min = 256;

inline constexpr std::uint32_t k_no_index = 0xffffffffu;

// An entry of PairList::held or WallList::held: a byte, but not a character type, whose stores
// the compiler would have to assume change any other array (and reload what it holds in
// registers).
enum class Held : std::uint8_t { no = 0, yes = 1 };

// What a pair hands its j particle when j sits in a later chunk than i (see PairList).
struct DeferredForce {
  Vec3 force_i;         // force on i (j gets the opposite)
  Vec3 torque_j;        // torque on j
  double roll_j = 0.0;  // j's constant-torque rolling limit (ContactResult::roll_j)
};

// Half neighbour list (i < j in the current particle order) in CSR by i, with the contact memory
// of every pair in its own slot.
//
// Forces are summed without a per-pair result array and in an order that does not depend on the
// thread count: the particles are cut into chunks of `chunk` consecutive indices (a function of n
// only). A chunk's rows are evaluated by one thread in pair order, and each pair adds its result
// straight to i and, when j is in the same chunk, to j. A pair whose j is in a later chunk leaves
// j's share in `deferred` (its own slot, zero whenever the pair has no memory), and j adds those
// after all chunks, in ascending pair order (`cross_begin`, `cross_slot`). Rows ascend in j, so
// a row's crossing pairs are its tail; their slots are numbered row after row, and pair k of
// row i has slot k + cross_off[i] (unsigned arithmetic, modulo 2^32).
struct PairList {
  BigVector<std::uint32_t> begin;     // (n + 1) first pair of particle i
  BigVector<std::uint32_t> j;         // (npair) partner of the pair
  BigVector<std::uint32_t> row;       // (npair) the pair's particle i (its row)
  BigVector<ContactHistory> history;  // (npair)
  // (npair) 1 where the pair has contact memory (history[k].flags != 0), kept with it by every
  // path that writes a pair's history: the pair scan reads one byte per listed pair instead of
  // pulling each 40-byte history through the cache (most listed pairs are not touching).
  BigVector<Held> held;
  // (npair) the EPSD rolling spring torque of each pair (ContactHistory), zero where the pair
  // has no memory; empty under the other rolling models.
  BigVector<Vec3> roll;
  BigVector<DeferredForce> deferred;     // (ncross) one slot per pair crossing chunks
  BigVector<std::uint32_t> cross_off;    // (n) slot of a row's crossing pair minus its index
  BigVector<std::uint32_t> cross_begin;  // (n + 1) cross-chunk pairs in which particle is j
  BigVector<std::uint32_t> cross_slot;   // (ncross) their slots, ascending per particle
  std::uint32_t chunk = 1;               // particles per chunk
  // (threads + 1) first chunk of each thread's share in the per-particle phases (thread_share())
  std::vector<std::uint32_t> thread_chunks;
  // (nchunks) one past the largest partner of the rows of chunks 0..c (0 when none): particles
  // from there on are named by no row before chunk c + 1.
  std::vector<std::uint32_t> chunk_reach;

  DeferredForce& slot(std::uint32_t i, std::uint32_t k) { return deferred[k + cross_off[i]]; }
};

// The chunk size for n particles: at least 512, and about 32 chunks for the threads to share.
inline std::uint32_t pair_chunk_size(std::size_t n) {
  const std::size_t c = (n + 31) / 32;
  return static_cast<std::uint32_t>(c < 512 ? 512 : c);
}

// Candidate wall contacts of each particle, CSR by particle, with their memory.
struct WallList {
  BigVector<std::uint32_t> begin;     // (n + 1)
  BigVector<std::uint32_t> elem;      // (nwc) wall element (planes, ..., mesh triangles)
  BigVector<ContactHistory> history;  // (nwc)
  BigVector<Held> held;               // (nwc) as PairList::held, for the wall loops
  BigVector<Vec3> roll;               // (nwc) as PairList::roll
};

// Contact k of a pair or wall list without memory: its history, its rolling spring (EPSD) and
// its flag, zero (a contact without flags has a zero memory; the pair loops rely on it).
template <class List>
inline void clear_memory(List& list, std::size_t k) {
  list.history[k] = ContactHistory{};
  if (!list.roll.empty()) list.roll[k] = Vec3{};
  list.held[k] = Held::no;
}

// Named phases of step(), timed; run.json reports the split.
enum Phase : int { k_integrate, k_rebuild, k_pair_forces, k_wall_forces, k_gather, k_phase_count };
inline constexpr std::array<const char*, k_phase_count> k_phase_names = {
    "integrate", "rebuild", "pair_forces", "wall_forces", "gather"};

struct Balance {
  std::uint64_t inserted = 0;
  std::uint64_t lost = 0;  // left the domain
  double inserted_kg = 0.0;
  double lost_kg = 0.0;
  std::uint64_t crushed = 0;  // removed as crushed (core/guards.hpp)
  double crushed_kg = 0.0;
};

// A particle removed as crushed (crush_pinched(), core/guards.hpp): when, which, and the contact
// that pressed it past the overlap limit.
struct CrushRecord {
  double time = 0.0;  // s
  std::uint32_t id = 0, partner_id = 0;
  double diameter = 0.0, partner_diameter = 0.0;  // m
  double mass = 0.0;                              // kg
  double overlap_fraction = 0.0;                  // of the crushed particle's radius
  Vec3 pos, vel;                                  // m, m/s, as it was crushed
};

// The cell grid of the last rebuild (particles are sorted by it). Cells are boxes of
// 1/inv_cell per axis; only those holding particles have first < last. Cells are numbered with
// the axis of most cells slowest and the one of fewest fastest (stride): on a long screen the
// cells across the deck at one place along it are neighbours in the numbering, and so are the
// particles in them (and most pairs fall within one PairList chunk).
struct CellGrid {
  Vec3 origin;
  std::array<double, 3> inv_cell{1.0, 1.0, 1.0};
  int nx = 1, ny = 1, nz = 1;
  std::array<std::size_t, 3> stride{1, 1, 1};  // cell index = sum of c[a] * stride[a]
  BigVector<std::uint32_t> first;              // (ncell) first particle of each cell
  BigVector<std::uint32_t> last;               // (ncell) one past its last
  BigVector<std::uint32_t> occupied;           // cells holding particles, ascending
  std::size_t n_sorted = 0;                    // particles covered; later ones were inserted since
};

// The particles' centres and radii plus shares at a rebuild, one array per coordinate (the
// candidate loop reads them eight at a time where the CPU has the vectors).
struct SphereColumns {
  BigVector<double> x, y, z, r;
};

// A particle's constant properties side by side, for the block kernel's loads (one 32-byte
// load per lane instead of four scattered ones).
struct alignas(32) BodyRecord {
  double radius, mass, inv_mass, inertia;
};

// The lists of the last rebuild while the next one carries their memories over (storage reused).
struct OldLists {
  BigVector<std::uint32_t> pair_begin, pair_j, wall_begin, wall_elem;
  BigVector<ContactHistory> pair_history, wall_history;
  BigVector<Vec3> pair_roll, wall_roll;
};

// What the chunks of the per-particle phases cost (plan_thread_shares()): the seconds the
// threads spent on each chunk's rows, with the first pass of the particles handed as they
// finish, in the fused pair passes (step.cpp, pairs_and_first_pass(); not the part after every
// thread's rows) since the last plan, and an exponential mean of the seconds per pass
// over the plans before; the next plan cuts the shares where that time, not the counted work,
// comes out even.
struct ShareTiming {
  std::vector<double> chunk_busy;  // (nchunk) s since the plan
  std::int64_t passes = 0;         // fused passes since the plan
  std::vector<double> cost;        // (nchunk) s per pass
  // Whole run (run.json): each thread's busy seconds, and the sum over the fused passes of the
  // slowest thread's (the rest is time the others waited).
  std::vector<double> busy_total;
  double slowest_total = 0.0;
};

struct State {
  Particles p;
  PairList pairs;
  WallList walls;
  double time = 0.0;  // s
  std::int64_t step = 0;
  std::uint32_t next_id = 0;
  std::int64_t rebuilds = 0;
  bool needs_rebuild = true;
  // The last step left its gather and second half-kick to the next (step(), defer_kick).
  bool kick_pending = false;
  // ... and its pair forces too (step.cpp, Model::engine.fused_pairs): the next step evaluates
  // them in its first pass, particle by particle as their rows finish.
  bool pairs_pending = false;
  // The step's first pass has set every force to gravity and every torque to zero (zero both for
  // removed particles), as the wall stage would begin: it skips that (one pass fewer).
  bool forces_preset = false;
  // The step's first pass has also added the non-mesh wall contacts of every particle within its
  // wall share (the others: scratch_past_walls, remapped by a rebuild): the wall stage does the
  // rest (step.cpp).
  bool walls_fused = false;
  Balance balance;
  std::vector<CrushRecord> crushed;  // every particle removed as crushed, in order
  std::size_t removed_pending = 0;   // flagged k_removed, dropped at the next rebuild
  double rebuild_time = 0.0;         // s, time of the last rebuild (moving meshes trigger the next)
  CellGrid grid;
  std::vector<std::vector<Vec3>> mesh_vertices;  // (nmesh)(nv) posed at `time`
  // (nwc) where the model records mesh forces (Model::record_mesh_forces): the force each mesh
  // contact of walls.elem put on its particle at the last wall stage (zero for non-mesh elements
  // and slots out of contact); mesh_reactions() sums them per mesh. Empty otherwise.
  std::vector<Vec3> mesh_contact_force;
  std::vector<FactoryState> factories;  // (nfactory)
  std::vector<SinkState> sinks;         // (nsink)
  std::array<double, k_phase_count> phase_seconds{};
  std::vector<std::uint32_t> scratch_new_index;  // (n) rebuild: new index of each old one
  std::vector<std::uint32_t> scratch_order;      // (n) reused by the sort at rebuild
  std::vector<std::uint32_t> scratch_sort;       // (n) the sort's second buffer
  SphereColumns scratch_spheres;                 // (n each) positions and reaches at rebuild
  // The neighbour lists stand while every particle stays within skin_half of where the mean
  // flow (skin_frame_velocity, the free particles' mean velocity at the rebuild) has carried its
  // rebuild position, and within wall_half of that position itself.
  Vec3 skin_frame_velocity;
  std::vector<double> skin_half;     // (n) pairs: how far a particle may move relative to the flow
  std::vector<double> wall_half;     // (n) walls: how far it may move
  std::vector<double> scratch_skin;  // (2n) both before the sort
  double list_rmax = 0.0;            // m, largest radius at the rebuild
  // (threads)(*) particles past their pair share, and past their wall share, this step (found
  // by the drift pass)
  std::vector<std::vector<std::uint32_t>> scratch_past, scratch_past_walls;
  std::int64_t lists_kept = 0;  // steps on which particles had left their shares, lists held
  std::int64_t walls_in_first_pass = 0;  // steps whose first pass did the walls (walls_fused)
  std::int64_t pairs_in_first_pass = 0;  // steps whose first pass did the last step's pairs
  ShareTiming share_timing;
  OldLists old_lists;
  std::vector<std::vector<std::uint32_t>> scratch_rows;        // (nchunk)(*) pair rows being built
  std::vector<std::vector<std::uint32_t>> scratch_wall_cands;  // (nelem)(*) rebuild: candidates
  // (n) radius, mass, inverse mass and inertia of the particles of the last rebuild, in their
  // order (set at each rebuild; the block kernel reads them where their count is the particles').
  // A particle removed since (k_removed) has a NaN radius here (mark_removed_body()): the pair
  // scan, which reads the radii from these records, finds its pairs from the sum of the radii
  // instead of from each pair's flags.
  BigVector<BodyRecord> bodies;
  // The material of every particle in `bodies` where they all have the same one (most cases:
  // one pellet material), else -1. The pair scan then takes the pair-table entry from it
  // instead of from each lane's two materials.
  int bodies_material = -1;
};

// The BodyRecords where they are in use (as many as the particles: none inserted since the
// rebuild), else null.
inline const BodyRecord* bodies_in_use(const State& s) {
  return s.bodies.size() == s.p.size() ? s.bodies.data() : nullptr;
}

// Particle i's BodyRecord marked removed (a NaN radius, State::bodies), where the records are
// in use.
inline void mark_removed_body(State& s, std::size_t i) {
  if (bodies_in_use(s) != nullptr) s.bodies[i].radius = std::numeric_limits<double>::quiet_NaN();
}

// Particle i taken out of the run (collected, lost or crushed; the caller counts it): flagged,
// its record marked, at rest and without forces, as the wall stage leaves a removed particle's,
// until the next rebuild drops it.
inline void remove_particle(State& s, std::size_t i) {
  Particles& p = s.p;
  p.flags[i] |= k_removed;
  mark_removed_body(s, i);
  p.vel[i] = p.omega[i] = Vec3{};
  p.force[i] = p.torque[i] = p.roll_spin[i] = Vec3{};
  p.roll_load[i] = 0.0;
  s.removed_pending += 1;
}

}  // namespace pdem
