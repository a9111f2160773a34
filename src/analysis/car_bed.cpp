// SPDX-License-Identifier: Apache-2.0
#include "analysis/car_bed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>

#include "analysis/doe_stats.hpp"
#include "io/atomic_file.hpp"

namespace pdem {
namespace {

constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();

nlohmann::json num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// Mean and half-width of the 95 % interval (Student t) of the finite values.
struct Estimate {
  double mean = k_nan, ci95 = k_nan;
  int n = 0;
};
Estimate estimate(const std::vector<double>& v) {
  Estimate e;
  double s = 0.0;
  for (const double x : v)
    if (std::isfinite(x)) s += x, ++e.n;
  if (e.n == 0) return e;
  e.mean = s / e.n;
  if (e.n < 2) return e;
  double ss = 0.0;
  for (const double x : v)
    if (std::isfinite(x)) ss += (x - e.mean) * (x - e.mean);
  e.ci95 = t_quantile(0.975, e.n - 1) * std::sqrt(ss / (e.n - 1) / e.n);
  return e;
}

// particles.csv's snapshots: (time, centres, radii), in file order.
struct Snapshot {
  double t = 0.0;
  std::vector<Vec3> centres;
  std::vector<double> radii;
};

std::vector<Snapshot> read_snapshots(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(file.string() + ": empty");
  std::vector<std::string> head;
  for (std::size_t a = 0; a <= line.size();) {
    std::size_t b = line.find(',', a);
    if (b == std::string::npos) b = line.size();
    head.push_back(line.substr(a, b - a));
    a = b + 1;
  }
  auto col = [&](const char* name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end())
      throw std::runtime_error(file.string() + ": no column \"" + std::string(name) + "\"");
    return static_cast<std::size_t>(it - head.begin());
  };
  const std::size_t ct = col("t"), cx = col("x"), cy = col("y"), cz = col("z"), cr = col("radius");
  std::vector<Snapshot> out;
  std::vector<double> cell(head.size());
  int n_line = 1;
  while (std::getline(in, line)) {
    ++n_line;
    if (line.empty()) continue;
    const char* p = line.c_str();
    for (std::size_t k = 0; k < head.size(); ++k) {
      char* end = nullptr;
      cell[k] = std::strtod(p, &end);
      if (end == p)
        throw std::runtime_error(
            fmt::format("{}:{}: column {} is not a number", file.string(), n_line, head[k]));
      p = *end == ',' ? end + 1 : end;
    }
    if (out.empty() || out.back().t != cell[ct]) out.push_back({cell[ct], {}, {}});
    out.back().centres.push_back({cell[cx], cell[cy], cell[cz]});
    out.back().radii.push_back(cell[cr]);
  }
  return out;
}

}  // namespace

void add_periodic_images(std::vector<Vec3>& centres, std::vector<double>& radii, double y_min,
                         double y_max) {
  const double w = y_max - y_min;
  const std::size_t n = centres.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 c = centres[i];
    const double r = radii[i];
    if (c.y - r < y_min) {
      centres.push_back({c.x, c.y + w, c.z});
      radii.push_back(r);
    }
    if (c.y + r > y_max) {
      centres.push_back({c.x, c.y - w, c.z});
      radii.push_back(r);
    }
  }
}

std::vector<CarBedWindow> measure_car_bed(std::span<const Vec3> centres,
                                          std::span<const double> radii, double time, double top,
                                          const CarBedSpec& spec) {
  std::vector<CarBedWindow> out;
  for (int k = 0; k < spec.windows; ++k) {
    CarBedWindow w;
    w.time = time;
    w.x_min = spec.window_x0 + k * spec.window_length;
    w.x_max = w.x_min + spec.window_length;
    BedOptions o = spec.bed;
    o.box_min = {w.x_min, spec.y_min, spec.floor_z};
    o.box_max = {w.x_max, spec.y_max, top};
    w.layered = analyse_bed(centres, radii, o);
    // The bed: up to the last layer, counted from the floor, that is still denser than the
    // surface's loose pellets.
    std::size_t n = 0;
    while (n < w.layered.layers.size() && w.layered.layers[n].voidage < spec.surface_voidage) ++n;
    w.bed_height = n > 0 ? w.layered.layers[n - 1].z_high - spec.floor_z : 0.0;
    if (n > 0) {
      o.box_max.z = w.layered.layers[n - 1].z_high;
      w.bed = analyse_bed(centres, radii, o);
    }
    out.push_back(std::move(w));
  }
  return out;
}

