// SPDX-License-Identifier: Apache-2.0
#include "io/case_scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "io/case_file.hpp"
#include "scene/size_distribution.hpp"

namespace pdem {
namespace {

constexpr double k_rpm = 2.0 * 3.14159265358979323846 / 60.0;

Vec3 unit(TomlReader& r, const std::string& key) {
  const Vec3 v = r.vec3(key);
  if (norm(v) == 0.0) r.fail(key, "must not be the zero vector");
  return normalized(v);
}

Vec3 any_perpendicular(const Vec3& n) {
  const Vec3 t = std::fabs(n.x) < 0.9 ? Vec3{1.0, 0.0, 0.0} : Vec3{0.0, 1.0, 0.0};
  return normalized(tangential(t, n));
}

void read_common(const CaseContext& c, TomlReader& r, WallCommon& common) {
  common.material = material_ref(c, r, "material");
  common.frictionless = r.boolean("frictionless", false);
}

// A rectangle from centre, normal, optional u axis and size = [along u, along v].
RectWall read_rect(const CaseContext& c, TomlReader& r) {
  RectWall w;
  w.center = r.vec3("center");
  w.normal = unit(r, "normal");
  w.u = r.has("u_axis") ? unit(r, "u_axis") : any_perpendicular(w.normal);
  if (std::fabs(dot(w.u, w.normal)) > 1e-9) r.fail("u_axis", "must be perpendicular to normal");
  const Vec3 size = [&] {
    const toml::node* n = r.node("size");
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->size() != 2 || !a->get(0)->is_number() || !a->get(1)->is_number())
      r.fail(n ? "size" : "", "size must be two lengths [along u_axis, across]",
             "size = [0.5, 1.8]");
    return Vec3{*a->get(0)->value<double>(), *a->get(1)->value<double>(), 0.0};
  }();
  if (size.x <= 0.0 || size.y <= 0.0) r.fail("size", "both lengths must be positive");
  w.half_u = 0.5 * size.x;
  w.half_v = 0.5 * size.y;
  read_common(c, r, w.common);
  return w;
}

}  // namespace

std::uint16_t material_ref(const CaseContext& c, TomlReader& r, const std::string& key) {
  const std::string name = r.string(key);
  auto it = c.mats->find(name);
  if (it == c.mats->end()) {
    std::string known;
    for (const auto& [n, i] : *c.mats) known += (known.empty() ? "" : ", ") + n;
    r.fail(key, "unknown material \"" + name + "\"", "defined materials: " + known);
  }
  return it->second;
}

std::filesystem::path resolve_data(const CaseContext& c, TomlReader& r, const std::string& key) {
  namespace fs = std::filesystem;
  const fs::path name = r.string(key);
  if (name.is_absolute()) {
    if (fs::exists(name)) return name;
  } else {
    // A value inherited through `extends` is relative to the file that wrote it; then the case.
    std::vector<fs::path> dirs;
    const std::string from = source_file(*r.node(key), "");
    if (!from.empty() && from.rfind("--set", 0) != 0 && fs::is_regular_file(from))
      dirs.push_back(fs::path(from).parent_path());
    if (dirs.empty() || dirs.front() != c.dir) dirs.push_back(c.dir);
    for (const fs::path& dir : dirs)
      for (const auto& base : {dir, dir / "data", dir / ".." / "data"})
        if (fs::exists(base / name)) return base / name;
  }
  r.fail(key, "file not found: " + name.string(),
         "paths are relative to the case file, or to a data/ folder beside it or above it");
}

