// SPDX-License-Identifier: Apache-2.0
#include "io/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <type_traits>

#include "core/big_vector.hpp"
#include "core/guards.hpp"
#include "core/pair_forces.hpp"
#include "core/step.hpp"
#include "core/wall_contacts.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/particle_csv.hpp"
#include "io/vtk_writer.hpp"
#include "machines/screen_sensors.hpp"
#include "pelletdem/version.hpp"
#include "physics/precision.hpp"

namespace pdem {
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) {
  g_stop = 1;
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

// Metres as millimetres the way the case gave them: rounded to the nanometre, so that 18 mm read
// as 0.018 m comes back as 18, not 18.000000000000004.
double to_mm(double m) {
  return std::round(m * 1e9) / 1e6;
}

// A deck's section as run.json lists it (an upper deck's has no stream: what passes it falls
// onto the lower deck).
nlohmann::json section_json(const ScreenSection& sec, bool with_stream) {
  std::vector<double> gaps_mm;
  for (double g : sec.gaps) gaps_mm.push_back(to_mm(g));
  nlohmann::json j = {{"name", sec.name},
                      {"length_m", sec.length},
                      {"built_length_m", sec.built_length},
                      {"gaps_mm", gaps_mm},
                      {"roll_diameter_mm", to_mm(sec.roll_diameter)},
                      {"speed_rpm", sec.speed_rpm},
                      {"rolls", sec.rolls}};
  if (with_stream) j["stream"] = sec.stream;
  return j;
}

// classes.csv: per factory and size class, the target mass fraction and what was inserted.
std::string classes_csv(const Model& m, const State& s) {
  std::string t =
      "factory,class,diameter_mm,lower_mm,upper_mm,target_mass_fraction,inserted_count,"
      "inserted_kg,inserted_mass_fraction\n";
  for (std::size_t f = 0; f < m.factories.size(); ++f) {
    const Factory& fac = m.factories[f];
    const FactoryState& fs = s.factories[f];
    for (std::size_t k = 0; k < fac.classes.size(); ++k) {
      const SizeClass& c = fac.classes[k];
      t += fmt::format("{},{},{:.6g},{:.6g},{:.6g},{:.9g},{},{:.9g},{:.9g}\n", fac.name,
                       fac.class_offset + static_cast<int>(k), 1e3 * c.diameter, 1e3 * c.lower,
                       1e3 * c.upper, c.mass_fraction, fs.class_count[k], fs.class_kg[k],
                       fs.inserted_kg > 0 ? fs.class_kg[k] / fs.inserted_kg : 0.0);
    }
  }
  return t;
}

// streams.csv: mass and count collected per sink and size class in each time bin (long format).
std::string streams_csv(const Case& kase, const State& s) {
  const Model& m = kase.model;
  // A screen's table also gives each row as t/h per whole screen (the slice's rate scaled by
  // width over simulated width), so that no one rescales by hand.
  const ScreenInfo& si = kase.screen;
  const bool screen = si.present && si.simulated_width > 0.0;
  const double to_screen_tph = screen ? 3.6 * si.width / si.simulated_width : 0.0;
  std::string t = std::string("t_start,t_end,sink,class,diameter_mm,mass_kg,count") +
                  (screen ? ",screen_tph\n" : "\n");
  const double w = m.output.streams_interval;
  // At least one bin, however long the interval against the run (a run shorter than a
  // billionth of its interval would round to none). The last step ends up to a step past the
  // duration: that sliver joins the last bin instead of making a bin of its own.
  const std::size_t nbin =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil((s.time - m.dt) / w - 1e-9)));
  const std::size_t ncls = m.classes.size() + 1;  // last column: particles without a class
  for (std::size_t k = 0; k < m.sinks.size(); ++k) {
    std::vector<double> kg(nbin * ncls, 0.0);
    std::vector<std::uint64_t> cnt(nbin * ncls, 0);
    for (const auto& rec : s.sinks[k].records) {
      const std::size_t b = std::min(nbin - 1, static_cast<std::size_t>(rec.time / w));
      const std::size_t c =
          rec.size_class >= 0 ? static_cast<std::size_t>(rec.size_class) : ncls - 1;
      kg[b * ncls + c] += rec.mass;
      cnt[b * ncls + c] += 1;
    }
    for (std::size_t b = 0; b < nbin; ++b)
      for (std::size_t c = 0; c < ncls; ++c) {
        if (c + 1 == ncls && cnt[b * ncls + c] == 0) continue;
        const double dmm = c + 1 < ncls ? 1e3 * m.classes[c].diameter : 0.0;
        const double t0 = static_cast<double>(b) * w;
        const double t1 = std::min(s.time, t0 + w);
        t += fmt::format("{:.6g},{:.6g},{},{},{:.6g},{:.9g},{}", t0, t1, m.sinks[k].name,
                         c + 1 < ncls ? static_cast<long>(c) : -1L, dmm, kg[b * ncls + c],
                         cnt[b * ncls + c]);
        if (screen)
          t += fmt::format(",{:.6g}", t1 > t0 ? kg[b * ncls + c] / (t1 - t0) * to_screen_tph : 0.0);
        t += '\n';
      }
  }
  return t;
}

