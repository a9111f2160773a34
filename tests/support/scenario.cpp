// SPDX-License-Identifier: Apache-2.0
#include "support/scenario.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace pdem::test {

Material make_material(const std::string& name, double youngs, double poisson, double density,
                       double yield_strength) {
  Material m;
  m.name = name;
  m.youngs_modulus = youngs;
  m.poisson = poisson;
  m.shear_modulus = youngs / (2.0 * (1.0 + poisson));
  m.density = density;
  m.yield_strength = yield_strength;
  return m;
}

Material material_from_shear(const std::string& name, double shear, double poisson,
                             double density) {
  return make_material(name, 2.0 * shear * (1.0 + poisson), poisson, density);
}

Material rigid_material(double poisson) {
  return make_material("rigid", 1e20, poisson, 1e20, 1e30);
}

Material pellet_material() {
  return material_from_shear("pellet", 1.8e6, 0.25, 3150.0);
}
Material steel_material() {
  return material_from_shear("steel", 70e9, 0.25, 7800.0);
}

void set_pair(Model& model, std::uint16_t a, std::uint16_t b, const Interaction& inter) {
  const std::size_t n = model.nmat();
  for (const std::size_t k : {a * n + b, b * n + a}) {
    PairParams& p = model.pairs[k];
    p = PairParams{};
    p.restitution = inter.restitution;
    p.mu_s = inter.mu_s;
    p.mu_r = inter.mu_r;
    p.gamma = inter.gamma;
    p.cohesion = inter.cohesion;
    p.rolling_damping = inter.rolling_damping;
    p.tangential_damping = inter.tangential_damping;
    mix_pair(model.materials[a], model.materials[b], p);
    model.pair_defined[k] = 1;
    set_pair_reach(model);
  }
}

Model make_model(const std::vector<Material>& materials, const Interaction& all) {
  Model m;
  m.name = "validation";
  m.materials = materials;
  const std::size_t n = materials.size();
  m.pairs.assign(n * n, PairParams{});
  m.pair_defined.assign(n * n, 0);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a; b < n; ++b)
      set_pair(m, static_cast<std::uint16_t>(a), static_cast<std::uint16_t>(b), all);
  m.domain_min = Vec3{-1.0, -1.0, -1.0};
  m.domain_max = Vec3{1.0, 1.0, 1.0};
  m.skin = 1e-3;
  return m;
}

void add_plane(Model& model, const Vec3& point, const Vec3& normal, std::uint16_t material) {
  PlaneWall w;
  w.point = point;
  w.normal = normal;
  w.material = material;
  model.planes.push_back(w);
}

std::size_t index_of(const State& state, std::uint32_t id) {
  for (std::size_t k = 0; k < state.p.size(); ++k)
    if (state.p.id[k] == id) return k;
  throw std::runtime_error("no particle with id " + std::to_string(id));
}

double sphere_mass(double radius, double density) {
  return 4.0 / 3.0 * k_pi * radius * radius * radius * density;
}

HertzImpact hertz_impact(double e_star, double r_eff, double m_eff, double v) {
  HertzImpact h;
  h.delta_max = std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
  h.force_max = 4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(h.delta_max, 1.5);
  // int_0^1 (1 - x^{5/2})^{-1/2} dx = (2/5) B(2/5, 1/2).
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  h.duration = 2.0 * integral * h.delta_max / v;
  return h;
}

namespace {

struct ContactProbe {
  double overlap = 0.0;
  double normal_force = 0.0;
};

ContactProbe probe(const Model& model, const State& s, Target target) {
  ContactProbe c;
  const std::size_t i = index_of(s, 0);
  if (target == Target::particle) {
    const std::size_t j = index_of(s, 1);
    const Vec3 d = s.p.pos[i] - s.p.pos[j];
    const double dist = norm(d);
    c.overlap = s.p.radius[i] + s.p.radius[j] - dist;
    c.normal_force = dot(s.p.force[i] - model.gravity * s.p.mass[i], d / dist);
  } else {
    const PlaneWall& w = model.planes.at(0);
    c.overlap = s.p.radius[i] - dot(s.p.pos[i] - w.point, w.normal);
    c.normal_force = dot(s.p.force[i] - model.gravity * s.p.mass[i], w.normal);
  }
  return c;
}

}  // namespace

ImpactResult run_impact(const Model& model, const std::vector<ParticleInit>& bodies, Target target,
                        double max_time) {
  State s;
  for (const ParticleInit& b : bodies) add_particle(model, s, b);
  initialize(model, s);
  ImpactResult r;
  r.ke_before = kinetic_energy(s);
  ContactProbe prev = probe(model, s, target);
  bool started = prev.overlap > 0.0;
  const auto max_steps = static_cast<std::int64_t>(std::ceil(max_time / model.dt));
  while (s.step < max_steps) {
    step(model, s);
    const ContactProbe c = probe(model, s, target);
    const double t = s.time;
    if (!started && c.overlap > 0.0) {
      started = true;
      r.t_start = t - model.dt * c.overlap / (c.overlap - prev.overlap);
    }
    if (started) {
      r.max_overlap = std::fmax(r.max_overlap, c.overlap);
      r.max_force = std::fmax(r.max_force, c.normal_force);
      if (c.overlap <= 0.0 && c.normal_force == 0.0) {
        if (prev.overlap > 0.0) r.t_end = t - model.dt * c.overlap / (c.overlap - prev.overlap);
        r.ended = true;
        break;
      }
    }
    prev = c;
  }
  r.ke_after = kinetic_energy(s);
  r.vel.resize(bodies.size());
  r.omega.resize(bodies.size());
  for (std::uint32_t id = 0; id < bodies.size(); ++id) {
    const std::size_t k = index_of(s, id);
    r.vel[id] = s.p.vel[k];
    r.omega[id] = s.p.omega[k];
  }
  return r;
}

}  // namespace pdem::test
