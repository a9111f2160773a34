// SPDX-License-Identifier: Apache-2.0
// Where the contact law may round to single precision (the aim: float wherever precision allows).
//
// The law's geometry (distance, overlap, normal, R*), its state (shear spring and its rotation,
// JKR's root and its Halley steps) and the forces it returns stay in double. The square roots and
// quotients that only make coefficients and ratios are rounded to float: the dashpots'
// sqrt(S_n m*), m* = 1 / (1/m_i + 1/m_j), the Coulomb limit's rescaling fcrit / |F_t|, the
// spring's 1 / S_t after a slip, the rolling torque's mu_r F_n R / |w|. Each is then off by at
// most 2^-24 (6e-8) of itself, an error recomputed from double inputs at every step, so it does
// not build up. A float vector divides and takes square roots in a fraction of a double one's
// time: the block kernel's evaluate takes 12 % less (docs/physics.md, "Precision"). IEEE
// single-precision square root and division are correctly rounded in scalar and vector code alike,
// so the scalar law and the block kernel still agree to the bit.
//
// `CoefDouble` is the double-precision reference: contact_law<NM, RM, CoefDouble>() in
// tests/unit/law_precision_test.cpp, or the whole engine with -DPDEM_LAW_DOUBLE=ON.
#pragma once

#include <cfloat>
#include <cmath>

#include "core/vec3.hpp"

namespace pdem {

// Coefficients rounded to float.
struct CoefSingle {
  // Inputs below FLT_MIN are taken as FLT_MIN: a subnormal float costs the CPU a microcode
  // assist, and what the law does with these values there (a tangential force or spin
  // squared under 1e-38) does not move a pellet.
  PDEM_HD static double sqrt(double v) {
    const float f = static_cast<float>(v > static_cast<double>(FLT_MIN) ? v : FLT_MIN);
    return static_cast<double>(std::sqrt(f));
  }
  PDEM_HD static double quot(double a, double b) {
    return static_cast<double>(static_cast<float>(a) / static_cast<float>(b));
  }
};

// The double-precision reference.
struct CoefDouble {
  PDEM_HD static double sqrt(double v) {
    return std::sqrt(v > static_cast<double>(FLT_MIN) ? v : static_cast<double>(FLT_MIN));
  }
  PDEM_HD static double quot(double a, double b) { return a / b; }
};

#ifdef PDEM_LAW_DOUBLE
using LawCoef = CoefDouble;
#else
using LawCoef = CoefSingle;
#endif

}  // namespace pdem
