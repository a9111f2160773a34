// SPDX-License-Identifier: Apache-2.0
// rebuild_neighbours(): the lists made anew, phase by phase (one file over 600 lines: the phases
// share the grid helpers and the candidate scans, which stay beside the one caller they have).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "core/cell_grid.hpp"
#include "core/neighbour.hpp"
#include "core/pair_forces.hpp"
#include "core/wall_contacts.hpp"

// The candidate scan in AVX-512 where GCC can target it per function (x86-64 only).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define PDEM_SCAN_V4 1
#include <immintrin.h>
#else
#define PDEM_SCAN_V4 0
#endif

namespace pdem {
namespace {

using cells::cell3;
using cells::linear;

// One occupied neighbour cell of a particle's cell in the rebuild's candidate loop: its
// particles j0..j1 - 1, the image shift, and which side of the own cell it lies on along each
// axis (an index into the particle's gaps along x, y, z).
struct Segment {
  std::uint32_t j0, j1;
  double sx, sy, sz;
  int qx, qy, qz;
};

#if PDEM_SCAN_V4
// Candidates j..j1-1 of one cell segment within reach of sphere i (centre xi, yi, zi, reach ri;
// the segment's image shift sx, sy, sz) appended to out from m: eight candidates at a time with
// the scalar loop's operations lane by lane (so the same list), the kept indices compressed
// into place. out must hold 8 entries past m + (j1 - j). Returns the new m.
__attribute__((target("arch=x86-64-v4"))) std::size_t scan_segment_v4(
    const SphereColumns& sp, std::uint32_t j, std::uint32_t j1, double xi, double yi, double zi,
    double ri, double sx, double sy, double sz, std::uint32_t* out, std::size_t m) {
  const __m512d vxi = _mm512_set1_pd(xi), vyi = _mm512_set1_pd(yi), vzi = _mm512_set1_pd(zi);
  const __m512d vri = _mm512_set1_pd(ri);
  const __m512d vsx = _mm512_set1_pd(sx), vsy = _mm512_set1_pd(sy), vsz = _mm512_set1_pd(sz);
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (; j < j1; j += 8) {
    const std::uint32_t left = j1 - j;
    const __mmask8 k = left >= 8 ? __mmask8{0xFF} : static_cast<__mmask8>((1u << left) - 1u);
    const __m512d xj = _mm512_maskz_loadu_pd(k, sp.x.data() + j);
    const __m512d yj = _mm512_maskz_loadu_pd(k, sp.y.data() + j);
    const __m512d zj = _mm512_maskz_loadu_pd(k, sp.z.data() + j);
    const __m512d rj = _mm512_maskz_loadu_pd(k, sp.r.data() + j);
    const __m512d dx = _mm512_sub_pd(_mm512_sub_pd(vxi, xj), vsx);
    const __m512d dy = _mm512_sub_pd(_mm512_sub_pd(vyi, yj), vsy);
    const __m512d dz = _mm512_sub_pd(_mm512_sub_pd(vzi, zj), vsz);
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    const __m512d cut = _mm512_add_pd(vri, rj);
    const __mmask8 hit = _mm512_mask_cmp_pd_mask(k, d2, _mm512_mul_pd(cut, cut), _CMP_LT_OQ);
    const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(j)), iota);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m), _mm256_maskz_compress_epi32(hit, idx));
    m += static_cast<std::size_t>(__builtin_popcount(hit));
  }
  return m;
}

// Row i of the half list: the segments within reach2 of sphere i (squared gaps gx, gy, gz to
// each neighbour cell; the own cell's first segment from i + 1 on), scanned by
// scan_segment_v4() in the scalar loop's segment order. out must hold 8 entries past m plus
// the segments' particles. Returns the new m.
__attribute__((target("arch=x86-64-v4"))) std::size_t scan_row_v4(
    const SphereColumns& sp, const Segment* seg, int nseg, const double* gx, const double* gy,
    const double* gz, double reach2, std::uint32_t i, std::uint32_t* out, std::size_t m) {
  const double xi = sp.x[i], yi = sp.y[i], zi = sp.z[i], ri = sp.r[i];
  for (int g = 0; g < nseg; ++g) {
    const Segment& sg = seg[g];
    if ((gz[sg.qz] + gy[sg.qy]) + gx[sg.qx] > reach2) continue;  // out of reach
    const std::uint32_t j = sg.j0 <= i ? i + 1 : sg.j0;
    m = scan_segment_v4(sp, j, sg.j1, xi, yi, zi, ri, sg.sx, sg.sy, sg.sz, out, m);
  }
  return m;
}
#endif

bool inside(const Model& m, const Vec3& x) {
  for (int a = 0; a < 3; ++a)
    if (!m.periodic[a] && (x[a] < m.domain_min[a] || x[a] > m.domain_max[a])) return false;
  return true;
}

// The axes from fastest to slowest in the cell numbering: fewest cells first (ties: x, y, z).
std::array<int, 3> axis_order(const CellGrid& g) {
  const int dims[3] = {g.nx, g.ny, g.nz};
  std::array<int, 3> ax{0, 1, 2};
  std::stable_sort(ax.begin(), ax.end(), [&](int a, int b) { return dims[a] < dims[b]; });
  return ax;
}

