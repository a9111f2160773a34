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

}  // namespace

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
  if (ov_frac <= 0.0) return std::nullopt;
  const PairList& pl = s.pairs;
  const long np = static_cast<long>(pl.j.size());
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

}  // namespace pdem
