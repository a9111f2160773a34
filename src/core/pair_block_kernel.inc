// SPDX-License-Identifier: Apache-2.0
// The block kernel and the pair loop that feeds it (core/pair_block.hpp), written once and
// compiled once per instruction set: core/pair_forces.cpp includes this file inside a namespace
// named by PDEM_PAIR_ISA, under the matching target (no include guard on purpose). The
// including file provides the helpers (add_pair(), clear_pair()) and the headers.
#ifndef PDEM_PAIR_ISA
#error "define PDEM_PAIR_ISA (the namespace of this instantiation) before including this file"
#endif

namespace pdem::PDEM_PAIR_ISA {

#if PDEM_PAIR_AVX2
// One Vec3 (x, y, z, then 0) per lane; nothing past the element is read.
inline __m256d load_xyz(const Vec3& v) {
#if PDEM_PAIR_AVX512
  return _mm256_maskz_loadu_pd(0x7, &v.x);
#else
  return _mm256_maskload_pd(&v.x, _mm256_set_epi64x(0, -1, -1, -1));
#endif
}

// The Vec3 at byte offset `off` of each lane's element of `base` (stride `Stride` bytes) into
// rows x, y, z: four lanes at a time, each element loaded whole and the 4 x 3 block transposed
// in registers. (GCC's generic tuning avoids the gather instruction, so a loop over lanes moves
// each index to a register and inserts each double on its own: about twice the shuffles, and
// more on the port the law's arithmetic needs.)
template <std::size_t Stride, std::size_t Off>
inline void gather_xyz(const void* base, const std::uint32_t* idx, double (*out)[k_block_lanes]) {
  const char* b = static_cast<const char*>(base) + Off;
  auto at = [&](int l) {
    return load_xyz(*reinterpret_cast<const Vec3*>(b + std::size_t{idx[l]} * Stride));
  };
  for (int l = 0; l < k_block_lanes; l += 4) {
    const __m256d v0 = at(l), v1 = at(l + 1), v2 = at(l + 2), v3 = at(l + 3);
    const __m256d t0 = _mm256_unpacklo_pd(v0, v1);  // x0 x1 z0 z1
    const __m256d t1 = _mm256_unpackhi_pd(v0, v1);  // y0 y1 0 0
    const __m256d t2 = _mm256_unpacklo_pd(v2, v3);  // x2 x3 z2 z3
    const __m256d t3 = _mm256_unpackhi_pd(v2, v3);  // y2 y3 0 0
    _mm256_store_pd(out[0] + l, _mm256_permute2f128_pd(t0, t2, 0x20));
    _mm256_store_pd(out[1] + l, _mm256_permute2f128_pd(t1, t3, 0x20));
    _mm256_store_pd(out[2] + l, _mm256_permute2f128_pd(t0, t2, 0x31));
  }
}

// Each lane's BodyRecord into rows radius, mass, inv_mass, inertia: four lanes at a time, the
// 4 x 4 block transposed in registers.
inline void gather_bodies(const BodyRecord* bodies, const std::uint32_t* idx, double* r,
                          double* mass, double* inv_m, double* in) {
  for (int l = 0; l < k_block_lanes; l += 4) {
    const __m256d b0 = _mm256_load_pd(&bodies[idx[l]].radius);
    const __m256d b1 = _mm256_load_pd(&bodies[idx[l + 1]].radius);
    const __m256d b2 = _mm256_load_pd(&bodies[idx[l + 2]].radius);
    const __m256d b3 = _mm256_load_pd(&bodies[idx[l + 3]].radius);
    const __m256d t0 = _mm256_unpacklo_pd(b0, b1);  // r0 r1 1/m0 1/m1
    const __m256d t1 = _mm256_unpackhi_pd(b0, b1);  // m0 m1 I0 I1
    const __m256d t2 = _mm256_unpacklo_pd(b2, b3);
    const __m256d t3 = _mm256_unpackhi_pd(b2, b3);
    _mm256_store_pd(r + l, _mm256_permute2f128_pd(t0, t2, 0x20));
    _mm256_store_pd(inv_m + l, _mm256_permute2f128_pd(t0, t2, 0x31));
    _mm256_store_pd(mass + l, _mm256_permute2f128_pd(t1, t3, 0x20));
    _mm256_store_pd(in + l, _mm256_permute2f128_pd(t1, t3, 0x31));
  }
}
#endif

// One side's particle data for every lane of a block (idx: the lane's particle on that side;
// bodies: the particles' BodyRecords, or null to read the particle arrays).
inline void gather_side(const Particles& p, const BodyRecord* bodies, const std::uint32_t* idx,
                        double* r, double* mass, double* inv_m, double* in,
                        double (*v)[k_block_lanes], double (*w)[k_block_lanes],
                        double (*pv)[k_block_lanes], double (*pw)[k_block_lanes]) {
  const double* radius = p.radius.data();
  const double* pmass = p.mass.data();
  const double* inv_mass = p.inv_mass.data();
  const double* inertia = p.inertia.data();
  const Vec3* vel = p.vel.data();
  const Vec3* omega = p.omega.data();
  const Vec3* vel_pred = p.vel_pred.data();
  const Vec3* omega_pred = p.omega_pred.data();
#if PDEM_PAIR_AVX2
  if (bodies != nullptr) {
    gather_bodies(bodies, idx, r, mass, inv_m, in);
  } else
#else
  (void)bodies;
#endif
  {
#pragma omp simd
    for (int l = 0; l < k_block_lanes; ++l) {
      const std::uint32_t i = idx[l];
      r[l] = radius[i];
      mass[l] = pmass[i];
      inv_m[l] = inv_mass[i];
      in[l] = inertia[i];
    }
  }
#if PDEM_PAIR_AVX2
  gather_xyz<sizeof(Vec3), 0>(vel, idx, v);
  gather_xyz<sizeof(Vec3), 0>(omega, idx, w);
  gather_xyz<sizeof(Vec3), 0>(vel_pred, idx, pv);
  gather_xyz<sizeof(Vec3), 0>(omega_pred, idx, pw);
#else
#pragma omp simd
  for (int l = 0; l < k_block_lanes; ++l) {
    const std::uint32_t i = idx[l];
    v[0][l] = vel[i].x;
    v[1][l] = vel[i].y;
    v[2][l] = vel[i].z;
    w[0][l] = omega[i].x;
    w[1][l] = omega[i].y;
    w[2][l] = omega[i].z;
    pv[0][l] = vel_pred[i].x;
    pv[1][l] = vel_pred[i].y;
    pv[2][l] = vel_pred[i].z;
    pw[0][l] = omega_pred[i].x;
    pw[1][l] = omega_pred[i].y;
    pw[2][l] = omega_pred[i].z;
  }
#endif
}

// A partial block's unused lanes repeat lane 0's inputs, so that the kernel runs over every lane
// (loops of a fixed count) on valid indices; their results are not read.
template <bool Wall>
inline void pad_block(PairBlock& b) {
  for (int l = b.count; l < k_block_lanes; ++l) {
    b.pair[l] = b.pair[0];
    b.i[l] = b.i[0];
    b.param[l] = b.param[0];
    if constexpr (Wall) {
      b.fric[l] = b.fric[0];
      b.nx[l] = b.nx[0];
      b.ny[l] = b.ny[0];
      b.nz[l] = b.nz[0];
      b.dist[l] = b.dist[0];
      for (int a = 0; a < 3; ++a) {
        b.vj[a][l] = b.vj[a][0];
        b.wj[a][l] = b.wj[a][0];
      }
    } else {
      b.j[l] = b.j[0];
      b.dx[l] = b.dx[0];
      b.dy[l] = b.dy[0];
      b.dz[l] = b.dz[0];
      b.d2[l] = b.d2[0];
    }
  }
}

// Gather what the law needs by index (vector gathers where the CPU has them), then settle which
// contacts are on: the scalar law's decisions of classify(), here lane by lane. Wall contacts
// (Wall): particle i against a wall whose hit the caller filled in (normal in nx..nz, distance in
// dist, surface velocity in vj, angular velocity in wj, frictionless flag in fric), as
// wall_forces_impl() hands them to contact_law().
template <NormalModel NM, RollingModel RM, bool Wall = false>
void gather_block(PairBlock& b, const Particles& p, const BodyRecord* bodies,
                  const PairParams* table, const ContactHistory* hist, const Vec3* roll) {
  constexpr int nl = k_block_lanes;  // every lane (pad_block() fills a partial block)
  gather_side(p, bodies, b.i, b.ri, b.mass_i, b.inv_m_i, b.in_i, b.vi, b.wi, b.pvi, b.pwi);
  if constexpr (Wall) {
#pragma omp simd
    for (int l = 0; l < nl; ++l) b.in_j[l] = 0.0;  // rigid
  } else {
    gather_side(p, bodies, b.j, b.rj, b.mass_j, b.inv_m_j, b.in_j, b.vj, b.wj, b.pvj, b.pwj);
  }
#if PDEM_PAIR_AVX2
  gather_xyz<sizeof(ContactHistory), offsetof(ContactHistory, shear)>(hist, b.pair, b.shear);
  if constexpr (RM == RollingModel::epsd) gather_xyz<sizeof(Vec3), 0>(roll, b.pair, b.roll);
#else
#pragma omp simd
  for (int l = 0; l < nl; ++l) {
    const ContactHistory& h = hist[b.pair[l]];
    b.shear[0][l] = h.shear.x;
    b.shear[1][l] = h.shear.y;
    b.shear[2][l] = h.shear.z;
    if constexpr (RM == RollingModel::epsd) {
      b.roll[0][l] = roll[b.pair[l]].x;
      b.roll[1][l] = roll[b.pair[l]].y;
      b.roll[2][l] = roll[b.pair[l]].z;
    }
  }
#endif
#pragma omp simd
  for (int l = 0; l < nl; ++l) {
    const ContactHistory& h = hist[b.pair[l]];
    b.delta_max[l] = h.delta_max;
    b.root[l] = h.root;
    b.touching[l] = h.flags != 0 ? 1.0 : 0.0;
  }
  // Most blocks have one pair type (one pellet material): one entry broadcast to every lane.
  auto params = [&](int l, const PairParams& pp) {
    b.e_star[l] = pp.e_star;
    b.g_star[l] = pp.g_star;
    b.mu_s[l] = pp.mu_s;
    b.mu_r[l] = pp.mu_r;
    b.gamma[l] = pp.gamma;
    b.jkr_c[l] = pp.jkr_c;
    b.damp_n[l] = pp.damp_n;
    b.damp_t_n[l] = pp.damp_t_n;
    if constexpr (NM == NormalModel::hysteretic_spring) {
      b.restitution[l] = pp.restitution;
      b.yield[l] = pp.yield_strength;
    }
    if constexpr (NM == NormalModel::linear_cohesion) b.cohesion[l] = pp.cohesion;
    if constexpr (RM == RollingModel::epsd) b.rolling_damping[l] = pp.rolling_damping;
    if constexpr (NM == NormalModel::jkr && RM != RollingModel::none) b.roll_mode[l] = pp.roll_mode;
    if constexpr (NM == NormalModel::jkr) {
      b.reach_i[l] = pp.reach_i, b.reach_j[l] = pp.reach_j;
      b.fric_po[l] = pp.fric_po, b.stiff_ov[l] = pp.stiff_overlap;
    }
  };
  bool uniform = true;
  for (int l = 1; l < nl; ++l) uniform &= b.param[l] == b.param[0];
  if (uniform) {
    const PairParams pp = table[b.param[0]];
#pragma omp simd
    for (int l = 0; l < nl; ++l) params(l, pp);
  } else {
#pragma omp simd
    for (int l = 0; l < nl; ++l) params(l, table[b.param[l]]);
  }
  if constexpr (Wall) {
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      b.mu_s[l] = b.fric[l] != 0.0 ? 0.0 : b.mu_s[l];
      b.mu_r[l] = b.fric[l] != 0.0 ? 0.0 : b.mu_r[l];
    }
  }
  // Distance and overlap; R* (JKR's break overlap needs it before the geometry pass).
  if constexpr (Wall) {
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      b.overlap[l] = b.ri[l] - b.dist[l];
      b.r_eff[l] = b.ri[l];
    }
  } else {
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      b.dist[l] = std::sqrt(b.d2[l]);
      b.overlap[l] = (b.ri[l] + b.rj[l]) - b.dist[l];
      b.r_eff[l] = b.ri[l] * b.rj[l] / (b.ri[l] + b.rj[l]);
    }
  }
  if constexpr (NM == NormalModel::jkr) {
    // A JKR contact forms when the surfaces touch, with its break overlap (rare: one by one).
    for (int l = 0; l < nl; ++l)
      if (b.touching[l] == 0.0 && b.overlap[l] >= 0.0) {
        b.touching[l] = 1.0;
        const double reach = jkr::reach(b.reach_i[l], b.ri[l], b.reach_j[l], Wall ? 0.0 : b.rj[l]);
        b.delta_max[l] =
            b.gamma[l] > 0.0 ? jkr::hold_overlap(b.r_eff[l], b.e_star[l], b.gamma[l], reach) : 0.0;
      }
#pragma omp simd
    for (int l = 0; l < nl; ++l)
      b.active[l] = b.touching[l] * jkr::holds(b.gamma[l], b.overlap[l], b.delta_max[l]);
  } else {
#pragma omp simd
    for (int l = 0; l < nl; ++l) b.active[l] = b.overlap[l] > 0.0 ? 1.0 : 0.0;
  }
}

