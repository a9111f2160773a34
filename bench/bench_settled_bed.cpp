// SPDX-License-Identifier: Apache-2.0
// bench_settled_bed: cost of one step of a settled bed of green pellets, with the calibrated
// materials and the plant feed of B. Barbabela e Silva, "Modelling and optimization of green
// pellets classification on roller screens using the discrete element method", MSc dissertation,
// COPPE/UFRJ, 2017.
//
// For each N: a steel box is filled with N pellets drawn from the plant feed curve (5.9-20 mm,
// mass-weighted) on a loose jittered cubic lattice (no overlaps), the bed settles under gravity
// once (JKR + constant-torque rolling friction, the calibrated values; a wider neighbour skin
// while it falls), and the settled State is kept. Each thread count then times R repetitions of
// M steps, each from a copy of the settled bed after W warm-up steps, interleaved with the other
// thread counts; the fastest repetition is reported. Results: particle-steps per second,
// microseconds per particle-step (and its ratio to the smallest N), the per-phase split of
// step(), process CPU time over wall time (near the thread count when the run had its cores) and
// a checksum of the final positions that must be the same for every thread count and repetition
// (a project goal). With --interleave every bed is built first and the N are timed in turn within
// each of R rounds, so that a shared machine's slow minutes fall on every N alike; the cost
// against the smallest N is then also given as the median over rounds of the ratio within a
// round. See bench/RESULTS.md.
//
// Usage: bench_settled_bed [--n N[,N...]]... [--threads T[,T...]] [--steps M] [--reps R]
//        [--warmup W] [--json FILE] [--settle-time S] [--settle-vrms V] [--layers L]
//        [--skin-factor F] [--skin-steps S] [--skin-check C] [--settle-skin-factor F]
//        [--dt-factor F] [--seed K] [--psd FILE] [--bed-cache DIR] [--interleave]
//        [--round-psteps P] [--jkr-law default|contact_radius]
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/model.hpp"
#include "core/neighbour.hpp"
#include "core/state.hpp"
#include "core/step.hpp"
#include "scene/size_distribution.hpp"

namespace {

using pdem::Vec3;

struct Options {
  std::vector<long> n;
  std::vector<int> threads;
  long steps = 200;
  long warmup = 50;
  int reps = 8;              // timed repetitions from the same settled bed; the fastest is reported
  double settle_time = 0.6;  // s, longest simulated settling
  double settle_vrms = 2e-3;        // m/s, settled when the rms speed falls below
  int layers = 12;                  // lattice layers before settling (sets the bed depth)
  double skin_factor = 0.1;         // base skin as a fraction of r_min
  double skin_steps = 30.0;         // flow-tuned skin shares, as a case file's default
  bool skin_check_local = true;     // simulation.skin_check = "local" (the default) or "global"
  bool fused_pairs = true;          // Model::engine.fused_pairs
  double settle_skin_factor = 0.5;  // skin while settling (fewer rebuilds in the fall), of r_min
  double dt_factor = 0.25;          // dt as a fraction of the Rayleigh time of the smallest pellet
  // --jkr-law: "default" (the case files' defaults) or "contact_radius" (rolling resistance on
  // the repulsive part, stiffnesses from the JKR contact radius: the law before the rigs
  // settled it), so that a build's cost can be compared on the same physics as an older one's.
  std::string jkr_law = "default";
  std::uint64_t seed = 20240601;
  std::string psd_file;  // empty: the built-in plant curve
  std::string json_file;
  std::string bed_cache;      // empty: settle every time
  bool interleave = false;    // every bed built first, then the N taken in turn within each round
  double round_psteps = 4e7;  // --interleave: particle-steps timed per N in each round
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "bench_settled_bed: %s (see --help)\n", msg.c_str());
  std::exit(2);
}

template <class T>
std::vector<T> parse_list(const std::string& flag, const std::string& text) {
  std::vector<T> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || v <= 0.0 || v != std::floor(v)) throw std::invalid_argument("");
      out.push_back(static_cast<T>(v));
    } catch (const std::exception&) {
      usage_error(flag + ": \"" + item + "\" is not a positive integer");
    }
    start = end + 1;
  }
  return out;
}

