// Particles as a structure of arrays. The field list is declared once (PDEM_PARTICLE_FIELDS) and
// every whole-array operation (resize, permute, erase, copy) is derived from it, so a new field
// cannot be forgotten in one of them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace pdem {

// X(type, name, comment): one line per per-particle field (shape: n).
#define PDEM_PARTICLE_FIELDS(X)                                      \
  X(std::uint32_t, id, "unique id, never reused")                    \
  X(std::uint16_t, material, "index into Model::materials")          \
  X(std::uint8_t, flags, "k_fixed and k_removed bits")               \
  X(std::int32_t, size_class, "feed size class, -1 when none")       \
  X(double, radius, "m")                                             \
  X(double, mass, "kg")                                              \
  X(double, inv_mass, "1/kg, 0 for kinematic particles")             \
  X(double, inertia, "moment of inertia 2/5 m r^2")                  \
  X(double, inv_inertia, "0 for kinematic particles")                \
  X(Vec3, pos, "m")                                                  \
  X(Vec3, vel, "m/s")                                                \
  X(Vec3, omega, "rad/s")                                            \
  X(Vec3, force, "N, total of the last force evaluation")            \
  X(Vec3, torque, "N m")                                             \
  X(Vec3, vel_pred, "m/s, predicted at the force's time (dashpots)") \
  X(Vec3, omega_pred, "rad/s, predicted at the force's time")        \
  X(Vec3, pos_at_rebuild, "position when the neighbour list was last built")

// Bits of Particles::flags.
inline constexpr std::uint8_t k_fixed = 1;    // kinematic: keeps its velocities
inline constexpr std::uint8_t k_removed = 2;  // collected or lost: inert until the next rebuild

struct Particles {
#define PDEM_DECLARE(type, name, comment) std::vector<type> name;
  PDEM_PARTICLE_FIELDS(PDEM_DECLARE)
#undef PDEM_DECLARE

  std::size_t size() const {
    return id.size();
  }

  void resize(std::size_t n) {
#define PDEM_RESIZE(type, name, comment) name.resize(n);
    PDEM_PARTICLE_FIELDS(PDEM_RESIZE)
#undef PDEM_RESIZE
  }

  // Reorder: new index k holds old index order[k]. `order` may be shorter than size() (drops).
  void permute(std::span<const std::uint32_t> order) {
#define PDEM_PERMUTE(type, name, comment) permute_one(name, order);
    PDEM_PARTICLE_FIELDS(PDEM_PERMUTE)
#undef PDEM_PERMUTE
  }

 private:
  template <class T>
  static void permute_one(std::vector<T>& v, std::span<const std::uint32_t> order) {
    std::vector<T> out(order.size());
    const long n = static_cast<long>(order.size());
#pragma omp parallel for schedule(static) if (n > 4096)
    for (long k = 0; k < n; ++k) out[k] = v[order[k]];
    v.swap(out);
  }
};

}  // namespace pdem