// One lane's 3-vector of a block's rows, and back (the law's functions take lane::V3).
inline lane::V3<double> lane3(const double (&src)[3][k_block_lanes], int l) {
  return {src[0][l], src[1][l], src[2][l]};
}
inline void put3(double (&dst)[3][k_block_lanes], int l, const lane::V3<double>& v) {
  dst[0][l] = v.x;
  dst[1][l] = v.y;
  dst[2][l] = v.z;
}

// Evaluate the block's contacts; lanes not active compute values nobody reads.
template <NormalModel NM, RollingModel RM, bool Wall = false>
void evaluate_pair_block(PairBlock& b, double dt) {
  constexpr int nl = k_block_lanes;  // every lane (pad_block() fills a partial block)
  // Geometry and kinematics (pair_forces' ContactGeometry; for walls wall_forces_impl()'s).
  if constexpr (Wall) {
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      b.lever_i[l] = clamp0(b.dist[l]);
      b.lever_j[l] = 0.0;
      b.m_eff[l] = b.mass_i[l];
      if constexpr (NM == NormalModel::linear_cohesion)
        b.load[l] = linear_cohesion::wall_lens_sq(b.ri[l], b.dist[l]);  // area_sq
    }
  } else {
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      const double inv_dist = 1.0 / b.dist[l];
      const double nx = b.dx[l] * inv_dist, ny = b.dy[l] * inv_dist, nz = b.dz[l] * inv_dist;
      b.nx[l] = nx;
      b.ny[l] = ny;
      b.nz[l] = nz;
      const double ov = b.overlap[l];
      const double li = clamp0(b.ri[l] - 0.5 * ov), lj = clamp0(b.rj[l] - 0.5 * ov);
      b.lever_i[l] = li;
      b.lever_j[l] = lj;
      const double inv_m = b.inv_m_i[l] + b.inv_m_j[l];
      b.m_eff[l] = LawCoef::quot(1.0, inv_m);  // inf for two kinematic particles: replaced below
      if constexpr (NM == NormalModel::linear_cohesion)  // area_sq until the normal part
        b.load[l] = linear_cohesion::lens_sq(b.d2[l], inv_dist, b.ri[l], b.rj[l]);
    }
    // Two kinematic particles: the mass mean (rare, so one by one).
    for (int l = 0; l < nl; ++l)
      if (!(b.inv_m_i[l] + b.inv_m_j[l] > 0.0))
        b.m_eff[l] = b.mass_i[l] * b.mass_j[l] / (b.mass_i[l] + b.mass_j[l]);
  }
  // Normal part: contact radius, elastic/cohesive force, friction load.
  if constexpr (NM == NormalModel::jkr) {
    // x = sqrt(a) from x^4 - cR x - R delta = 0 by jkr::root_halley from the last root, lane by
    // lane; state 0 iterating, 1 converged, 2 closed form needed. Hertz lanes (gamma 0) are done.
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      // Lanes off or without cohesion start done (1); as 0/1 arithmetic.
      const double seeded = b.root[l] > 0.0 ? 0.0 : 2.0;
      const double coh = b.gamma[l] > 0.0 ? 1.0 : 0.0;
      const double on = b.active[l];
      b.state[l] = on * (coh * seeded + (1.0 - coh)) + (1.0 - on);
    }
    for (int it = 0; it < jkr::k_halley_max; ++it) {
      // Lanes still iterating, counted in integers (a floating-point sum over the lanes would be
      // added one lane after the other: its order is kept).
      int pending = 0;
#pragma omp simd reduction(+ : pending)
      for (int l = 0; l < nl; ++l) {
        const double cr = b.jkr_c[l] * b.r_eff[l], rd = b.r_eff[l] * b.overlap[l];
        const double x = b.root[l];
        const jkr::HalleyStep<double> hs = jkr::halley_step(x, cr, rd);
        // The lane's next state as arithmetic on 0/1 flags (exact; the compiler does not
        // vectorise the same logic written as nested selects): iterating and the step valid:
        // converged or not; iterating and not valid: closed form; otherwise unchanged.
        const double s0 = b.state[l];
        const double ok = hs.valid ? 1.0 : 0.0;
        const double live = s0 == 0.0 ? 1.0 : 0.0;
        const double conv = hs.done ? 1.0 : 0.0;
        b.root[l] = live * ok > 0.0 ? hs.x : x;
        const double now = ok * conv + (1.0 - ok) * 2.0;
        const double st = live * now + (1.0 - live) * s0;
        b.state[l] = st;
        pending += st == 0.0 ? 1 : 0;
      }
      if (pending == 0) break;
    }
    for (int l = 0; l < nl; ++l)
      if (b.active[l] > 0.0 && b.gamma[l] > 0.0 && (b.state[l] != 1.0 || b.root[l] == 0.0))
        b.root[l] = jkr::root_closed_form(b.jkr_c[l] * b.r_eff[l], b.r_eff[l] * b.overlap[l]);
    // Lanes without cohesion take the Hertz radius (and c = 0: Hertz's force); a block of
    // cohesive pairs (the usual one) skips its square root.
    bool any_hertz = false;
    for (int l = 0; l < nl; ++l) any_hertz |= !(b.gamma[l] > 0.0);
    if (any_hertz) {
#pragma omp simd
      for (int l = 0; l < nl; ++l) {
        const double x = b.root[l];
        const double a_hz = hertz::radius(b.r_eff[l], b.overlap[l]);
        b.radius[l] = b.gamma[l] > 0.0 ? x * x : a_hz;
      }
    } else {
#pragma omp simd
      for (int l = 0; l < nl; ++l) b.radius[l] = b.root[l] * b.root[l];
    }
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      // The stored root is a float, as in the scalar law; the force uses the double.
      const jkr::Normal<double> jn =
          jkr::normal(b.e_star[l], b.jkr_c[l], b.root[l], b.radius[l], b.overlap[l], b.r_eff[l],
                      b.fric_po[l], RM != RollingModel::none ? b.roll_mode[l] : 0.0, b.stiff_ov[l]);
      b.fnorm[l] = jn.force;
      b.load[l] = jn.load;
      if constexpr (RM != RollingModel::none) b.rload[l] = jn.roll;
      b.radius[l] = jn.radius;
    }
  } else {
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      const double d = b.overlap[l], r = b.r_eff[l];
      const double a = hertz::radius(r, d);
      b.radius[l] = a;
      if constexpr (NM == NormalModel::hysteretic_spring) {
        double dmax = b.delta_max[l];
        const double f = hysteretic::force(r, b.yield[l], b.restitution[l], d, dmax);
        b.delta_max[l] = dmax;
        b.fnorm[l] = f;
        b.load[l] = f;
      } else {
        const double hz = hertz::force(b.e_star[l], a, d);
        double f = hz;
        if constexpr (NM == NormalModel::linear_cohesion)
          f -= linear_cohesion::attraction(b.cohesion[l], b.load[l]);  // load holds area_sq here
        b.fnorm[l] = f;
        b.load[l] = hz;
      }
    }
  }
  // Dashpots, tangential spring with Coulomb limit, torques, rolling resistance (contact_law), in
  // passes short enough that the out-of-order core overlaps the square roots and divisions of
  // the block's vectors (one pass in all waited on each chain in turn).