double parse_positive(const std::string& flag, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && v > 0.0 && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  usage_error(flag + ": \"" + text + "\" is not a positive number");
}

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "bench_settled_bed: time step() on a settled bed of green pellets.\n"
          "  --n N[,N...]       particle counts, repeatable (default 5000,10000,20000,40000)\n"
          "  --threads T[,...]  OpenMP thread counts (default 1,2)\n"
          "  --steps M          timed steps per repetition (default 200)\n"
          "  --warmup W         untimed steps before timing (default 50)\n"
          "  --reps R           timed repetitions, each from the settled bed; best reported "
          "(default 8)\n"
          "  --settle-time S    longest simulated settling, s (default 0.6)\n"
          "  --settle-vrms V    settled below this rms speed, m/s (default 0.002)\n"
          "  --layers L         lattice layers, sets bed depth (default 12)\n"
          "  --skin-factor F    neighbour skin as a fraction of r_min (default 0.1)\n"
          "  --skin-steps S     skin shares that last S steps at each particle's speed relative\n"
          "                     to the mean flow, capped at r_max/4, as a case file's\n"
          "                     simulation.skin_steps (default 30; 0: every particle gets skin/2)\n"
          "  --skin-check C     local (the default) or global, as simulation.skin_check\n"
          "  --fused-pairs B    on (the default) or off: the pair forces in the next step's\n"
          "                     first pass (Model::engine.fused_pairs), or in a pass of their own\n"
          "  --settle-skin-factor F  skin while settling, of r_min (default 0.5)\n"
          "  --dt-factor F      time step as a fraction of the Rayleigh time (default 0.25)\n"
          "  --jkr-law L        default, or contact_radius: JKR rolling on the repulsive part and\n"
          "                     stiffnesses from the contact radius (the law before the rigs)\n"
          "  --seed K           size and jitter seed\n"
          "  --psd FILE         size curve CSV (default: the built-in plant curve)\n"
          "  --json FILE        also write the results as JSON\n"
          "  --bed-cache DIR    keep each settled bed in DIR and start from it next time\n"
          "                     (particles only: contact memory re-forms in the warm-up)\n"
          "  --interleave       build every bed first, then time them in rounds: each round\n"
          "                     takes every N and thread count once, in an order rotated\n"
          "                     from round to round, so that a slow minute of a shared\n"
          "                     machine falls on all of them; reports the fastest round and\n"
          "                     the median over rounds of each N's cost against the\n"
          "                     smallest N's in the same round (R rounds)\n"
          "  --round-psteps P   with --interleave: at least P particle-steps timed per N and\n"
          "                     thread count in a round, as repetitions of M steps from the\n"
          "                     settled bed (default 4e7: one repetition of 100 steps at 4e5)\n");
      std::exit(0);
    }
    if (a == "--interleave") {
      o.interleave = true;
      continue;
    }
    if (i + 1 >= argc) usage_error(a + " needs a value (or unknown flag)");
    const std::string v = argv[++i];
    if (a == "--n") {
      for (long n : parse_list<long>(a, v)) o.n.push_back(n);
    } else if (a == "--threads") {
      o.threads = parse_list<int>(a, v);
    } else if (a == "--steps") {
      o.steps = parse_list<long>(a, v).at(0);
    } else if (a == "--warmup") {
      o.warmup = v == "0" ? 0 : parse_list<long>(a, v).at(0);
    } else if (a == "--reps") {
      o.reps = parse_list<int>(a, v).at(0);
    } else if (a == "--settle-time") {
      o.settle_time = parse_positive(a, v);
    } else if (a == "--settle-vrms") {
      o.settle_vrms = parse_positive(a, v);
    } else if (a == "--layers") {
      o.layers = parse_list<int>(a, v).at(0);
    } else if (a == "--skin-factor") {
      o.skin_factor = parse_positive(a, v);
    } else if (a == "--skin-steps") {
      o.skin_steps = v == "0" ? 0.0 : parse_positive(a, v);
    } else if (a == "--skin-check") {
      if (v != "local" && v != "global") usage_error("--skin-check takes local or global");
      o.skin_check_local = v == "local";
    } else if (a == "--fused-pairs") {
      if (v != "on" && v != "off") usage_error("--fused-pairs takes on or off");
      o.fused_pairs = v == "on";
    } else if (a == "--settle-skin-factor") {
      o.settle_skin_factor = parse_positive(a, v);
    } else if (a == "--dt-factor") {
      o.dt_factor = parse_positive(a, v);
    } else if (a == "--jkr-law") {
      if (v != "default" && v != "contact_radius")
        usage_error("--jkr-law takes default or contact_radius");
      o.jkr_law = v;
    } else if (a == "--seed") {
      o.seed = static_cast<std::uint64_t>(parse_list<long>(a, v).at(0));
    } else if (a == "--psd") {
      o.psd_file = v;
    } else if (a == "--json") {
      o.json_file = v;
    } else if (a == "--bed-cache") {
      o.bed_cache = v;
    } else if (a == "--round-psteps") {
      o.round_psteps = parse_positive(a, v);
    } else {
      usage_error("unknown flag " + a);
    }
  }
  if (o.n.empty()) o.n = {5000, 10000, 20000, 40000};
  if (o.threads.empty()) o.threads = {1, 2};
  return o;
}

// ---------------------------------------------------------------------------------------------
// Scene: the calibrated materials and pairs (data/materials.toml), steel box, pellets on a lattice.

constexpr std::uint16_t k_pellet = 0, k_steel = 1;
constexpr double k_d_min_mm = 5.9, k_d_max_mm = 20.0;

pdem::Material material(const char* name, double density, double poisson, double shear) {
  pdem::Material m;
  m.name = name;
  m.density = density;
  m.poisson = poisson;
  m.shear_modulus = shear;
  m.youngs_modulus = 2.0 * shear * (1.0 + poisson);
  return m;
}

void set_pair(pdem::Model& m, std::size_t a, std::size_t b, double e, double mu_s, double mu_r,
              double gamma) {
  const std::size_t n = m.nmat();
  for (const std::size_t k : {a * n + b, b * n + a}) {
    pdem::PairParams& p = m.pairs[k];
    p.restitution = e;
    p.mu_s = mu_s;
    p.mu_r = mu_r;
    p.gamma = gamma;
    pdem::mix_pair(m.materials[a], m.materials[b], p);
    m.pair_defined[k] = 1;
  }
}

struct Box {
  double side = 0.0;     // m, square footprint
  double spacing = 0.0;  // m, lattice pitch
  int per_side = 0;      // lattice sites along x and y
};