std::uint16_t read_wall(const CaseContext& c, TomlReader& r) {
  Model& m = *c.model;
  const std::string type = r.string("type");
  if (type == "plane" || type == "symmetry") {
    PlaneWall w;
    w.point = r.vec3("point");
    w.normal = unit(r, "normal");
    w.material = material_ref(c, r, "material");
    w.surface_velocity = r.vec3("surface_velocity", Vec3{});
    if (std::abs(dot(w.surface_velocity, w.normal)) > 1e-9 * (norm(w.surface_velocity) + 1e-30))
      r.fail("surface_velocity", "must lie in the plane (no component along the normal)");
    w.frictionless = type == "symmetry" || r.boolean("frictionless", false);
    m.planes.push_back(w);
    return w.material;
  }
  if (type == "rectangle" || type == "belt") {
    RectWall w = read_rect(c, r);
    if (type == "belt") {
      const double speed = r.number("speed");
      const Vec3 dir = r.has("direction") ? unit(r, "direction") : w.u;
      if (std::fabs(dot(dir, w.normal)) > 1e-9)
        r.fail("direction", "must lie in the belt's plane (perpendicular to normal)");
      w.surface_velocity = dir * speed;
    } else {
      w.surface_velocity = r.vec3("surface_velocity", Vec3{});
      if (std::abs(dot(w.surface_velocity, w.normal)) > 1e-9 * (norm(w.surface_velocity) + 1e-30))
        r.fail("surface_velocity", "must lie in the rectangle's plane");
    }
    m.rects.push_back(w);
    return w.common.material;
  }
  if (type == "box") {
    const Vec3 lo = r.vec3("min"), hi = r.vec3("max");
    for (int a = 0; a < 3; ++a)
      if (!(hi[a] > lo[a])) r.fail("max", "every component of max must exceed the one of min");
    const bool inside = r.boolean("inside", true);
    WallCommon common;
    read_common(c, r, common);
    if (!inside) {
      m.boxes.push_back({lo, hi, common});
      return common.material;
    }
    // Particles inside: six inward-facing rectangles (concave corners push from both faces).
    const Vec3 mid = (lo + hi) * 0.5, half = (hi - lo) * 0.5;
    for (int a = 0; a < 3; ++a)
      for (int s = -1; s <= 1; s += 2) {
        RectWall w;
        w.normal = Vec3{};
        w.normal[a] = -s;
        w.center = mid;
        w.center[a] += s * half[a];
        const int ua = (a + 1) % 3, va = (a + 2) % 3;
        w.u = Vec3{};
        w.u[ua] = 1.0;
        // v = normal x u; its axis is va either way, only the sign flips.
        w.half_u = half[ua];
        w.half_v = half[va];
        w.common = common;
        m.rects.push_back(w);
      }
    return common.material;
  }
  if (type == "cylinder") {
    CylinderWall w;
    w.center = r.vec3("center");
    w.axis = unit(r, "axis");
    w.radius = r.positive("radius");
    w.half_length = 0.5 * r.positive("length");
    const bool has_rpm = r.has("speed_rpm"), has_w = r.has("angular_velocity");
    if (has_rpm && has_w)
      r.fail("angular_velocity", "give speed_rpm or angular_velocity, not both");
    w.omega = has_rpm ? r.number("speed_rpm") * k_rpm : r.number("angular_velocity", 0.0);
    const std::uint64_t facets = r.integer("facets", 0);
    if (facets != 0 && (facets < 6 || facets > 100000))
      r.fail("facets", "use 0 (an exact cylinder) or 6 to 100000 flat faces");
    w.facets = static_cast<int>(facets);
    cylinder_frame(w.axis, w.e1, w.e2);
    read_common(c, r, w.common);
    m.cylinders.push_back(w);
    return w.common.material;
  }
  if (type == "mesh") {
    const auto file = resolve_data(c, r, "file");
    const double scale = r.positive("scale", 1.0);
    const Vec3 translate = r.vec3("translate", Vec3{});
    const double rot = r.number("rotate_z_deg", 0.0);
    MeshWall w;
    try {
      w = read_stl(file.string(), scale, translate, rot);
    } catch (const std::exception& e) {
      r.fail("file", e.what());
    }
    w.name = r.name("name", file.stem().string());
    w.motion.velocity = r.vec3("velocity", Vec3{});
    w.motion.axis_point = r.vec3("rotation_point", Vec3{});
    if (r.has("rotation_axis")) w.motion.axis = unit(r, "rotation_axis");
    w.motion.omega =
        r.has("speed_rpm") ? r.number("speed_rpm") * k_rpm : r.number("angular_velocity", 0.0);
    w.motion.start = r.number("motion_start", 0.0);
    if (w.motion.start < 0.0) r.fail("motion_start", "must be >= 0 s");
    if (r.has("motion_stop")) {
      w.motion.stop = r.number("motion_stop");
      if (!(w.motion.stop > w.motion.start))
        r.fail("motion_stop", "must be later than motion_start");
    }
    read_common(c, r, w.common);
    update_motion_bounds(w);
    m.meshes.push_back(std::move(w));
    return m.meshes.back().common.material;
  }
  r.fail("type", "unknown wall type \"" + type + "\"",
         "one of plane, symmetry, rectangle, belt, box, cylinder, mesh");
}