// Cells at least `cell` wide along each axis, tiling the domain exactly (a periodic axis needs a
// whole number of them), as close to `cell` as that allows: each axis has its own width, so a
// thin periodic slice does not widen the cells along the other axes. Only the cells holding
// particles are touched at a rebuild, so empty cells cost memory only (8 bytes each); the count
// is capped at 32 per particle plus 2^20 by widening the cells.
void size_grid(const Model& m, double cell, std::size_t n, CellGrid& g) {
  g.origin = m.domain_min;
  const Vec3 ext = m.domain_max - m.domain_min;
  const double max_cells = 32.0 * static_cast<double>(n) + 1048576.0;
  for (;;) {
    g.nx = std::max(1, static_cast<int>(std::floor(ext.x / cell)));
    g.ny = std::max(1, static_cast<int>(std::floor(ext.y / cell)));
    g.nz = std::max(1, static_cast<int>(std::floor(ext.z / cell)));
    if (static_cast<double>(g.nx) * g.ny * g.nz <= max_cells) break;
    cell *= 1.25;
  }
  g.inv_cell = {g.nx / ext.x, g.ny / ext.y, g.nz / ext.z};
  const int dims[3] = {g.nx, g.ny, g.nz};
  const std::array<int, 3> ax = axis_order(g);
  g.stride[ax[0]] = 1;
  g.stride[ax[1]] = static_cast<std::size_t>(dims[ax[0]]);
  g.stride[ax[2]] = static_cast<std::size_t>(dims[ax[0]]) * static_cast<std::size_t>(dims[ax[1]]);
}

// Stable sort of 0..key.size()-1 by key (LSD radix, 11-bit digits): the order a stable counting
// sort gives, in O(n) whatever the number of cells. Each thread counts and places one contiguous
// part of the order, its places for a digit after those of the parts before it: the same order
// for any thread count.
void sort_by_key(const std::vector<std::uint32_t>& key, std::uint32_t key_max,
                 std::vector<std::uint32_t>& order, std::vector<std::uint32_t>& tmp) {
  const std::size_t n = key.size();
  order.resize(n);
  tmp.resize(n);
  constexpr int k_bits = 11;
  constexpr std::size_t k_digits = std::size_t{1} << k_bits;
  constexpr std::uint32_t k_mask = (1u << k_bits) - 1u;
  const long nl = static_cast<long>(n);
  const int threads = nl > 8 * k_parallel_min ? omp_get_max_threads() : 1;
  std::vector<std::uint32_t> hist(k_digits * static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    std::uint32_t* mine = hist.data() + k_digits * t;
    for (std::size_t i = lo; i < hi; ++i) order[i] = static_cast<std::uint32_t>(i);
    for (int shift = 0; shift < 32 && (key_max >> shift) != 0; shift += k_bits) {
      std::fill(mine, mine + k_digits, 0u);
      for (std::size_t k = lo; k < hi; ++k) mine[(key[order[k]] >> shift) & k_mask] += 1;
#pragma omp barrier
#pragma omp single
      {
        std::uint32_t sum = 0;
        for (std::size_t d = 0; d < k_digits; ++d)
          for (std::size_t u = 0; u < nt; ++u) {
            const std::uint32_t c = hist[k_digits * u + d];
            hist[k_digits * u + d] = sum;
            sum += c;
          }
      }
      for (std::size_t k = lo; k < hi; ++k) {
        const std::uint32_t i = order[k];
        tmp[mine[(key[i] >> shift) & k_mask]++] = i;
      }
#pragma omp barrier
#pragma omp single
      order.swap(tmp);
    }
  }
}

// Neighbour cells of a cell along one axis, distinct and ascending, each with the shift that
// takes a particle there to its image nearest the cell: -L or +L where the axis is periodic and
// the cell wrapped around, else 0. On a periodic axis of fewer than 3 cells a neighbour cell has
// no single image (the caller takes the minimum image per pair there) and the shift is 0.
struct AxisCells {
  int n = 0;
  int cell[3];
  double shift[3];
  int side[3];  // -1 below, +1 above the cell, 0 the cell itself (or no single image)
};

AxisCells axis_cells(int c, int n, bool periodic, double len) {
  AxisCells out;
  for (int d = -1; d <= 1; ++d) {
    int cc = c + d;
    double sh = 0.0;
    int side = d;
    if (periodic && n < 3) side = 0;
    if (periodic) {
      if (cc < 0) {
        cc += n;
        sh = -len;
      } else if (cc >= n) {
        cc -= n;
        sh = len;
      }
      if (n < 3) sh = 0.0;
    }
    if (cc < 0 || cc >= n) continue;
    bool dup = false;
    for (int q = 0; q < out.n; ++q) dup |= out.cell[q] == cc;
    if (dup) continue;
    int k = out.n++;  // insertion in ascending cell order
    for (; k > 0 && out.cell[k - 1] > cc; --k) {
      out.cell[k] = out.cell[k - 1];
      out.shift[k] = out.shift[k - 1];
      out.side[k] = out.side[k - 1];
    }
    out.cell[k] = cc;
    out.shift[k] = sh;
    out.side[k] = side;
  }
  return out;
}

// Squared distance along one axis from a point at u (from the grid origin) in cell c of width w
// to each of its neighbour cells (0 for its own cell and where the side is unknown).
void axis_gaps(const AxisCells& ax, double u, int c, double w, double out[3]) {
  for (int q = 0; q < ax.n; ++q) {
    const double g = ax.side[q] < 0 ? u - c * w : (ax.side[q] > 0 ? (c + 1) * w - u : 0.0);
    out[q] = g > 0.0 ? g * g : 0.0;
  }
}