pdem::Model make_model(const Box& box, double lattice_height, double skin_factor,
                       const Options& o) {
  pdem::Model m;
  m.name = "bench_settled_bed";
  m.materials = {material("pellet", 3150.0, 0.25, 1.8e6), material("steel", 7800.0, 0.25, 70e9)};
  const std::size_t nm = m.nmat();
  m.pairs.assign(nm * nm, pdem::PairParams{});
  m.pair_defined.assign(nm * nm, 0);
  set_pair(m, k_pellet, k_pellet, 0.05, 0.30, 0.10, 1.5);  // data/materials.toml
  set_pair(m, k_pellet, k_steel, 0.08, 0.35, 0.25, 0.5);   // data/materials.toml
  pdem::mix_pair(m.materials[k_steel], m.materials[k_steel], m.pairs[k_steel * nm + k_steel]);
  m.normal = pdem::NormalModel::jkr;
  m.rolling = pdem::RollingModel::constant_torque;
  if (o.jkr_law == "contact_radius")
    for (pdem::PairParams& p : m.pairs) p.roll_mode = 0.0, p.stiff_overlap = 0.0;

  const double L = box.side;
  auto wall = [&](Vec3 point, Vec3 normal) {
    pdem::PlaneWall w;
    w.point = point;
    w.normal = normal;
    w.material = k_steel;
    m.planes.push_back(w);
  };
  wall({0, 0, 0}, {0, 0, 1});  // floor
  wall({0, 0, 0}, {1, 0, 0});
  wall({L, 0, 0}, {-1, 0, 0});
  wall({0, 0, 0}, {0, 1, 0});
  wall({0, L, 0}, {0, -1, 0});
  const double margin = 0.02;
  m.domain_min = {-margin, -margin, -margin};
  m.domain_max = {L + margin, L + margin, lattice_height + 2.0 * margin};
  m.gravity = {0, 0, -9.81};

  const double r_min = 0.5e-3 * k_d_min_mm, r_max = 0.5e-3 * k_d_max_mm;
  m.dt = o.dt_factor * pdem::rayleigh_time(m.materials[k_pellet], r_min);
  m.skin = skin_factor * r_min;
  m.skin = pdem::effective_skin(m, r_max);
  // The case file's defaults (io/case_file.cpp): shares for skin_steps steps, capped at r_max/4.
  m.skin_steps = o.skin_steps;
  m.skin_check_local = o.skin_check_local;
  m.engine.fused_pairs = o.fused_pairs;
  m.skin_cap = std::max(0.5 * m.skin, 0.25 * r_max);
  m.seed = 0;
  return m;
}

struct Bed {
  pdem::Model model;
  pdem::State state;
  Box box;
  double mean_d_mm = 0.0;
  double settle_sim_s = 0.0;
  double settle_wall_s = 0.0;
  double vrms = 0.0;
  double bed_height = 0.0;  // m, top of the 95th-percentile particle
  std::int64_t settle_rebuilds = 0;
};

double rms_speed(const pdem::State& s) {
  double mass = 0.0;
  for (double m : s.p.mass) mass += m;
  return mass > 0.0 ? std::sqrt(2.0 * pdem::kinetic_energy(s) / mass) : 0.0;
}

// The settled-bed cache (--bed-cache): a bed's particles, every field of Particles by name with
// its element size and raw bytes, after a header of the settling's figures. A file is named by
// the options that shape the bed, so another setting settles anew; one that does not match the
// running build's fields (a field added or resized since) is settled anew too and replaced.
struct CacheHeader {
  char magic[8] = {'P', 'D', 'E', 'M', 'B', 'E', 'D', '1'};
  std::uint64_t n = 0, next_id = 0, rebuilds = 0, step = 0;
  double time = 0.0, mean_d_mm = 0.0, settle_sim_s = 0.0, settle_wall_s = 0.0;
};

std::string cache_path(long n, const Options& o) {
  char key[512];
  std::snprintf(key, sizeof key, "n%ld_seed%llu_layers%d_t%.6g_v%.6g_sk%.6g_dt%.6g_psd[%s]%s", n,
                static_cast<unsigned long long>(o.seed), o.layers, o.settle_time, o.settle_vrms,
                o.settle_skin_factor, o.dt_factor, o.psd_file.c_str(),
                o.jkr_law == "default" ? "" : ("_jkr" + o.jkr_law).c_str());
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a of the key
  for (const char* c = key; *c != '\0'; ++c) {
    h ^= static_cast<unsigned char>(*c);
    h *= 1099511628211ull;
  }
  char name[96];
  std::snprintf(name, sizeof name, "/bed_n%ld_%016llx.bin", n, static_cast<unsigned long long>(h));
  return o.bed_cache + name;
}

void save_bed(const std::string& path, const Bed& bed) {
  const std::string tmp = path + ".tmp";
  std::ofstream out(tmp, std::ios::binary);
  CacheHeader hd;
  hd.n = bed.state.p.size();
  hd.next_id = bed.state.next_id;
  hd.rebuilds = static_cast<std::uint64_t>(bed.settle_rebuilds);
  hd.step = static_cast<std::uint64_t>(bed.state.step);
  hd.time = bed.state.time;
  hd.mean_d_mm = bed.mean_d_mm;
  hd.settle_sim_s = bed.settle_sim_s;
  hd.settle_wall_s = bed.settle_wall_s;
  out.write(reinterpret_cast<const char*>(&hd), sizeof hd);
  auto field = [&](const char* name, std::uint32_t elem, const void* data, std::size_t count) {
    const auto len = static_cast<std::uint32_t>(std::strlen(name));
    out.write(reinterpret_cast<const char*>(&len), sizeof len);
    out.write(name, len);
    out.write(reinterpret_cast<const char*>(&elem), sizeof elem);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(elem * count));
  };
  const pdem::Particles& p = bed.state.p;
