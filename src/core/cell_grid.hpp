// SPDX-License-Identifier: Apache-2.0
// The cell grid's numbering, shared by the rebuild and the lists' check: a position's cell
// (clamped to the grid) and a cell's linear index.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "core/state.hpp"

namespace pdem::cells {

inline int clampi(double v, int n) {
  return std::clamp(static_cast<int>(std::floor(v)), 0, n - 1);
}

inline std::array<int, 3> cell3(const CellGrid& g, const Vec3& x) {
  return {clampi((x.x - g.origin.x) * g.inv_cell[0], g.nx),
          clampi((x.y - g.origin.y) * g.inv_cell[1], g.ny),
          clampi((x.z - g.origin.z) * g.inv_cell[2], g.nz)};
}

inline std::size_t linear(const CellGrid& g, int cx, int cy, int cz) {
  return static_cast<std::size_t>(cx) * g.stride[0] + static_cast<std::size_t>(cy) * g.stride[1] +
         static_cast<std::size_t>(cz) * g.stride[2];
}

}  // namespace pdem::cells
