// SPDX-License-Identifier: Apache-2.0
#include "analysis/rigs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "analysis/pile.hpp"
#include "geometry/mesh.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

// The last rows of a particle table (t, x, y, z, radius, vx, vy, vz): the pile at the end.
struct Snapshot {
  double t = 0.0;
  std::vector<Vec3> centres, velocities;
  std::vector<double> radii;
};
Snapshot last_snapshot(const CsvTable& tab) {
  const std::size_t ct = tab.column("t"), cx = tab.column("x"), cy = tab.column("y"),
                    cz = tab.column("z"), cr = tab.column("radius"), cvx = tab.column("vx"),
                    cvy = tab.column("vy"), cvz = tab.column("vz");
  Snapshot s;
  if (tab.rows() == 0) return s;
  s.t = tab.number(tab.rows() - 1, ct);
  for (std::size_t k = 0; k < tab.rows(); ++k) {
    if (tab.number(k, ct) != s.t) continue;
    s.centres.push_back({tab.number(k, cx), tab.number(k, cy), tab.number(k, cz)});
    s.velocities.push_back({tab.number(k, cvx), tab.number(k, cvy), tab.number(k, cvz)});
    s.radii.push_back(tab.number(k, cr));
  }
  return s;
}

Snapshot last_snapshot(const fs::path& csv) {
  return last_snapshot(CsvTable(csv));
}

// The mean and sample standard deviation of the finite values (NaN where too few).
std::pair<double, double> mean_spread(const std::vector<double>& v) {
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) sum += x, sum2 += x * x, ++n;
  const double m = n ? sum / static_cast<double>(n) : NAN;
  const double sd =
      n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * m) / static_cast<double>(n - 1))) : NAN;
  return {m, sd};
}

// The lowest and highest z of a mesh's vertices in its t = 0 pose.
std::pair<double, double> z_range(const MeshWall& w) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& v : w.vertices) lo = std::min(lo, v.z), hi = std::max(hi, v.z);
  return {lo, hi};
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The drum: the rig's first mesh, its largest distance from the x axis.
double mantle_radius(const Case& c) {
  if (c.model.meshes.empty()) throw std::runtime_error("the mill rig needs its drum as a mesh");
  return c.model.meshes[0].max_radius_from_axis;
}
double pellet_density(const Case& c) {
  for (const auto& f : c.model.factories) return c.model.materials[f.material].density;
  return c.model.materials[0].density;
}

}  // namespace

Targets read_targets(const std::filesystem::path& file) {
  Targets out;
  const CsvTable tab(file);
  const std::size_t ct = tab.column("test"), cq = tab.column("quantity"), cv = tab.column("target"),
                    cu = tab.column("unit");
  for (std::size_t k = 0; k < tab.rows(); ++k)
    out[{tab.text(k, ct), tab.text(k, cq)}] = {tab.number(k, cv), tab.text(k, cu)};
  return out;
}

double target_of(const Targets& targets, const std::string& test, const std::string& quantity) {
  const auto it = targets.find({test, quantity});
  return it != targets.end() ? it->second.first : NAN;
}
// The still pile's flanks over eight azimuths (both sides of every diameter), fitted between
// 30 % and 80 % of its height; the spread is the sectors' standard deviation. Rest: the median
// pellet speed in the last particle table, which must be far below a pellet's size per second.
RigResult measure_angle_of_repose(const fs::path& dir, const std::string& model, const Case& c,
                                  const Targets& targets, double wall) {
  const Snapshot s = last_snapshot(dir / "particles.csv");
  PileOptions o;
  // Pellets still held inside the lifted tube, above its lower rim, are not the pile's.
  if (!c.model.meshes.empty()) {
    const MeshWall& tube = c.model.meshes[0];
    o.top_z = z_range(tube).first + tube.motion.velocity.z * tube.motion.moved(s.t);
  }
  const PileAngle a = measure_pile_angle(s.centres, s.radii, o);
  int held = 0;
  for (const Vec3& x : s.centres) held += x.z > o.top_z ? 1 : 0;
  std::vector<double> speed;
  for (const Vec3& v : s.velocities) speed.push_back(norm(v));
  RigResult r;
  r.test = "angle_of_repose";
  r.quantity = "angle";
  r.model = model;
  r.unit = "deg";
  r.simulated = a.angle_deg;
  r.spread = a.spread_deg;
  r.target = target_of(targets, r.test, r.quantity);
  r.wall_s = wall;
  r.note = fmt::format(
      "pile {:.0f} mm high, toe at {:.0f} mm; {} sectors fitted; median pellet speed at {:.1f} s "
      "{:.3g} mm/s; {} pellets still in the tube",
      1e3 * a.height, 1e3 * a.toe_radius, a.sectors_fitted, s.t, 1e3 * median(speed), held);
  // The profile, for plotting (radius, height by sector, and whether the fit used it).
  std::ofstream prof(dir / "pile_profile.csv");
  prof << "sector,r_m,h_m,flank\n";
  for (const PilePoint& p : a.surface)
    prof << p.sector << ',' << p.r << ',' << p.h << ',' << (p.flank ? 1 : 0) << '\n';
  return r;
}