nlohmann::json car_bed(const std::filesystem::path& dir, double steady_from) {
  nlohmann::json run;
  {
    std::ifstream in(dir / "run.json");
    if (!in) throw std::runtime_error((dir / "run.json").string() + ": cannot open");
    in >> run;
  }
  if (!run.contains("screen") || !run["screen"].contains("car"))
    throw std::runtime_error((dir / "run.json").string() + ": the screen has no pallet car");
  const auto& c = run["screen"]["car"];
  CarBedSpec spec;
  spec.floor_z = c["floor_z_m"];
  spec.window_x0 = c["window_x0_m"];
  spec.window_length = c["window_length_m"];
  spec.windows = c["windows"];
  spec.y_min = c["y_min_m"];
  spec.y_max = c["y_max_m"];
  spec.periodic_y = c["periodic_y"];
  spec.measure_from = c["measure_from_s"];
  spec.measure_interval = c["measure_interval_s"];
  spec.bed.slab = c["slab_m"];
  spec.bed.gas_velocity = c["gas_velocity_m_s"];
  spec.bed.gas_viscosity = c["gas_viscosity_pa_s"];
  spec.bed.gas_density = c["gas_density_kg_m3"];
  spec.bed.sphericity = c["sphericity"];
  spec.bed.tortuosity_exponent = c["tortuosity_exponent"];
  spec.x_start = c.value("x_start_m", spec.window_x0);
  spec.x_end = c.value("x_end_m", spec.window_x0 + spec.windows * spec.window_length);
  const std::filesystem::path table = dir / c.value("particles_csv", std::string("particles.csv"));
  std::vector<Snapshot> snaps = read_snapshots(table);
  // The snapshots measured: from measure_from on, each at least measure_interval after the last
  // one taken (so each brings a new bed into the windows). A snapshot is taken at the first step
  // past its time: 1 % of the interval allows for that.
  std::vector<Snapshot*> use;
  const double slack = 0.01 * spec.measure_interval;
  auto pick = [&](double from) {
    use.clear();
    for (auto& s : snaps)
      if (s.t >= from - slack &&
          (use.empty() || s.t - use.back()->t >= spec.measure_interval - slack))
        use.push_back(&s);
  };
  // From the steady window on where it leaves a snapshot, else from measure_from.
  bool steady = true;
  pick(std::max(spec.measure_from, steady_from));
  if (use.empty() && steady_from > spec.measure_from) {
    steady = false;
    pick(spec.measure_from);
  }
  if (use.empty())
    throw std::runtime_error(fmt::format(
        "{}: no snapshot at or after {:.4g} s (measure_from) to measure the car's bed in",
        table.string(), spec.measure_from));
  // One height for every window's layers (so they average layer by layer): the highest pellet's
  // top over the windows, rounded up to whole layers.
  double top = spec.floor_z + spec.bed.slab;
  const double x_lo = spec.window_x0, x_hi = spec.window_x0 + spec.windows * spec.window_length;
  for (Snapshot* s : use)
    for (std::size_t i = 0; i < s->centres.size(); ++i)
      if (s->centres[i].x + s->radii[i] > x_lo && s->centres[i].x - s->radii[i] < x_hi)
        top = std::max(top, s->centres[i].z + s->radii[i]);
  top = spec.floor_z + std::ceil((top - spec.floor_z) / spec.bed.slab - 1e-9) * spec.bed.slab;
  std::vector<CarBedWindow> all;
  for (Snapshot* s : use) {
    if (spec.periodic_y) add_periodic_images(s->centres, s->radii, spec.y_min, spec.y_max);
    for (auto& w : measure_car_bed(s->centres, s->radii, s->t, top, spec))
      all.push_back(std::move(w));
  }

  // Layer by layer over the windows, and the bed's figures.
  const std::size_t nlayer = all.front().layered.layers.size();
  nlohmann::json layers = nlohmann::json::array();
  std::string csv =
      "z_low_m,z_high_m,voidage,voidage_ci95,d_mean_mm,d_mean_mm_ci95,d32_mm,d10_mm,d50_mm,"
      "d50_mm_ci95,d90_mm,permeability_m2,pressure_drop_pa,windows\n";
  auto cell = [](double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : std::string(); };
  for (std::size_t k = 0; k < nlayer; ++k) {
    std::vector<double> eps, dm, d32, d10, d50, d90, perm, dp;
    for (const auto& w : all) {
      const BedLayer& l = w.layered.layers[k];
      eps.push_back(l.voidage);
      dm.push_back(1e3 * l.d_mean);
      d32.push_back(1e3 * l.d32);
      d10.push_back(1e3 * l.d10);
      d50.push_back(1e3 * l.d50);
      d90.push_back(1e3 * l.d90);
      perm.push_back(l.permeability_m2);
      dp.push_back(l.pressure_drop_pa);
    }
    const BedLayer& l0 = all.front().layered.layers[k];
    const Estimate e = estimate(eps), m = estimate(dm), m32 = estimate(d32), m10 = estimate(d10),
                   m50 = estimate(d50), m90 = estimate(d90), kp = estimate(perm), p = estimate(dp);
    const double z0 = l0.z_low - spec.floor_z, z1 = l0.z_high - spec.floor_z;
    csv += fmt::format("{:.9g},{:.9g},{},{},{},{},{},{},{},{},{},{},{},{}\n", z0, z1, cell(e.mean),
                       cell(e.ci95), cell(m.mean), cell(m.ci95), cell(m32.mean), cell(m10.mean),
                       cell(m50.mean), cell(m50.ci95), cell(m90.mean), cell(kp.mean), cell(p.mean),
                       m.n);
    layers.push_back({{"z_low_m", z0},
                      {"z_high_m", z1},
                      {"voidage", num(e.mean)},
                      {"voidage_ci95", num(e.ci95)},
                      {"d_mean_mm", num(m.mean)},
                      {"d_mean_mm_ci95", num(m.ci95)},
                      {"d32_mm", num(m32.mean)},
                      {"d10_mm", num(m10.mean)},
                      {"d50_mm", num(m50.mean)},
                      {"d50_mm_ci95", num(m50.ci95)},
                      {"d90_mm", num(m90.mean)},
                      {"permeability_m2", num(kp.mean)},
                      {"pressure_drop_pa", num(p.mean)},
                      {"windows", m.n}});
  }
  std::vector<double> h, solid, eps, d32, d50, seg, ratio, perm, dp;
  nlohmann::json windows = nlohmann::json::array();
  const double area = spec.window_length * (spec.y_max - spec.y_min);
  for (const auto& w : all) {
    const bool any = w.bed_height > 0.0;
    h.push_back(w.bed_height);
    double v = 0.0;  // every layer's solids: the load on the grate as a depth of solid
    for (const BedLayer& l : w.layered.layers) v += l.solids_m3;
    solid.push_back(v / area);
    eps.push_back(any ? w.bed.voidage : k_nan);
    d32.push_back(any ? 1e3 * w.bed.d32 : k_nan);
    d50.push_back(any ? 1e3 * w.bed.d50 : k_nan);
    seg.push_back(any ? w.bed.segregation_index : k_nan);
    ratio.push_back(any ? w.bed.top_bottom_size_ratio : k_nan);
    perm.push_back(any ? w.bed.permeability_m2 : k_nan);
    dp.push_back(any ? w.bed.pressure_drop_pa : k_nan);
    windows.push_back({{"t_s", w.time},
                       {"x_min_m", w.x_min},
                       {"x_max_m", w.x_max},
                       {"bed_height_m", w.bed_height},
                       {"solids_depth_m", solid.back()},
                       {"spheres", any ? w.bed.spheres : 0},
                       {"voidage", num(eps.back())},
                       {"d32_mm", num(d32.back())},
                       {"d50_mm", num(d50.back())},
                       {"segregation_index", num(seg.back())},
                       {"top_bottom_size_ratio", num(ratio.back())},
                       {"permeability_m2", num(perm.back())},
                       {"pressure_drop_pa", num(dp.back())}});
  }
  nlohmann::json summary;
  for (const auto& [key, v] :
       {std::pair<const char*, const std::vector<double>*>{"bed_height_m", &h},
        {"solids_depth_m", &solid},
        {"voidage", &eps},
        {"d32_mm", &d32},
        {"d50_mm", &d50},
        {"segregation_index", &seg},
        {"top_bottom_size_ratio", &ratio},
        {"permeability_m2", &perm},
        {"pressure_drop_pa", &dp}}) {
    const Estimate e = estimate(*v);
    summary[key] = num(e.mean);
    summary[std::string(key) + "_ci95"] = num(e.ci95);
  }
  summary["windows"] = static_cast<int>(all.size());
  summary["from_steady_window"] = steady;
  summary["snapshots"] = static_cast<int>(use.size());
  summary["first_snapshot_s"] = use.front()->t;
  summary["last_snapshot_s"] = use.back()->t;
  summary["gas_velocity_m_s"] = spec.bed.gas_velocity;
  summary["section_t_s"] = use.back()->t;
  const nlohmann::json bed = {{"source", (table.filename()).string()},
                              {"floor_z_m", spec.floor_z},
                              {"slab_m", spec.bed.slab},
                              {"surface_voidage", spec.surface_voidage},
                              {"gas",
                               {{"velocity_m_s", spec.bed.gas_velocity},
                                {"viscosity_pa_s", spec.bed.gas_viscosity},
                                {"density_kg_m3", spec.bed.gas_density}}},
                              {"sphericity", spec.bed.sphericity},
                              {"tortuosity_exponent", spec.bed.tortuosity_exponent},
                              {"bed", summary},
                              {"windows", windows},
                              {"layers", layers}};
  write_file_atomic(dir / "bed.json", bed.dump(2) + "\n");
  write_file_atomic(dir / "bed_profile.csv", csv);
  {  // The last snapshot's bed cut across the middle of the width, for the report's side view.
    const Snapshot& s = *use.back();
    const double y_mid = 0.5 * (spec.y_min + spec.y_max);
    std::string sec = "x_m,z_m,cut_radius_m,diameter_mm\n";
    for (std::size_t i = 0; i < s.centres.size(); ++i) {
      const Vec3& p = s.centres[i];
      const double r = s.radii[i], dy = p.y - y_mid;
      if (std::fabs(dy) >= r || p.x < spec.x_start || p.x > spec.x_end || p.z < spec.floor_z)
        continue;
      sec += fmt::format("{:.6g},{:.6g},{:.6g},{:.4g}\n", p.x, p.z, std::sqrt(r * r - dy * dy),
                         2e3 * r);
    }
    write_file_atomic(dir / "bed_section.csv", sec);
  }
  return summary;
}

}  // namespace pdem
