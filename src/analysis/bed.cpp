// SPDX-License-Identifier: Apache-2.0
#include "analysis/bed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>

namespace pdem {
namespace {

constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();

// Solids of one layer (or of the bed): (diameter, volume) of each sphere's part in it.
struct Solids {
  std::vector<std::pair<double, double>> parts;
  double volume() const {
    double v = 0.0;
    for (const auto& [d, dv] : parts) v += dv;
    return v;
  }
};

// The diameter below which the share p of the solids' volume lies: the sizes sorted, each part
// placed at the middle of its share of the cumulative volume, linear between them.
double volume_percentile(std::vector<std::pair<double, double>> parts, double p) {
  if (parts.empty()) return k_nan;
  std::sort(parts.begin(), parts.end());
  double total = 0.0;
  for (const auto& [d, v] : parts) total += v;
  if (!(total > 0.0)) return k_nan;
  double below = 0.0, f_prev = 0.0, d_prev = parts.front().first;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const double f = (below + 0.5 * parts[k].second) / total;
    if (p <= f) {
      if (k == 0) return parts[0].first;
      return d_prev + (parts[k].first - d_prev) * (p - f_prev) / (f - f_prev);
    }
    below += parts[k].second;
    f_prev = f;
    d_prev = parts[k].first;
  }
  return parts.back().first;
}

struct Sizes {
  double mean = k_nan, d32 = k_nan, d10 = k_nan, d50 = k_nan, d90 = k_nan;
};

Sizes sizes_of(const Solids& s) {
  Sizes z;
  double v = 0.0, vd = 0.0, v_over_d = 0.0;
  for (const auto& [d, dv] : s.parts) {
    v += dv;
    vd += dv * d;
    v_over_d += dv / d;
  }
  if (!(v > 0.0)) return z;
  z.mean = vd / v;
  z.d32 = v / v_over_d;  // 6 V / S with S = sum of 6 v / d
  z.d10 = volume_percentile(s.parts, 0.1);
  z.d50 = volume_percentile(s.parts, 0.5);
  z.d90 = volume_percentile(s.parts, 0.9);
  return z;
}

nlohmann::json num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

double sphere_slab_volume(double zc, double r, double a, double b) {
  const double lo = std::max(a, zc - r) - zc, hi = std::min(b, zc + r) - zc;
  if (!(hi > lo)) return 0.0;
  // The sphere's cross-section pi (r^2 - u^2) integrated from lo to hi.
  auto prim = [r](double u) { return r * r * u - u * u * u / 3.0; };
  return M_PI * (prim(hi) - prim(lo));
}

namespace {

// Area of the disc (radius rho, centre 0) left of x = X and below y = Y: the integral over x of
// the disc's chord below Y, in closed form (G: the integral of sqrt(rho^2 - x^2)).
double disc_quadrant_area(double rho, double X, double Y) {
  if (X <= -rho || Y <= -rho) return 0.0;
  const double xc = std::min(X, rho);
  auto g = [rho](double x) {
    const double t = std::clamp(x / rho, -1.0, 1.0);
    return 0.5 * (x * rho * std::sqrt(std::max(0.0, 1.0 - t * t)) + rho * rho * std::asin(t));
  };
  // Integral over [a, b] clipped to [-rho, xc] of (k s(x) + c), s the half chord.
  auto part = [&](double a, double b, double k, double c) {
    a = std::max(a, -rho);
    b = std::min(b, xc);
    return b > a ? k * (g(b) - g(a)) + c * (b - a) : 0.0;
  };
  if (Y >= rho) return part(-rho, rho, 2.0, 0.0);
  const double xy = std::sqrt(std::max(0.0, rho * rho - Y * Y));
  if (Y >= 0.0)  // the full chord where it lies below Y, else from -s(x) to Y
    return part(-rho, -xy, 2.0, 0.0) + part(-xy, xy, 1.0, Y) + part(xy, rho, 2.0, 0.0);
  return part(-xy, xy, 1.0, Y);  // only where the disc reaches below Y < 0
}

}  // namespace

double disc_rectangle_area(double rho, double x0, double x1, double y0, double y1) {
  if (!(rho > 0.0) || !(x1 > x0) || !(y1 > y0)) return 0.0;
  const double a = disc_quadrant_area(rho, x1, y1) - disc_quadrant_area(rho, x0, y1) -
                   disc_quadrant_area(rho, x1, y0) + disc_quadrant_area(rho, x0, y0);
  return std::max(0.0, a);
}

double sphere_box_volume(const Vec3& c, double r, const Vec3& lo, const Vec3& hi) {
  const double za = std::max(lo.z, c.z - r), zb = std::min(hi.z, c.z + r);
  if (!(zb > za)) return 0.0;
  const double x0 = lo.x - c.x, x1 = hi.x - c.x, y0 = lo.y - c.y, y1 = hi.y - c.y;
  if (x1 <= -r || x0 >= r || y1 <= -r || y0 >= r) return 0.0;
  if (x0 <= -r && x1 >= r && y0 <= -r && y1 >= r) return sphere_slab_volume(c.z, r, lo.z, hi.z);
  // The cross-section's area is smooth in height between the heights where its radius equals
  // the distance to a side or a corner: split there, 8-point Gauss-Legendre on each piece.
  std::vector<double> cuts{za - c.z, zb - c.z};
  auto cut_at = [&](double e) {
    if (e > 0.0 && e < r) {
      const double u = std::sqrt(r * r - e * e);
      for (const double v : {-u, u})
        if (v > cuts[0] && v < cuts[1]) cuts.push_back(v);
    }
  };
  for (const double e : {x0, x1, y0, y1}) cut_at(std::fabs(e));
  for (const double ex : {x0, x1})
    for (const double ey : {y0, y1}) cut_at(std::hypot(ex, ey));
  std::sort(cuts.begin(), cuts.end());
  // At a piece's ends the area goes as (distance)^(3/2), which Gauss-Legendre resolves slowly:
  // u = a + (b - a)(3t^2 - 2t^3) makes the integrand analytic in t.
  static constexpr double k_node[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                       0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                       0.9445750230732326, 0.9894009349916499};
  static constexpr double k_weight[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                         0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                         0.0622535239386479, 0.0271524594117541};
  double v = 0.0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double a = cuts[k], len = cuts[k + 1] - cuts[k];
    if (!(len > 0.0)) continue;
    for (int q = 0; q < 8; ++q)
      for (const double sgn : {-1.0, 1.0}) {
        const double t = 0.5 * (1.0 + sgn * k_node[q]);
        const double u = a + len * t * t * (3.0 - 2.0 * t);
        const double rho = std::sqrt(std::max(0.0, r * r - u * u));
        v += 0.5 * k_weight[q] * len * 6.0 * t * (1.0 - t) *
             disc_rectangle_area(rho, x0, x1, y0, y1);
      }
  }
  return v;
}