// The bench's pile and flow (handling_bench.toml). The bulkhead is the rig's first rectangle;
// its lower edge (x_e, z_e) is where the flow leaves it. The pile: the pellets below that edge
// in the last particle table, in three bands across the flow (each 60 mm, the bulkhead's width
// split in three), its height in 20 mm bins along the flow the highest sphere top of the bin;
// per band the peak, and a line fitted to each flank's bins between 30 % and 80 % of the peak's
// height (upstream: towards the bulkhead). Mean and spread over the bands. The flow angle: the
// direction below horizontal of every pellet moving faster than 0.1 m/s within 30 mm past the
// edge (and at most 50 mm below it) in every particle table; mean and spread over them.
std::vector<RigResult> measure_handling_bench(const fs::path& dir, const std::string& model,
                                              const Case& c, const Targets& targets, double wall) {
  if (c.model.rects.empty())
    throw std::runtime_error("the handling bench needs its bulkhead as the first rectangle");
  const RectWall& bh = c.model.rects[0];
  const Vec3 a = bh.center + bh.u * bh.half_u, b = bh.center - bh.u * bh.half_u;
  const Vec3 edge = a.z < b.z ? a : b;
  const double deg = 180.0 / std::numbers::pi;
  const double band_w = 2.0 * bh.half_v / 3.0, bin = 0.02;
  const CsvTable tab(dir / "particles.csv");  // read once: the last table and every table
  const Snapshot s = last_snapshot(tab);
  double total = 0.0, held = 0.0;  // pellet volumes (one density): all, and not below the edge
  struct Band {
    double height = NAN, peak_x = NAN, up = NAN, down = NAN;
  };
  std::vector<Band> bands(3);
  std::string prof = "band,x_m,h_m,flank\n";
  std::vector<std::map<long, double>> top(3);  // band -> bin -> highest top
  for (std::size_t k = 0; k < s.centres.size(); ++k) {
    const Vec3& x = s.centres[k];
    const double v = std::pow(s.radii[k], 3);
    total += v;
    if (x.z >= edge.z - 0.02) {
      held += v;
      continue;
    }
    const double yb = (x.y - bh.center.y + bh.half_v) / band_w;
    if (yb < 0.0 || yb >= 3.0) continue;
    double& h = top[static_cast<std::size_t>(yb)][std::lround(std::floor(x.x / bin))];
    h = std::max(h, x.z + s.radii[k]);
  }
  auto fit_slope = [](const std::vector<std::pair<double, double>>& pts) {
    if (pts.size() < 2) return std::numeric_limits<double>::quiet_NaN();
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [x, y] : pts) sx += x, sy += y, sxx += x * x, sxy += x * y;
    const double n = static_cast<double>(pts.size()), den = n * sxx - sx * sx;
    return den > 0.0 ? (n * sxy - sx * sy) / den : std::numeric_limits<double>::quiet_NaN();
  };
  for (std::size_t bnd = 0; bnd < 3; ++bnd) {
    if (top[bnd].empty()) continue;
    auto peak = top[bnd].begin();
    for (auto it = top[bnd].begin(); it != top[bnd].end(); ++it)
      if (it->second > peak->second) peak = it;
    Band& B = bands[bnd];
    B.height = peak->second;
    B.peak_x = (static_cast<double>(peak->first) + 0.5) * bin;
    std::vector<std::pair<double, double>> up, down;
    for (const auto& [key, h] : top[bnd]) {
      const double x = (static_cast<double>(key) + 0.5) * bin;
      const bool flank = h >= 0.3 * B.height && h <= 0.8 * B.height;
      if (flank) (key < peak->first ? up : down).emplace_back(x, h);
      prof += fmt::format("{},{:.4f},{:.5f},{}\n", bnd, x, h, flank ? 1 : 0);
    }
    B.up = std::atan(std::abs(fit_slope(up))) * deg;
    B.down = std::atan(std::abs(fit_slope(down))) * deg;
  }
  write_file_atomic(dir / "bench_profile.csv", prof);
  // The flow leaving the edge, over every table.
  const std::size_t cx = tab.column("x"), cz = tab.column("z"), cvx = tab.column("vx"),
                    cvy = tab.column("vy"), cvz = tab.column("vz");
  std::vector<double> flow;
  for (std::size_t k = 0; k < tab.rows(); ++k) {
    const double x = tab.number(k, cx), z = tab.number(k, cz);
    if (x < edge.x || x > edge.x + 0.03 || z > edge.z + 0.01 || z < edge.z - 0.05) continue;
    const Vec3 v{tab.number(k, cvx), tab.number(k, cvy), tab.number(k, cvz)};
    if (norm(v) < 0.1) continue;
    flow.push_back(std::atan2(-v.z, v.x) * deg);
  }
  std::vector<double> h, px, up, down;
  for (const Band& B : bands)
    h.push_back(1e3 * B.height), px.push_back(1e3 * (B.peak_x - edge.x)), up.push_back(B.up),
        down.push_back(B.down);
  const double held_share = total > 0.0 ? held / total : NAN;
  std::vector<RigResult> out;
  auto row = [&](const char* quantity, const char* unit, std::pair<double, double> v,
                 const std::string& note) {
    RigResult r;
    r.test = "handling_bench";
    r.quantity = quantity;
    r.model = model;
    r.unit = unit;
    r.simulated = v.first;
    r.spread = v.second;
    r.target = target_of(targets, r.test, r.quantity);
    r.wall_s = wall;
    r.note = note;
    out.push_back(r);
  };
  const std::string where = fmt::format(
      "at {:.1f} s; {:.1f} % of the pellets' volume still above the bulkhead's lower edge", s.t,
      100.0 * held_share);
  row("pile_height", "mm", mean_spread(h),
      "highest sphere top, three bands across the flow; " + where);
  row("pile_peak_distance", "mm", mean_spread(px), "peak's distance along the flow from the edge");
  row("upstream_angle", "deg", mean_spread(up),
      "flank towards the bulkhead, 30-80 % of the height");
  row("downstream_angle", "deg", mean_spread(down), "flank away from the bulkhead");
  row("flow_angle", "deg", mean_spread(flow),
      fmt::format("below horizontal, {} pellet samples within 30 mm past the edge", flow.size()));
  out.back().extra["held_share"] = held_share;
  return out;
}

