// SPDX-License-Identifier: Apache-2.0
// Small hand-built set-ups for the physics validation tests: materials and pair tables, single
// impacts run to the end of contact, and the analytic values they are checked against.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/model.hpp"
#include "core/state.hpp"
#include "core/step.hpp"

namespace pdem::test {

inline constexpr double k_pi = 3.14159265358979323846;

// A material from E, nu and rho, with G = E / (2 (1 + nu)) filled in.
Material make_material(const std::string& name, double youngs, double poisson, double density,
                       double yield_strength = 0.0);
// A material from G instead of E (the calibrated set, data/materials.toml, gives the pellet's
// shear modulus).
Material material_from_shear(const std::string& name, double shear, double poisson, double density);
// A plane that does not deform: E = 1e20 Pa, so against a particle of modulus E the mixed
// E* = E / (1 - nu^2) and G* = E / (2 (2 - nu)(1 + nu)) to better than 1e-8 (Chung & Ooi 2011,
// rigid plane). The yield strength is huge too, so min(Y1, Y2) is the particle's.
Material rigid_material(double poisson = 0.25);

// The calibrated materials of data/materials.toml (Barbabela e Silva 2017).
Material pellet_material();
Material steel_material();

// Interaction values of a pair (the rest of PairParams is mixed from the materials).
struct Interaction {
  double restitution = 1.0;
  double mu_s = 0.0;
  double mu_r = 0.0;
  double gamma = 0.0;
  double cohesion = 0.0;
  double rolling_damping = 0.0;
  double tangential_damping = 1.0;
};

// A model with these materials, every pair given `all`, a 2 m box around the origin, no gravity,
// no walls, Hertz-Mindlin, no rolling resistance. dt must be set by the caller.
Model make_model(const std::vector<Material>& materials, const Interaction& all);
// Give pair (a, b) and (b, a) these interaction values and mix them.
void set_pair(Model& model, std::uint16_t a, std::uint16_t b, const Interaction& inter);
// An infinite plane through `point` with unit `normal` (particles live on its +normal side).
void add_plane(Model& model, const Vec3& point, const Vec3& normal, std::uint16_t material);

// Index of the particle with this id (particles are reordered at neighbour rebuilds).
std::size_t index_of(const State& state, std::uint32_t id);

double sphere_mass(double radius, double density);

// Hertz (1882) elastic impact of two bodies with E*, R*, m* at normal relative speed v:
// delta_max = (15 m* v^2 / (16 E* R*^{1/2}))^{2/5}, F_max = 4/3 E* R*^{1/2} delta_max^{3/2},
// t_c = 2 (delta_max / v) int_0^1 dx / sqrt(1 - x^{5/2}) = 2.9432 delta_max / v.
struct HertzImpact {
  double delta_max = 0.0;
  double force_max = 0.0;
  double duration = 0.0;
};
HertzImpact hertz_impact(double e_star, double r_eff, double m_eff, double v);

// The contact the impact follows: between particles 0 and 1, or particle 0 and model.planes[0].
enum class Target : std::uint8_t { particle, plane };

// What one impact gave. Times come from linear interpolation of the overlap between steps
// (exact for the drift of velocity Verlet), so they are not quantised to dt.
struct ImpactResult {
  bool ended = false;        // the contact formed and ended before max_time
  double t_start = 0.0;      // s, overlap crossed zero upwards
  double t_end = 0.0;        // s, overlap crossed zero downwards
  double max_overlap = 0.0;  // m, largest overlap at a step
  double max_force = 0.0;    // N, largest normal contact force on particle 0 at a step
  double ke_before = 0.0;    // J, at the start
  double ke_after = 0.0;     // J, first step after the contact ended
  std::vector<Vec3> vel;     // by id, first step after the contact ended
  std::vector<Vec3> omega;   // by id
  double duration() const { return t_end - t_start; }
};

// Add `bodies` (ids 0, 1, ...), initialise and step until the followed contact has ended (the
// overlap is back below zero and the contact force is zero) or max_time has passed.
ImpactResult run_impact(const Model& model, const std::vector<ParticleInit>& bodies, Target target,
                        double max_time);

}  // namespace pdem::test