double kozeny_carman_permeability(double eps, double d, const BedOptions& o) {
  if (!(eps > 0.0) || !(d > 0.0)) return 0.0;
  if (eps >= 1.0) return std::numeric_limits<double>::infinity();
  const double tau = std::pow(1.0 / eps, o.tortuosity_exponent);
  const double pd = o.sphericity * d;
  return eps * eps * eps * pd * pd / (72.0 * tau * tau * (1.0 - eps) * (1.0 - eps));
}

double ergun_pressure_gradient(double eps, double d, const BedOptions& o) {
  if (!(d > 0.0) || eps >= 1.0) return 0.0;
  if (!(eps > 0.0)) return std::numeric_limits<double>::infinity();
  const double pd = o.sphericity * d, e3 = eps * eps * eps, u = o.gas_velocity;
  return 150.0 * o.gas_viscosity * u * (1.0 - eps) * (1.0 - eps) / (e3 * pd * pd) +
         1.75 * o.gas_density * u * u * (1.0 - eps) / (e3 * pd);
}

BedAnalysis analyse_bed(std::span<const Vec3> centres, std::span<const double> radii,
                        const BedOptions& o) {
  if (centres.size() != radii.size())
    throw std::invalid_argument("bed: as many radii as centres are needed");
  const Vec3 lo = o.box_min, hi = o.box_max;
  if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
    throw std::invalid_argument("bed: the window's max must exceed its min on every axis");
  if (!(o.slab > 0.0)) throw std::invalid_argument("bed: the slab height must be positive");
  const double area = (hi.x - lo.x) * (hi.y - lo.y);
  const auto nlayer = static_cast<std::size_t>(std::ceil((hi.z - lo.z) / o.slab - 1e-9));
  std::vector<Solids> solids(nlayer);
  Solids all;
  struct Sphere {
    double z, d, v;
  };
  std::vector<Sphere> in;  // the spheres counted, with their volume in the window's height
  BedAnalysis bed;
  bed.layers.resize(nlayer);
  for (std::size_t k = 0; k < nlayer; ++k) {
    bed.layers[k].z_low = lo.z + static_cast<double>(k) * o.slab;
    bed.layers[k].z_high = std::min(hi.z, lo.z + static_cast<double>(k + 1) * o.slab);
  }
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Vec3& c = centres[i];
    const double r = radii[i];
    if (!(r > 0.0) || c.x + r <= lo.x || c.x - r >= hi.x || c.y + r <= lo.y || c.y - r >= hi.y)
      continue;
    if (c.z + r <= lo.z || c.z - r >= hi.z) continue;
    const double d = 2.0 * r;
    double v_in = 0.0;
    // Only the layers the sphere reaches.
    const auto k0 = static_cast<std::size_t>(std::max(0.0, std::floor((c.z - r - lo.z) / o.slab)));
    for (std::size_t k = k0; k < nlayer && bed.layers[k].z_low < c.z + r; ++k) {
      const double v = sphere_box_volume(c, r, {lo.x, lo.y, bed.layers[k].z_low},
                                         {hi.x, hi.y, bed.layers[k].z_high});
      if (v > 0.0) {
        solids[k].parts.emplace_back(d, v);
        bed.layers[k].spheres += 1;
        v_in += v;
      }
    }
    if (v_in > 0.0) {
      all.parts.emplace_back(d, v_in);
      in.push_back({c.z, d, v_in});
      bed.spheres += 1;
    }
  }
  double pressure = 0.0;
  for (std::size_t k = 0; k < nlayer; ++k) {
    BedLayer& l = bed.layers[k];
    l.solids_m3 = solids[k].volume();
    l.voidage = 1.0 - l.solids_m3 / (area * (l.z_high - l.z_low));
    const Sizes z = sizes_of(solids[k]);
    l.d_mean = z.mean;
    l.d32 = z.d32;
    l.d10 = z.d10;
    l.d50 = z.d50;
    l.d90 = z.d90;
    l.permeability_m2 = std::isfinite(l.d32) ? kozeny_carman_permeability(l.voidage, l.d32, o)
                                             : std::numeric_limits<double>::infinity();
    l.pressure_drop_pa = std::isfinite(l.d32)
                             ? ergun_pressure_gradient(l.voidage, l.d32, o) * (l.z_high - l.z_low)
                             : 0.0;
    pressure += l.pressure_drop_pa;
  }
  const double v_all = all.volume();
  bed.voidage = 1.0 - v_all / (area * (hi.z - lo.z));
  const Sizes z = sizes_of(all);
  bed.d32 = z.d32;
  bed.d50 = z.d50;
  bed.permeability_m2 = std::isfinite(z.d32) ? kozeny_carman_permeability(bed.voidage, z.d32, o)
                                             : std::numeric_limits<double>::infinity();
  bed.pressure_drop_pa = pressure;
  // Segregation: the layers' mean sizes about the bed's, weighted by their solids.
  double w = 0.0, var = 0.0;
  for (const BedLayer& l : bed.layers)
    if (l.solids_m3 > 0.0) {
      w += l.solids_m3;
      var += l.solids_m3 * (l.d_mean - z.mean) * (l.d_mean - z.mean);
    }
  bed.segregation_index = w > 0.0 ? std::sqrt(var / w) / z.mean : k_nan;
  // The upper third of the solids (by the centres' height) against the lower third.
  std::sort(in.begin(), in.end(), [](const Sphere& a, const Sphere& b) { return a.z < b.z; });
  double cum = 0.0, low_v = 0.0, low_vd = 0.0, up_v = 0.0, up_vd = 0.0;
  for (const Sphere& s : in) {
    const double mid = (cum + 0.5 * s.v) / v_all;
    if (mid < 1.0 / 3.0) {
      low_v += s.v;
      low_vd += s.v * s.d;
    } else if (mid > 2.0 / 3.0) {
      up_v += s.v;
      up_vd += s.v * s.d;
    }
    cum += s.v;
  }
  bed.top_bottom_size_ratio = low_v > 0.0 && up_v > 0.0 ? (up_vd / up_v) / (low_vd / low_v) : k_nan;
  return bed;
}

