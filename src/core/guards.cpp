// SPDX-License-Identifier: Apache-2.0
#include "core/guards.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>

namespace pdem {
namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string where(const Particles& p, std::size_t i) {
  return fmt::format(
      "particle {} (radius {:.4g} mm) at ({:.6g}, {:.6g}, {:.6g}) m, velocity ({:.4g}, "
      "{:.4g}, {:.4g}) m/s",
      p.id[i], 1e3 * p.radius[i], p.pos[i].x, p.pos[i].y, p.pos[i].z, p.vel[i].x, p.vel[i].y,
      p.vel[i].z);
}

// The first pair in contact that overlaps more than guard_overlap_fraction of the smaller
// radius, or the pairs' count.
long first_overdeep(const Model& m, const State& s) {
  const Particles& p = s.p;
  const double ov_frac = m.guard_overlap_fraction;
  const PairList& pl = s.pairs;
  const long np = static_cast<long>(pl.j.size());
  if (ov_frac <= 0.0) return np;
  long bad_pair = np;
#pragma omp parallel for reduction(min : bad_pair) schedule(static) if (np > 4096)
  for (long k = 0; k < np; ++k) {
    if (pl.held[k] != Held::yes) continue;
    const std::uint32_t i = pl.row[k], j = pl.j[k];
    if ((p.flags[i] | p.flags[j]) & k_removed) continue;
    const double d = norm(m.min_image(p.pos[j] - p.pos[i]));
    const double overlap = p.radius[i] + p.radius[j] - d;
    if (overlap > ov_frac * std::fmin(p.radius[i], p.radius[j]) && k < bad_pair) bad_pair = k;
  }
  return bad_pair;
}

}  // namespace

bool any_pinched(const Model& m, const State& s) {
  return first_overdeep(m, s) < static_cast<long>(s.pairs.j.size());
}

std::optional<std::string> check_guards(const Model& m, const State& s) {
  const Particles& p = s.p;
  const long n = static_cast<long>(p.size());
  const double step_frac = m.guard_step_fraction;
  // The first particle that is not finite or moves too far in a step.
  long bad = n;
#pragma omp parallel for reduction(min : bad) schedule(static) if (n > k_parallel_min)
  for (long i = 0; i < n; ++i) {
    if (p.flags[i] & k_removed) continue;
    const bool ok = finite(p.pos[i]) && finite(p.vel[i]) && finite(p.omega[i]) &&
                    (step_frac <= 0.0 || norm(p.vel[i]) * m.dt <= step_frac * p.radius[i]);
    if (!ok && i < bad) bad = i;
  }
  if (bad < n) {
    const auto i = static_cast<std::size_t>(bad);
    if (!finite(p.pos[i]) || !finite(p.vel[i]) || !finite(p.omega[i]))
      return fmt::format("{} is not finite at t = {:.9g} s (step {})", where(p, i), s.time, s.step);
    return fmt::format(
        "{} moves {:.3g} of its radius in one step (dt = {:.4g} s) at t = {:.9g} s (step {}), more "
        "than simulation.guard_step_fraction = {:.3g}",
        where(p, i), norm(p.vel[i]) * m.dt / p.radius[i], m.dt, s.time, s.step, step_frac);
  }
  // The first pair in contact that overlaps too deep.
  const double ov_frac = m.guard_overlap_fraction;
  const PairList& pl = s.pairs;
  const long np = static_cast<long>(pl.j.size());
  const long bad_pair = first_overdeep(m, s);
  if (bad_pair < np) {
    const auto k = static_cast<std::size_t>(bad_pair);
    const std::uint32_t i = pl.row[k], j = pl.j[k];
    const double d = norm(m.min_image(p.pos[j] - p.pos[i]));
    return fmt::format(
        "the contact of {} with {} overlaps {:.4g} mm, {:.3g} of the smaller radius, at t = {:.9g} "
        "s "
        "(step {}), more than simulation.guard_overlap_fraction = {:.3g}",
        where(p, i), where(p, j), 1e3 * (p.radius[i] + p.radius[j] - d),
        (p.radius[i] + p.radius[j] - d) / std::fmin(p.radius[i], p.radius[j]), s.time, s.step,
        ov_frac);
  }
  return std::nullopt;
}

std::size_t crush_pinched(const Model& m, State& s) {
  const double ov_frac = m.guard_overlap_fraction;
  if (ov_frac <= 0.0) return 0;
  Particles& p = s.p;
  const PairList& pl = s.pairs;
  const std::size_t before = s.crushed.size();
  for (auto k = static_cast<std::size_t>(first_overdeep(m, s)); k < pl.j.size(); ++k) {
    if (pl.held[k] != Held::yes) continue;
    const std::uint32_t i = pl.row[k], j = pl.j[k];
    if ((p.flags[i] | p.flags[j]) & k_removed) continue;
    const double d = norm(m.min_image(p.pos[j] - p.pos[i]));
    const double small = std::fmin(p.radius[i], p.radius[j]);
    const double overlap = p.radius[i] + p.radius[j] - d;
    if (!(overlap > ov_frac * small)) continue;
    // The smaller one breaks first: both carry the same force, and a green pellet's crushing
    // load grows as its diameter squared.
    const bool i_breaks =
        p.radius[i] < p.radius[j] || (p.radius[i] == p.radius[j] && p.id[i] > p.id[j]);
    const std::uint32_t c = i_breaks ? i : j, o = i_breaks ? j : i;
    if (p.flags[c] & k_fixed) continue;  // a kinematic particle is not crushed
    s.crushed.push_back(CrushRecord{s.time, p.id[c], p.id[o], 2.0 * p.radius[c], 2.0 * p.radius[o],
                                    p.mass[c], overlap / p.radius[c], p.pos[c], p.vel[c]});
    s.balance.crushed += 1;
    s.balance.crushed_kg += p.mass[c];
    remove_particle(s, c);
  }
  return s.crushed.size() - before;
}

std::string describe(const CrushRecord& c) {
  return fmt::format(
      "particle {} ({:.3g} mm) crushed at t = {:.6g} s at ({:.4g}, {:.4g}, {:.4g}) m: {:.2f} of "
      "its radius into particle {} ({:.3g} mm), moving at {:.3g} m/s",
      c.id, 1e3 * c.diameter, c.time, c.pos.x, c.pos.y, c.pos.z, c.overlap_fraction, c.partner_id,
      1e3 * c.partner_diameter, norm(c.vel));
}

}  // namespace pdem