#define PDEM_SAVE(type, name, comment) field(#name, sizeof(type), p.name.data(), p.name.size());
  PDEM_PARTICLE_FIELDS(PDEM_SAVE)
#undef PDEM_SAVE
  out.close();
  if (!out || std::rename(tmp.c_str(), path.c_str()) != 0)
    std::fprintf(stderr, "bench_settled_bed: could not write the bed cache %s\n", path.c_str());
}

// The cached bed into `bed` (its model already made); false when there is none or it does not
// match this build.
bool load_bed(const std::string& path, Bed& bed) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  CacheHeader hd, want;
  in.read(reinterpret_cast<char*>(&hd), sizeof hd);
  if (!in || std::memcmp(hd.magic, want.magic, sizeof hd.magic) != 0) return false;
  pdem::Particles& p = bed.state.p;
  p.resize(hd.n);
  bool ok = true;
  auto field = [&](const char* name, std::uint32_t elem, void* data, std::size_t count) {
    std::uint32_t len = 0, size = 0;
    in.read(reinterpret_cast<char*>(&len), sizeof len);
    std::string got(len < 64 ? len : 0, '\0');
    in.read(got.data(), static_cast<std::streamsize>(got.size()));
    in.read(reinterpret_cast<char*>(&size), sizeof size);
    if (!in || got != name || size != elem) {
      ok = false;
      return;
    }
    in.read(static_cast<char*>(data), static_cast<std::streamsize>(elem * count));
    ok = ok && static_cast<bool>(in);
  };
#define PDEM_LOAD(type, name, comment) \
  if (ok) field(#name, sizeof(type), p.name.data(), p.name.size());
  PDEM_PARTICLE_FIELDS(PDEM_LOAD)
#undef PDEM_LOAD
  if (!ok) {
    bed.state = pdem::State{};
    return false;
  }
  bed.state.next_id = static_cast<std::uint32_t>(hd.next_id);
  bed.state.step = static_cast<std::int64_t>(hd.step);
  bed.state.time = hd.time;
  bed.settle_rebuilds = static_cast<std::int64_t>(hd.rebuilds);
  bed.mean_d_mm = hd.mean_d_mm;
  bed.settle_sim_s = hd.settle_sim_s;
  bed.settle_wall_s = hd.settle_wall_s;
  return true;
}

// The bed's rms speed, height and timed skin, once it has settled (or was read from the cache).
void finish_bed(Bed& bed, double lattice_height, const Options& o) {
  bed.vrms = rms_speed(bed.state);
  std::vector<double> tops;
  for (std::size_t i = 0; i < bed.state.p.size(); ++i)
    tops.push_back(bed.state.p.pos[i].z + bed.state.p.radius[i]);
  std::sort(tops.begin(), tops.end());
  bed.bed_height = tops.empty() ? 0.0 : tops[(tops.size() - 1) * 95 / 100];
  // The benchmark's own skin from here on; the next step rebuilds the lists with it (contact
  // memory is carried over by particle ids).
  bed.model.skin = make_model(bed.box, lattice_height, o.skin_factor, o).skin;
  bed.state.needs_rebuild = true;
}

Bed build_and_settle(long n, const Options& o, const pdem::SizeDistribution& psd) {
  Bed bed;
  // Lattice: pitch d_max + 5 %, `layers` layers, square footprint holding n / layers columns.
  Box& box = bed.box;
  box.spacing = 1.05e-3 * k_d_max_mm;
  box.per_side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n) / o.layers)));
  box.side = box.per_side * box.spacing;
  const long per_layer = static_cast<long>(box.per_side) * box.per_side;
  const long nlayers = (n + per_layer - 1) / per_layer;
  const double lattice_height = static_cast<double>(nlayers) * box.spacing;
  // Settle with a wider skin: in the fall every particle moves ~0.15 mm a step and the timed skin
  // would rebuild the lists almost every step. The timed model differs only in its skin.
  bed.model = make_model(box, lattice_height, o.settle_skin_factor, o);
  const std::string cache = o.bed_cache.empty() ? std::string() : cache_path(n, o);
  if (!cache.empty() && load_bed(cache, bed)) {
    std::fprintf(stderr, "  settled bed read from %s\n", cache.c_str());
    pdem::initialize(bed.model, bed.state);
    finish_bed(bed, lattice_height, o);
    return bed;
  }

  std::mt19937_64 rng(o.seed ^ static_cast<std::uint64_t>(n));
  double sum_d = 0.0;
  for (long k = 0; k < n; ++k) {
    const double d = 1e-3 * psd.sample_by_mass(rng);
    const double r = 0.5 * d;
    const long ix = k % box.per_side, iy = (k / box.per_side) % box.per_side, iz = k / per_layer;
    // Jitter inside the site so that the sphere stays inside its cube: no overlap, no stacking.
    const double slack = 0.9 * (0.5 * box.spacing - r);
    auto jitter = [&] { return slack * (2.0 * pdem::uniform_open01(rng) - 1.0); };
    pdem::ParticleInit init;
    init.material = k_pellet;
    init.radius = r;
    init.pos = {(static_cast<double>(ix) + 0.5) * box.spacing + jitter(),
                (static_cast<double>(iy) + 0.5) * box.spacing + jitter(),
                (static_cast<double>(iz) + 0.5) * box.spacing + jitter()};
    pdem::add_particle(bed.model, bed.state, init);
    sum_d += d;
  }
  bed.mean_d_mm = 1e3 * sum_d / static_cast<double>(n);

  const auto t0 = std::chrono::steady_clock::now();
  pdem::initialize(bed.model, bed.state);
  const long check_every = 200;
  const long max_steps = static_cast<long>(std::ceil(o.settle_time / bed.model.dt));
  // A minimum of 0.1 s so the bed cannot be "settled" before it has fallen.
  const long min_steps = static_cast<long>(std::ceil(0.1 / bed.model.dt));
  long k = 0;
  for (; k < max_steps; ++k) {
    pdem::step(bed.model, bed.state);
    if ((k + 1) % check_every == 0) {
      bed.vrms = rms_speed(bed.state);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr,
                   "  settle N=%ld: t=%.3f s  v_rms=%.2e m/s  rebuilds=%lld  pairs=%zu  (%.0f s)\n",
                   n, bed.state.time, bed.vrms, static_cast<long long>(bed.state.rebuilds),
                   bed.state.pairs.j.size(), wall);
      if (k + 1 >= min_steps && bed.vrms < o.settle_vrms) {
        ++k;
        break;
      }
    }
  }
  bed.settle_sim_s = bed.state.time;
  bed.settle_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bed.settle_rebuilds = bed.state.rebuilds;
  if (!cache.empty()) save_bed(cache, bed);
  finish_bed(bed, lattice_height, o);
  return bed;
}