#pragma omp simd
  for (int l = 0; l < nl; ++l) {
    using V = lane::V3<double>;
    const V n{b.nx[l], b.ny[l], b.nz[l]};
    const double li = b.lever_i[l];
    const V vi = lane3(b.vi, l), wi = lane3(b.wi, l);
    const V pvi = lane3(b.pvi, l);
    const V pwi = lane3(b.pwi, l);
    const V vj = lane3(b.vj, l);
    V vc, vd;
    if constexpr (Wall) {
      // The wall's surface velocity is in vj; the dashpots' velocity from i's predicted one.
      vc = lane::wall_slip(vi, wi, li, n, vj);
      vd = lane::wall_slip(pvi, pwi, li, n, vj);
    } else {
      const double lj = b.lever_j[l];
      const V wj = lane3(b.wj, l);
      const V pvj = lane3(b.pvj, l);
      const V pwj = lane3(b.pwj, l);
      vc = lane::slip(vi, wi, li, vj, wj, lj, n);
      // The same from velocities predicted at the force's time (dashpots).
      vd = lane::slip(pvi, pwi, li, pvj, pwj, lj, n);
    }
    const V vt = lane::tangential(vc, n);
    const double vn_d = lane::dot(vd, n);
    const lane::V3<double> vtd = lane::tangential(vd, n);

    double fn = b.fnorm[l];
    // Rolling resistance sees the load (JKR: set with the normal part above).
    if constexpr (NM != NormalModel::jkr && RM != RollingModel::none) b.rload[l] = b.load[l];
    const double root_sn_m = dashpot::root_sn_m<LawCoef>(b.e_star[l], b.radius[l], b.m_eff[l]);
    if constexpr (NM != NormalModel::hysteretic_spring)
      fn = dashpot::normal(fn, b.damp_n[l], root_sn_m, vn_d);

    const lane::V3<double> xi = mindlin::displacement(lane3(b.shear, l), n, vt, dt);
    put3(b.xi, l, xi);
    put3(b.vtd, l, vtd);
    b.fnorm[l] = fn;
    b.rsm[l] = root_sn_m;
  }