// Minimum image of one coordinate difference, as Model::min_image does it.
inline double min_image_1d(double d, double len) {
  const double up = d - len, down = d + len;
  return d > 0.5 * len ? up : (d < -0.5 * len ? down : d);
}

}  // namespace

// The phases of rebuild_neighbours(), in its order. What one leaves for the next travels in
// State (the lists, the grid, the scratch arrays) and in Reach.
namespace {

// How far the new lists reach: the least skin share, the largest pair and wall shares, the
// largest radius.
struct Reach {
  double h0 = 0.0, hmax = 0.0, wmax = 0.0, rmax = 0.0;
};

// The old lists moved aside (their storage is reused); carry_memory() takes their contacts'
// memories over.
void move_lists_aside(State& s) {
  auto& pl = s.pairs;
  auto& wl = s.walls;
  OldLists& old = s.old_lists;
  old.pair_begin.swap(pl.begin);
  old.pair_j.swap(pl.j);
  old.pair_history.swap(pl.history);
  old.pair_roll.swap(pl.roll);
  old.wall_begin.swap(wl.begin);
  old.wall_elem.swap(wl.elem);
  old.wall_history.swap(wl.history);
  old.wall_roll.swap(wl.roll);
}

// 0. Each particle's shares of the skin (scratch_skin: pair shares, then wall shares, in the
//    old order) and the frame velocity the pair shares are measured in. A pair (i, j) is listed
//    when its gap is below h_i + h_j, and the lists stand while every particle stays within h_i
//    of its rebuild position carried along by one velocity U common to all (the mean flow):
//    then |(x_i - x_j) - (x_i0 - x_j0)| <= |dx_i - U t| + |dx_j - U t| <= h_i + h_j, so no pair
//    can close unseen, and a bed conveyed as a whole keeps its lists. The least share is
//    skin / 2 (JKR's attached gap fits in two of them); a particle moving through the flow gets
//    what lasts skin_steps steps at its speed relative to U, up to skin_cap, so a few fast ones
//    (a falling feed) no longer force a rebuild every other step. Walls do not move with the
//    flow: a wall element is listed within r_i + w_i (+ skin / 2 for moving meshes) and each
//    particle stays within w_i of its rebuild position, w_i sized on its own speed.
Reach skin_shares(const Model& model, State& s) {
  const Particles& p = s.p;
  const double h0 = 0.5 * model.skin;
  double hmax = h0, wmax = h0;
  const double h_per_speed = model.skin_steps * model.dt;
  const double h_cap = std::max(h0, model.skin_cap);
  // Wall shares last twice as long: a particle conveyed at the rolls' speed keeps its roll
  // listed while the pair shares, relative to the flow, decide the rebuild; wall candidates are
  // few per particle, so the wider margin costs little.
  const double w_per_speed = 2.0 * h_per_speed, w_cap = 2.0 * h_cap;
  {
    Vec3 vsum{};
    std::size_t nfree = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!(p.flags[i] & (k_removed | k_fixed))) {
        vsum += p.vel[i];
        nfree += 1;
      }
    s.skin_frame_velocity =
        nfree > 0 && h_per_speed > 0.0 ? vsum * (1.0 / static_cast<double>(nfree)) : Vec3{};
  }
  const Vec3 u = s.skin_frame_velocity;
  const std::size_t n_old = p.size();
  const long n_old_l = static_cast<long>(n_old);
  auto& h_unsorted = s.scratch_skin;
  h_unsorted.resize(2 * n_old);
  double rmax = 0.0;
#pragma omp parallel for reduction(max : hmax, wmax, rmax) if (n_old_l > k_parallel_min)
  for (long il = 0; il < n_old_l; ++il) {
    const auto i = static_cast<std::size_t>(il);
    const double h = std::clamp(norm(p.vel[i] - u) * h_per_speed, h0, h_cap);
    const double hw = std::clamp(norm(p.vel[i]) * w_per_speed, h0, w_cap);
    h_unsorted[i] = h;
    h_unsorted[n_old + i] = hw;
    hmax = std::max(hmax, h);
    wmax = std::max(wmax, hw);
    rmax = std::max(rmax, p.radius[i]);
  }
  return Reach{h0, hmax, wmax, rmax};
}