std::vector<SizeClass> read_size_distribution(const CaseContext& c, TomlReader& d) {
  std::vector<SizeClass> classes;
  const double scale = d.positive("diameter_scale", 1.0);
  if (d.has("classes_mm")) {  // a discrete class list
    const toml::array* dm = d.node("classes_mm")->as_array();
    const toml::node* fn = d.node("mass_fractions");
    const toml::array* fr = fn ? fn->as_array() : nullptr;
    if (!dm || !fr || dm->size() != fr->size() || dm->empty())
      d.fail("mass_fractions", "classes_mm and mass_fractions must be arrays of equal length");
    double sum = 0.0;
    for (std::size_t k = 0; k < dm->size(); ++k) {
      const auto dv = dm->get(k)->value<double>();
      const auto fv = fr->get(k)->value<double>();
      if (!dv || !fv || *dv <= 0.0 || *fv < 0.0)
        d.fail("classes_mm", "diameters must be positive numbers, fractions non-negative");
      const double dia = 1e-3 * scale * *dv;
      classes.push_back({dia, dia, dia, *fv});
      sum += *fv;
    }
    if (sum <= 0.0) d.fail("mass_fractions", "must not all be zero");
    for (auto& cl : classes) cl.mass_fraction /= sum;
  } else {
    std::vector<PassingPoint> pts;
    if (d.has("cumulative_csv")) {
      const auto file = resolve_data(c, d, "cumulative_csv");
      try {
        pts = read_passing_curve_csv(file);
      } catch (const std::exception& e) {
        d.fail("cumulative_csv", e.what());
      }
    } else if (d.has("cumulative")) {
      const toml::array* a = d.node("cumulative")->as_array();
      if (!a) d.fail("cumulative", "must be an array of [diameter_mm, passing_pct] pairs");
      for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::array* row = a->get(k)->as_array();
        if (!row || row->size() != 2 || !row->get(0)->is_number() || !row->get(1)->is_number())
          d.fail("cumulative", "every entry must be [diameter_mm, passing_pct]");
        pts.push_back({*row->get(0)->value<double>(), *row->get(1)->value<double>()});
      }
    } else {
      d.fail("", "give cumulative_csv, cumulative or classes_mm + mass_fractions");
    }
    double dmin = pts.front().diameter_mm, dmax = pts.front().diameter_mm;
    for (const auto& q : pts)
      dmin = std::min(dmin, q.diameter_mm), dmax = std::max(dmax, q.diameter_mm);
    const double lo = d.positive("min_diameter_mm", dmin);
    const double hi = d.positive("max_diameter_mm", dmax);
    const int n = static_cast<int>(d.integer("classes", 36));
    if (n < 1) d.fail("classes", "must be at least 1");
    try {
      classes = discretise(SizeDistribution(pts, lo, hi), n, scale);
    } catch (const std::exception& e) {
      d.fail("", e.what());
    }
  }
  return classes;
}

