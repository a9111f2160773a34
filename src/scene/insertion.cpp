// SPDX-License-Identifier: Apache-2.0
#include "scene/insertion.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "core/step.hpp"
#include "physics/jkr.hpp"
#include "scene/size_distribution.hpp"

namespace pdem {
namespace {

bool in_box(const Vec3& x, const Vec3& lo, const Vec3& hi) {
  return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
}

}  // namespace

void start_factories(const Model& m, State& s) {
  if (s.factories.size() == m.factories.size()) return;
  s.factories.assign(m.factories.size(), FactoryState{});
  for (std::size_t f = 0; f < m.factories.size(); ++f) {
    const Factory& fac = m.factories[f];
    FactoryState& fs = s.factories[f];
    fs.rng.seed(fac.seed);
    fs.class_kg.assign(fac.classes.size(), 0.0);
    fs.class_count.assign(fac.classes.size(), 0);
    fs.next_batch = fac.start;
    fs.owed_from = fac.start;
  }
}

bool factory_due(const Model& m, const Factory& fac, const FactoryState& fs, double time) {
  return time + 0.5 * m.dt >= fs.next_batch && time <= fac.stop + fac.interval;
}

void run_factories(const Model& m, State& s) {
  for (std::size_t f = 0; f < m.factories.size(); ++f) {
    const Factory& fac = m.factories[f];
    FactoryState& fs = s.factories[f];
    if (!factory_due(m, fac, fs, s.time)) continue;
    fs.next_batch += fac.interval;
    const double target = fac.mass_rate * (std::min(s.time, fac.stop) - fs.owed_from);
    if (fs.inserted_kg >= target) continue;
    // Particles that could overlap a new one: centres within the box grown by two radii.
    double rmax_new = 0.0;
    for (const auto& c : fac.classes) rmax_new = std::max(rmax_new, 0.5 * c.diameter);
    double rmax_old = rmax_new;
    for (double r : s.p.radius) rmax_old = std::max(rmax_old, r);
    const Vec3 grow{rmax_new + rmax_old, rmax_new + rmax_old, rmax_new + rmax_old};
    std::vector<std::pair<Vec3, double>> near;
    for (std::size_t i = 0; i < s.p.size(); ++i)
      if (!(s.p.flags[i] & k_removed) && in_box(s.p.pos[i], fac.box_min - grow, fac.box_max + grow))
        near.emplace_back(s.p.pos[i], s.p.radius[i]);
    const double rho = m.materials[fac.material].density;
    while (fs.inserted_kg < target) {
      std::size_t c = 0;
      double best = -1e300;
      for (std::size_t k = 0; k < fac.classes.size(); ++k) {
        const double deficit = fac.classes[k].mass_fraction * target - fs.class_kg[k];
        if (deficit > best) best = deficit, c = k;
      }
      const double r = 0.5 * fac.classes[c].diameter;
      bool placed = false;
      Vec3 x;
      for (int a = 0; a < fac.max_attempts && !placed; ++a) {
        for (int d = 0; d < 3; ++d) {
          const double lo = fac.box_min[d] + r, hi = fac.box_max[d] - r;
          x[d] = hi > lo ? lo + (hi - lo) * uniform_open01(fs.rng) : 0.5 * (lo + hi);
        }
        placed = std::none_of(near.begin(), near.end(), [&](const auto& q) {
          const double cut = q.second + r;
          return norm2(m.min_image(x - q.first)) < cut * cut;
        });
      }
      if (!placed) {  // the box is full for now: the rest waits for the next batch
        fs.shortfall_kg = target - fs.inserted_kg;
        break;
      }
      near.emplace_back(x, r);
      ParticleInit pi;
      pi.material = fac.material;
      pi.radius = r;
      pi.pos = x;
      pi.vel = fac.velocity;
      pi.size_class = fac.class_offset + static_cast<std::int32_t>(c);
      add_particle(m, s, pi);
      const double mass = 4.0 / 3.0 * jkr::k_pi * r * r * r * rho;
      fs.inserted_kg += mass;
      fs.inserted += 1;
      fs.class_kg[c] += mass;
      fs.class_count[c] += 1;
      s.p.force.back() = m.gravity * s.p.mass.back();
    }
  }
}

}  // namespace pdem
