// SPDX-License-Identifier: Apache-2.0
// The lane: the type every contact sub-model (physics/normal_*.hpp, cohesion_*.hpp,
// tangential_mindlin.hpp, rolling_*.hpp) is written for. A sub-model's functions are templates on
// the scalar T of one contact. The scalar reference, contact_law(), calls them with double for one
// contact; the block kernels (core/pair_block_kernel.inc) call the same functions inside their
// loops over a block's lanes (`omp simd`), where the compiler turns each double into one lane of a
// vector register; a device backend would call them once per thread. So the law is one source for
// every backend, and the block kernels give the scalar reference's bits (tests/unit/
// pair_block_test.cpp). What a function decides it writes as a select (c ? a : b on values, no
// early return), which vectorises; the order of every operation is the law's, as the compiler may
// not reassociate (-ffp-contract=off, no -ffast-math).
#pragma once

#include "core/vec3.hpp"

namespace pdem {

// The smaller and the larger of two numbers as one compare-and-select each (std::fmin is a library
// call with NaN rules the law does not need).
template <class T>
PDEM_HD inline T lesser(T a, T b) {
  return b < a ? b : a;
}
template <class T>
PDEM_HD inline T greater(T a, T b) {
  return b > a ? b : a;
}
template <class T>
PDEM_HD inline T clamp0(T v) {
  return v > T(0) ? v : T(0);
}

namespace lane {

// A 3-vector of one lane's values (Vec3 for T = double, with the same operations in the same
// order, so that a law written on it gives Vec3's bits).
template <class T>
struct V3 {
  T x, y, z;
};

PDEM_HD inline V3<double> of(const Vec3& v) {
  return {v.x, v.y, v.z};
}
PDEM_HD inline Vec3 vec3(const V3<double>& v) {
  return {v.x, v.y, v.z};
}

template <class T>
PDEM_HD inline V3<T> operator+(const V3<T>& a, const V3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
PDEM_HD inline V3<T> operator-(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
PDEM_HD inline V3<T> operator*(const V3<T>& a, T s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class T>
PDEM_HD inline T dot(const V3<T>& a, const V3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
PDEM_HD inline T norm2(const V3<T>& a) {
  return dot(a, a);
}
template <class T>
PDEM_HD inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// The component of a in the plane normal to the unit vector n.
template <class T>
PDEM_HD inline V3<T> tangential(const V3<T>& a, const V3<T>& n) {
  const T an = dot(a, n);
  return {a.x - n.x * an, a.y - n.y * an, a.z - n.z * an};
}
template <class T>
PDEM_HD inline V3<T> select(bool c, const V3<T>& a, const V3<T>& b) {
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}

// The velocity of i's surface less j's at the contact point, n pointing from j to i and the point
// lever_i from i's centre, lever_j from j's: (v_i - (w_i x n) l_i) - (v_j + (w_j x n) l_j).
template <class T>
PDEM_HD inline V3<T> slip(const V3<T>& vi, const V3<T>& wi, T li, const V3<T>& vj, const V3<T>& wj,
                          T lj, const V3<T>& n) {
  return (vi - cross(wi, n) * li) - (vj + cross(wj, n) * lj);
}
// The same against a wall whose surface moves at v_wall there.
template <class T>
PDEM_HD inline V3<T> wall_slip(const V3<T>& vi, const V3<T>& wi, T li, const V3<T>& n,
                               const V3<T>& v_wall) {
  return (vi - cross(wi, n) * li) - v_wall;
}

}  // namespace lane
}  // namespace pdem
