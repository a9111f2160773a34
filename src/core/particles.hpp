// SPDX-License-Identifier: Apache-2.0
// Particles as a structure of arrays. The field list is declared once (PDEM_PARTICLE_FIELDS) and
// every whole-array operation (resize, permute, erase, copy) is derived from it, so a new field
// cannot be forgotten in one of them.
#pragma once

#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "core/big_vector.hpp"
#include "core/vec3.hpp"

namespace pdem {

// X(type, name, comment): one line per per-particle field (shape: n).
#define PDEM_PARTICLE_FIELDS(X)                                      \
  X(std::uint32_t, id, "unique id, never reused")                    \
  X(std::uint16_t, material, "index into Model::materials")          \
  X(std::uint8_t, flags, "k_fixed, k_removed, k_through_upper bits") \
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
  X(double, roll_load, "N m, constant-torque rolling limit")         \
  X(Vec3, roll_spin, "N m rad/s, walls' spins by limit")             \
  X(Vec3, vel_pred, "m/s, predicted at the force's time (dashpots)") \
  X(Vec3, omega_pred, "rad/s, predicted at the force's time")        \
  X(Vec3, pos_at_rebuild, "position when the neighbour list was last built")

// Bits of Particles::flags.
inline constexpr std::uint8_t k_fixed = 1;    // kinematic: keeps its velocities
inline constexpr std::uint8_t k_removed = 2;  // collected or lost: inert until the next rebuild
inline constexpr std::uint8_t k_through_upper = 4;  // fell through an upper deck's gaps

struct Particles {
#define PDEM_DECLARE(type, name, comment) BigVector<type> name;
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
  // Every field in one parallel region; each is gathered into the spare array of its element
  // type and swapped with it, so the spares keep storage from one call to the next (a rebuild
  // allocated and zeroed a new array per field before, most of its reordering time).
  void permute(std::span<const std::uint32_t> order) {
    const long n = static_cast<long>(order.size());
#pragma omp parallel if (n > 4096)
    {
#define PDEM_PERMUTE(type, name, comment) permute_one(name, order, spare<type>());
      PDEM_PARTICLE_FIELDS(PDEM_PERMUTE)
#undef PDEM_PERMUTE
    }
  }

  // The spare arrays' bytes (engine memory).
  std::size_t spare_bytes() const {
    return spare_u32_.capacity() * sizeof(std::uint32_t) +
           spare_u16_.capacity() * sizeof(std::uint16_t) +
           spare_u8_.capacity() * sizeof(std::uint8_t) +
           spare_i32_.capacity() * sizeof(std::int32_t) + spare_d_.capacity() * sizeof(double) +
           spare_v_.capacity() * sizeof(Vec3);
  }

 private:
  BigVector<std::uint32_t> spare_u32_;
  BigVector<std::uint16_t> spare_u16_;
  BigVector<std::uint8_t> spare_u8_;
  BigVector<std::int32_t> spare_i32_;
  BigVector<double> spare_d_;
  BigVector<Vec3> spare_v_;

  template <class T>
  BigVector<T>& spare() {
    if constexpr (std::is_same_v<T, std::uint32_t>) return spare_u32_;
    if constexpr (std::is_same_v<T, std::uint16_t>) return spare_u16_;
    if constexpr (std::is_same_v<T, std::uint8_t>) return spare_u8_;
    if constexpr (std::is_same_v<T, std::int32_t>) return spare_i32_;
    if constexpr (std::is_same_v<T, double>) return spare_d_;
    if constexpr (std::is_same_v<T, Vec3>) return spare_v_;
  }

  // Inside permute()'s parallel region (or alone when it runs on one thread).
  template <class T>
  static void permute_one(BigVector<T>& v, std::span<const std::uint32_t> order,
                          BigVector<T>& tmp) {
#pragma omp single
    tmp.resize(order.size());
    const long n = static_cast<long>(order.size());
#pragma omp for schedule(static)
    for (long k = 0; k < n; ++k) tmp[k] = v[order[k]];
#pragma omp single
    v.swap(tmp);
  }
};

}  // namespace pdem