std::string bed_profile_csv(const BedAnalysis& bed) {
  std::string s =
      "z_low_m,z_high_m,voidage,solids_m3,spheres,d_mean_mm,d32_mm,d10_mm,d50_mm,d90_mm,"
      "permeability_m2,pressure_drop_pa\n";
  auto cell = [](double v, double f) {
    return std::isfinite(v) ? fmt::format("{:.9g}", f * v) : std::string();
  };
  for (const BedLayer& l : bed.layers)
    s += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{},{},{},{},{},{},{},{:.9g}\n", l.z_low, l.z_high,
                     l.voidage, l.solids_m3, l.spheres, cell(l.d_mean, 1e3), cell(l.d32, 1e3),
                     cell(l.d10, 1e3), cell(l.d50, 1e3), cell(l.d90, 1e3),
                     cell(l.permeability_m2, 1.0), l.pressure_drop_pa);
  return s;
}

std::string bed_json(const BedAnalysis& bed, const BedOptions& o, const std::string& source) {
  nlohmann::json layers = nlohmann::json::array();
  for (const BedLayer& l : bed.layers)
    layers.push_back({{"z_low_m", l.z_low},
                      {"z_high_m", l.z_high},
                      {"voidage", l.voidage},
                      {"solids_m3", l.solids_m3},
                      {"spheres", l.spheres},
                      {"d_mean_mm", num(1e3 * l.d_mean)},
                      {"d32_mm", num(1e3 * l.d32)},
                      {"d10_mm", num(1e3 * l.d10)},
                      {"d50_mm", num(1e3 * l.d50)},
                      {"d90_mm", num(1e3 * l.d90)},
                      {"permeability_m2", num(l.permeability_m2)},
                      {"pressure_drop_pa", l.pressure_drop_pa}});
  const nlohmann::json j = {{"source", source},
                            {"window",
                             {{"min", {o.box_min.x, o.box_min.y, o.box_min.z}},
                              {"max", {o.box_max.x, o.box_max.y, o.box_max.z}}}},
                            {"slab_m", o.slab},
                            {"gas",
                             {{"velocity_m_s", o.gas_velocity},
                              {"viscosity_pa_s", o.gas_viscosity},
                              {"density_kg_m3", o.gas_density}}},
                            {"sphericity", o.sphericity},
                            {"tortuosity_exponent", o.tortuosity_exponent},
                            {"spheres", bed.spheres},
                            {"voidage", bed.voidage},
                            {"d32_mm", num(1e3 * bed.d32)},
                            {"d50_mm", num(1e3 * bed.d50)},
                            {"segregation_index", num(bed.segregation_index)},
                            {"top_bottom_size_ratio", num(bed.top_bottom_size_ratio)},
                            {"permeability_m2", num(bed.permeability_m2)},
                            {"pressure_drop_pa", bed.pressure_drop_pa},
                            {"layers", layers}};
  return j.dump(2) + "\n";
}

}  // namespace pdem
