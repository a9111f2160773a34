// Particle-pair contacts evaluated in blocks of lanes, so that the compiler vectorises the contact
// law across contacts instead of waiting on each contact's chain of square roots and divisions.
//
// The block computes exactly what pair_geometry() + contact_law<NM, RM>() compute for one pair,
// operation for operation (no contraction into FMA: -ffp-contract=off), so its results are the
// same bits; tests/unit/pair_block_test.cpp checks that for every model combination. Branches
// become selects over values computed in every lane, with safe operands where a lane would divide
// by zero. The JKR root keeps the scalar law's Newton iteration lane by lane (a lane stops at the
// step where the scalar one stops); the rare lanes that need the closed form get it one by one.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/state.hpp"
#include "physics/contact_law.hpp"

namespace pdem {

inline constexpr int k_block_lanes = 32;

// One block: inputs gathered per lane, outputs written back by the caller.
struct PairBlock {
  int count = 0;
  std::uint32_t pair[k_block_lanes];  // index into the pair list
  // Geometry from the pair loop: centre distance vector (i - j), its length and the overlap.
  alignas(64) double dx[k_block_lanes], dy[k_block_lanes], dz[k_block_lanes];
  alignas(64) double d2[k_block_lanes], dist[k_block_lanes], overlap[k_block_lanes];
  // Both particles.
  alignas(64) double ri[k_block_lanes], rj[k_block_lanes];
  alignas(64) double mass_i[k_block_lanes], mass_j[k_block_lanes];
  alignas(64) double inv_m_i[k_block_lanes], inv_m_j[k_block_lanes];
  alignas(64) double in_i[k_block_lanes], in_j[k_block_lanes];          // moments of inertia
  alignas(64) double inv_in_i[k_block_lanes], inv_in_j[k_block_lanes];  // and their inverses
  alignas(64) double vi[3][k_block_lanes], vj[3][k_block_lanes];
  alignas(64) double wi[3][k_block_lanes], wj[3][k_block_lanes];
  alignas(64) double fi[3][k_block_lanes], fj[3][k_block_lanes];  // last force and torque
  alignas(64) double ti[3][k_block_lanes], tj[3][k_block_lanes];
  // Contact memory (in and out).
  alignas(64) double shear[3][k_block_lanes], roll[3][k_block_lanes];
  alignas(64) double delta_max[k_block_lanes], root[k_block_lanes];
  // Pair parameters.
  alignas(64) double e_star[k_block_lanes], g_star[k_block_lanes], mu_s[k_block_lanes];
  alignas(64) double mu_r[k_block_lanes], gamma[k_block_lanes], jkr_c[k_block_lanes];
  alignas(64) double damp_n[k_block_lanes], damp_t_n[k_block_lanes];
  alignas(64) double restitution[k_block_lanes], yield[k_block_lanes];
  alignas(64) double cohesion[k_block_lanes], rolling_damping[k_block_lanes];
  // Outputs.
  alignas(64) double force[3][k_block_lanes], torque_i[3][k_block_lanes];
  alignas(64) double torque_j[3][k_block_lanes], normal_force[k_block_lanes];
  // Scratch between the passes.
  alignas(64) double nx[k_block_lanes], ny[k_block_lanes], nz[k_block_lanes];
  alignas(64) double lever_i[k_block_lanes], lever_j[k_block_lanes], r_eff[k_block_lanes];
  alignas(64) double m_eff[k_block_lanes], radius[k_block_lanes], load[k_block_lanes];
  alignas(64) double fnorm[k_block_lanes], state[k_block_lanes];
};

namespace block_detail {
inline double clamp0(double v) {
  return v > 0.0 ? v : 0.0;
}
}  // namespace block_detail

// Evaluate the block's contacts: every lane is a pair in contact (the caller has already settled
// the pairs that are apart, breaking or removed, and marked a new JKR contact as touching with its
// break overlap in delta_max).
template <NormalModel NM, RollingModel RM>
void evaluate_pair_block(PairBlock& b, double dt, double hdt) {
  using namespace block_detail;
  const int nl = b.count;
  // Geometry and kinematics (pair_forces' ContactGeometry).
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
    b.r_eff[l] = b.ri[l] * b.rj[l] / (b.ri[l] + b.rj[l]);
    const double inv_m = b.inv_m_i[l] + b.inv_m_j[l];
    const double m_inv = 1.0 / inv_m;  // inf for two kinematic particles, then not used
    const double m_mean = b.mass_i[l] * b.mass_j[l] / (b.mass_i[l] + b.mass_j[l]);
    b.m_eff[l] = inv_m > 0.0 ? m_inv : m_mean;
    if constexpr (NM == NormalModel::linear_cohesion) {
      const double r_i = b.ri[l], r_j = b.rj[l];
      const double xl = (b.d2[l] + r_i * r_i - r_j * r_j) * (0.5 * inv_dist);
      b.load[l] = clamp0(r_i * r_i - xl * xl);  // area_sq until the normal part
    }
  }
  // Normal part: contact radius, elastic/cohesive force, friction load.
  if constexpr (NM == NormalModel::jkr) {
    // x = sqrt(a) from x^4 - cR x - R delta = 0 by jkr::root_newton from the last root, lane by
    // lane; state 0 iterating, 1 converged, 2 closed form needed. Hertz lanes (gamma 0) are done.
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      const double seeded = b.root[l] > 0.0 ? 0.0 : 2.0;
      b.state[l] = b.gamma[l] > 0.0 ? seeded : 1.0;
    }
    for (int it = 0; it < jkr::k_newton_max; ++it) {
      double pending = 0.0;
#pragma omp simd reduction(+ : pending)
      for (int l = 0; l < nl; ++l) {
        const double cr = b.jkr_c[l] * b.r_eff[l], rd = b.r_eff[l] * b.overlap[l];
        const double x = b.root[l];
        const double x2 = x * x;
        const double df = 4.0 * x2 * x - cr;
        const double dx = (x2 * x2 - cr * x - rd) / df;  // not used where df <= 0
        const double xn = x - dx;
        // The lane's next state as arithmetic on 0/1 flags (exact; the compiler does not
        // vectorise the same logic written as nested selects): iterating and df > 0: converged
        // or not; iterating and df <= 0: closed form; otherwise unchanged.
        const double s0 = b.state[l];
        const double ok = df > 0.0 ? 1.0 : 0.0;
        const double live = s0 == 0.0 ? 1.0 : 0.0;
        const double conv = std::fabs(dx) <= 1e-5 * xn ? 1.0 : 0.0;
        b.root[l] = live * ok > 0.0 ? xn : x;
        const double now = ok * conv + (1.0 - ok) * 2.0;
        const double st = live * now + (1.0 - live) * s0;
        b.state[l] = st;
        pending += st == 0.0 ? 1.0 : 0.0;
      }
      if (pending == 0.0) break;
    }
    for (int l = 0; l < nl; ++l)
      if (b.gamma[l] > 0.0 && (b.state[l] != 1.0 || b.root[l] == 0.0))
        b.root[l] = jkr::root_closed_form(b.jkr_c[l] * b.r_eff[l], b.r_eff[l] * b.overlap[l]);
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      const double e = b.e_star[l], r = b.r_eff[l];
      // The stored root is a float, as in the scalar law; the force uses the double.
      const double x = b.root[l];
      const double a_jkr = x * x;
      const double a_hz = std::sqrt(r * b.overlap[l]);
      const bool coh = b.gamma[l] > 0.0;
      const double a = coh ? a_jkr : a_hz;
      const double load = 4.0 * e * a * a * a / (3.0 * r);
      b.radius[l] = a;
      b.load[l] = load;
      // 4 sqrt(pi gamma E*) a^{3/2} = 2 c E* a x; a Hertz lane has c = 0, so no select is needed
      // (one here keeps the compiler from vectorising the loop).
      b.fnorm[l] = load - 2.0 * b.jkr_c[l] * e * a * x;
    }
  } else {
#pragma omp simd
    for (int l = 0; l < nl; ++l) {
      const double d = b.overlap[l], r = b.r_eff[l];
      const double a = std::sqrt(r * d);
      b.radius[l] = a;
      if constexpr (NM == NormalModel::hysteretic_spring) {
        const double k1 = 5.0 * r * b.yield[l];
        const double k2 = k1 / (b.restitution[l] * b.restitution[l]);
        const double dmax = d >= b.delta_max[l] ? d : b.delta_max[l];
        b.delta_max[l] = dmax;
        const double d0 = dmax * (1.0 - k1 / k2);
        const double f = greater(0.0, lesser(k1 * d, k2 * (d - d0)));
        b.fnorm[l] = f;
        b.load[l] = f;
      } else {
        const double hertz = 4.0 / 3.0 * b.e_star[l] * a * d;
        double f = hertz;
        if constexpr (NM == NormalModel::linear_cohesion)
          f -= b.cohesion[l] * jkr::k_pi * b.load[l];  // load holds area_sq here
        b.fnorm[l] = f;
        b.load[l] = hertz;
      }
    }
  }
  // Dashpots, tangential spring with Coulomb limit, torques, rolling resistance (contact_law).
  const double inv_dt = 1.0 / dt;