// 1. Removed particles (collected or lost) dropped, the rest sorted by cell (stable radix sort),
//    the grid's cell ranges set, the shares in the new order (skin_half, wall_half), and
//    scratch_new_index the new index of each old one (k_no_index: dropped). Returns the cell of
//    each particle in the new order.
std::vector<std::uint32_t> sort_by_cell(const Model& model, State& s, const Reach& r) {
  Particles& p = s.p;
  CellGrid& grid = s.grid;
  const std::size_t n_old = p.size();
  const long n_old_l = static_cast<long>(n_old);
  const int dims0[3] = {grid.nx, grid.ny, grid.nz};
  size_grid(model, 2.0 * (r.rmax + r.hmax), p.size(), grid);
  const std::size_t ncell = static_cast<std::size_t>(grid.nx) * grid.ny * grid.nz;
  if (grid.nx != dims0[0] || grid.ny != dims0[1] || grid.nz != dims0[2] ||
      grid.first.size() != ncell) {
    grid.first.assign(ncell, 0);
    grid.last.assign(ncell, 0);
  } else {
    for (const std::uint32_t c : grid.occupied) grid.first[c] = grid.last[c] = 0;
  }
  grid.occupied.clear();
  std::vector<std::uint32_t> cell_of(p.size());
  std::size_t n = 0;
  int any_left = 0;
#pragma omp parallel for schedule(static) reduction(+ : n) reduction(| : any_left) \
    if (n_old_l > k_parallel_min)
  for (long il = 0; il < n_old_l; ++il) {
    const auto i = static_cast<std::size_t>(il);
    if ((p.flags[i] & k_removed) || !inside(model, p.pos[i])) {
      any_left |= (p.flags[i] & k_removed) ? 0 : 1;
      cell_of[i] = static_cast<std::uint32_t>(ncell);  // sorts last, dropped
      continue;
    }
    const auto c = cell3(grid, p.pos[i]);
    cell_of[i] = static_cast<std::uint32_t>(linear(grid, c[0], c[1], c[2]));
    n += 1;
  }
  if (any_left)  // left the domain since the sensors looked: counted in index order
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!(p.flags[i] & k_removed) && !inside(model, p.pos[i])) {
        s.balance.lost += 1;
        s.balance.lost_kg += p.mass[i];
      }
  auto& order = s.scratch_order;
  sort_by_key(cell_of, static_cast<std::uint32_t>(ncell), order, s.scratch_sort);
  order.resize(n);
  auto& new_index = s.scratch_new_index;
  new_index.assign(n_old, k_no_index);
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (nl > k_parallel_min)
  for (long k = 0; k < nl; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);
  if (s.walls_fused)  // the particles whose walls the wall stage still owes, by their new index
    for (auto& v : s.scratch_past_walls) {
      std::size_t kept = 0;
      for (const std::uint32_t i : v)
        if (new_index[i] != k_no_index) v[kept++] = new_index[i];
      v.resize(kept);
    }
  std::vector<std::uint32_t> cell_sorted(n);
  {
    // Each thread one contiguous part: the cells that begin in it (ascending, joined in order)
    // and the ends of those that end in it.
    const int threads = nl > 8 * k_parallel_min ? omp_get_max_threads() : 1;
    std::vector<std::vector<std::uint32_t>> begun(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      const auto nt = static_cast<std::size_t>(omp_get_num_threads());
      const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
      for (std::size_t k = lo; k < hi; ++k) cell_sorted[k] = cell_of[order[k]];
#pragma omp barrier
      for (std::size_t k = lo; k < hi; ++k) {
        const std::uint32_t c = cell_sorted[k];
        if (k == 0 || c != cell_sorted[k - 1]) {
          grid.first[c] = static_cast<std::uint32_t>(k);
          begun[t].push_back(c);
        }
        if (k + 1 == n || cell_sorted[k + 1] != c) grid.last[c] = static_cast<std::uint32_t>(k + 1);
      }
    }
    for (const auto& v : begun) grid.occupied.insert(grid.occupied.end(), v.begin(), v.end());
  }
  p.permute(order);
  const auto& h_unsorted = s.scratch_skin;
  s.skin_half.resize(n);
  s.wall_half.resize(n);
#pragma omp parallel for schedule(static) if (nl > k_parallel_min)
  for (long k = 0; k < nl; ++k) {
    s.skin_half[k] = h_unsorted[order[k]];
    s.wall_half[k] = h_unsorted[n_old + order[k]];
  }
  grid.n_sorted = n;
  s.removed_pending = 0;
  return cell_sorted;
}

// The occupied neighbour cells of one cell from it on, in ascending cell order (the own cell
// first), found once per cell and scanned by each of its particles: their particles j0..j1,
// the image shift, and which side of the own cell they lie on along each axis.
struct CellSegments {
  Segment seg[27];
  int nseg = 0;
  AxisCells xs, ys, zs;
  int cx = 0, cy = 0, cz = 0;
};