#pragma omp simd
  for (int l = 0; l < nl; ++l) {
    const lane::V3<double> n{b.nx[l], b.ny[l], b.nz[l]};
    const double fn = b.fnorm[l];
    const mindlin::Tangential<double> t =
        mindlin::force<LawCoef>(lane3(b.xi, l), lane3(b.vtd, l), b.g_star[l], b.radius[l],
                                b.damp_t_n[l], b.rsm[l], b.mu_s[l], b.load[l]);
    put3(b.shear, l, t.shear);
    const lane::V3<double> f = n * fn + t.force;
    put3(b.force, l, f);
    b.normal_force[l] = fn;
    const mindlin::Torques<double> tq = mindlin::torques(n, t.force, b.lever_i[l], b.lever_j[l]);
    put3(b.torque_i, l, tq.i);
    put3(b.torque_j, l, tq.j);
  }
  if constexpr (RM == RollingModel::constant_torque) {
    // The limits only, for i and (a particle) j; the kick applies them (physics/rolling.hpp).
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      b.roll_i[l] = constant_torque::limit(b.mu_r[l], b.rload[l], b.lever_i[l]);
      b.roll_j[l] =
          b.in_j[l] > 0.0 ? constant_torque::limit(b.mu_r[l], b.rload[l], b.lever_j[l]) : 0.0;
    }
  } else if constexpr (RM != RollingModel::none) {
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      const lane::V3<double> n{b.nx[l], b.ny[l], b.nz[l]};
      const lane::V3<double> wi = lane3(b.wi, l);
      const lane::V3<double> wj = lane3(b.wj, l);
      lane::V3<double> ti = lane3(b.torque_i, l);
      lane::V3<double> tj = lane3(b.torque_j, l);
      if constexpr (RM == RollingModel::rvd) {
        rvd::apply(wi, wj, n, b.mu_r[l], b.rload[l], b.r_eff[l], b.in_i[l], b.in_j[l], dt, ti, tj);
      } else if constexpr (RM == RollingModel::epsd) {
        lane::V3<double> m = lane3(b.roll, l);
        epsd::apply(wi, wj, n, b.e_star[l], b.radius[l], b.mu_r[l], b.rload[l], b.r_eff[l],
                    b.rolling_damping[l], b.m_eff[l], b.lever_i[l], b.lever_j[l], b.in_i[l],
                    b.in_j[l], dt, m, ti, tj);
        put3(b.roll, l, m);
      }
      put3(b.torque_i, l, ti);
      put3(b.torque_j, l, tj);
    }
  }
}

inline Vec3 get3(const double (&src)[3][k_block_lanes], int l) {
  return {src[0][l], src[1][l], src[2][l]};
}

// An active lane's contact memory back into its history and rolling spring (`roll`: the list's
// roll array, EPSD only; pairs and walls alike).
template <NormalModel NM, RollingModel RM>
inline void store_memory(ContactHistory& h, Vec3* roll, const PairBlock& b, int l) {
  h.flags = ContactHistory::k_touching;
  h.shear = get3(b.shear, l);
  if constexpr (RM == RollingModel::epsd) roll[b.pair[l]] = get3(b.roll, l);
  if constexpr (NM == NormalModel::hysteretic_spring || NM == NormalModel::jkr)
    h.delta_max = b.delta_max[l];
  if constexpr (NM == NormalModel::jkr) h.root = static_cast<float>(b.root[l]);
}

// Software prefetch of the pair loop's leading edge. A particle's data is first needed when it
// is the partner j of a row i about a cell layer before its own row (rows ascend in j, and the
// particles are sorted by cell), then again as i from the cache. At 1e5 particles and more
// those first loads come from memory, spread over a dozen streams (the neighbour cells' runs of
// eight arrays) that the hardware prefetchers do not follow. The rows' largest partner index
// advances with the rows, so the data of every particle up to it plus k_ahead is asked for
// once, in order: two particles per step (a Vec3 array's line holds 2.7, a BodyRecord's 2).
// Prefetches change no result. (Settled bed, 4e5 pellets: pair phase -12 %, step -9 %; 16, 64
// and 256 particles ahead alike; neutral at 1e4, where everything is in cache.)
class PartnerPrefetch {
 public:
  PartnerPrefetch(const Particles& p, const Vec3* force, const Vec3* torque,
                  const BodyRecord* bodies)
      : n_(static_cast<std::uint32_t>(p.size())),
        vec3_{p.pos.data(),        p.vel.data(), p.omega.data(), p.vel_pred.data(),
              p.omega_pred.data(), force,        torque},
        bodies_(bodies) {}

  // Everything up to partner index jmax + k_ahead asked for (jmax: the largest partner of rows
  // from row i on).
  void to(std::uint32_t jmax, std::uint32_t i) {
    std::uint32_t target = std::min(n_, jmax + k_ahead);
    if (next_ + k_skip < jmax) {
      if (next_ < i) {
        next_ = jmax;  // the rows have passed the edge (a new chunk): no burst behind them
      } else {
        // Far past an edge that is still ahead of the rows: most often a partner across a
        // periodic axis, not a new edge. Along the fastest axis of the cell order the first
        // cell of a row of cells lists the last cell of its row and of the rows after it, a
        // row's worth of particles past the edge (1.8 m screen slice: ~200; 0.3 m: ~35,
        // within k_skip). Jumping there, as this did before, left the particles in between
        // unasked for, on every row of cells. The edge moves on by k_catch instead; a real
        // jump in the order is caught up in a few calls.
        target = std::min(n_, next_ + k_catch);
      }
    }
    for (; next_ < target; next_ += 2) {
      for (const Vec3* a : vec3_) __builtin_prefetch(a + next_, 0, 3);
      if (bodies_ != nullptr) __builtin_prefetch(bodies_ + next_, 0, 3);
    }
  }

  // The eight partners j[0..7] asked for once more, each: what the scan and gather_side() read
  // of them (position, velocities, BodyRecord), not the force and torque the flush adds to.
  __attribute__((always_inline)) void partners(const std::uint32_t* j) const {
    for (int l = 0; l < 8; ++l) {
      for (int a = 0; a < k_read; ++a) __builtin_prefetch(vec3_[a] + j[l], 0, 3);
      if (bodies_ != nullptr) __builtin_prefetch(bodies_ + j[l], 0, 3);
    }
  }

 private:
  static constexpr std::uint32_t k_ahead = 64, k_skip = 64, k_catch = 16;
  static constexpr int k_read = 5;  // vec3_'s arrays read of a partner (then force, torque)
  std::uint32_t n_, next_ = 0;
  const Vec3* vec3_[7];
  const BodyRecord* bodies_;
};

