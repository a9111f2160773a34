// SPDX-License-Identifier: Apache-2.0
// Small 3-vector of doubles, usable on host and (later) CUDA device code: no STL inside.
#pragma once

#include <cmath>

#if defined(__CUDACC__)
#define PDEM_HD __host__ __device__
#else
#define PDEM_HD
#endif

namespace pdem {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  PDEM_HD constexpr Vec3() = default;
  PDEM_HD constexpr Vec3(double ax, double ay, double az) : x(ax), y(ay), z(az) {}

  PDEM_HD constexpr Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  PDEM_HD constexpr Vec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  PDEM_HD constexpr Vec3& operator*=(double s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  PDEM_HD constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  PDEM_HD constexpr double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

PDEM_HD constexpr Vec3 operator+(Vec3 a, const Vec3& b) {
  return a += b;
}
PDEM_HD constexpr Vec3 operator-(Vec3 a, const Vec3& b) {
  return a -= b;
}
PDEM_HD constexpr Vec3 operator-(const Vec3& a) {
  return {-a.x, -a.y, -a.z};
}
PDEM_HD constexpr Vec3 operator*(Vec3 a, double s) {
  return a *= s;
}
PDEM_HD constexpr Vec3 operator*(double s, Vec3 a) {
  return a *= s;
}
PDEM_HD constexpr Vec3 operator/(const Vec3& a, double s) {
  return {a.x / s, a.y / s, a.z / s};
}
PDEM_HD constexpr bool operator==(const Vec3& a, const Vec3& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}

PDEM_HD constexpr double dot(const Vec3& a, const Vec3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
PDEM_HD constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
PDEM_HD constexpr double norm2(const Vec3& a) {
  return dot(a, a);
}
PDEM_HD inline double norm(const Vec3& a) {
  return std::sqrt(dot(a, a));
}
// Unit vector along a; the zero vector stays zero (callers test for it where direction matters).
PDEM_HD inline Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0.0 ? a / n : Vec3{};
}
// Component of a in the plane normal to the unit vector n.
PDEM_HD constexpr Vec3 tangential(const Vec3& a, const Vec3& n) {
  return a - n * dot(a, n);
}

}  // namespace pdem