void find_segments(const Model& model, const CellGrid& grid, const std::array<int, 3>& ax,
                   const Vec3& len, std::size_t own, CellSegments& cs) {
  const std::uint32_t* cfirst = grid.first.data();
  const std::uint32_t* clast = grid.last.data();
  cs.cx = static_cast<int>(own / grid.stride[0] % static_cast<std::size_t>(grid.nx));
  cs.cy = static_cast<int>(own / grid.stride[1] % static_cast<std::size_t>(grid.ny));
  cs.cz = static_cast<int>(own / grid.stride[2] % static_cast<std::size_t>(grid.nz));
  cs.xs = axis_cells(cs.cx, grid.nx, model.periodic[0], len.x);
  cs.ys = axis_cells(cs.cy, grid.ny, model.periodic[1], len.y);
  cs.zs = axis_cells(cs.cz, grid.nz, model.periodic[2], len.z);
  // Slowest axis outermost, so the cells come in ascending order. Each axis's part of a cell:
  // its index offset, its shift and gap index (zero on the other axes).
  struct Term {
    std::size_t off;
    double sx, sy, sz;
    int qx, qy, qz;
  };
  Term t[3][3];
  int nt[3];
  const AxisCells* acs[3] = {&cs.xs, &cs.ys, &cs.zs};
  for (int sl = 0; sl < 3; ++sl) {
    const int a = ax[static_cast<std::size_t>(sl)];
    const AxisCells& ac = *acs[a];
    nt[sl] = ac.n;
    for (int v = 0; v < ac.n; ++v) {
      Term& tm = t[sl][v];
      tm = Term{static_cast<std::size_t>(ac.cell[v]) * grid.stride[a], 0.0, 0.0, 0.0, 0, 0, 0};
      if (a == 0) tm.sx = ac.shift[v], tm.qx = v;
      if (a == 1) tm.sy = ac.shift[v], tm.qy = v;
      if (a == 2) tm.sz = ac.shift[v], tm.qz = v;
    }
  }
  // Cells next to each other along the fastest axis (stride 1) hold consecutive particles: one
  // segment for them where the image shift is the same, whose gap along that axis is the own
  // column's (0), so that the segment is pruned on the other two axes only. The list is the
  // same (pruning only skips candidates out of reach, and the row stays ascending); fewer,
  // longer segments suit the vector scan.
  const int a0 = ax[0];
  const AxisCells& fast = *acs[a0];
  const int own_col = a0 == 0 ? cs.cx : (a0 == 1 ? cs.cy : cs.cz);
  int v_own = 0;
  for (int v = 0; v < fast.n; ++v)
    if (fast.cell[v] == own_col) v_own = v;
  int nseg = 0;
  Segment* seg = cs.seg;
  for (int u2 = 0; u2 < nt[2]; ++u2)
    for (int u1 = 0; u1 < nt[1]; ++u1) {
      const int row_first = nseg;  // segments of this row of cells
      for (int u0 = 0; u0 < nt[0]; ++u0) {
        const Term &t0 = t[0][u0], &t1 = t[1][u1], &t2 = t[2][u2];
        const std::size_t cell = t2.off + t1.off + t0.off;
        if (cell < own || cfirst[cell] == clast[cell]) continue;  // before i, or empty
        // (The shifts are 0 or +-L: the sums are exact.)
        const Segment next{cfirst[cell],          clast[cell],           t0.sx + t1.sx + t2.sx,
                           t0.sy + t1.sy + t2.sy, t0.sz + t1.sz + t2.sz, t0.qx + t1.qx + t2.qx,
                           t0.qy + t1.qy + t2.qy, t0.qz + t1.qz + t2.qz};
        if (nseg > row_first) {
          Segment& prev = seg[nseg - 1];
          if (prev.j1 == next.j0 && prev.sx == next.sx && prev.sy == next.sy &&
              prev.sz == next.sz) {
            prev.j1 = next.j1;
            (a0 == 0 ? prev.qx : (a0 == 1 ? prev.qy : prev.qz)) = v_own;
            continue;
          }
        }
        seg[nseg++] = next;
      }
    }
  cs.nseg = nseg;
}

// Row i of the half list, scalar: the candidates of the segments within reach2 of sphere i (as
// scan_row_v4(), whose list it gives), each kept by advancing m without a branch; periodic axes
// of fewer than 3 cells (bits of k_mask) take the minimum image per pair. buf grows as needed.
// Returns the new m.
template <int k_mask>
std::size_t scan_row(const SphereColumns& sp, const Segment* seg, int nseg, const double* gx,
                     const double* gy, const double* gz, double reach2, std::uint32_t i,
                     const Vec3& len, std::vector<std::uint32_t>& buf, std::size_t m) {
  const double *spx = sp.x.data(), *spy = sp.y.data(), *spz = sp.z.data(), *spr = sp.r.data();
  const double xi = spx[i], yi = spy[i], zi = spz[i], ri = spr[i];
  for (int g = 0; g < nseg; ++g) {
    const Segment& sg = seg[g];
    if ((gz[sg.qz] + gy[sg.qy]) + gx[sg.qx] > reach2) continue;  // out of reach
    const std::uint32_t j1 = sg.j1;
    // The own cell (the first segment): only the particles after i.
    std::uint32_t j = sg.j0 <= i ? i + 1 : sg.j0;
    const double sx = sg.sx, sy = sg.sy, sz = sg.sz;
    if (j < j1 && buf.size() < m + (j1 - j)) buf.resize(2 * (m + (j1 - j)) + 256);
    std::uint32_t* out = buf.data();
    for (; j < j1; ++j) {
      // (x_i - x_j) - shift: the same operations as Model::min_image's.
      double dx = (xi - spx[j]) - sx, dy = (yi - spy[j]) - sy, dz = (zi - spz[j]) - sz;
      if constexpr (k_mask & 1) dx = min_image_1d(dx, len.x);
      if constexpr (k_mask & 2) dy = min_image_1d(dy, len.y);
      if constexpr (k_mask & 4) dz = min_image_1d(dz, len.z);
      const double cut = ri + spr[j];
      out[m] = j;
      m += dx * dx + dy * dy + dz * dz < cut * cut ? 1 : 0;
    }
  }
  return m;
}