// Software prefetch of the pair list's own arrays, which the pair loop reads in order: the
// partners, the rows' particles, the memory flags, the histories and (EPSD) the rolling springs.
// They are sequential streams, but at large N the loop and the first pass it carries read some
// twenty streams at once, more than the hardware prefetchers follow: without this each new line
// of these arrays came from memory when the loop reached it (settled bed, 4e5 pellets, 1
// thread: step x1.13 with it, same bits; 1e4 x1.01). at(k), called once per 8 pairs, asks for
// pairs k + k_ahead .. + 7: a line of partners, rows and flags (most of them already asked for)
// and the five lines of their 8 x 40-byte histories (three of 8 x 24-byte springs). Prefetches
// change no result. (Inlined: as a call it gave none of the gain, the vector scan's registers
// being saved around it.)
class PairListPrefetch {
 public:
  explicit PairListPrefetch(const PairList& pl)
      : last_(static_cast<std::uint32_t>(pl.j.size() -
                                         std::min(pl.j.size(), std::size_t{k_ahead + 8}))),
        j_(pl.j.data()),
        row_(pl.row.size() == pl.j.size() ? pl.row.data() : nullptr),
        held_(pl.held.data()),
        hist_(pl.history.data()),
        roll_(pl.roll.size() == pl.j.size() ? pl.roll.data() : nullptr) {}

  __attribute__((always_inline)) void at(std::uint32_t k) const {
    if (k >= last_) return;  // (nothing past the arrays)
    const std::uint32_t a = k + k_ahead;
    __builtin_prefetch(j_ + a, 0, 3);
    if (row_ != nullptr) __builtin_prefetch(row_ + a, 0, 3);
    __builtin_prefetch(held_ + a, 0, 3);
    const char* h = reinterpret_cast<const char*>(hist_ + a);
    for (int q = 0; q < 5; ++q) __builtin_prefetch(h + 64 * q, 1, 3);
    if (roll_ != nullptr) {
      const char* r = reinterpret_cast<const char*>(roll_ + a);
      for (int q = 0; q < 3; ++q) __builtin_prefetch(r + 64 * q, 1, 3);
    }
  }

 private:
  static constexpr std::uint32_t k_ahead = 256;  // pairs
  std::uint32_t last_;  // from this k on, pairs k + k_ahead .. + 7 run past the list: none
  const std::uint32_t* j_;
  const std::uint32_t* row_;
  const Held* held_;
  const ContactHistory* hist_;
  const Vec3* roll_;
};