// collected.csv: every particle a sink took, in the order taken.
// With an upper deck, `through_upper`: 1 for a particle that fell through its gaps.
std::string collected_csv(const Case& c, const State& s) {
  const Model& m = c.model;
  const bool upper = c.screen.upper_deck.present;
  std::string t = upper ? "t,id,sink,class,diameter_mm,mass_kg,x,y,z,through_upper\n"
                        : "t,id,sink,class,diameter_mm,mass_kg,x,y,z\n";
  for (std::size_t k = 0; k < m.sinks.size(); ++k)
    for (const auto& r : s.sinks[k].records) {
      t += fmt::format("{:.9g},{},{},{},{:.6g},{:.9g},{:.9g},{:.9g},{:.9g}", r.time, r.id,
                       m.sinks[k].name, r.size_class, 1e3 * r.diameter, r.mass, r.pos.x, r.pos.y,
                       r.pos.z);
      t += upper ? fmt::format(",{}\n", (r.flags & k_through_upper) ? 1 : 0) : "\n";
    }
  return t;
}

nlohmann::json run_json(const Case& c, const State& s, const RunSummary& r, int threads,
                        const char* status) {
  const Model& m = c.model;
  double in_domain_kg = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    if (!(s.p.flags[i] & k_removed)) in_domain_kg += s.p.mass[i];
  nlohmann::json collected = nlohmann::json::object(), collected_kg = nlohmann::json::object();
  std::uint64_t ncollected = 0;
  for (std::size_t k = 0; k < m.sinks.size(); ++k) {
    collected[m.sinks[k].name] = s.sinks[k].count;
    collected_kg[m.sinks[k].name] = s.sinks[k].kg;
    ncollected += s.sinks[k].count;
  }
  const std::uint64_t in_domain = particles_in_domain(s);
  nlohmann::json j;
  j["version"] = k_version;
  j["case"] = m.source;
  j["case_hash"] = c.hash;
  j["status"] = status;
  j["steps"] = r.steps;
  j["dt"] = m.dt;
  j["rayleigh_time"] = c.rayleigh_time;
  j["dt_fraction_of_rayleigh"] = c.rayleigh_time > 0 ? m.dt / c.rayleigh_time : 0.0;
  j["dt_rule"] = c.dt_rule;
  j["duration"] = m.duration;
  j["simulated_time"] = s.time;
  j["particle_steps"] = r.particle_steps;
  j["wall_seconds"] = r.wall_seconds;
  j["particle_steps_per_second"] = r.wall_seconds > 0 ? r.particle_steps / r.wall_seconds : 0.0;
  j["threads"] = threads;
  j["pair_kernel"] = pair_kernel_name(PairKernel::block);  // which vector width ran the pairs
  // The contact law's coefficients: "mixed" (rounded to float, physics/precision.hpp) or "double"
  // (a build with -DPDEM_LAW_DOUBLE=ON).
  j["law_precision"] = std::is_same_v<LawCoef, CoefDouble> ? "double" : "mixed";
  // Whether the large arrays got huge pages (core/big_vector.hpp): "madvise" or "always" yes.
  j["transparent_huge_pages"] = huge_page_mode();
  j["neighbour_rebuilds"] = s.rebuilds;
  j["skin"] = m.skin;
  j["skin_steps"] = m.skin_steps;
  j["skin_check"] = m.skin_check_local ? "local" : "global";
  j["lists_kept"] = s.lists_kept;
  // Steps whose first pass also did the analytic walls (State::walls_fused; the others: rebuilds
  // forced by insertions or by the particles' shares missing).
  j["walls_in_first_pass"] = s.walls_in_first_pass;
  j["pairs_in_first_pass"] = s.pairs_in_first_pass;
  // The fused pair passes: each thread's busy seconds, and the share of the slowest thread's
  // time the others spent waiting for it (0: even; the shares follow the measured time).
  {
    const ShareTiming& st = s.share_timing;
    j["thread_busy_seconds"] = st.busy_total;
    double sum = 0.0;
    for (const double b : st.busy_total) sum += b;
    const auto nt = static_cast<double>(st.busy_total.size());
    j["thread_wait_fraction"] =
        st.slowest_total > 0.0 && nt > 1.0 ? 1.0 - sum / (nt * st.slowest_total) : 0.0;
  }
  j["engine_bytes"] = engine_bytes(s);
  {  // the physics as the case gave it, for the report and for whoever reruns it
    nlohmann::json mats = nlohmann::json::array(), inter = nlohmann::json::array();
    for (const Material& mat : m.materials)
      mats.push_back({{"name", mat.name},
                      {"density", mat.density},
                      {"poisson", mat.poisson},
                      {"youngs_modulus", mat.youngs_modulus},
                      {"shear_modulus", mat.shear_modulus}});
    for (std::size_t a = 0; a < m.nmat(); ++a)
      for (std::size_t b = a; b < m.nmat(); ++b) {
        if (!m.pair_defined[a * m.nmat() + b]) continue;
        const PairParams& pp = m.pair(a, b);
        inter.push_back({{"pair", {m.materials[a].name, m.materials[b].name}},
                         {"restitution", pp.restitution},
                         {"static_friction", pp.mu_s},
                         {"rolling_friction", pp.mu_r},
                         {"surface_energy", pp.gamma},
                         {"cohesion_energy_density", pp.cohesion},
                         {"e_star", pp.e_star},
                         {"g_star", pp.g_star}});
      }
    j["contact"] = {{"model", k_normal_names[static_cast<int>(m.normal)]},
                    {"rolling", k_rolling_names[static_cast<int>(m.rolling)]},
                    {"materials", mats},
                    {"interactions", inter}};
  }
  j["particles"] = in_domain;
  j["balance"] = {
      {"inserted", s.balance.inserted},
      {"in_domain", in_domain},
      {"lost", s.balance.lost},
      {"collected", collected},
      {"inserted_kg", s.balance.inserted_kg},
      {"in_domain_kg", in_domain_kg},
      {"lost_kg", s.balance.lost_kg},
      {"collected_kg", collected_kg},
      {"crushed", s.balance.crushed},
      {"crushed_kg", s.balance.crushed_kg},
      {"exact", s.balance.inserted == in_domain + s.balance.lost + ncollected + s.balance.crushed}};
  nlohmann::json crushed = nlohmann::json::array();
  for (const CrushRecord& cr : s.crushed)
    crushed.push_back({{"time", cr.time},
                       {"id", cr.id},
                       {"diameter_mm", 1e3 * cr.diameter},
                       {"mass_kg", cr.mass},
                       {"position", {cr.pos.x, cr.pos.y, cr.pos.z}},
                       {"speed", norm(cr.vel)},
                       {"overlap_fraction", cr.overlap_fraction},
                       {"partner_id", cr.partner_id},
                       {"partner_diameter_mm", 1e3 * cr.partner_diameter}});
  j["crushed"] = std::move(crushed);
  j["guard_overlap_action"] =
      m.guard_overlap_action == Model::OverlapAction::crush ? "crush" : "stop";
  nlohmann::json fac = nlohmann::json::array();
  for (std::size_t f = 0; f < m.factories.size(); ++f)
    fac.push_back({{"name", m.factories[f].name},
                   {"target_kg",
                    m.factories[f].mass_rate * std::max(0.0, std::min(s.time, m.factories[f].stop) -
                                                                 s.factories[f].owed_from)},
                   {"inserted_kg", s.factories[f].inserted_kg},
                   {"inserted", s.factories[f].inserted},
                   {"shortfall_kg", s.factories[f].shortfall_kg}});
  j["factories"] = fac;
  j["streams_interval"] = m.output.streams_interval;
  if (c.screen.present) {
    const ScreenInfo& si = c.screen;
    nlohmann::json streams = nlohmann::json::array(), sections = nlohmann::json::array();
    for (const auto& st : si.streams) streams.push_back({{"sink", st.sink}, {"kind", st.kind}});
    for (const auto& sec : si.sections) sections.push_back(section_json(sec, true));
    j["screen"] = {{"domain", si.domain},
                   {"width_m", si.width},
                   {"simulated_width_m", si.simulated_width},
                   {"sector_factor", si.sector_factor},
                   {"feed_tph", si.feed_tph},
                   {"inclination_deg", si.inclination_deg},
                   {"fines_below_mm", to_mm(si.fines_below)},
                   {"coarse_above_mm", to_mm(si.coarse_above)},
                   {"rolls", si.rolls},
                   {"deck_length_m", si.deck_length},
                   {"streams", streams},
                   {"sections", sections}};
    if (si.upper_deck.present) {
      const UpperDeckInfo& u = si.upper_deck;
      nlohmann::json us = nlohmann::json::array();
      for (const auto& sec : u.sections) us.push_back(section_json(sec, false));
      j["screen"]["upper_deck"] = {{"kind", u.kind},       {"inclination_deg", u.inclination_deg},
                                   {"height_m", u.height}, {"start_m", u.start},
                                   {"rolls", u.rolls},     {"deck_length_m", u.deck_length},
                                   {"sections", us}};
    }
    if (si.car.present) {
      const CarInfo& k = si.car;
      nlohmann::json hearth = nlohmann::json::array();  // the hearth factory's classes
      for (const auto& f : m.factories)
        if (f.name == "hearth")
          for (std::size_t q = 0; q < f.classes.size(); ++q)
            hearth.push_back(f.class_offset + static_cast<int>(q));
      j["screen"]["car"] = {{"speed_m_s", k.speed},
                            {"bed_height_m", k.bed_height},
                            {"floor_z_m", k.floor_z},
                            {"x_start_m", k.x_start},
                            {"x_end_m", k.x_end},
                            {"discharge_x_m", k.discharge_x},
                            {"hearth_height_m", k.hearth_height},
                            {"hold_length_m", k.hold_length},
                            {"hearth_classes", hearth},
                            {"windows", k.windows},
                            {"window_length_m", k.window_length},
                            {"window_x0_m", k.window_x0},
                            {"y_min_m", m.domain_min.y},
                            {"y_max_m", m.domain_max.y},
                            {"periodic_y", m.periodic[1]},
                            {"slab_m", k.slab},
                            {"measure_from_s", k.measure_from},
                            {"measure_interval_s", k.measure_interval},
                            {"gas_velocity_m_s", k.gas_velocity},
                            {"gas_viscosity_pa_s", k.gas_viscosity},
                            {"gas_density_kg_m3", k.gas_density},
                            {"sphericity", k.sphericity},
                            {"tortuosity_exponent", k.tortuosity_exponent},
                            {"particles_csv", m.output.particles_csv}};
    }
    if (!si.plant.empty()) {
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
      nlohmann::json figs = nlohmann::json::array();
      for (const auto& f : si.plant)
        figs.push_back({{"key", f.key},
                        {"value", num(f.value)},
                        {"low", num(f.low)},
                        {"high", num(f.high)},
                        {"note", f.note}});
      j["screen"]["plant"] = {{"source", si.plant_source}, {"figures", figs}};
    }
  }
  nlohmann::json t = nlohmann::json::object();
  for (int ph = 0; ph < k_phase_count; ++ph) t[k_phase_names[ph]] = s.phase_seconds[ph];
  j["timings"] = t;
  j["warnings"] = c.warnings;
  return j;
}