// 2. The half pair list in one pass: the particles are cut into chunks of consecutive indices,
//    each chunk's rows go to its own buffer, and the buffers are joined in chunk order. Each i
//    visits its neighbour cells in ascending cell order, so its row is ascending in j and the
//    list is the same for any thread count and any chunking. The contacts start without memory.
void build_pair_rows(const Model& model, State& s, const std::vector<std::uint32_t>& cell_sorted,
                     const Reach& r) {
  const Particles& p = s.p;
  const CellGrid& grid = s.grid;
  auto& pl = s.pairs;
  const std::size_t n = cell_sorted.size();
  const long nl = static_cast<long>(n);
  const std::size_t ncell = static_cast<std::size_t>(grid.nx) * grid.ny * grid.nz;
  const bool rolling_spring = model.rolling == RollingModel::epsd;
  const double* rad = p.radius.data();
  const Vec3* pos = p.pos.data();
  auto& spheres = s.scratch_spheres;  // centre and reach (radius + share), one column each
  spheres.x.resize(n);
  spheres.y.resize(n);
  spheres.z.resize(n);
  spheres.r.resize(n);
  const double* hs = s.skin_half.data();
#pragma omp parallel for schedule(static) if (nl > k_parallel_min)
  for (long i = 0; i < nl; ++i) {
    spheres.x[i] = pos[i].x;
    spheres.y[i] = pos[i].y;
    spheres.z[i] = pos[i].z;
    spheres.r[i] = rad[i] + hs[i];
  }
#if PDEM_SCAN_V4
  static const bool scan_v4 = __builtin_cpu_supports("x86-64-v4");
#endif
  pl.begin.assign(n + 1, 0);
  const int threads = nl > k_parallel_min ? omp_get_max_threads() : 1;
  const long nchunk = threads > 1 ? 8L * threads : 1;
  auto& bufs = s.scratch_rows;
  if (bufs.size() < static_cast<std::size_t>(nchunk)) bufs.resize(static_cast<std::size_t>(nchunk));
  std::vector<std::size_t> chunk_len(static_cast<std::size_t>(nchunk));
  // Periodic axes of at least 3 cells: a neighbour cell's image is fixed by the cell (shift).
  // Of fewer cells: the minimum image per pair, along that axis only (bit a of the mask).
  int mask = 0;
  for (int a = 0; a < 3; ++a) {
    const int na = a == 0 ? grid.nx : (a == 1 ? grid.ny : grid.nz);
    if (model.periodic[a] && na < 3) mask |= 1 << a;
  }
  const double rmax = r.rmax, hmax = r.hmax;
  auto build = [&](auto mask_c) {
    constexpr int k_mask = decltype(mask_c)::value;
    const Vec3 len{model.period(0), model.period(1), model.period(2)};
    const double *spx = spheres.x.data(), *spy = spheres.y.data(), *spz = spheres.z.data(),
                 *spr = spheres.r.data();
    const Vec3 w{1.0 / grid.inv_cell[0], 1.0 / grid.inv_cell[1], 1.0 / grid.inv_cell[2]};
    const std::array<int, 3> ax = axis_order(grid);
#pragma omp parallel for schedule(dynamic, 1) if (nchunk > 1)
    for (long ch = 0; ch < nchunk; ++ch) {
      // The chunk's rows: buf is storage (never shrunk), m its length. Every candidate is
      // written and kept by advancing m (no branch on the outcome).
      std::vector<std::uint32_t>& buf = bufs[static_cast<std::size_t>(ch)];
      std::size_t m = 0;
      const std::size_t lo = static_cast<std::size_t>(nl * ch / nchunk);
      const std::size_t hi = static_cast<std::size_t>(nl * (ch + 1) / nchunk);
      std::size_t own = ncell;  // cell of the segments below
      CellSegments cs;
      for (std::size_t i = lo; i < hi; ++i) {
        const std::size_t ci = cell_sorted[i];
        if (ci != own) {
          own = ci;
          find_segments(model, grid, ax, len, own, cs);
        }
        const Segment* seg = cs.seg;
        const int nseg = cs.nseg;
        const std::size_t row0 = m;
        const double xi = spx[i], yi = spy[i], zi = spz[i];
        const double ri = spr[i];  // r_i + h_i
        // Cells farther from x_i than any partner can reach (r_i + h_i + r_max + h_max, with a
        // margin far above the rounding of the cell bounds) hold no pair: skipped.
        const double reach = (ri + rmax + hmax) * (1.0 + 1e-9) + 1e-12;
        const double reach2 = reach * reach;
        double gx[3], gy[3], gz[3];  // squared distance to each neighbour cell along each axis
        axis_gaps(cs.xs, xi - grid.origin.x, cs.cx, w.x, gx);
        axis_gaps(cs.ys, yi - grid.origin.y, cs.cy, w.y, gy);
        axis_gaps(cs.zs, zi - grid.origin.z, cs.cz, w.z, gz);
#if PDEM_SCAN_V4
        if (k_mask == 0 && scan_v4) {
          std::size_t most = 8;  // (8 spare entries: the vector scan stores whole vectors)
          for (int g = 0; g < nseg; ++g) most += seg[g].j1 - seg[g].j0;
          if (buf.size() < m + most) buf.resize(2 * (m + most) + 256);
          m = scan_row_v4(spheres, seg, nseg, gx, gy, gz, reach2, static_cast<std::uint32_t>(i),
                          buf.data(), m);
          pl.begin[i + 1] = static_cast<std::uint32_t>(m - row0);
          continue;
        }
#endif
        m = scan_row<k_mask>(spheres, seg, nseg, gx, gy, gz, reach2, static_cast<std::uint32_t>(i),
                             len, buf, m);
        pl.begin[i + 1] = static_cast<std::uint32_t>(m - row0);
      }
      chunk_len[static_cast<std::size_t>(ch)] = m;
    }
  };
  switch (mask) {
    case 0:
      build(std::integral_constant<int, 0>{});
      break;
    case 1:
      build(std::integral_constant<int, 1>{});
      break;
    case 2:
      build(std::integral_constant<int, 2>{});
      break;
    case 3:
      build(std::integral_constant<int, 3>{});
      break;
    case 4:
      build(std::integral_constant<int, 4>{});
      break;
    case 5:
      build(std::integral_constant<int, 5>{});
      break;
    case 6:
      build(std::integral_constant<int, 6>{});
      break;
    default:
      build(std::integral_constant<int, 7>{});
      break;
  }
  for (std::size_t i = 0; i < n; ++i) pl.begin[i + 1] += pl.begin[i];
  const std::size_t npair = pl.begin[n];
  pl.j.resize(npair);
  pl.row.resize(npair);
  pl.history.resize(npair);  // zeroed below, chunk by chunk
  pl.held.resize(npair);
  pl.roll.resize(rolling_spring ? npair : 0);
#pragma omp parallel for schedule(static) if (nchunk > 1)
  for (long ch = 0; ch < nchunk; ++ch) {
    const std::vector<std::uint32_t>& buf = bufs[static_cast<std::size_t>(ch)];
    const std::size_t lo = static_cast<std::size_t>(nl * ch / nchunk);
    const std::size_t hi = static_cast<std::size_t>(nl * (ch + 1) / nchunk);
    const auto len = static_cast<std::ptrdiff_t>(chunk_len[static_cast<std::size_t>(ch)]);
    std::copy(buf.begin(), buf.begin() + len, pl.j.begin() + pl.begin[lo]);
    std::fill(pl.history.begin() + pl.begin[lo], pl.history.begin() + pl.begin[lo] + len,
              ContactHistory{});
    std::fill(pl.held.begin() + pl.begin[lo], pl.held.begin() + pl.begin[lo] + len, Held::no);
    if (rolling_spring)
      std::fill(pl.roll.begin() + pl.begin[lo], pl.roll.begin() + pl.begin[lo] + len, Vec3{});
    for (std::size_t i = lo; i < hi; ++i)
      std::fill(pl.row.begin() + pl.begin[i], pl.row.begin() + pl.begin[i + 1],
                static_cast<std::uint32_t>(i));
  }
}