// ---------------------------------------------------------------------------------------------
// Timing.

struct Run {
  long n = 0;
  int threads = 0;
  long steps = 0;
  double wall_s = 0.0;
  double cpu_s = 0.0;  // process CPU time: near threads * wall_s when the run had the cores
  double particle_steps_per_s = 0.0;
  double us_per_particle_step = 0.0;
  long long rebuilds = 0;
  double pairs_per_particle = 0.0;     // neighbour-list entries (i < j) per particle
  double contacts_per_particle = 0.0;  // active pair contacts per particle (coordination / 2)
  std::array<double, pdem::k_phase_count> phase_s{};
  std::uint64_t checksum = 0;
  double bytes_per_particle = 0.0;  // engine_bytes / n after the timed steps
  bool repeatable = true;           // every repetition ended bit-identical
  long minor_faults = 0;            // page faults in the timed steps
  std::vector<double> rep_walls;    // s, every repetition
  // --interleave: us per particle-step in every round, its median, and the median over rounds of
  // the ratio to the smallest N's cost in the same round (same thread count).
  std::vector<double> round_us;
  double median_us = 0.0;
  double median_ratio = 0.0;
  int subreps = 1;  // repetitions of `steps` steps that made one round's figure
};

std::uint64_t position_checksum(const pdem::State& s) {
  // FNV-1a over the bit patterns of id and position, in index order.
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](std::uint64_t v) {
    for (int b = 0; b < 8; ++b) {
      h ^= (v >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    mix(s.p.id[i]);
    for (int c = 0; c < 3; ++c) {
      std::uint64_t bits = 0;
      const double v = s.p.pos[i][c];
      std::memcpy(&bits, &v, sizeof bits);
      mix(bits);
    }
  }
  return h;
}

std::size_t active_contacts(const pdem::State& s) {
  std::size_t c = 0;
  for (const auto& h : s.pairs.history) c += h.active() ? 1 : 0;
  return c;
}

// The 1, 5 and 15 minute load averages: the machine may be shared, so results carry them.
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return in ? a + " " + b + " " + c : "n/a";
}

// Minor page faults of the process so far: a timed step that faults allocates (or first touches)
// memory, a cost that grows with N and that a steady run would not pay again.
long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// One timed repetition: a copy of the settled bed, `warmup` untimed steps, `steps` timed ones.
Run time_once(const Bed& bed, int threads, const Options& o) {
  omp_set_num_threads(threads);
  pdem::State s = bed.state;  // the settled bed, untouched for the next run
  for (long k = 0; k < o.warmup; ++k) pdem::step(bed.model, s);
  s.phase_seconds.fill(0.0);
  const std::int64_t rebuilds0 = s.rebuilds;
  const long faults0 = minor_faults();
  const double cpu0 = process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  // As a run steps (io/runner.cpp): each second half-kick joined to the next step's first pass.
  for (long k = 0; k < o.steps; ++k) pdem::step(bed.model, s, /*defer_kick=*/true);
  pdem::finish_step(bed.model, s);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = process_cpu_seconds() - cpu0;
  const long faults = minor_faults() - faults0;
  Run r;
  r.n = static_cast<long>(s.p.size());
  r.threads = threads;
  r.steps = o.steps;
  r.wall_s = wall;
  r.cpu_s = cpu;
  r.minor_faults = faults;
  const double psteps = static_cast<double>(r.n) * static_cast<double>(o.steps);
  r.particle_steps_per_s = psteps / wall;
  r.us_per_particle_step = 1e6 * wall / psteps;
  r.rebuilds = static_cast<long long>(s.rebuilds - rebuilds0);
  r.pairs_per_particle = static_cast<double>(s.pairs.j.size()) / static_cast<double>(r.n);
  r.contacts_per_particle = static_cast<double>(active_contacts(s)) / static_cast<double>(r.n);
  r.phase_s = s.phase_seconds;
  r.checksum = position_checksum(s);
  r.bytes_per_particle = static_cast<double>(pdem::engine_bytes(s)) / static_cast<double>(r.n);
  return r;
}

