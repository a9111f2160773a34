// SPDX-License-Identifier: Apache-2.0
// Whether the neighbour lists still hold (the rebuild itself: core/rebuild.cpp).
#include "core/neighbour.hpp"

#include <omp.h>

#include <algorithm>
#include <vector>

#include "core/cell_grid.hpp"
#include "core/wall_contacts.hpp"

namespace pdem {

using cells::cell3;
using cells::linear;

double effective_skin(const Model& model, double max_radius) {
  return std::max(model.skin, 1.2 * max_attached_gap(model, max_radius));
}

bool lists_outdated(const Model& model, const State& state) {
  // Moving meshes have half the least skin; each particle its own shares (skin_half, wall_half).
  if (max_wall_travel(model, state.rebuild_time, state.time) > 0.5 * model.skin) return true;
  return state.skin_half.size() != state.p.size() || state.wall_half.size() != state.p.size();
}

bool lists_hold(const Model& model, const State& s, const Vec3& carried, double dmax) {
  const Particles& p = s.p;
  const CellGrid& g = s.grid;
  const PairList& pl = s.pairs;
  const WallList& wl = s.walls;
  std::size_t past = 0, past_w = 0;
  for (const auto& v : s.scratch_past) past += v.size();
  for (const auto& v : s.scratch_past_walls) past_w += v.size();
  // Each one costs a look at 27 (or 125) cells: beyond a few, rebuilding is cheaper.
  if (past + past_w > std::max<std::size_t>(64, p.size() / 256)) return false;
  if (g.n_sorted != p.size() || pl.begin.size() != p.size() + 1 || wl.begin.size() != p.size() + 1)
    return false;
  // Walls: those past their wall share touch no element they do not list (analytic walls only;
  // the triangles of a mesh would need their own search).
  const std::uint32_t ne = model.mesh_first(0);
  if (past_w > 0 && !model.meshes.empty()) return false;
  for (const auto& v : s.scratch_past_walls)
    for (const std::uint32_t i : v) {
      if (p.flags[i] & k_removed) continue;
      const auto* row0 = wl.elem.data() + wl.begin[i];
      const auto* row1 = wl.elem.data() + wl.begin[i + 1];
      const double reach = p.radius[i] * (1.0 + 1e-6);
      for (std::uint32_t e = 0; e < ne; ++e)
        if (element_distance(model, s, e, p.pos[i]) <= reach && !std::binary_search(row0, row1, e))
          return false;
    }
  // Pairs. A particle more than k cells away from i's along an axis was k cells' widths away or
  // more at the rebuild, and the two moved at most d_i + dmax since: it cannot reach i when k
  // widths exceed r_i + r_max + d_i + dmax. So i looks at the 3 (or 5) cells around its own along
  // each axis, all of them where the axis has no more.
  const int dims[3] = {g.nx, g.ny, g.nz};
  const bool per = model.any_periodic();
  auto clear_of_unlisted = [&](std::uint32_t i) {
    if (p.flags[i] & k_removed) return true;
    Vec3 d = p.pos[i] - p.pos_at_rebuild[i];
    if (per) d = model.min_image(d);
    const double ri = p.radius[i];
    const double reach = (ri + s.list_rmax + norm(d - carried) + dmax) * (1.0 + 1e-9);
    const auto c = cell3(g, p.pos_at_rebuild[i]);
    int cells[3][5], nc[3];  // the cells to look at along each axis
    for (int a = 0; a < 3; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      const double w = 1.0 / g.inv_cell[ua];
      const int k = reach < w ? 1 : (reach < 2.0 * w ? 2 : 3);
      nc[a] = 0;
      if (dims[a] <= 2 * k + 1 && (model.periodic[ua] || k > 2)) {
        if (dims[a] > 5) return false;  // too far to look: rebuild
        for (int q = 0; q < dims[a]; ++q) cells[a][nc[a]++] = q;
        continue;
      }
      if (k > 2) return false;
      for (int o = -k; o <= k; ++o) {
        int q = c[ua] + o;
        if (model.periodic[ua])
          q = (q + dims[a]) % dims[a];
        else if (q < 0 || q >= dims[a])
          continue;
        cells[a][nc[a]++] = q;
      }
    }
    for (int uz = 0; uz < nc[2]; ++uz)
      for (int uy = 0; uy < nc[1]; ++uy)
        for (int ux = 0; ux < nc[0]; ++ux) {
          const std::size_t cell = linear(g, cells[0][ux], cells[1][uy], cells[2][uz]);
          for (std::uint32_t j = g.first[cell]; j < g.last[cell]; ++j) {
            if (j == i || (p.flags[j] & k_removed)) continue;
            Vec3 dv = p.pos[j] - p.pos[i];
            if (per) dv = model.min_image(dv);
            const double rr = ri + p.radius[j];
            if (norm2(dv) > rr * rr * (1.0 + 1e-6)) continue;  // apart
            // Touching (or nearly): the pair must be listed, in the row of the lower index.
            const std::uint32_t lo = std::min(i, j), hi = std::max(i, j);
            const auto* row0 = pl.j.data() + pl.begin[lo];
            const auto* row1 = pl.j.data() + pl.begin[lo + 1];
            if (!std::binary_search(row0, row1, hi)) return false;
          }
        }
    return true;
  };
  std::vector<std::uint32_t> all;
  all.reserve(past);
  for (const auto& v : s.scratch_past) all.insert(all.end(), v.begin(), v.end());
  const long na = static_cast<long>(all.size());
  bool hold = true;
#pragma omp parallel for schedule(dynamic, 8) reduction(&& : hold) if (na > 64)
  for (long k = 0; k < na; ++k) hold = hold && clear_of_unlisted(all[static_cast<std::size_t>(k)]);
  return hold;
}

}  // namespace pdem
