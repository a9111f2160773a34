// SPDX-License-Identifier: Apache-2.0
// Contact parameters of one material pair, mixed once when the Model is built (effective moduli
// and radii of Hertz theory, Johnson 1985, Contact Mechanics; EDEM's Hertz-Mindlin conventions).
#pragma once

#include <cstdint>

namespace pdem {

// Normal contact law of the whole case; strings become this enum at the case-file boundary.
enum class NormalModel : std::uint8_t { hertz_mindlin, jkr, hysteretic_spring, linear_cohesion };
// Whether a normal model keeps a contact that has formed after the bodies part: JKR holds an
// attached pair down to its break overlap (physics/jkr.hpp, holds()). The pair and wall lists then
// keep such pairs (max_attached_gap()), and the narrow phases pass them to the law.
template <NormalModel NM>
inline constexpr bool k_holds_apart = NM == NormalModel::jkr;
// Rolling resistance law of the whole case.
enum class RollingModel : std::uint8_t { none, constant_torque, rvd, epsd };

// The case-file names of the models (docs/case-file.md, [contact]), in enum order.
inline constexpr const char* k_normal_names[] = {
    "hertz_mindlin", "hertz_mindlin_jkr", "hysteretic_spring", "hertz_mindlin_linear_cohesion"};
inline constexpr const char* k_rolling_names[] = {"none", "constant_torque", "rvd", "epsd"};

inline constexpr double k_two_sqrt_5_6 = 1.8257418583505538;  // 2 sqrt(5/6), EDEM's dashpots

struct PairParams {
  double e_star = 0.0;              // effective Young's modulus E* (Pa)
  double g_star = 0.0;              // effective shear modulus G* (Pa)
  double restitution = 1.0;         // e of the pair
  double beta = 0.0;                // ln e / sqrt(ln^2 e + pi^2), <= 0
  double mu_s = 0.0;                // static (Coulomb) friction
  double mu_r = 0.0;                // rolling friction coefficient
  double gamma = 0.0;               // JKR surface energy per surface (J/m^2)
  double cohesion = 0.0;            // linear cohesion energy density k (J/m^3)
  double yield_strength = 0.0;      // min(Y1, Y2) for the hysteretic spring (Pa)
  double rolling_damping = 0.0;     // EPSD viscous damping ratio eta_r
  double tangential_damping = 1.0;  // factor on the EDEM tangential dashpot (1 = EDEM)
  // JKR: how far past touch the contact may hold, as (contact radius - radius) / radius of the
  // entry's first (i) and second (j) material (set_pair_reach): it breaks below
  // max(delta_c, -(reach_i R_i + reach_j R_j)), R_j = 0 for a wall.
  double reach_i = 0.0, reach_j = 0.0;
  // JKR ([contact] jkr_rolling_load): the load rolling resistance sees, 2 (the default) the
  // Hertz force of the overlap, 1 the net normal force where it pushes, 0 the repulsive part.
  double roll_mode = 2.0;
  // JKR ([contact] jkr_friction_load): 0 the Coulomb limit sees the repulsive part; else the
  // limit sees |F + fric_po R*| with fric_po = 2 * 3 pi gamma (twice the pull-off, Thornton 1991).
  double fric_po = 0.0;
  // JKR ([contact] jkr_stiffness): 1 (the default) Hertz's sqrt(R* delta) of the overlap (zero
  // outside it), as Hertz-Mindlin; 0 the JKR contact radius a.
  double stiff_overlap = 1.0;
  // Derived by mix_pair, so that the contact law does not recompute them for every contact:
  double jkr_c = 0.0;     // sqrt(4 pi gamma / E*): the overlap law's x^4 - c R* x - R* delta
  double damp_n = 0.0;    // -2 sqrt(5/6) beta: F_d = damp_n sqrt(S_n m*) v_n
  double damp_t_n = 0.0;  // the tangential dashpot over sqrt(S_n m*): damp_n sqrt(4 G*/E*) factor
};

}  // namespace pdem