// Pairs not apart gathered into blocks, the law vectorised over each block; chunk by chunk, each
// block's results added to the particles in pair order (core/state.hpp, PairList).
template <NormalModel NM, RollingModel RM>
void pair_forces_block(const Model& m, State& s, std::vector<ContactResult>* out, RowsDone* done) {
  Particles& p = s.p;
  PairList& pl = s.pairs;
  const auto n = static_cast<std::uint32_t>(p.size());
  const double dt = m.dt;
  const auto nmat = static_cast<std::uint32_t>(m.nmat());
  const long nchunk = (n + pl.chunk - 1) / pl.chunk;
  Vec3* force = p.force.data();
  Vec3* torque = p.torque.data();
  double* roll_load = p.roll_load.data();
  // Collected or lost particles stay flagged until the next rebuild; most steps have none.
  const bool any_removed = s.removed_pending > 0;
  const BodyRecord* bodies = bodies_in_use(s);
  Held* const held = pl.held.data();  // (PairList::held, read by the scan)
#pragma omp parallel if (n > k_parallel_min)
  {
    PairBlock b;
    PartnerPrefetch ahead(p, force, torque, bodies);
    const PairListPrefetch list_ahead(pl);
    std::uint32_t end = 0;  // one past the chunk's last particle
    auto flush = [&] {
      pad_block<false>(b);
      gather_block<NM, RM>(b, p, bodies, m.pairs.data(), pl.history.data(), pl.roll.data());
      evaluate_pair_block<NM, RM>(b, dt);
      for (int l = 0; l < b.count; ++l) {
        const std::uint32_t k = b.pair[l];
        ContactHistory& h = pl.history[k];
        if (b.active[l] == 0.0) {
          clear_pair(pl, b.i[l], b.j[l], k, end, out);
          continue;
        }
        const Vec3 f = get3(b.force, l), ti = get3(b.torque_i, l), tj = get3(b.torque_j, l);
        if constexpr (RM == RollingModel::constant_torque) {
          if (out)
            (*out)[k] = ContactResult{f, ti, tj, b.normal_force[l], b.roll_i[l], b.roll_j[l]};
          add_pair(force, torque, roll_load, pl, b.i[l], b.j[l], k, end, f, ti, tj, b.roll_i[l],
                   b.roll_j[l]);
        } else {
          if (out) (*out)[k] = ContactResult{f, ti, tj, b.normal_force[l]};
          add_pair(force, torque, pl, b.i[l], b.j[l], k, end, f, ti, tj);
        }
        store_memory<NM, RM>(h, pl.roll.data(), b, l);
        held[k] = Held::yes;
      }
      b.count = 0;
    };
    // The rows of particles i0..i1 - 1; the minimum image along the periodic axes in `k_mask`
    // only (the same operations as apart() and Model::min_image).
    const Vec3 len{m.period(0), m.period(1), m.period(2)};
    // Everything the loop reads through local pointers and the lane count in a local: flush()
    // is a call, after which the compiler would otherwise reload them from memory.
    const Vec3* pos = p.pos.data();
    const double* radius = p.radius.data();
    const std::uint16_t* material = p.material.data();
    const std::uint8_t* pflags = p.flags.data();
    const std::uint32_t* row_begin = pl.begin.data();
    const std::uint32_t* partner = pl.j.data();
    auto rows = [&](auto mask_c, std::uint32_t i0, std::uint32_t i1) {
      constexpr int k_mask = decltype(mask_c)::value;
      auto wrap = [](double d, double l) {
        return d > 0.5 * l ? d - l : (d < -0.5 * l ? d + l : d);
      };
      int count = b.count;
      for (std::uint32_t i = i0; i < i1; ++i) {
        const std::uint32_t row = material[i] * nmat;
        const double xix = pos[i].x, xiy = pos[i].y, xiz = pos[i].z;
        const double ri = radius[i];
        const std::uint32_t k1 = row_begin[i + 1];
        if (k1 > row_begin[i]) ahead.to(partner[k1 - 1], i);  // the row's largest partner
        for (std::uint32_t k = row_begin[i]; k < k1; ++k) {
          if ((k & 7u) == 0) list_ahead.at(k);
          const std::uint32_t j = partner[k];
          double dx = xix - pos[j].x, dy = xiy - pos[j].y, dz = xiz - pos[j].z;
          if constexpr ((k_mask & 1) != 0) dx = wrap(dx, len.x);
          if constexpr ((k_mask & 2) != 0) dy = wrap(dy, len.y);
          if constexpr ((k_mask & 4) != 0) dz = wrap(dz, len.z);
          const double d2 = dx * dx + dy * dy + dz * dz;
          const double reach = ri + radius[j];
          // Written to the next lane whether or not it is kept: the lane counts only when the
          // pair is not apart (without a branch, which ~1 pair in 5 would mispredict).
          const int l = count;
          b.pair[l] = k;
          b.i[l] = i;
          b.j[l] = j;
          b.param[l] = row + material[j];
          b.dx[l] = dx;
          b.dy[l] = dy;
          b.dz[l] = dz;
          b.d2[l] = d2;
          bool keep = (held[k] != Held::no) | !(d2 > reach * reach * (1.0 + 1e-14));
          if (any_removed && keep && ((pflags[i] | pflags[j]) & k_removed)) {
            clear_pair(pl, i, j, k, end, out);
            keep = false;
          }
          count += keep ? 1 : 0;
          if (count == k_block_lanes) {
            b.count = count;
            flush();
            count = 0;
          }
        }
      }
      b.count = count;
    };
#if PDEM_PAIR_AVX512
    // The same rows eight candidates at a time (AVX-512): the pair's particles from the pair
    // list's row and partner arrays, positions and radii gathered, the memory flags loaded
    // (PairList::held), the same operations as rows() lane by lane, and the pairs kept compressed
    // onto the block's next lanes in candidate order: the block gets the same lanes in the same
    // order. On steps with removed particles (collected or lost since the rebuild) the kept lanes
    // are checked one by one, and the pairs of a removed particle cleared, as rows() does. (A stage
    // of 4 or 16 blocks between the scan and the law, to overlap the scan's gathers, made the scan
    // 15-25 % faster and the law's loads as much slower: not kept.)
    const std::uint32_t* row_of = pl.row.data();
    // The partners k_near candidates ahead, from L2 into L1 (below), from k_near_min particles
    // on: with fewer, a plane of cells fits in L1 anyway (0.3 m slice, 1e4 bed). near_end: the
    // pair list's end, or 0 for none.
    constexpr std::uint32_t k_near_min = 32768;
    const auto near_end = n >= k_near_min ? static_cast<std::uint32_t>(pl.j.size()) : 0u;
    constexpr std::uint32_t k_near = 16;
    const bool vector_scan =
        pl.row.size() == pl.j.size() && 4 * static_cast<std::uint64_t>(n) < (1ull << 31);
    // The radii from the BodyRecords where there are some (index 4 i, scale 8: 32 bytes a
    // record), which PartnerPrefetch already asks for at the leading edge; the radius array is
    // one more stream that nothing prefetches (perf, 4e5 bed: the radius gathers were the scan's
    // largest stall, +2.8 ns a particle-step against 1e4).
    const double* scan_radius = bodies != nullptr ? &bodies[0].radius : radius;
    // Where every particle has the same material (State::bodies_material): its pair-table
    // entry, else -1. The materials of the lanes' partners are one more array that nothing
    // prefetches (perf, 1 thread: 0.6 ns a particle-step at 0.3 m, 1.7 at 1.8 m).
    const long one_param = bodies != nullptr && s.bodies_material >= 0
                               ? static_cast<long>(s.bodies_material) * (nmat + 1)
                               : -1;
    const int radius_shift = bodies != nullptr ? 2 : 0;
    static_assert(sizeof(BodyRecord) == 4 * sizeof(double));
    auto scan = [&](auto mask_c, std::uint32_t i0, std::uint32_t i1) {
      constexpr int k_mask = decltype(mask_c)::value;
      const double* px = &pos[0].x;
      const __m512d zero = _mm512_setzero_pd();
      const __m512d tol = _mm512_set1_pd(1.0 + 1e-14);
      const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
      // d > l/2 ? d - l : (d < -l/2 ? d + l : d), as rows()' wrap().
      auto wrap = [&](__m512d d, double l) {
        const __m512d lv = _mm512_set1_pd(l);
        const __mmask8 hi = _mm512_cmp_pd_mask(d, _mm512_set1_pd(0.5 * l), _CMP_GT_OQ);
        const __mmask8 lo = _mm512_cmp_pd_mask(d, _mm512_set1_pd(-0.5 * l), _CMP_LT_OQ);
        const __m512d up = _mm512_mask_add_pd(d, lo, d, lv);
        return _mm512_mask_sub_pd(up, hi, d, lv);
      };
      // The pair-table entries of the block's first `lanes` lanes (rows() sets them as it goes).
      auto set_params = [&](int lanes) {
        if (one_param >= 0) {
          for (int l = 0; l < lanes; ++l) b.param[l] = static_cast<std::uint32_t>(one_param);
          return;
        }
        for (int l = 0; l < lanes; ++l) b.param[l] = material[b.i[l]] * nmat + material[b.j[l]];
      };
      int count = b.count;
      const std::uint32_t k_end = row_begin[i1];
      for (std::uint32_t k = row_begin[i0]; k < k_end; k += 8) {
        const std::uint32_t left = k_end - k;
        const __mmask8 live = left >= 8 ? __mmask8(0xff) : __mmask8((1u << left) - 1u);
        const __m256i kv = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), iota);
        const __m256i jv = _mm256_maskz_loadu_epi32(live, partner + k);
        list_ahead.at(k);
        // The leading edge (PartnerPrefetch) brings a particle in about one plane of cells
        // before its rows; where a plane holds more particles than L1 does (the 1.8 m screen
        // slice: ~650, 130 kB of their arrays) the partners' loads then wait on L2. So the
        // partners of the candidates k_near ahead are asked for once more, each: their
        // position and BodyRecord for this scan, their velocities for gather_side(). (Screen
        // slice, 1 thread: 1.8 m x0.91-0.94, 0.3 m x1.00; adding force and torque: 0.3 m
        // x0.98.)
        if (k + k_near + 8 <= near_end) ahead.partners(partner + k + k_near);
        {  // the partners' leading edge, ahead of the loads (PartnerPrefetch)
          __m256i mx = _mm256_max_epu32(jv, _mm256_permute2x128_si256(jv, jv, 1));
          mx = _mm256_max_epu32(mx, _mm256_shuffle_epi32(mx, 0x4E));
          mx = _mm256_max_epu32(mx, _mm256_shuffle_epi32(mx, 0xB1));
          ahead.to(static_cast<std::uint32_t>(_mm256_cvtsi256_si32(mx)), row_of[k]);
        }
        const __m256i iv = _mm256_maskz_loadu_epi32(live, row_of + k);
        const __m256i j3 = _mm256_add_epi32(jv, _mm256_add_epi32(jv, jv));
        const __m256i i3 = _mm256_add_epi32(iv, _mm256_add_epi32(iv, iv));
        __m512d dx = _mm512_sub_pd(_mm512_mask_i32gather_pd(zero, live, i3, px, 8),
                                   _mm512_mask_i32gather_pd(zero, live, j3, px, 8));
        __m512d dy = _mm512_sub_pd(_mm512_mask_i32gather_pd(zero, live, i3, px + 1, 8),
                                   _mm512_mask_i32gather_pd(zero, live, j3, px + 1, 8));
        __m512d dz = _mm512_sub_pd(_mm512_mask_i32gather_pd(zero, live, i3, px + 2, 8),
                                   _mm512_mask_i32gather_pd(zero, live, j3, px + 2, 8));
        if constexpr ((k_mask & 1) != 0) dx = wrap(dx, len.x);
        if constexpr ((k_mask & 2) != 0) dy = wrap(dy, len.y);
        if constexpr ((k_mask & 4) != 0) dz = wrap(dz, len.z);
        const __m512d d2 = _mm512_add_pd(
            _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
        const __m256i ir = _mm256_slli_epi32(iv, radius_shift);
        const __m256i jr = _mm256_slli_epi32(jv, radius_shift);
        const __m512d reach =
            _mm512_add_pd(_mm512_mask_i32gather_pd(zero, live, ir, scan_radius, 8),
                          _mm512_mask_i32gather_pd(zero, live, jr, scan_radius, 8));
        const __mmask8 far =
            _mm512_cmp_pd_mask(d2, _mm512_mul_pd(_mm512_mul_pd(reach, reach), tol), _CMP_GT_OQ);
        const __m128i fl = _mm_maskz_loadu_epi8(live, reinterpret_cast<const char*>(held + k));
        const auto memory = static_cast<__mmask8>(_mm_test_epi8_mask(fl, fl));
        __mmask8 keep = live & (memory | static_cast<__mmask8>(~far));
        if (any_removed) {
          // The kept lanes with a removed particle, cleared in candidate order. With
          // BodyRecords a removed particle's radius is NaN there (State::bodies), so is the
          // reach of each of its pairs: one compare finds them. (The flags of both particles,
          // lane by lane, which is what is left without them, cost 1.5 ns a particle-step on
          // the 1.8 m screen slice, where some particle leaves nearly every step, against 0.2
          // at 0.3 m.) A lane cleared that had no memory changes nothing: its history and
          // deferred slot are zero already.
          alignas(32) std::uint32_t li[8], lj[8];
          _mm256_store_si256(reinterpret_cast<__m256i*>(li), iv);
          _mm256_store_si256(reinterpret_cast<__m256i*>(lj), jv);
          __mmask8 gone = 0;
          if (bodies != nullptr) {
            gone = keep & _mm512_cmp_pd_mask(reach, reach, _CMP_UNORD_Q);
          } else {
            for (unsigned rest = keep; rest != 0; rest &= rest - 1) {
              const int l = __builtin_ctz(rest);
              if ((pflags[li[l]] | pflags[lj[l]]) & k_removed)
                gone = static_cast<__mmask8>(gone | (1u << l));
            }
          }
          for (unsigned rest = gone; rest != 0; rest &= rest - 1) {
            const int l = __builtin_ctz(rest);
            clear_pair(pl, li[l], lj[l], k + static_cast<std::uint32_t>(l), end, out);
          }
          keep = static_cast<__mmask8>(keep & ~gone);
        }
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.pair + count),
                            _mm256_maskz_compress_epi32(keep, kv));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.i + count),
                            _mm256_maskz_compress_epi32(keep, iv));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.j + count),
                            _mm256_maskz_compress_epi32(keep, jv));
        _mm512_storeu_pd(b.dx + count, _mm512_maskz_compress_pd(keep, dx));
        _mm512_storeu_pd(b.dy + count, _mm512_maskz_compress_pd(keep, dy));
        _mm512_storeu_pd(b.dz + count, _mm512_maskz_compress_pd(keep, dz));
        _mm512_storeu_pd(b.d2 + count, _mm512_maskz_compress_pd(keep, d2));
        count += __builtin_popcount(keep);
        if (count >= k_block_lanes) {
          set_params(k_block_lanes);
          b.count = k_block_lanes;
          flush();
          // The lanes past the block start the next one.
          count -= k_block_lanes;
          _mm256_storeu_si256(
              reinterpret_cast<__m256i*>(b.pair),
              _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.pair + k_block_lanes)));
          _mm256_storeu_si256(
              reinterpret_cast<__m256i*>(b.i),
              _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.i + k_block_lanes)));
          _mm256_storeu_si256(
              reinterpret_cast<__m256i*>(b.j),
              _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.j + k_block_lanes)));
          _mm512_storeu_pd(b.dx, _mm512_loadu_pd(b.dx + k_block_lanes));
          _mm512_storeu_pd(b.dy, _mm512_loadu_pd(b.dy + k_block_lanes));
          _mm512_storeu_pd(b.dz, _mm512_loadu_pd(b.dz + k_block_lanes));
          _mm512_storeu_pd(b.d2, _mm512_loadu_pd(b.d2 + k_block_lanes));
        }
      }
      set_params(count);
      b.count = count;
    };