// The upper platen (the rig's first mesh) closes on the pellet (its first particle) resting on
// the lower one (the second mesh): its load F from the mesh force table, the total deformation
// alpha = d - gap from the platens' poses. E* = 3F/(d^1/2 alpha^3/2) (the laboratory's formula;
// Hertz for a sphere between two platens gives E* = 1/((1 - nu^2)/E + (1 - nu_p^2)/E_p)) by
// least squares over the rows carrying at least 10 % of the largest load, where the pellet's
// weight (on the lower contact only) shifts alpha by under 1 %. The spread: the standard
// deviation of the row-by-row values over the same rows. force_deformation.csv: every row with
// the fitted Hertz curve.
RigResult measure_compression(const fs::path& dir, const std::string& model, const Case& c,
                              const Targets& targets, double wall) {
  if (c.model.meshes.size() < 2 || c.particles.empty())
    throw std::runtime_error("the compression rig needs two platens (meshes) and a pellet");
  const MeshWall& upper = c.model.meshes[0];
  const MeshWall& lower = c.model.meshes[1];
  const double z_upper0 = z_range(upper).first, z_lower = z_range(lower).second;
  const ParticleInit& pellet = c.particles[0];
  const double d = 2.0 * pellet.radius;
  const CsvTable tab(dir / c.model.output.mesh_forces_csv);
  const std::size_t ct = tab.column("time_s"), cm = tab.column("mesh"), cf = tab.column("fz_N");
  std::vector<double> alpha, force;
  for (std::size_t k = 0; k < tab.rows(); ++k) {
    if (tab.text(k, cm) != upper.name) continue;
    const double t = tab.number(k, ct);
    const double gap = z_upper0 + upper.motion.velocity.z * upper.motion.moved(t) - z_lower;
    alpha.push_back(d - gap);
    force.push_back(tab.number(k, cf));
  }
  const double fmax = force.empty() ? 0.0 : *std::max_element(force.begin(), force.end());
  double sfg = 0.0, sgg = 0.0;
  std::vector<double> each;
  for (std::size_t k = 0; k < alpha.size(); ++k) {
    if (!(alpha[k] > 0.0) || force[k] < 0.1 * fmax) continue;
    const double g = std::sqrt(d) * std::pow(alpha[k], 1.5) / 3.0;
    sfg += force[k] * g, sgg += g * g;
    each.push_back(force[k] / g);
  }
  const double e_star = sgg > 0.0 ? sfg / sgg : NAN;
  double var = 0.0;
  for (double v : each) var += (v - e_star) * (v - e_star);
  const Material& pm = c.model.materials[pellet.material];
  const Material& sm = c.model.materials[upper.common.material];
  const double nu = pm.poisson;
  const double e_contact = 1.0 / ((1.0 - nu * nu) / pm.youngs_modulus +
                                  (1.0 - sm.poisson * sm.poisson) / sm.youngs_modulus);
  RigResult r;
  r.test = "compression";
  r.quantity = "young_modulus";
  r.model = model;
  r.unit = "Pa";
  r.simulated = e_star;
  r.spread = each.size() > 1 ? std::sqrt(var / static_cast<double>(each.size() - 1)) : NAN;
  r.target = target_of(targets, r.test, r.quantity);
  r.wall_s = wall;
  r.extra["young_modulus_times_1_minus_nu2"] = e_star * (1.0 - nu * nu);
  r.extra["input_young_modulus"] = pm.youngs_modulus;
  r.extra["hertz_contact_modulus"] = e_contact;
  r.extra["max_force_N"] = fmax;
  r.extra["max_deformation_mm"] = alpha.empty() ? NAN : 1e3 * alpha.back();
  r.note = fmt::format(
      "{:.1f} mm pellet, {:.2f} mm deformation, {:.3g} N; by the laboratory's formula "
      "E/(1-nu^2); times (1 - nu^2) = {:.4g} MPa against the input E = {:.4g} MPa (Hertz with "
      "these platens: {:.4g} MPa); {} rows fitted",
      1e3 * d, alpha.empty() ? 0.0 : 1e3 * alpha.back(), fmax, 1e-6 * e_star * (1.0 - nu * nu),
      1e-6 * pm.youngs_modulus, 1e-6 * e_contact, each.size());
  std::string csv = "alpha_m,force_N,hertz_fit_N\n";
  for (std::size_t k = 0; k < alpha.size(); ++k) {
    const double fit = alpha[k] > 0.0 ? e_star * std::sqrt(d) * std::pow(alpha[k], 1.5) / 3.0 : 0.0;
    csv += fmt::format("{:.9g},{:.9g},{:.9g}\n", alpha[k], force[k], fit);
  }
  write_file_atomic(dir / "force_deformation.csv", csv);
  return r;
}