// The time loop of run_case(), with its outputs. `rc` holds the runner's counters: fresh, or
// those of the checkpoint the run resumes from (whose outputs it then goes on writing).
void run_steps(const Case& c, const RunOptions& opt, State& s, RunCounters& rc, RunSummary& r,
               int threads, bool resumed) {
  const bool imported = !rc.started_checkpoint.empty();
  const Model& m = c.model;
  namespace fs = std::filesystem;
  const fs::path out(opt.out_dir);
  std::unique_ptr<ParticleCsv> csv;
  if (!m.output.particles_csv.empty()) {
    const std::string path = (out / m.output.particles_csv).string();
    csv = resumed ? std::make_unique<ParticleCsv>(path, rc.particles_csv_bytes)
                  : std::make_unique<ParticleCsv>(path);
  }
  const std::int64_t nsteps = static_cast<std::int64_t>(std::ceil(m.duration / m.dt - 1e-9));
  auto maybe_output = [&] {
    if (!csv) return;
    const double next = static_cast<double>(rc.particles_out) * m.output.particles_interval;
    if (s.time + 0.5 * m.dt >= next) {
      finish_step(m, s);
      csv->write(s);
      rc.particles_out =
          static_cast<std::int64_t>(std::floor(s.time / m.output.particles_interval + 0.5)) + 1;
    }
    rc.particles_csv_bytes = csv->bytes();
  };
  std::unique_ptr<VtkSeries> vtk;
  if (m.output.vtk_interval > 0.0) {
    vtk = std::make_unique<VtkSeries>(out);
    if (c.screen.present) vtk->set_size_categories({c.screen.fines_below, c.screen.coarse_above});
    if (resumed) vtk->restore(rc.vtk_particles, rc.vtk_walls);
  }
  auto maybe_vtk = [&] {
    if (!vtk || s.time + 0.5 * m.dt < rc.next_vtk) return;
    finish_step(m, s);
    rc.next_vtk += m.output.vtk_interval;
    // The particle series starts with the first frame that holds a particle (a fed screen is
    // empty at t = 0, and ParaView opens a series at its first frame); the walls start at once.
    if (vtk->particle_frames() == 0 && s.p.size() == s.removed_pending) {
      // nothing to show yet
    } else if (s.removed_pending == 0) {
      vtk->write_particles(s.time, s.p);
    } else {  // leave out the collected and lost particles still in the arrays
      std::vector<std::uint32_t> keep;
      for (std::size_t i = 0; i < s.p.size(); ++i)
        if (!(s.p.flags[i] & k_removed)) keep.push_back(static_cast<std::uint32_t>(i));
      Particles alive = s.p;
      alive.permute(keep);
      vtk->write_particles(s.time, alive);
    }
    std::vector<VtkMesh> meshes;
    for (std::size_t k = 0; k < m.meshes.size(); ++k)
      meshes.push_back({&m.meshes[k], s.mesh_vertices[k]});
    VtkWalls walls{m.planes, m.rects, m.boxes, m.cylinders, meshes};
    walls.plane_size = norm(m.domain_max - m.domain_min);
    walls.plane_center = (m.domain_min + m.domain_max) * 0.5;
    vtk->write_walls(s.time, walls);
    rc.vtk_particles = vtk->particle_frame_list();
    rc.vtk_walls = vtk->wall_frame_list();
  };
  // The force on every mesh (mesh_reactions()), one row per mesh and output time.
  if (!resumed) rc.mesh_rows = "time_s,mesh,fx_N,fy_N,fz_N,contacts\n";
  // A row when one is due; the file (rewritten whole) when `write` asks for it.
  auto maybe_mesh_forces = [&](bool write) {
    if (m.output.mesh_forces_csv.empty()) return;
    const double next = static_cast<double>(rc.mesh_out) * m.output.mesh_forces_interval;
    if (s.time + 0.5 * m.dt >= next) {
      finish_step(m, s);
      const std::vector<MeshReaction> rs = mesh_reactions(m, s);
      for (std::size_t k = 0; k < rs.size(); ++k)
        rc.mesh_rows += fmt::format("{:.9g},{},{:.9g},{:.9g},{:.9g},{}\n", s.time, m.meshes[k].name,
                                    rs[k].force.x, rs[k].force.y, rs[k].force.z, rs[k].contacts);
      rc.mesh_out =
          static_cast<std::int64_t>(std::floor(s.time / m.output.mesh_forces_interval + 0.5)) + 1;
    }
    if (write) write_file_atomic(out / m.output.mesh_forces_csv, rc.mesh_rows);
  };
  if (resumed && m.output.checkpoint_interval > 0.0)  // its own interval, which may be new
    rc.next_checkpoint = (std::floor(s.time / m.output.checkpoint_interval + 1e-9) + 1.0) *
                         m.output.checkpoint_interval;
  if (!resumed) {
    if (imported) {  // the outputs go on from the checkpoint's time, on the case's own grids
      const double t0 = s.time, w = m.output.streams_interval;
      if (csv) rc.particles_out = std::llround(t0 / m.output.particles_interval);
      if (!m.output.mesh_forces_csv.empty())
        rc.mesh_out = std::llround(t0 / m.output.mesh_forces_interval);
      rc.next_vtk = t0;
      rc.next_streams = (std::floor(t0 / w + 1e-9) + 1.0) * w;
    } else {
      rc.next_streams = m.output.streams_interval;
    }
    rc.next_checkpoint = s.time + m.output.checkpoint_interval;
    maybe_output();
    maybe_vtk();
    maybe_mesh_forces(false);
  }
  // The tables, and run.json with them, so that a killed run's folder says how far it got and
  // its tables and balance agree.
  std::string last_checkpoint = r.resumed_checkpoint;  // file name, for run.json
  double checkpoint_time = r.resumed_from;             // s, its time
  // The tables are written once per step: a checkpoint on a bin's step (or at the end) rewrites
  // only run.json, to name it.
  std::int64_t tables_step = -1;
  auto write_tables = [&](const char* status) {
    finish_step(m, s);
    if (tables_step != s.step) {
      tables_step = s.step;
      if (!m.factories.empty()) write_file_atomic(out / "classes.csv", classes_csv(m, s));
      if (!m.sinks.empty()) {
        write_file_atomic(out / m.output.streams_csv, streams_csv(c, s));
        write_file_atomic(out / "collected.csv", collected_csv(c, s));
      }
    }
    nlohmann::json j = run_json(c, s, r, threads, status);
    if (!last_checkpoint.empty()) {
      j["checkpoint"] = last_checkpoint;
      // This session's checkpoints: how many, the seconds spent writing them, the last one's size.
      j["checkpoint_writes"] = {{"count", r.checkpoints},
                                {"seconds", r.checkpoint_seconds},
                                {"last_bytes", r.checkpoint_bytes}};
    }
    if (resumed) j["resumed_from_time"] = r.resumed_from;
    if (imported)
      j["started_from"] = {{"checkpoint", rc.started_checkpoint}, {"time", rc.started_from}};
    write_file_atomic(out / "run.json", j.dump(2) + "\n");
  };

  const bool tty = isatty(STDERR_FILENO) != 0;
  // Wall time counts on from the sessions before a resumption.
  const auto t0 = std::chrono::steady_clock::now() -
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(rc.wall_seconds));
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // performance.csv: cumulative wall time and work at each streams bin, so that the cost of any
  // window of the run (e.g. after the fill) can be read off; rewritten with the tables.
  // Then the seconds of each named phase of the step so far (`<phase>_s`: run.json's timings at
  // the last row), so that a window's cost can be split (how much the rebuilds take, say).
  if (!resumed) {
    rc.performance =
        "time_s,wall_s,particles,steps,particle_steps,neighbour_rebuilds,pair_list_entries";
    for (const char* name : k_phase_names) rc.performance += fmt::format(",{}_s", name);
    rc.performance += '\n';
  }
  auto perf_row = [&] {
    if (r.steps == rc.performance_steps) return;
    rc.performance_steps = r.steps;
    rc.performance +=
        fmt::format("{:.6g},{:.6f},{},{},{:.0f},{},{}", s.time, wall(), particles_in_domain(s),
                    r.steps, r.particle_steps, s.rebuilds, s.pairs.j.size());
    for (const double sec : s.phase_seconds) rc.performance += fmt::format(",{:.6f}", sec);
    rc.performance += '\n';
    write_file_atomic(out / "performance.csv", rc.performance);
  };
  if (!resumed) perf_row();
  // A checkpoint of the state after this step (its deferred half-kick finished first, which
  // changes no bit of what follows), with run.json rewritten to name it.
  auto checkpoint = [&](const char* status) {
    if (m.output.keep_checkpoints <= 0) return;
    finish_step(m, s);
    r.wall_seconds = wall();
    rc.steps = r.steps;
    rc.particle_steps = r.particle_steps;
    rc.wall_seconds = r.wall_seconds;
    const auto w0 = std::chrono::steady_clock::now();
    const fs::path file = write_checkpoint(out, c, s, rc, m.output.keep_checkpoints);
    r.checkpoint_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    r.checkpoints += 1;
    std::error_code ec;
    r.checkpoint_bytes = fs::file_size(file, ec);
    last_checkpoint = fs::relative(file, out).generic_string();
    checkpoint_time = s.time;
    write_tables(status);
  };
  // The screen's sensors (machines/screen_sensors.hpp), then the guards (core/guards.hpp), every
  // 32 steps: a run gone wrong stops with a diagnosis, the particles as they were then
  // (failure_particles.vtp, for ParaView) and the last checkpoint named, instead of writing
  // nonsense to its end.
  auto guard = [&] {
    screen_sensors(c.screen, m, s);
    std::optional<std::string> finding;
    if (m.guard_overlap_action == Model::OverlapAction::crush && any_pinched(m, s)) {
      finish_step(m, s);
      const std::size_t before = s.crushed.size();
      crush_pinched(m, s);
      for (std::size_t k = before; k < s.crushed.size(); ++k)
        if (k < 10)
          fmt::print(stderr, "warning: {}{}\n", describe(s.crushed[k]),
                     k == 9 ? " (further ones: run.json \"crushed\")" : "");
      const double limit = m.guard_crush_limit * static_cast<double>(s.balance.inserted);
      if (s.balance.crushed > 10 && static_cast<double>(s.balance.crushed) > limit)
        finding = fmt::format(
            "{} particles have been crushed of {} inserted, more than "
            "simulation.guard_crush_limit = {:.3g} of them (the last: {}); a healthy run crushes "
            "a pellet now and then in a nip, not a share of its feed (simulation.dt too large, "
            "a material too soft for the loads, particles placed inside each other?)",
            s.balance.crushed, s.balance.inserted, m.guard_crush_limit, describe(s.crushed.back()));
    }
    if (!finding) finding = check_guards(m, s);
    if (!finding) return;
    std::string saved;
    try {
      write_particles_vtp(out / "failure_particles.vtp", s.time, s.p);
      saved = "; the particles at that moment: failure_particles.vtp";
    } catch (const std::exception&) {
    }
    if (last_checkpoint.empty())
      throw std::runtime_error(fmt::format(
          "the run went wrong: {}{}. No checkpoint was written before it: correct the case (a "
          "smaller simulation.dt, stiffer materials, a gentler start) and rerun it",
          *finding, saved));
    throw std::runtime_error(fmt::format(
        "the run went wrong: {}{}. The last checkpoint before it is {} (t = {:.6g} s): start the "
        "corrected case (a smaller simulation.dt, ...) from it with --from-checkpoint {}, or rerun "
        "it. For a checkpoint just before the failure, --resume this folder with --set "
        "output.checkpoint_interval={:.3g}: the run repeats itself bit for bit up to it",
        *finding, saved, last_checkpoint, checkpoint_time, (out / last_checkpoint).string(),
        32.0 * m.dt));
  };
  auto last_report = t0;
  std::int64_t last_steps = r.steps;
  double rate_ema = 0.0;  // steps per wall second, recent
  while (s.step < nsteps && !g_stop) {
    // The second half-kick joins the next step's first pass; every output finishes it first.
    step(m, s, /*defer_kick=*/true);
    r.steps += 1;
    r.particle_steps += static_cast<double>(particles_in_domain(s));
    maybe_output();
    maybe_vtk();
    maybe_mesh_forces(false);
    if ((r.steps & 31) == 0) guard();
    if (s.time + 0.5 * m.dt >= rc.next_streams) {  // a finished time bin: tables on disk
      r.wall_seconds = wall();
      write_tables("running");
      maybe_mesh_forces(true);
      perf_row();
      rc.next_streams += m.output.streams_interval;
    }
    // (not on the step before the last: the end writes one)
    if (m.output.checkpoint_interval > 0.0 && s.time + 0.5 * m.dt >= rc.next_checkpoint &&
        s.step + 1 < nsteps) {
      while (rc.next_checkpoint <= s.time + 0.5 * m.dt)
        rc.next_checkpoint += m.output.checkpoint_interval;
      checkpoint("running");
    }
    if ((r.steps & 63) == 0 && !opt.quiet) {
      const auto now = std::chrono::steady_clock::now();
      const double since = std::chrono::duration<double>(now - last_report).count();
      if (wall() - rc.wall_seconds > 3.0 && since >= (tty ? 1.0 : 60.0)) {
        // The ETA from the recent rate (the last ~30 s of wall time), not the average since the
        // start: a filling screen slows as its particles multiply.
        const double recent = static_cast<double>(r.steps - last_steps) / since;
        const double w = std::min(1.0, since / 30.0);
        rate_ema = rate_ema > 0.0 ? (1.0 - w) * rate_ema + w * recent : recent;
        last_report = now;
        last_steps = r.steps;
        const double rate = rate_ema;
        const double eta = static_cast<double>(nsteps - s.step) / rate;
        fmt::print(stderr, "{}t = {:.4g} / {:.4g} s  particles {}  {:.0f} steps/s  ETA {}{}",
                   tty ? "\r" : "", s.time, m.duration, particles_in_domain(s), rate,
                   format_duration(eta), tty ? "   " : "\n");
      }
    }
  }
  finish_step(m, s);
  if (!opt.quiet && tty && last_report != t0) fmt::print(stderr, "\n");
  r.wall_seconds = wall();
  r.interrupted = g_stop != 0;
  const char* status = r.interrupted ? "interrupted" : "complete";
  write_tables(status);
  maybe_mesh_forces(true);
  perf_row();          // the end, unless a bin just ended there
  checkpoint(status);  // where an interrupted run resumes, or a finished one goes on longer
}

}  // namespace