// 4. Wall candidates: every wall element within radius + share, found through the cell grid,
//    element by element in parallel; each particle's candidates in ascending element order. The
//    contacts start without memory.
void find_wall_candidates(const Model& model, State& s, const Reach& r) {
  const Particles& p = s.p;
  const CellGrid& grid = s.grid;
  auto& wl = s.walls;
  const auto n = static_cast<std::uint32_t>(p.size());
  const long nl = static_cast<long>(n);
  const double* rad = p.radius.data();
  const Vec3* pos = p.pos.data();
  const double* hw = s.wall_half.data();
  const double h0 = r.h0, rmax = r.rmax, wmax = r.wmax;
  const bool rolling_spring = model.rolling == RollingModel::epsd;
  const std::uint32_t ne = model.wall_elements();
  auto& cand = s.scratch_wall_cands;  // (ne) candidate particles of each element
  if (cand.size() < ne) cand.resize(ne);
  const long ne_l = static_cast<long>(ne);
#pragma omp parallel for schedule(dynamic, 1) if (nl > k_parallel_min && ne_l > 1)
  for (long el = 0; el < ne_l; ++el) {
    const auto e = static_cast<std::uint32_t>(el);
    std::vector<std::uint32_t>& ce = cand[e];
    ce.clear();
    Vec3 lo, hi;
    const bool bounded = element_bounds(model, s, e, lo, hi);
    std::array<int, 3> c0{0, 0, 0}, c1{grid.nx - 1, grid.ny - 1, grid.nz - 1};
    if (bounded) {
      const double margin = rmax + wmax + h0;
      c0 = cell3(grid, lo - Vec3{margin, margin, margin});
      c1 = cell3(grid, hi + Vec3{margin, margin, margin});
    }
    const double box_cells =
        static_cast<double>(c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (c1[2] - c0[2] + 1);
    if (box_cells > static_cast<double>(n)) {
      // More cells than particles (a plane, a large box): test the particles themselves.
      for (std::uint32_t i = 0; i < n; ++i)
        if (element_distance(model, s, e, pos[i]) < rad[i] + hw[i] + h0) ce.push_back(i);
      continue;
    }
    for (int cz = c0[2]; cz <= c1[2]; ++cz)
      for (int cy = c0[1]; cy <= c1[1]; ++cy)
        for (int cx = c0[0]; cx <= c1[0]; ++cx) {
          const std::size_t cell = linear(grid, cx, cy, cz);
          for (std::uint32_t i = grid.first[cell]; i < grid.last[cell]; ++i)
            if (element_distance(model, s, e, pos[i]) < rad[i] + hw[i] + h0) ce.push_back(i);
        }
  }
  wl.begin.assign(n + 1, 0);
  for (std::uint32_t e = 0; e < ne; ++e)
    for (const std::uint32_t i : cand[e]) wl.begin[i + 1] += 1;
  for (std::size_t i = 0; i < n; ++i) wl.begin[i + 1] += wl.begin[i];
  wl.elem.resize(wl.begin[n]);
  wl.history.assign(wl.begin[n], ContactHistory{});
  wl.held.assign(wl.begin[n], Held::no);
  wl.roll.assign(rolling_spring ? wl.begin[n] : 0, Vec3{});
  {
    std::vector<std::uint32_t> fill(wl.begin.begin(), wl.begin.end() - 1);
    for (std::uint32_t e = 0; e < ne; ++e)
      for (const std::uint32_t i : cand[e]) wl.elem[fill[i]++] = e;
  }
}

// 5. The memory carried over: each old contact with memory whose particles both stay finds its
//    slot in the new row of the first of them (rows are short). The old rows cover the
//    particles of the last rebuild; those inserted since come after them and have none. Two
//    old contacts never share a new slot, so the rows are shared among threads freely. EPSD's
//    rolling springs (ContactHistory) come along where the old lists kept them.
void carry_memory(const Model& model, State& s) {
  auto& pl = s.pairs;
  auto& wl = s.walls;
  const OldLists& old = s.old_lists;
  const auto& new_index = s.scratch_new_index;
  const bool rolling_spring = model.rolling == RollingModel::epsd;
  const bool carry_pair_roll = rolling_spring && old.pair_roll.size() == old.pair_history.size();
  const bool carry_wall_roll = rolling_spring && old.wall_roll.size() == old.wall_history.size();
  const long n_old_rows = old.pair_begin.empty() ? 0 : static_cast<long>(old.pair_begin.size()) - 1;
#pragma omp parallel for schedule(dynamic, 1024) if (n_old_rows > k_parallel_min)
  for (long oi = 0; oi < n_old_rows; ++oi) {
    const std::uint32_t ia = new_index[static_cast<std::size_t>(oi)];
    if (ia == k_no_index) continue;
    for (std::uint32_t k = old.pair_begin[oi]; k < old.pair_begin[oi + 1]; ++k) {
      const ContactHistory& h = old.pair_history[k];
      if (!h.active()) continue;
      const std::uint32_t ib = new_index[old.pair_j[k]];
      if (ib == k_no_index) continue;
      const std::uint32_t lo = std::min(ia, ib), hi = std::max(ia, ib);
      for (std::uint32_t q = pl.begin[lo]; q < pl.begin[lo + 1]; ++q)
        if (pl.j[q] == hi) {
          pl.history[q] = h;
          pl.held[q] = Held::yes;
          if (ia != lo) pl.history[q].shear = -h.shear;  // i and j swapped: seen from i
          if (carry_pair_roll) pl.roll[q] = ia != lo ? -old.pair_roll[k] : old.pair_roll[k];
          break;
        }
    }
  }
  const long n_old_walls =
      old.wall_begin.empty() ? 0 : static_cast<long>(old.wall_begin.size()) - 1;
#pragma omp parallel for schedule(dynamic, 1024) if (n_old_walls > k_parallel_min)
  for (long oi = 0; oi < n_old_walls; ++oi) {
    const std::uint32_t i = new_index[static_cast<std::size_t>(oi)];
    if (i == k_no_index) continue;
    for (std::uint32_t k = old.wall_begin[oi]; k < old.wall_begin[oi + 1]; ++k) {
      if (!old.wall_history[k].active()) continue;
      for (std::uint32_t q = wl.begin[i]; q < wl.begin[i + 1]; ++q)
        if (wl.elem[q] == old.wall_elem[k]) {
          wl.history[q] = old.wall_history[k];
          wl.held[q] = Held::yes;
          if (carry_wall_roll) wl.roll[q] = old.wall_roll[k];
          break;
        }
    }
  }
}

// The body records side by side, the rebuild positions, the threads' shares.
void finish_rebuild(const Model& model, State& s, const Reach& r) {
  Particles& p = s.p;
  const std::size_t n = p.size();
  const long nl = static_cast<long>(n);
  s.bodies.resize(n);
  const std::uint16_t material0 = n > 0 ? p.material[0] : 0;
  bool one_material = n > 0;
#pragma omp parallel for schedule(static) reduction(&& : one_material) if (nl > k_parallel_min)
  for (long i = 0; i < nl; ++i) {
    p.pos_at_rebuild[i] = p.pos[i];
    s.bodies[i] = {p.radius[i], p.mass[i], p.inv_mass[i], p.inertia[i]};
    one_material = one_material && p.material[i] == material0;
  }
  s.bodies_material = one_material ? material0 : -1;
  plan_thread_shares(s, omp_get_max_threads(), model.engine.measured_shares);
  s.list_rmax = r.rmax;
  s.rebuild_time = s.time;
  s.rebuilds += 1;
  s.needs_rebuild = false;
}

}  // namespace

void rebuild_neighbours(const Model& model, State& s) {
  move_lists_aside(s);
  const Reach r = skin_shares(model, s);
  const std::vector<std::uint32_t> cell_sorted = sort_by_cell(model, s, r);
  build_pair_rows(model, s, cell_sorted, r);
  // 3. The pairs crossing chunks (j in a later chunk than i), grouped by j, ascending pair index.
  index_pair_chunks(s.pairs, cell_sorted.size());
  find_wall_candidates(model, s, r);
  carry_memory(model, s);
  finish_rebuild(model, s, r);
}

}  // namespace pdem