#endif
    const int mask = (m.periodic[0] ? 1 : 0) | (m.periodic[1] ? 2 : 0) | (m.periodic[2] ? 4 : 0);
    // This thread's chunks (thread_share(): the same particles as in the other phases).
    const int thread = omp_get_thread_num();
    const ParticleShare share = thread_share(s, thread, omp_get_num_threads());
    if (done != nullptr) done->begin(thread, omp_get_num_threads());
    // With `done`: windows of rows, each flushed and reported (the same pairs in the same order,
    // so the same sums; only the blocks are cut at the windows' ends).
    constexpr std::uint32_t k_window = 512;
    // (A share starts on a chunk's first particle, or past the listed ones when it has no
    // chunk: rounded up, none then.)
    const std::uint32_t c_first = (share.first + pl.chunk - 1) / pl.chunk;
    const auto c_last =
        static_cast<std::uint32_t>(std::min<long>(nchunk, (share.last + pl.chunk - 1) / pl.chunk));
    for (std::uint32_t c = c_first; c < c_last; ++c) {
      end = std::min(n, c * pl.chunk + pl.chunk);
      for (std::uint32_t i0 = c * pl.chunk; i0 < end;) {
        const std::uint32_t i1 = done != nullptr ? std::min(end, i0 + k_window) : end;
#if PDEM_PAIR_AVX512
        if (vector_scan) {
          switch (mask) {
            case 0:
              scan(std::integral_constant<int, 0>{}, i0, i1);
              break;
            case 1:
              scan(std::integral_constant<int, 1>{}, i0, i1);
              break;
            case 2:
              scan(std::integral_constant<int, 2>{}, i0, i1);
              break;
            case 3:
              scan(std::integral_constant<int, 3>{}, i0, i1);
              break;
            case 4:
              scan(std::integral_constant<int, 4>{}, i0, i1);
              break;
            case 5:
              scan(std::integral_constant<int, 5>{}, i0, i1);
              break;
            case 6:
              scan(std::integral_constant<int, 6>{}, i0, i1);
              break;
            default:
              scan(std::integral_constant<int, 7>{}, i0, i1);
              break;
          }
          if (b.count > 0) flush();
          if (done != nullptr) done->rows(thread, i0, i1);
          i0 = i1;
          continue;
        }
#endif
        switch (mask) {
          case 0:
            rows(std::integral_constant<int, 0>{}, i0, i1);
            break;
          case 1:
            rows(std::integral_constant<int, 1>{}, i0, i1);
            break;
          case 2:
            rows(std::integral_constant<int, 2>{}, i0, i1);
            break;
          case 3:
            rows(std::integral_constant<int, 3>{}, i0, i1);
            break;
          case 4:
            rows(std::integral_constant<int, 4>{}, i0, i1);
            break;
          case 5:
            rows(std::integral_constant<int, 5>{}, i0, i1);
            break;
          case 6:
            rows(std::integral_constant<int, 6>{}, i0, i1);
            break;
          default:
            rows(std::integral_constant<int, 7>{}, i0, i1);
            break;
        }
        if (b.count > 0) flush();
        if (done != nullptr) done->rows(thread, i0, i1);
        i0 = i1;
      }
    }
  }
}

void pair_forces_blocks(const Model& m, State& s, std::vector<ContactResult>* out, RowsDone* done) {
  with_contact_models(m.normal, m.rolling, [&]<NormalModel NM, RollingModel RM>() {
    pair_forces_block<NM, RM>(m, s, out, done);
  });
}

// One thread's non-mesh wall contacts in blocks, particle by particle: particle(i) adds lanes for
// i's touching (or JKR-held) analytic candidates in candidate order and clears the others'
// memory; a full block is evaluated and added to the particles, so each particle's contacts are
// added in candidate order, as wall_forces_impl() adds them. The block's other lanes change
// nothing in a lane's result: which particles share a block changes no bit.
template <NormalModel NM, RollingModel RM>
class WallBlocks {
 public:
  WallBlocks(const Model& m, State& s, double time)
      : m_(m),
        s_(s),
        time_(time),
        wl_(s.walls),
        mesh0_(m.mesh_first(0)),
        cyl0_(m.cyl0()),
        nmat_(static_cast<std::uint32_t>(m.nmat())),
        bodies_(bodies_in_use(s)),
        force_(s.p.force.data()),
        torque_(s.p.torque.data()),
        roll_load_(s.p.roll_load.data()),
        roll_spin_(s.p.roll_spin.data()),
        held_(s.walls.held.data()) {}

