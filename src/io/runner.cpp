// SPDX-License-Identifier: Apache-2.0
#include "io/runner.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "core/guards.hpp"
#include "core/step.hpp"
#include "core/wall_contacts.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/particle_csv.hpp"
#include "io/run_tables.hpp"
#include "io/vtk_writer.hpp"
#include "machines/screen_sensors.hpp"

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
  // Each output is due at the first step whose time t passes its next time less half a step.
  // The loop asks before each step whether one will be due after it (observed()), and then lets
  // that step finish its own work (no deferred half-kick): every output reads a finished state.
  const double half = 0.5 * m.dt;
  auto finished = [&] {
    if (s.kick_pending || s.pairs_pending)
      throw std::logic_error("an output read a step that deferred its second half-kick");
  };
  auto csv_due = [&](double t) {
    return csv && t + half >= static_cast<double>(rc.particles_out) * m.output.particles_interval;
  };
  auto maybe_output = [&] {
    if (!csv) return;
    if (csv_due(s.time)) {
      finished();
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
  auto vtk_due = [&](double t) { return vtk && t + half >= rc.next_vtk; };
  auto maybe_vtk = [&] {
    if (!vtk_due(s.time)) return;
    finished();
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
  auto mesh_due = [&](double t) {
    return !m.output.mesh_forces_csv.empty() &&
           t + half >= static_cast<double>(rc.mesh_out) * m.output.mesh_forces_interval;
  };
  auto maybe_mesh_forces = [&](bool write) {
    if (m.output.mesh_forces_csv.empty()) return;
    if (mesh_due(s.time)) {
      finished();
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
    finished();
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
    finished();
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
  // (not on the step before the last: the end writes one)
  auto checkpoint_due = [&](double t, std::int64_t k) {
    return m.output.checkpoint_interval > 0.0 && t + half >= rc.next_checkpoint && k + 1 < nsteps;
  };
  // Whether anything reads the state after the step that ends at step k, time t: an output due,
  // a finished bin (tables), a checkpoint or the end.
  auto observed = [&](double t, std::int64_t k) {
    return k >= nsteps || csv_due(t) || vtk_due(t) || mesh_due(t) || t + half >= rc.next_streams ||
           checkpoint_due(t, k);
  };
  while (s.step < nsteps && !g_stop) {
    // A step nothing reads leaves its second half-kick to the next step's first pass (the same
    // bits, one pass over the particles fewer); one that an output reads finishes its work. The
    // time after it is computed as step() does.
    const std::int64_t k = s.step + 1;
    step(m, s, /*defer_kick=*/!observed(static_cast<double>(k) * m.dt, k));
    r.steps += 1;
    r.particle_steps += static_cast<double>(particles_in_domain(s));
    maybe_output();
    maybe_vtk();
    maybe_mesh_forces(false);
    if ((r.steps & 31) == 0) guard();
    if (s.time + half >= rc.next_streams) {  // a finished time bin: tables on disk
      r.wall_seconds = wall();
      write_tables("running");
      maybe_mesh_forces(true);
      perf_row();
      rc.next_streams += m.output.streams_interval;
    }
    if (checkpoint_due(s.time, s.step)) {
      while (rc.next_checkpoint <= s.time + half)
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
  finish_step(m, s);  // a run stopped by a signal: its last step may have deferred its kick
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