void read_factory(const CaseContext& c, TomlReader& r, std::size_t index) {
  Model& m = *c.model;
  Factory f;
  f.name = r.name("name", fmt::format("factory{}", index));
  f.material = material_ref(c, r, "material");
  f.box_min = r.vec3("box_min");
  f.box_max = r.vec3("box_max");
  for (int a = 0; a < 3; ++a)
    if (!(f.box_max[a] > f.box_min[a]))
      r.fail("box_max", "every component of box_max must exceed the one of box_min");
  f.mass_rate = r.positive("mass_rate");
  f.start = r.positive("start", 0.0, true);
  f.stop = r.positive("stop", m.duration);
  if (f.stop <= f.start) r.fail("stop", "must be later than start");
  f.interval = r.positive("interval", 0.01);
  f.velocity = r.vec3("velocity", Vec3{});
  const std::uint64_t attempts = r.integer("max_attempts", 60);
  if (attempts < 1 || attempts > 100000)
    r.fail("max_attempts", fmt::format("{} is not in 1 to 100000", attempts),
           "a full box is retried at the next batch anyway; 60 is the default");
  f.max_attempts = static_cast<int>(attempts);
  for (int a = 0; a < 3; ++a)
    if (f.box_max[a] < m.domain_min[a] || f.box_min[a] > m.domain_max[a])
      r.fail("box_min", "the factory's box lies wholly outside the domain",
             "its particles would be lost as soon as they are made");
  f.seed = m.seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull * (index + 1);

  const toml::table* sd = r.table("size_distribution");
  if (!sd)
    r.fail("", "missing size_distribution",
           "size_distribution = { cumulative_csv = \"feed_psd_plant.csv\" }");
  TomlReader d(*sd, r.key_path("size_distribution"), r.file());
  f.classes = read_size_distribution(c, d);
  d.finish();
  double dmax = 0.0, per_volume = 0.0;  // particles per m^3 of solid
  for (const auto& cl : f.classes) {
    dmax = std::max(dmax, cl.diameter);
    per_volume +=
        cl.mass_fraction / (std::numbers::pi / 6.0 * cl.diameter * cl.diameter * cl.diameter);
  }
  for (int a = 0; a < 3; ++a)
    if (f.box_max[a] - f.box_min[a] < dmax)
      r.fail("box_max",
             fmt::format("the box is {:.4g} m across along axis {}, less than its largest "
                         "particle ({:.4g} m): particles would stick out of it",
                         f.box_max[a] - f.box_min[a], a, dmax),
             "widen the box");
  // Particles over the run against what this machine holds (case_file.hpp, memory_estimate():
  // ~1 kB a particle in the engine with its contacts, and its record once a sink takes it).
  const double count = f.mass_rate * (std::min(f.stop, m.duration) - f.start) /
                       m.materials[f.material].density * per_volume;
  const double ram = physical_memory_bytes();
  if (count > 1e8 || (ram > 0.0 && count * k_bytes_per_particle > ram))
    r.fail("mass_rate",
           fmt::format("the factory would make ~{:.3g} particles over the run (~{:.3g} GB, this "
                       "machine has {:.3g} GB)",
                       count, count * k_bytes_per_particle / 1e9, ram / 1e9),
           "check the units: mass_rate is in kg/s");
  f.class_offset = static_cast<std::int32_t>(m.classes.size());
  m.classes.insert(m.classes.end(), f.classes.begin(), f.classes.end());
  m.factories.push_back(std::move(f));
}

void read_sink(const CaseContext& c, TomlReader& r) {
  Sink s;
  s.name = r.name("name");
  for (const auto& o : c.model->sinks)
    if (o.name == s.name) r.fail("name", "sink \"" + s.name + "\" is defined twice");
  SinkBox b{r.vec3("box_min"), r.vec3("box_max")};
  for (int a = 0; a < 3; ++a)
    if (!(b.max[a] > b.min[a]))
      r.fail("box_max", "every component of box_max must exceed the one of box_min");
  s.boxes.push_back(b);
  c.model->sinks.push_back(s);
}

}  // namespace pdem