// Each free pellet's centre over time: released 1 m above its surface, its rebound the height
// it regains above where it touched; e = sqrt(rebound / drop) per pellet, the mean and spread
// over the sizes per surface (drop.toml: the surface by lane of x). One that never leaves the
// surface again (JKR can hold a slow pellet) counts as e = 0 and is named in the note.
std::vector<RigResult> measure_drop(const fs::path& dir, const std::string& model,
                                    const Targets& targets, double wall) {
  const CsvTable tab(dir / "particles.csv");
  const std::size_t ct = tab.column("t"), cid = tab.column("id"), cx = tab.column("x"),
                    cz = tab.column("z"), cvz = tab.column("vz"), cvx = tab.column("vx"),
                    cr = tab.column("radius");
  struct Track {
    double x = 0.0, z0 = 0.0, r = 0.0, zmax = -1e9;
    bool fixed = true, falling = true, rose = false;
  };
  std::map<long, Track> tracks;
  for (std::size_t k = 0; k < tab.rows(); ++k) {
    Track& tr = tracks[std::lround(tab.number(k, cid))];
    const double z = tab.number(k, cz), vz = tab.number(k, cvz);
    if (tab.number(k, ct) == 0.0) {
      tr.x = tab.number(k, cx), tr.z0 = z, tr.r = tab.number(k, cr);
      continue;
    }
    if (vz != 0.0 || tab.number(k, cvx) != 0.0) tr.fixed = false;
    if (tr.falling && vz > 0.0) tr.falling = false, tr.rose = true;
    if (!tr.falling) tr.zmax = std::max(tr.zmax, z);
  }
  struct Lane {
    const char* test;
    double x_lo, x_hi;
  };
  const Lane lanes[] = {{"drop_1m_steel", -1e9, -0.1},
                        {"drop_1m_rubber", -0.1, 0.1},
                        {"drop_1m_pellet_layer", 0.1, 1e9}};
  std::vector<RigResult> out;
  for (const Lane& lane : lanes) {
    std::vector<double> e;
    std::string sizes;
    int stuck = 0;
    for (const auto& [id, tr] : tracks) {
      if (tr.fixed || tr.x < lane.x_lo || tr.x >= lane.x_hi) continue;
      const double touch = tr.z0 - 1.0;  // released 1 m above the surface
      const double rebound = tr.rose ? std::max(0.0, tr.zmax - touch) : 0.0;
      const double ei = std::sqrt(rebound / 1.0);
      if (!tr.rose || ei < 1e-3) ++stuck;
      e.push_back(ei);
      sizes += fmt::format("{}{:.1f} mm {:.4f}", sizes.empty() ? "" : ", ", 2e3 * tr.r, ei);
    }
    RigResult r;
    r.test = lane.test;
    r.quantity = "restitution";
    r.model = model;
    r.unit = "-";
    std::tie(r.simulated, r.spread) = mean_spread(e);
    r.target = target_of(targets, r.test, r.quantity);
    r.wall_s = wall;
    r.note = fmt::format("by size: {}{}", sizes,
                         stuck > 0 ? fmt::format("; {} stuck (e = 0)", stuck) : std::string());
    out.push_back(r);
  }
  return out;
}

