// SPDX-License-Identifier: Apache-2.0
#include "machines/screen_sensors.hpp"

#include <vector>

#include "core/step.hpp"

namespace pdem {

std::size_t mark_upper_deck_passage(const ScreenInfo& screen, State& s) {
  const UpperDeckInfo& u = screen.upper_deck;
  if (!u.present) return 0;
  Particles& p = s.p;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.flags[i] & (k_removed | k_through_upper)) continue;
    const Vec3 d = p.pos[i] - u.origin;  // to the deck frame: x' = c dx - s dz, z' = s dx + c dz
    const double xd = u.cos_incl * d.x - u.sin_incl * d.z;
    const double zd = u.sin_incl * d.x + u.cos_incl * d.z;
    if (xd >= u.x_first && xd <= u.x_last && zd < -0.5 * u.max_diameter &&
        zd > -0.75 * u.max_diameter) {
      p.flags[i] |= k_through_upper;
      ++n;
    }
  }
  return n;
}

std::size_t hold_car_exit(const ScreenInfo& screen, const Model& m, State& s) {
  const CarInfo& c = screen.car;
  if (!c.present || !(c.hold_length > 0.0)) return 0;
  Particles& p = s.p;
  const double x0 = c.x_end - c.hold_length;
  std::vector<std::size_t> held;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!(p.flags[i] & (k_removed | k_fixed)) && p.pos[i].x >= x0 && p.pos[i].x <= c.x_end &&
        p.pos[i].z > c.floor_z && p.pos[i].z < c.floor_z + 1.5 * c.bed_height)
      held.push_back(i);
  if (held.empty()) return 0;
  finish_step(m, s);
  const Vec3 v{c.speed, 0.0, 0.0};
  for (const std::size_t i : held) {
    p.flags[i] |= k_fixed;
    p.vel[i] = p.vel_pred[i] = v;
    p.omega[i] = p.omega_pred[i] = Vec3{};
    p.inv_mass[i] = 0.0;
    p.inv_inertia[i] = 0.0;
  }
  s.needs_rebuild = true;
  return held.size();
}

void screen_sensors(const ScreenInfo& screen, const Model& m, State& s) {
  mark_upper_deck_passage(screen, s);
  hold_car_exit(screen, m, s);
}

}  // namespace pdem
