// SPDX-License-Identifier: Apache-2.0
// Model: everything a case fixes, built once and never changed during a run.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/mesh.hpp"
#include "geometry/walls.hpp"
#include "physics/pair_params.hpp"
#include "scene/feed.hpp"

namespace pdem {

struct Material {
  std::string name;
  double density = 0.0;  // kg/m^3
  double poisson = 0.0;
  double youngs_modulus = 0.0;  // Pa (from shear_modulus when the case gives that)
  double shear_modulus = 0.0;   // Pa, E = 2 G (1 + nu)
  double yield_strength = 0.0;  // Pa, hysteretic spring only
  // Contact radius over the physical radius (EDEM's contact detection: a contact exists while the
  // contact spheres overlap), >= 1. It bounds how far past touch a JKR contact holds.
  double contact_radius_factor = 1.0;
};

struct OutputSpec {
  std::string particles_csv;                // empty: none
  double particles_interval = 0.0;          // s
  std::string streams_csv = "streams.csv";  // written when the case has sinks
  double streams_interval = 0.5;            // s, time bin of the stream table
  double vtk_interval = 0.0;                // s, 0: no ParaView output
  std::string mesh_forces_csv;              // empty: none
  double mesh_forces_interval = 0.0;        // s
  // s, simulated time between checkpoints (0: only at the end and on SIGINT/SIGTERM)
  double checkpoint_interval = 5.0;
  int keep_checkpoints = 2;  // the newest so many are kept; 0: no checkpoints
};

struct Model {
  std::string name;                        // case name (file stem)
  std::string source;                      // case file path, for messages
  std::vector<Material> materials;         // (nmat)
  std::vector<PairParams> pairs;           // (nmat * nmat), symmetric
  std::vector<std::uint8_t> pair_defined;  // (nmat * nmat) 1 where the case gave the pair
  NormalModel normal = NormalModel::hertz_mindlin;
  RollingModel rolling = RollingModel::none;
  // Walls by type. Together they form the wall elements 0..wall_elements() in this order:
  // planes, rectangles, boxes, cylinders, then every triangle of every mesh.
  std::vector<PlaneWall> planes;        // (nplane)
  std::vector<RectWall> rects;          // (nrect)
  std::vector<BoxWall> boxes;           // (nbox)
  std::vector<CylinderWall> cylinders;  // (ncyl)
  std::vector<MeshWall> meshes;         // (nmesh)
  std::array<bool, 3> periodic{};       // per axis: the domain wraps around
  std::vector<Factory> factories;       // (nfactory)
  std::vector<Sink> sinks;              // (nsink)
  SinkIndex sink_index;                 // built from sinks by index_sinks()
  std::vector<SizeClass> classes;       // (nclass) all factories' classes, globally numbered
  Vec3 domain_min, domain_max;
  Vec3 gravity;
  double dt = 0.0;        // s
  double duration = 0.0;  // s
  double skin = 0.0;      // m, Verlet skin of the neighbour list (its least value)
  // Skin tuned to the flow: at each rebuild a particle gets the share of the skin it needs to last
  // skin_steps steps at its speed relative to the mean flow, between skin / 2 and skin_cap
  // (0: skin / 2 for all); see rebuild_neighbours().
  double skin_steps = 0.0;
  double skin_cap = 0.0;  // m, the largest share one particle may get
  // When a particle has left its pair share, the lists may still hold: kick_drift_sense() looks
  // at the cells around the few that did and rebuilds only when one of them touches a particle
  // it is not listed with (false: every such move rebuilds, the classic Verlet test).
  bool skin_check_local = true;
  // Guards (core/guards.hpp), 0: off. A particle may move at most this share of its radius in
  // one step, and two particles may overlap by at most this share of the smaller radius.
  double guard_step_fraction = 0.5;
  double guard_overlap_fraction = 0.75;
  // What the overlap guard does: stop the run, or remove the smaller particle of the pair as
  // crushed and go on (crush_pinched(), core/guards.hpp), stopping only when more than
  // guard_crush_limit of the particles inserted (and more than ten) have been crushed.
  enum class OverlapAction : std::uint8_t { stop, crush };
  OverlapAction guard_overlap_action = OverlapAction::stop;
  double guard_crush_limit = 0.001;
  std::uint64_t seed = 0;
  // Keep the force of every mesh contact (State::mesh_contact_force) for mesh_reactions(): set
  // by [output] mesh_forces_csv, or by a caller that reads the forces itself.
  bool record_mesh_forces = false;
  // Engine paths that give the same bits as their references (kept for the tests and benchmarks
  // that compare them; a case file cannot set them).
  struct Engine {
    // The first pass of step() (half-kick, drift, sinks, skin test) eight particles at a time in
    // AVX-512 where the CPU has it (drift_vector_supported()); false: the scalar body everywhere.
    bool vector_drift = true;
    // The analytic walls of the particles within their wall shares evaluated in the first pass,
    // as the drift leaves each window of particles; false: all in the wall stage after it
    // (State::walls_fused).
    bool fused_walls = true;
    // A deferred step's pair forces evaluated in the next step's first pass: each thread's
    // particles half-kicked, drifted and sensed window by window as soon as their rows are done,
    // while their data are still in the cache; those named by another thread's rows wait for
    // it. false: the pair phase, then a first pass of its own.
    bool fused_pairs = true;
    // The threads' shares cut by the chunks' measured costs once timed (plan_thread_shares());
    // false: by the work counted, always.
    bool measured_shares = true;
  } engine;
  OutputSpec output;

  std::size_t nmat() const { return materials.size(); }
  double period(int axis) const { return domain_max[axis] - domain_min[axis]; }
  // Minimum-image form of a displacement along the periodic axes.
  Vec3 min_image(Vec3 d) const {
    for (int a = 0; a < 3; ++a)
      if (periodic[a]) {
        const double len = period(a);
        if (d[a] > 0.5 * len)
          d[a] -= len;
        else if (d[a] < -0.5 * len)
          d[a] += len;
      }
    return d;
  }
  bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }
  // First wall element of each type and of mesh k (k = meshes.size(): one past the last).
  std::uint32_t rect0() const { return static_cast<std::uint32_t>(planes.size()); }
  std::uint32_t box0() const { return rect0() + static_cast<std::uint32_t>(rects.size()); }
  std::uint32_t cyl0() const { return box0() + static_cast<std::uint32_t>(boxes.size()); }
  std::uint32_t mesh_first(std::size_t k) const {
    std::uint32_t e = cyl0() + static_cast<std::uint32_t>(cylinders.size());
    for (std::size_t m = 0; m < k; ++m) e += static_cast<std::uint32_t>(meshes[m].triangles.size());
    return e;
  }
  std::uint32_t wall_elements() const { return mesh_first(meshes.size()); }
  const PairParams& pair(std::size_t a, std::size_t b) const { return pairs[a * nmat() + b]; }
};

// Mix the pair table from the materials (E*, G*, beta); interaction values must already be set.
void mix_pair(const Material& a, const Material& b, PairParams& p);

// Rayleigh time of a particle: T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (EDEM Theory
// Reference Guide; Li et al. 2005).
double rayleigh_time(const Material& m, double radius);

// Largest gap (m, >= 0) at which an attached JKR contact still pulls, over the pairs and radii.
double max_attached_gap(const Model& model, double max_radius);

// Each pair-table entry's reach_i and reach_j from its two materials' contact_radius_factor
// (call after the pairs are mixed).
void set_pair_reach(Model& model);

}  // namespace pdem