// The drum's cross-section (its axis along x through the origin), in every particle table
// from 3 s on (the drum turns from 1 s): angles from the top, in the direction the drum turns.
// A pellet is in flight when its force is its weight alone (it touches nothing). The bed is
// the rest: its dynamic angle the inclination of its cross-section's principal axis; its toe
// and shoulder the ends of the arc of pellets touching the mantle (the arc's complement is the
// largest empty gap between them). Mean over the tables (angles as circular means), the spread
// the tables' standard deviation. Regime: cataracting when at least 1 % of the pellets are in
// flight; slumping when the bed's centroid swings by more than 10 degrees from table to table
// (it rides up as a lump and falls back); slipping when the bed's surface stays within 10
// degrees of level (the wall slides under it); rolling otherwise.
RigResult measure_mill(const fs::path& dir, const std::string& model, double rpm, const Case& c,
                       const Targets& targets, double wall) {
  const double drum_r = mantle_radius(c);
  const CsvTable tab(dir / "particles.csv");
  const std::size_t ct = tab.column("t"), cy = tab.column("y"), cz = tab.column("z"),
                    cr = tab.column("radius"), cfx = tab.column("fx"), cfy = tab.column("fy"),
                    cfz = tab.column("fz");
  const double rho = pellet_density(c);
  const Vec3 g = c.model.gravity;
  // The drum turns about +x: at the top its surface moves towards -y, so the angle from the
  // top in the direction of turning is atan2(-y, z) (turned the other way: atan2(y, z)).
  const double sense = rpm >= 0.0 ? 1.0 : -1.0;
  auto angle_of = [&](double y, double z) {
    double a = std::atan2(-sense * y, z) * 180.0 / std::numbers::pi;
    return a < 0.0 ? a + 360.0 : a;
  };
  std::map<double, std::vector<std::size_t>> by_time;
  for (std::size_t k = 0; k < tab.rows(); ++k)
    if (tab.number(k, ct) >= 3.0 - 1e-9) by_time[tab.number(k, ct)].push_back(k);
  std::vector<double> dyn, toe, shoulder, flight, centroid;
  for (const auto& [t, ks] : by_time) {
    std::vector<double> arc;
    double n = 0.0, sy = 0.0, sz = 0.0, syy = 0.0, szz = 0.0, syz = 0.0;
    int flying = 0;
    for (const std::size_t k : ks) {
      const double r = tab.number(k, cr), m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
      const Vec3 f{tab.number(k, cfx), tab.number(k, cfy), tab.number(k, cfz)};
      if (norm(f - g * m) <= 1e-9 * norm(g) * m) {
        ++flying;
        continue;
      }
      const double y = tab.number(k, cy), z = tab.number(k, cz);
      n += 1.0, sy += y, sz += z, syy += y * y, szz += z * z, syz += y * z;
      if (std::hypot(y, z) > drum_r - r - 0.5e-3) arc.push_back(angle_of(y, z));
    }
    if (n < 3.0 || arc.size() < 2) continue;
    flight.push_back(static_cast<double>(flying) / static_cast<double>(ks.size()));
    const double my = sy / n, mz = sz / n;
    const double vy = syy / n - my * my, vz = szz / n - mz * mz, cyz = syz / n - my * mz;
    // The principal axis' inclination from level (0-90 degrees).
    const double axis = 0.5 * std::atan2(2.0 * cyz, vy - vz);
    dyn.push_back(std::fabs(std::atan(std::tan(axis))) * 180.0 / std::numbers::pi);
    centroid.push_back(angle_of(my, mz));
    std::sort(arc.begin(), arc.end());
    std::size_t gap = arc.size() - 1;  // the gap after arc[gap] (the last one wraps round)
    double widest = arc.front() + 360.0 - arc.back();
    for (std::size_t q = 0; q + 1 < arc.size(); ++q)
      if (arc[q + 1] - arc[q] > widest) widest = arc[q + 1] - arc[q], gap = q;
    shoulder.push_back(arc[gap]);
    toe.push_back(arc[(gap + 1) % arc.size()]);
  }
  auto mean_sd = [](const std::vector<double>& v, bool circular) -> std::pair<double, double> {
    if (v.empty()) return {NAN, NAN};
    double m = 0.0;
    if (circular) {
      double cs = 0.0, sn = 0.0;
      for (double a : v)
        cs += std::cos(a * std::numbers::pi / 180.0), sn += std::sin(a * std::numbers::pi / 180.0);
      m = std::atan2(sn, cs) * 180.0 / std::numbers::pi;
      if (m < 0.0) m += 360.0;
    } else {
      for (double a : v) m += a;
      m /= static_cast<double>(v.size());
    }
    double ss = 0.0;
    for (double a : v) {
      double d = a - m;
      if (circular) d = std::remainder(d, 360.0);
      ss += d * d;
    }
    return {m, v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0};
  };
  const auto [sh, sh_sd] = mean_sd(shoulder, true);
  const auto [to, to_sd] = mean_sd(toe, true);
  const auto [dy, dy_sd] = mean_sd(dyn, false);
  const auto [fl, fl_sd] = mean_sd(flight, false);
  const auto [ce, ce_sd] = mean_sd(centroid, true);
  const char* regime = fl >= 0.01     ? "cataracting"
                       : ce_sd > 10.0 ? "slumping"
                       : dy < 10.0    ? "slipping"
                                      : "rolling";
  RigResult r;
  r.test = fmt::format("tumbling_{:g}rpm", rpm);
  r.quantity = "shoulder_angle";
  r.model = model;
  r.unit = "deg";
  r.simulated = sh;
  r.spread = sh_sd;
  r.target = target_of(targets, r.test, r.quantity);
  r.wall_s = wall;
  r.extra = {{"dynamic_angle", dy},
             {"dynamic_angle_spread", dy_sd},
             {"toe_angle", to},
             {"toe_angle_spread", to_sd},
             {"flight_share", fl},
             {"regime", regime},
             {"tables", dyn.size()},
             {"drum_radius_m", drum_r},
             {"rpm", rpm}};
  r.note = fmt::format(
      "{}: dynamic angle {:.1f} +- {:.1f} deg, toe {:.0f} +- {:.0f} deg, {:.2f} % in flight, bed "
      "centroid at {:.0f} +- {:.0f} deg ({} tables from 3 s)",
      regime, dy, dy_sd, to, to_sd, 100.0 * fl, ce, ce_sd, dyn.size());
  // A shoulder near 0 (360) is a difference across the wrap.
  if (std::isfinite(r.target) && std::isfinite(r.simulated))
    r.extra["difference"] = std::remainder(r.simulated - r.target, 360.0);
  return r;
}

}  // namespace pdem