  // Particle i's analytic wall contacts added to its force and torque (set before: gravity).
  // (Inlined into the callers' loops: a call per particle cost the stage ~10 %.)
  __attribute__((always_inline)) void particle(std::uint32_t i) {
    const Particles& p = s_.p;
    WallList& wl = wl_;
    if (wl.begin[i] == wl.begin[i + 1]) return;
    // (From the BodyRecord where there is one: the pair loop has just read it, while nothing
    // else in the step reads the radius array.)
    const double ri = bodies_ != nullptr ? bodies_[i].radius : p.radius[i];
    const Vec3 x = p.pos[i];
    for (std::uint32_t k = wl.begin[i]; k < wl.begin[i + 1] && wl.elem[k] < mesh0_; ++k) {
      const std::uint32_t e = wl.elem[k];
      // The candidate's memory flag, not its history (a cache line each, most of them not
      // touching): the history is read when the candidate goes into a block or is cleared.
      const bool memory = held_[k] == Held::yes;
      const bool holds = k_holds_apart<NM> && memory;  // JKR: held below contact
      // Cleared when the candidate is apart (a history without flags is zero already).
      auto clear = [&] {
        if (memory) clear_memory(wl, k);
      };
      WallCommon common;
      WallHit hit;
      if (e >= cyl0_) {
        // Most candidates are rolls the particle is not touching: their distance only. The
        // rest take the whole hit here, inline (element_hit()'s for a cylinder), so the
        // compiler shares the distance's operations between the two.
        const CylinderWall& cw = m_.cylinders[e - cyl0_];
        if (!holds && clear_of_mantle(cw, x, ri)) {
          clear();
          continue;
        }
        common = cw.common;
        hit = hit_cylinder(cw, x, time_);
      } else {
        hit = element_hit(m_, e, x, time_, common);
      }
      if (ri - hit.dist < 0.0 && !holds) {
        clear();
        continue;
      }
      PairBlock& b = b_;
      const int l = b.count;
      b.pair[l] = k;
      b.i[l] = i;
      b.param[l] = p.material[i] * nmat_ + common.material;
      b.fric[l] = common.frictionless ? 1.0 : 0.0;
      b.nx[l] = hit.n.x;
      b.ny[l] = hit.n.y;
      b.nz[l] = hit.n.z;
      b.dist[l] = hit.dist;
      b.vj[0][l] = hit.velocity.x;
      b.vj[1][l] = hit.velocity.y;
      b.vj[2][l] = hit.velocity.z;
      b.wj[0][l] = hit.omega.x;
      b.wj[1][l] = hit.omega.y;
      b.wj[2][l] = hit.omega.z;
      if (++b.count == k_block_lanes) flush();
    }
  }

  // The lanes still waiting, evaluated.
  void finish() {
    if (b_.count > 0) flush();
  }

 private:
  void flush() {
    PairBlock& b = b_;
    pad_block<true>(b);
    gather_block<NM, RM, true>(b, s_.p, bodies_, m_.pairs.data(), wl_.history.data(),
                               wl_.roll.data());
    evaluate_pair_block<NM, RM, true>(b, m_.dt);
    for (int l = 0; l < b.count; ++l) {
      const std::uint32_t k = b.pair[l], i = b.i[l];
      ContactHistory& h = wl_.history[k];
      if (b.active[l] == 0.0) {
        clear_memory(wl_, k);
        continue;
      }
      force_[i] += get3(b.force, l);
      torque_[i] += get3(b.torque_i, l);
      if constexpr (RM == RollingModel::constant_torque) {
        roll_load_[i] += b.roll_i[l];
        roll_spin_[i] += get3(b.wj, l) * b.roll_i[l];
      }
      store_memory<NM, RM>(h, wl_.roll.data(), b, l);
      held_[k] = Held::yes;
    }
    b.count = 0;
  }

  const Model& m_;
  State& s_;
  double time_;  // of the particles' positions (a faceted cylinder's pose)
  WallList& wl_;
  const std::uint32_t mesh0_, cyl0_, nmat_;
  const BodyRecord* bodies_;
  Vec3* force_;
  Vec3* torque_;
  double* roll_load_;
  Vec3* roll_spin_;
  Held* held_;
  PairBlock b_;
};

// Gravity and the non-mesh wall contacts, in blocks: each particle's force starts at gravity and
// its contacts are added in candidate order (WallBlocks).
template <NormalModel NM, RollingModel RM>
void wall_forces_block(const Model& m, State& s) {
  Particles& p = s.p;
  const long n = static_cast<long>(p.size());
  Vec3* force = p.force.data();
  Vec3* torque = p.torque.data();
#pragma omp parallel if (n > k_parallel_min)
  {
    auto walls = std::make_unique<WallBlocks<NM, RM>>(m, s, s.time);  // (a PairBlock: 12 kB)
    // This thread's particles (thread_share(): the same as in the other phases).
    const ParticleShare share = thread_share(s, omp_get_thread_num(), omp_get_num_threads());
    const bool preset = s.forces_preset;  // (State: the drift pass set them already)
    for (std::uint32_t i = share.first; i < share.last; ++i) {
      if (!preset) {
        force[i] = (p.flags[i] & k_removed) ? Vec3{} : m.gravity * p.mass[i];
        torque[i] = Vec3{};
        if constexpr (RM == RollingModel::constant_torque) {  // (the only model that fills them)
          p.roll_load[i] = 0.0;
          p.roll_spin[i] = Vec3{};
        }
      }
      if (p.flags[i] & k_removed) continue;
      walls->particle(i);
    }
    walls->finish();
  }
}

void wall_forces_blocks(const Model& m, State& s) {
  with_contact_models(m.normal, m.rolling,
                      [&]<NormalModel NM, RollingModel RM>() { wall_forces_block<NM, RM>(m, s); });
}

// WallStream (core/pair_forces.hpp) over WallBlocks.
template <NormalModel NM, RollingModel RM>
class WallStreamBlocks final : public WallStream {
 public:
  WallStreamBlocks(const Model& m, State& s, double time) : walls_(m, s, time) {}
  void add(std::uint32_t i) override { walls_.particle(i); }
  void add_range(std::uint32_t first, std::uint32_t last, const bool* skip) override {
    for (std::uint32_t i = first; i < last; ++i)
      if (!skip[i - first]) walls_.particle(i);
  }
  void finish() override { walls_.finish(); }

 private:
  WallBlocks<NM, RM> walls_;
};

// This instruction set's entry points, for the dispatch in core/pair_forces.cpp.
struct BlockKernels {
  static void pairs(const Model& m, State& s, std::vector<ContactResult>* out, RowsDone* done) {
    pair_forces_blocks(m, s, out, done);
  }
  static void walls(const Model& m, State& s) { PDEM_PAIR_ISA::wall_forces_blocks(m, s); }
  static std::unique_ptr<WallStream> wall_stream(const Model& m, State& s, double time) {
    std::unique_ptr<WallStream> out;
    with_contact_models(m.normal, m.rolling, [&]<NormalModel NM, RollingModel RM>() {
      out = std::make_unique<WallStreamBlocks<NM, RM>>(m, s, time);
    });
    return out;
  }
};

}  // namespace pdem::PDEM_PAIR_ISA