// For every thread count, the fastest of `reps` repetitions, the thread counts interleaved within
// each round so that they see the same machine (it may be shared: the minimum is the estimate
// least disturbed by other load). Every repetition starts from the settled bed, so every one does
// the same work and must end in the same state.
std::vector<Run> time_runs(const Bed& bed, const Options& o) {
  std::vector<Run> best(o.threads.size());
  std::vector<std::vector<double>> walls(o.threads.size());
  std::vector<bool> repeatable(o.threads.size(), true);
  for (int k = 0; k < o.reps; ++k) {
    for (std::size_t t = 0; t < o.threads.size(); ++t) {
      const Run r = time_once(bed, o.threads[t], o);
      std::fprintf(stderr,
                   "    rep %d, %d thread(s): %.3f s (%.3f us/particle-step), cpu/wall %.2f, "
                   "load average %s\n",
                   k + 1, o.threads[t], r.wall_s, r.us_per_particle_step, r.cpu_s / r.wall_s,
                   load_average().c_str());
      if (k > 0 && r.checksum != best[t].checksum) repeatable[t] = false;
      if (k == 0 || r.wall_s < best[t].wall_s) best[t] = r;
      walls[t].push_back(r.wall_s);
    }
  }
  for (std::size_t t = 0; t < o.threads.size(); ++t) {
    best[t].rep_walls = walls[t];
    best[t].repeatable = repeatable[t];
  }
  return best;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// --interleave: R rounds, each timing every bed at every thread count once. A round's figure for
// one N is the wall time over the particle-steps of enough repetitions of M steps (each from the
// settled bed, as time_once) to reach `round_psteps`, so that a small N is timed about as long as
// a large one and a slow minute weighs on both alike. The order of the beds is rotated by one
// each round and reversed every other round, so no N always follows the largest (whose run
// leaves the caches cold) or always comes first. Returns one Run per N and thread count, N-major
// as time_runs' results are pushed: the fastest round's, with every round's cost, their median
// and the median of the per-round ratio to the smallest N.
std::vector<Run> time_interleaved(const std::vector<Bed>& beds, const Options& o) {
  const std::size_t nb = beds.size(), nt = o.threads.size();
  std::vector<Run> best(nb * nt);
  std::vector<std::uint64_t> checksum(nb * nt, 0);  // every repetition must end in these bits
  std::vector<bool> repeatable(nb * nt, true);
  std::vector<std::vector<double>> us(nb * nt);  // every round's cost; empty before the first
  std::size_t smallest = 0;
  for (std::size_t b = 0; b < nb; ++b)
    if (beds[b].state.p.size() < beds[smallest].state.p.size()) smallest = b;
  for (int k = 0; k < o.reps; ++k) {
    std::vector<std::size_t> order(nb);
    for (std::size_t b = 0; b < nb; ++b) order[b] = (b + static_cast<std::size_t>(k)) % nb;
    if (k % 2 == 1) std::reverse(order.begin(), order.end());
    for (const std::size_t b : order) {
      const double psteps_one =
          static_cast<double>(beds[b].state.p.size()) * static_cast<double>(o.steps);
      const int subreps = std::max(1, static_cast<int>(std::ceil(o.round_psteps / psteps_one)));
      for (std::size_t t = 0; t < nt; ++t) {
        const std::size_t slot = b * nt + t;
        const bool first_round = us[slot].empty();
        double wall = 0.0, cpu = 0.0;
        Run last;
        for (int s = 0; s < subreps; ++s) {
          last = time_once(beds[b], o.threads[t], o);
          wall += last.wall_s;
          cpu += last.cpu_s;
          if (first_round && s == 0) checksum[slot] = last.checksum;
          if (last.checksum != checksum[slot]) repeatable[slot] = false;
        }
        const double sample = 1e6 * wall / (psteps_one * subreps);
        std::fprintf(stderr,
                     "    round %d, N=%zu, %d thread(s): %d x %ld steps, %.4f us/particle-step, "
                     "cpu/wall %.2f, load average %s\n",
                     k + 1, beds[b].state.p.size(), o.threads[t], subreps, o.steps, sample,
                     cpu / wall, load_average().c_str());
        if (first_round || sample < best[slot].us_per_particle_step) {
          best[slot] = last;
          best[slot].wall_s = wall / subreps;  // per repetition, as time_runs reports
          best[slot].cpu_s = cpu / subreps;
          best[slot].us_per_particle_step = sample;
          best[slot].particle_steps_per_s = 1e6 / sample;
        }
        best[slot].subreps = subreps;
        us[slot].push_back(sample);
      }
    }
  }
  for (std::size_t b = 0; b < nb; ++b)
    for (std::size_t t = 0; t < nt; ++t) {
      Run& r = best[b * nt + t];
      r.repeatable = repeatable[b * nt + t];
      r.round_us = us[b * nt + t];
      r.median_us = median(r.round_us);
      std::vector<double> ratios;
      const std::vector<double>& base = us[smallest * nt + t];
      for (std::size_t k = 0; k < r.round_us.size(); ++k) ratios.push_back(r.round_us[k] / base[k]);
      r.median_ratio = median(ratios);
      for (double u : r.round_us)
        r.rep_walls.push_back(1e-6 * u * static_cast<double>(r.n) * static_cast<double>(o.steps));
    }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse_args(argc, argv);
  std::vector<pdem::PassingPoint> curve = {{5.0, 0.6},   {6.3, 1.0},   {8.0, 2.2},   {10.0, 9.2},
                                           {12.5, 38.8}, {16.0, 87.4}, {20.0, 100.0}};
  try {
    if (!o.psd_file.empty()) curve = pdem::read_passing_curve_csv(o.psd_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_settled_bed: %s\n", e.what());
    return 1;
  }
  const pdem::SizeDistribution psd(curve, k_d_min_mm, k_d_max_mm);
  const int max_threads = *std::max_element(o.threads.begin(), o.threads.end());

  std::printf("bench_settled_bed: calibrated green pellets, plant curve %.1f-%.1f mm by mass\n",
              k_d_min_mm, k_d_max_mm);
  std::printf(
      "JKR + constant-torque rolling; best of %d x %ld timed steps after %ld warm-up; "
      "dt %.2f T_R; omp max %d; load average %s\n",
      o.reps, o.steps, o.warmup, o.dt_factor, omp_get_max_threads(), load_average().c_str());
  const std::string load_start = load_average();

  std::vector<Run> runs;
  nlohmann::json jbeds = nlohmann::json::array();
  bool deterministic = true;
  // One N's runs (one per thread count): printed, checked against the first thread count's bits,
  // kept for the summary.
  auto report = [&](const std::vector<Run>& timed) {
    std::uint64_t first_checksum = 0;
    for (std::size_t t = 0; t < timed.size(); ++t) {
      const Run& r = timed[t];
      if (t == 0) first_checksum = r.checksum;
      const bool same = r.checksum == first_checksum && r.repeatable;
      deterministic = deterministic && same;
      std::printf(
          "  threads %d: %.3f s for %ld steps: %.4g particle-steps/s, %.3f us/particle-step, "
          "%lld rebuilds, coordination %.2f, checksum %016llx%s\n",
          r.threads, r.wall_s, r.steps, r.particle_steps_per_s, r.us_per_particle_step, r.rebuilds,
          2.0 * r.contacts_per_particle, static_cast<unsigned long long>(r.checksum),
          t == 0 ? "" : (same ? " (same)" : " (DIFFERS)"));
      std::printf("    repetitions (s):");
      for (double w : r.rep_walls) std::printf(" %.3f", w);
      std::printf("; best has cpu/wall %.2f%s; load average %s\n", r.cpu_s / r.wall_s,
                  r.repeatable ? "" : " (NOT bit-identical)", load_average().c_str());
      std::printf(
          "    memory: %.0f bytes per particle in the engine's arrays, %.2f list entries, %ld page "
          "faults in the timed steps\n",
          r.bytes_per_particle, r.pairs_per_particle, r.minor_faults);
      std::printf("    phases:");
      double total = 0.0;
      for (double v : r.phase_s) total += v;
      for (int ph = 0; ph < pdem::k_phase_count; ++ph)
        std::printf(" %s %.1f%%", pdem::k_phase_names[ph], 100.0 * r.phase_s[ph] / total);
      std::printf("\n");
      std::fflush(stdout);
      runs.push_back(r);
      if (r.median_us > 0.0) {
        std::printf("    rounds (us/particle-step):");
        for (double u : r.round_us) std::printf(" %.4f", u);
        std::printf(
            "; median %.4f, median ratio to the smallest N in the same round %.3f (%d x "
            "%ld steps a round)\n",
            r.median_us, r.median_ratio, r.subreps, r.steps);
      }
      std::fflush(stdout);
    }
  };
  std::vector<Bed> beds;  // --interleave: every bed, timed after the last is built
  for (long n : o.n) {
    std::fprintf(stderr, "N=%ld: building and settling on %d threads\n", n, max_threads);
    omp_set_num_threads(max_threads);
    Bed bed = build_and_settle(n, o, psd);
    const pdem::Model& m = bed.model;
    std::printf(
        "\nN=%ld  box %.3f m square, bed %.3f m deep, mean d %.2f mm, dt %.3g s, skin %.3g mm\n"
        "  settled: %.3f s simulated in %.1f s wall, v_rms %.2e m/s, %lld rebuilds, %zu lost\n",
        n, bed.box.side, bed.bed_height, bed.mean_d_mm, m.dt, 1e3 * m.skin, bed.settle_sim_s,
        bed.settle_wall_s, bed.vrms, static_cast<long long>(bed.settle_rebuilds),
        static_cast<std::size_t>(bed.state.balance.lost));
    jbeds.push_back({{"n", n},
                     {"box_side_m", bed.box.side},
                     {"bed_height_m", bed.bed_height},
                     {"mean_diameter_mm", bed.mean_d_mm},
                     {"dt_s", m.dt},
                     {"skin_m", m.skin},
                     {"settle_simulated_s", bed.settle_sim_s},
                     {"settle_wall_s", bed.settle_wall_s},
                     {"settle_vrms_m_s", bed.vrms},
                     {"lost", bed.state.balance.lost}});
    if (o.interleave) {
      beds.push_back(std::move(bed));
      continue;
    }
    std::fprintf(stderr, "N=%ld: timing %d x %ld steps per thread count\n", n, o.reps, o.steps);
    report(time_runs(bed, o));
  }
  if (o.interleave) {
    std::fprintf(stderr, "timing %zu beds in %d interleaved rounds\n", beds.size(), o.reps);
    const std::vector<Run> timed = time_interleaved(beds, o);
    for (std::size_t b = 0; b < beds.size(); ++b) {
      const auto first = timed.begin() + static_cast<std::ptrdiff_t>(b * o.threads.size());
      std::printf("\nN=%zu, fastest of %d interleaved rounds:\n", beds[b].state.p.size(), o.reps);
      report(std::vector<Run>(first, first + static_cast<std::ptrdiff_t>(o.threads.size())));
    }
  }

  // Summary: throughput table and the cost-per-step scan against the smallest N.
  std::printf("\n%8s %7s %10s %16s %9s %8s %8s %9s %8s%s\n", "N", "threads", "steps/s",
              "particle-steps/s", "us/p-step", "vs Nmin", "speedup", "cpu/wall", "rebuilds",
              o.interleave ? "  median us  median vs Nmin" : "");
  for (const Run& r : runs) {
    const Run* base_n = nullptr;  // smallest N, same threads
    const Run* base_t = nullptr;  // same N, first thread count
    for (const Run& q : runs) {
      if (q.threads == r.threads && (!base_n || q.n < base_n->n)) base_n = &q;
      if (q.n == r.n && !base_t) base_t = &q;
    }
    std::printf("%8ld %7d %10.2f %16.4g %9.3f %8.2f %8.2f %9.2f %8lld", r.n, r.threads,
                static_cast<double>(r.steps) / r.wall_s, r.particle_steps_per_s,
                r.us_per_particle_step, r.us_per_particle_step / base_n->us_per_particle_step,
                base_t->wall_s / r.wall_s, r.cpu_s / r.wall_s, r.rebuilds);
    if (o.interleave) std::printf("  %9.4f  %14.3f", r.median_us, r.median_ratio);
    std::printf("\n");
  }
  std::printf(
      "(vs Nmin: us per particle-step relative to the smallest N at the same thread count, 1.00 "
      "= linear cost; speedup: wall time relative to the first thread count; cpu/wall: process "
      "CPU time over wall time, below the thread count when other load took the cores; "
      "rebuilds: neighbour-list rebuilds in the timed steps%s)\n",
      o.interleave ? "; median vs Nmin: the median over rounds of the ratio to the smallest N's "
                     "cost in the same round, the figure least moved by the machine's drift"
                   : "");
  std::printf("positions bit-identical across thread counts and repetitions: %s\n",
              deterministic ? "yes" : "NO");
  std::printf("load average at start %s, at end %s\n", load_start.c_str(), load_average().c_str());

  if (!o.json_file.empty()) {
    nlohmann::json j;
    j["benchmark"] = "bench_settled_bed";
    j["steps"] = o.steps;
    j["warmup"] = o.warmup;
    j["seed"] = o.seed;
    j["reps"] = o.reps;
    j["dt_factor"] = o.dt_factor;
    j["skin_factor"] = o.skin_factor;
    j["skin_steps"] = o.skin_steps;
    j["skin_check"] = o.skin_check_local ? "local" : "global";
    j["fused_pairs"] = o.fused_pairs;
    j["settle_skin_factor"] = o.settle_skin_factor;
    j["layers"] = o.layers;
    j["interleave"] = o.interleave;
    j["round_particle_steps"] = o.round_psteps;
    j["load_average_start"] = load_start;
    j["load_average_end"] = load_average();
    j["beds"] = jbeds;
    j["deterministic_across_threads"] = deterministic;
    nlohmann::json jr = nlohmann::json::array();
    for (const Run& r : runs) {
      nlohmann::json ph;
      for (int k = 0; k < pdem::k_phase_count; ++k) ph[pdem::k_phase_names[k]] = r.phase_s[k];
      jr.push_back({{"n", r.n},
                    {"threads", r.threads},
                    {"steps", r.steps},
                    {"wall_s", r.wall_s},
                    {"cpu_s", r.cpu_s},
                    {"particle_steps_per_s", r.particle_steps_per_s},
                    {"us_per_particle_step", r.us_per_particle_step},
                    {"rebuilds", r.rebuilds},
                    {"pairs_per_particle", r.pairs_per_particle},
                    {"contacts_per_particle", r.contacts_per_particle},
                    {"bytes_per_particle", r.bytes_per_particle},
                    {"minor_page_faults", r.minor_faults},
                    {"phase_seconds", ph},
                    {"rep_wall_s", r.rep_walls},
                    {"round_us_per_particle_step", r.round_us},
                    {"median_us_per_particle_step", r.median_us},
                    {"median_ratio_to_smallest_n", r.median_ratio},
                    {"repetitions_per_round", r.subreps},
                    {"repeatable", r.repeatable},
                    {"checksum", r.checksum}});
    }
    j["runs"] = jr;
    std::ofstream out(o.json_file);
    if (!out) {
      std::fprintf(stderr, "bench_settled_bed: cannot write %s\n", o.json_file.c_str());
      return 1;
    }
    out << j.dump(2) << "\n";
  }
  return deterministic ? 0 : 3;
}