#pragma omp simd
  for (int l = 0; l < nl; ++l) {
    const double nx = b.nx[l], ny = b.ny[l], nz = b.nz[l];
    const double li = b.lever_i[l], lj = b.lever_j[l];
    const double wix = b.wi[0][l], wiy = b.wi[1][l], wiz = b.wi[2][l];
    const double wjx = b.wj[0][l], wjy = b.wj[1][l], wjz = b.wj[2][l];
    // v_contact = (v_i - (w_i x n) l_i) - (v_j + (w_j x n) l_j)
    const double vcx =
        (b.vi[0][l] - (wiy * nz - wiz * ny) * li) - (b.vj[0][l] + (wjy * nz - wjz * ny) * lj);
    const double vcy =
        (b.vi[1][l] - (wiz * nx - wix * nz) * li) - (b.vj[1][l] + (wjz * nx - wjx * nz) * lj);
    const double vcz =
        (b.vi[2][l] - (wix * ny - wiy * nx) * li) - (b.vj[2][l] + (wjx * ny - wjy * nx) * lj);
    // The same from velocities predicted at the force's time (dashpots).
    const double hmi = hdt * b.inv_m_i[l], hmj = hdt * b.inv_m_j[l];
    const double hii = hdt * b.inv_in_i[l], hij = hdt * b.inv_in_j[l];
    const double pvix = b.vi[0][l] + b.fi[0][l] * hmi, pviy = b.vi[1][l] + b.fi[1][l] * hmi,
                 pviz = b.vi[2][l] + b.fi[2][l] * hmi;
    const double pvjx = b.vj[0][l] + b.fj[0][l] * hmj, pvjy = b.vj[1][l] + b.fj[1][l] * hmj,
                 pvjz = b.vj[2][l] + b.fj[2][l] * hmj;
    const double pwix = wix + b.ti[0][l] * hii, pwiy = wiy + b.ti[1][l] * hii,
                 pwiz = wiz + b.ti[2][l] * hii;
    const double pwjx = wjx + b.tj[0][l] * hij, pwjy = wjy + b.tj[1][l] * hij,
                 pwjz = wjz + b.tj[2][l] * hij;
    const double vdx =
        (pvix - (pwiy * nz - pwiz * ny) * li) - (pvjx + (pwjy * nz - pwjz * ny) * lj);
    const double vdy =
        (pviy - (pwiz * nx - pwix * nz) * li) - (pvjy + (pwjz * nx - pwjx * nz) * lj);
    const double vdz =
        (pviz - (pwix * ny - pwiy * nx) * li) - (pvjz + (pwjx * ny - pwjy * nx) * lj);

    const double vc_n = vcx * nx + vcy * ny + vcz * nz;
    const double vtx = vcx - nx * vc_n, vty = vcy - ny * vc_n, vtz = vcz - nz * vc_n;
    const double vn_d = vdx * nx + vdy * ny + vdz * nz;
    const double vtdx = vdx - nx * vn_d, vtdy = vdy - ny * vn_d, vtdz = vdz - nz * vn_d;

    const double a = b.radius[l], load = b.load[l];
    double fn = b.fnorm[l];
    const double root_sn_m = std::sqrt(2.0 * b.e_star[l] * a * b.m_eff[l]);
    if constexpr (NM != NormalModel::hysteretic_spring) fn -= b.damp_n[l] * root_sn_m * vn_d;

    const double sx = b.shear[0][l], sy = b.shear[1][l], sz = b.shear[2][l];
    const double s_n = sx * nx + sy * ny + sz * nz;
    double xix = sx - nx * s_n, xiy = sy - ny * s_n, xiz = sz - nz * s_n;
    const double xi2 = xix * xix + xiy * xiy + xiz * xiz;
    const double s2 = sx * sx + sy * sy + sz * sz;
    const double keep = std::sqrt(s2 / (xi2 > 0.0 ? xi2 : 1.0));
    xix = xi2 > 0.0 ? xix * keep : xix;
    xiy = xi2 > 0.0 ? xiy * keep : xiy;
    xiz = xi2 > 0.0 ? xiz * keep : xiz;
    xix += vtx * dt;
    xiy += vty * dt;
    xiz += vtz * dt;
    const double st = 8.0 * b.g_star[l] * a;
    const double ct = b.damp_t_n[l] * root_sn_m;
    double ftx = xix * -st - vtdx * ct, fty = xiy * -st - vtdy * ct, ftz = xiz * -st - vtdz * ct;
    const double fcrit = b.mu_s[l] * load;
    const double ft_len = std::sqrt(ftx * ftx + fty * fty + ftz * ftz);
    const bool slide = ft_len > fcrit;
    const double scale = fcrit / (slide ? ft_len : 1.0);
    ftx = slide ? ftx * scale : ftx;
    fty = slide ? fty * scale : fty;
    ftz = slide ? ftz * scale : ftz;
    const double st_safe = st > 0.0 ? st : 1.0;
    const double rx = st > 0.0 ? -ftx / st_safe : 0.0, ry = st > 0.0 ? -fty / st_safe : 0.0,
                 rz = st > 0.0 ? -ftz / st_safe : 0.0;
    b.shear[0][l] = slide ? rx : xix;
    b.shear[1][l] = slide ? ry : xiy;
    b.shear[2][l] = slide ? rz : xiz;

    b.force[0][l] = nx * fn + ftx;
    b.force[1][l] = ny * fn + fty;
    b.force[2][l] = nz * fn + ftz;
    b.normal_force[l] = fn;
    const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
    double tix = cx * -li, tiy = cy * -li, tiz = cz * -li;
    double tjx = cx * -lj, tjy = cy * -lj, tjz = cz * -lj;

    if constexpr (RM == RollingModel::constant_torque) {
      const double tq = b.mu_r[l] * load;
      const bool rigid_j = !(b.in_j[l] > 0.0);
      const double rix = rigid_j ? wix - wjx : wix, riy = rigid_j ? wiy - wjy : wiy,
                   riz = rigid_j ? wiz - wjz : wiz;
      const double wi2 = rix * rix + riy * riy + riz * riz;
      const double ci = lesser(tq * li / std::sqrt(wi2 > 0.0 ? wi2 : 1.0), b.in_i[l] * inv_dt);
      tix = wi2 > 0.0 ? tix - rix * ci : tix;
      tiy = wi2 > 0.0 ? tiy - riy * ci : tiy;
      tiz = wi2 > 0.0 ? tiz - riz * ci : tiz;
      const double wj2 = wjx * wjx + wjy * wjy + wjz * wjz;
      const double cj = lesser(tq * lj / std::sqrt(wj2 > 0.0 ? wj2 : 1.0), b.in_j[l] * inv_dt);
      const bool use_j = !rigid_j && wj2 > 0.0;
      tjx = use_j ? tjx - wjx * cj : tjx;
      tjy = use_j ? tjy - wjy * cj : tjy;
      tjz = use_j ? tjz - wjz * cj : tjz;
    } else if constexpr (RM == RollingModel::rvd) {
      const double dwx = wix - wjx, dwy = wiy - wjy, dwz = wiz - wjz;
      const double dw_n = dwx * nx + dwy * ny + dwz * nz;
      const double wrx = dwx - nx * dw_n, wry = dwy - ny * dw_n, wrz = dwz - nz * dw_n;
      const double wr_len = std::sqrt(wrx * wrx + wry * wry + wrz * wrz);
      const double ii = b.in_i[l], ij = b.in_j[l];
      const double inertia = ij > 0.0 ? ii * ij / (ii + (ij > 0.0 ? ij : 1.0)) : ii;
      const double t = lesser(b.mu_r[l] * load * b.r_eff[l], inertia * wr_len / dt);
      const double f = t / (wr_len > 0.0 ? wr_len : 1.0);
      const bool on = wr_len > 0.0;
      const double tx = wrx * f, ty = wry * f, tz = wrz * f;
      tix = on ? tix - tx : tix;
      tiy = on ? tiy - ty : tiy;
      tiz = on ? tiz - tz : tiz;
      tjx = on ? tjx + tx : tjx;
      tjy = on ? tjy + ty : tjy;
      tjz = on ? tjz + tz : tjz;
    } else if constexpr (RM == RollingModel::epsd) {
      const double dwx = wix - wjx, dwy = wiy - wjy, dwz = wiz - wjz;
      const double dw_n = dwx * nx + dwy * ny + dwz * nz;
      const double wrx = dwx - nx * dw_n, wry = dwy - ny * dw_n, wrz = dwz - nz * dw_n;
      const double sn = 2.0 * b.e_star[l] * a;
      const double re = b.r_eff[l], mr = b.mu_r[l];
      const double kr = 2.25 * sn * mr * mr * re * re;
      const double ox = b.roll[0][l], oy = b.roll[1][l], oz = b.roll[2][l];
      const double o_n = ox * nx + oy * ny + oz * nz;
      const double kdt = kr * dt;
      double mx = (ox - nx * o_n) - wrx * kdt, my = (oy - ny * o_n) - wry * kdt,
             mz = (oz - nz * o_n) - wrz * kdt;
      const double mmax = mr * load * re;
      const double mlen = std::sqrt(mx * mx + my * my + mz * mz);
      const bool yield = mlen > mmax;
      const double ms = mmax / (yield ? mlen : 1.0);
      const double me = b.m_eff[l];
      const double ii = b.in_i[l] + me * li * li;
      const double ij = b.in_j[l] > 0.0 ? b.in_j[l] + me * lj * lj : 0.0;
      const double ir = ij > 0.0 ? ii * ij / (ii + ij) : ii;
      const double cd = b.rolling_damping[l] * 2.0 * std::sqrt(ir * kr);
      mx = yield ? mx * ms : mx;
      my = yield ? my * ms : my;
      mz = yield ? mz * ms : mz;
      const double taux = yield ? mx : mx - wrx * cd, tauy = yield ? my : my - wry * cd,
                   tauz = yield ? mz : mz - wrz * cd;
      b.roll[0][l] = mx;
      b.roll[1][l] = my;
      b.roll[2][l] = mz;
      tix += taux;
      tiy += tauy;
      tiz += tauz;
      tjx -= taux;
      tjy -= tauy;
      tjz -= tauz;
    }
    b.torque_i[0][l] = tix;
    b.torque_i[1][l] = tiy;
    b.torque_i[2][l] = tiz;
    b.torque_j[0][l] = tjx;
    b.torque_j[1][l] = tjy;
    b.torque_j[2][l] = tjz;
  }
}

}  // namespace pdem