RunSummary run_case(const Case& c, const RunOptions& opt) {
  const Model& m = c.model;
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const int threads = omp_get_max_threads();
  namespace fs = std::filesystem;
  const fs::path out(opt.out_dir);
  if (std::error_code ec; !fs::create_directories(out, ec) && ec)
    throw std::runtime_error("cannot make the output folder " + out.string() + ": " + ec.message());
  // The screen as built, labelled (the report shows it beside the case).
  if (!opt.screen_svg.empty()) write_file_atomic(out / "screen.svg", opt.screen_svg);

  State s;
  RunCounters rc;
  RunSummary r;
  bool resumed = false;
  if (opt.resume) {
    std::optional<LoadedCheckpoint> ck = load_checkpoint(out, c);
    if (!ck)
      throw std::runtime_error(fmt::format(
          "--resume: {} holds no checkpoint (the run wrote none before it stopped, or it is "
          "another folder); run the case without --resume",
          (out / "checkpoints").string()));
    for (const auto& why : ck->skipped)
      fmt::print(stderr, "warning: skipped a checkpoint that does not read back: {}\n", why);
    s = std::move(ck->state);
    rc = std::move(ck->counters);
    r.steps = rc.steps;
    r.particle_steps = rc.particle_steps;
    r.wall_seconds = rc.wall_seconds;
    r.resumed_from = s.time;
    r.resumed_checkpoint = fs::relative(ck->file, out).generic_string();
    resumed = true;
    if (!opt.quiet)
      fmt::print(stderr, "resuming from {} at t = {:.6g} s (step {})\n",
                 fs::relative(ck->file, out).generic_string(), s.time, s.step);
  } else if (!opt.from_checkpoint.empty()) {
    LoadedCheckpoint ck = import_checkpoint(opt.from_checkpoint, c);
    s = std::move(ck.state);
    rc = std::move(ck.counters);
    rc.started_checkpoint = fs::absolute(ck.file).lexically_normal().string();
    rc.started_from = s.time;
    initialize(m, s);
    if (!opt.quiet)
      fmt::print(stderr, "starting from {} at t = {:.6g} s ({} particles)\n", rc.started_checkpoint,
                 s.time, particles_in_domain(s));
    write_file_atomic(out / "run.json", run_json(c, s, r, threads, "running").dump(2) + "\n");
  } else {
    for (const auto& pi : c.particles) add_particle(m, s, pi);
    initialize(m, s);
    write_file_atomic(out / "run.json", run_json(c, s, r, threads, "running").dump(2) + "\n");
  }
  r.resumed = resumed;
  g_stop = 0;
  auto old_int = std::signal(SIGINT, on_signal);
  auto old_term = std::signal(SIGTERM, on_signal);
  try {
    run_steps(c, opt, s, rc, r, threads, resumed);
  } catch (const std::exception& e) {
    // The folder says the run failed and why (if it can still be written).
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    try {
      nlohmann::json j = run_json(c, s, r, threads, "failed");
      j["error"] = e.what();
      write_file_atomic(out / "run.json", j.dump(2) + "\n");
    } catch (const std::exception&) {
    }
    throw;
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  return r;
}

}  // namespace pdem
