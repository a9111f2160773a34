// SPDX-License-Identifier: Apache-2.0
#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "pelletdem/version.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

constexpr char k_magic[8] = {'P', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};
// Bumped whenever the layout below changes: an older file is then refused, not misread.
constexpr std::uint32_t k_format = 4;
constexpr const char* k_extension = ".pdck";

constexpr std::uint64_t k_fnv_offset = 1469598103934665603ull;
constexpr std::uint64_t k_fnv_prime = 1099511628211ull;

std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= b[i];
    h *= k_fnv_prime;
  }
  return h;
}

// Bytes out, through a buffer, with their running checksum.
class Writer {
 public:
  Writer(std::FILE* f, std::string path) : f_(f), path_(std::move(path)) { buf_.reserve(k_buf); }

  void bytes(const void* data, std::size_t n) {
    hash_ = fnv1a(hash_, data, n);
    const auto* b = static_cast<const char*>(data);
    while (n > 0) {
      const std::size_t take = std::min(n, k_buf - buf_.size());
      buf_.insert(buf_.end(), b, b + take);
      b += take;
      n -= take;
      if (buf_.size() == k_buf) flush();
    }
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof(T));
  }
  template <class T, class A>
  void vec(const std::vector<T, A>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  template <class T>
  void vecs(const std::vector<std::vector<T>>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    for (const auto& x : v) vec(x);
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    bytes(s.data(), s.size());
  }
  // The checksum of everything so far, then the buffer to the file.
  void finish() {
    const std::uint64_t h = hash_;
    bytes(&h, sizeof h);
    flush();
  }

 private:
  static constexpr std::size_t k_buf = 1 << 22;
  void flush() {
    if (!buf_.empty() && std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
      throw std::runtime_error(
          fmt::format("cannot write {}: {} (disk full?)", path_, std::strerror(errno)));
    buf_.clear();
  }
  std::FILE* f_;
  std::string path_;
  std::vector<char> buf_;
  std::uint64_t hash_ = k_fnv_offset;
};

// Bytes in, from a file read whole and verified, with bounds checks: a file cut short or
// lying about a length is an error, never an overrun.
class Reader {
 public:
  Reader(std::string data, std::string path) : d_(std::move(data)), path_(std::move(path)) {}

  void bytes(void* out, std::size_t n) {
    if (n > d_.size() - pos_) fail("truncated");
    std::memcpy(out, d_.data() + pos_, n);
    pos_ += n;
  }
  template <class T>
  T pod() {
    T v;
    bytes(&v, sizeof(T));
    return v;
  }
  template <class T>
  void pod(T& v) {
    bytes(&v, sizeof(T));
  }
  template <class T, class A>
  void vec(std::vector<T, A>& v) {
    const auto n = pod<std::uint64_t>();
    if (n > (d_.size() - pos_) / sizeof(T)) fail("truncated (an array longer than the file)");
    v.resize(n);
    if (n > 0) bytes(v.data(), n * sizeof(T));
  }
  template <class T>
  void vecs(std::vector<std::vector<T>>& v) {
    const auto n = pod<std::uint64_t>();
    if (n > d_.size() - pos_) fail("truncated");
    v.resize(n);
    for (auto& x : v) vec(x);
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > d_.size() - pos_) fail("truncated");
    std::string s = d_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t left() const { return d_.size() - pos_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(fmt::format("{}: {}", path_, why));
  }

 private:
  std::string d_;
  std::string path_;
  std::size_t pos_ = 0;
};

// The State's fields a run carries from one step to the next, in one order for both
// directions (the scratch arrays, rebuilt before they are read, are left out).
template <class IO, class S>
void state_fields(IO& io, S& s) {
#define PDEM_CKPT_FIELD(type, name, comment) io.vec(s.p.name);
  PDEM_PARTICLE_FIELDS(PDEM_CKPT_FIELD)
#undef PDEM_CKPT_FIELD
  auto& pl = s.pairs;
  io.vec(pl.begin);
  io.vec(pl.j);
  io.vec(pl.row);
  io.vec(pl.history);
  io.vec(pl.held);
  io.vec(pl.roll);
  io.vec(pl.deferred);
  io.vec(pl.cross_off);
  io.vec(pl.cross_begin);
  io.vec(pl.cross_slot);
  io.pod(pl.chunk);
  io.vec(pl.thread_chunks);
  io.vec(pl.chunk_reach);
  auto& wl = s.walls;
  io.vec(wl.begin);
  io.vec(wl.elem);
  io.vec(wl.history);
  io.vec(wl.held);
  io.vec(wl.roll);
  io.pod(s.time);
  io.pod(s.step);
  io.pod(s.next_id);
  io.pod(s.rebuilds);
  io.pod(s.needs_rebuild);
  io.pod(s.kick_pending);
  io.pod(s.pairs_pending);
  io.pod(s.forces_preset);
  io.pod(s.walls_fused);
  io.pod(s.balance);
  io.vec(s.crushed);
  io.pod(s.removed_pending);
  io.pod(s.rebuild_time);
  auto& g = s.grid;
  io.pod(g.origin);
  io.pod(g.inv_cell);
  io.pod(g.nx);
  io.pod(g.ny);
  io.pod(g.nz);
  io.pod(g.stride);
  io.vec(g.first);
  io.vec(g.last);
  io.vec(g.occupied);
  io.pod(g.n_sorted);
  io.vecs(s.mesh_vertices);
  io.vec(s.mesh_contact_force);
  io.pod(s.phase_seconds);
  io.pod(s.skin_frame_velocity);
  io.vec(s.skin_half);
  io.vec(s.wall_half);
  io.pod(s.list_rmax);
  io.vecs(s.scratch_past);
  io.vecs(s.scratch_past_walls);
  io.pod(s.lists_kept);
  io.pod(s.walls_in_first_pass);
  io.pod(s.pairs_in_first_pass);
  auto& st = s.share_timing;
  io.vec(st.chunk_busy);
  io.pod(st.passes);
  io.vec(st.cost);
  io.vec(st.busy_total);
  io.pod(st.slowest_total);
  io.vec(s.bodies);
  io.pod(s.bodies_material);
}

template <class IO, class C>
void counter_fields(IO& io, C& rc) {
  io.pod(rc.steps);
  io.pod(rc.particle_steps);
  io.pod(rc.wall_seconds);
  io.pod(rc.particles_out);
  io.pod(rc.next_vtk);
  io.pod(rc.mesh_out);
  io.pod(rc.next_streams);
  io.pod(rc.next_checkpoint);
  io.pod(rc.performance_steps);
  io.pod(rc.particles_csv_bytes);
  io.pod(rc.started_from);
}

void write_frames(Writer& w, const std::vector<std::pair<double, std::string>>& frames) {
  w.pod(static_cast<std::uint64_t>(frames.size()));
  for (const auto& [t, f] : frames) {
    w.pod(t);
    w.str(f);
  }
}

void read_frames(Reader& r, std::vector<std::pair<double, std::string>>& frames) {
  const auto n = r.pod<std::uint64_t>();
  if (n > r.left()) r.fail("truncated");
  frames.resize(n);
  for (auto& [t, f] : frames) {
    r.pod(t);
    f = r.str();
  }
}

// The model fingerprint's input, field by field (no struct padding).
class Digest {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    h_ = fnv1a(h_, &v, sizeof v);
  }
  void vec3(const Vec3& v) {
    pod(v.x);
    pod(v.y);
    pod(v.z);
  }
  void str(const std::string& s) {
    pod(s.size());
    h_ = fnv1a(h_, s.data(), s.size());
  }
  void common(const WallCommon& c) {
    pod(c.material);
    pod(c.frictionless);
  }
  std::string hex() const { return fmt::format("{:016x}", h_); }

 private:
  std::uint64_t h_ = k_fnv_offset;
};

std::string read_whole(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return std::move(ss).str();
}

}  // namespace

namespace {

// The walls' shapes and poses over time, the domain and its periodic axes
// (geometry_fingerprint()).
void add_geometry(Digest& d, const Model& m) {
  d.pod(m.planes.size());
  for (const PlaneWall& w : m.planes) {
    d.vec3(w.point);
    d.vec3(w.normal);
  }
  d.pod(m.rects.size());
  for (const RectWall& w : m.rects) {
    d.vec3(w.center);
    d.vec3(w.normal);
    d.vec3(w.u);
    d.pod(w.half_u);
    d.pod(w.half_v);
  }
  d.pod(m.boxes.size());
  for (const BoxWall& w : m.boxes) {
    d.vec3(w.min);
    d.vec3(w.max);
  }
  d.pod(m.cylinders.size());
  for (const CylinderWall& w : m.cylinders) {
    d.vec3(w.center);
    d.vec3(w.axis);
    d.pod(w.radius);
    d.pod(w.half_length);
    d.pod(w.facets);
    // A faceted roll's faces stand where its speed has turned them (omega t): another speed
    // puts them elsewhere under the bed. A round one is the same surface at any speed.
    d.pod(w.facets > 0 ? w.omega : 0.0);
  }
  d.pod(m.meshes.size());
  for (const MeshWall& w : m.meshes) {  // posed by their motion at the time
    d.pod(w.vertices.size());
    for (const Vec3& v : w.vertices) d.vec3(v);
    d.pod(w.triangles.size());
    for (const auto& t : w.triangles)
      for (const std::uint32_t k : t) d.pod(k);
    d.vec3(w.motion.velocity);
    d.vec3(w.motion.axis_point);
    d.vec3(w.motion.axis);
    d.pod(w.motion.omega);
    d.pod(w.motion.start);
    d.pod(w.motion.stop);
  }
  for (const bool p : m.periodic) d.pod(p);
  d.vec3(m.domain_min);
  d.vec3(m.domain_max);
}

// What a contact's memory means: the contact and rolling models and every pair's coefficients
// (contact_fingerprint()).
void add_contact(Digest& d, const Model& m) {
  d.pod(m.normal);
  d.pod(m.rolling);
  d.pod(m.pairs.size());
  static_assert(sizeof(PairParams) % sizeof(double) == 0);
  for (const PairParams& pp : m.pairs) {  // every field a double (pair_params.hpp)
    double v[sizeof(PairParams) / sizeof(double)];
    std::memcpy(v, &pp, sizeof pp);
    for (double x : v) d.pod(x);
  }
}

std::string contact_fingerprint(const Model& m) {
  Digest d;
  add_contact(d, m);
  return d.hex();
}

}  // namespace

std::string geometry_fingerprint(const Model& m) {
  Digest d;
  add_geometry(d, m);
  return d.hex();
}

std::string model_fingerprint(const Case& c) {
  const Model& m = c.model;
  Digest d;
  add_geometry(d, m);
  add_contact(d, m);
  // What else the trajectory depends on: materials, the walls' own materials, belts and speeds,
  // the feed and the sinks, the time step and the initial particles.
  d.pod(m.materials.size());
  for (const Material& mat : m.materials) {
    d.str(mat.name);
    for (double v : {mat.density, mat.poisson, mat.youngs_modulus, mat.shear_modulus,
                     mat.yield_strength, mat.contact_radius_factor})
      d.pod(v);
  }
  for (const std::uint8_t b : m.pair_defined) d.pod(b);
  for (const PlaneWall& w : m.planes) {
    d.pod(w.material);
    d.vec3(w.surface_velocity);
    d.pod(w.frictionless);
  }
  for (const RectWall& w : m.rects) {
    d.vec3(w.surface_velocity);
    d.common(w.common);
  }
  for (const BoxWall& w : m.boxes) d.common(w.common);
  for (const CylinderWall& w : m.cylinders) {
    d.pod(w.omega);
    d.common(w.common);
  }
  for (const MeshWall& w : m.meshes) d.common(w.common);
  d.pod(m.factories.size());
  for (const Factory& f : m.factories) {
    d.str(f.name);
    d.pod(f.material);
    d.vec3(f.box_min);
    d.vec3(f.box_max);
    // A factory that feeds to the end (its stop at the duration, the default) feeds on when the
    // run is made longer.
    const double stop = f.stop >= m.duration ? std::numeric_limits<double>::infinity() : f.stop;
    for (double v : {f.mass_rate, f.start, stop, f.interval}) d.pod(v);
    d.vec3(f.velocity);
    d.pod(f.classes.size());
    for (const SizeClass& k : f.classes)
      for (double v : {k.diameter, k.lower, k.upper, k.mass_fraction}) d.pod(v);
    d.pod(f.class_offset);
    d.pod(f.seed);
    d.pod(f.max_attempts);
  }
  d.pod(m.sinks.size());
  for (const Sink& k : m.sinks) {
    d.str(k.name);
    d.pod(k.boxes.size());
    for (const SinkBox& b : k.boxes) {
      d.vec3(b.min);
      d.vec3(b.max);
    }
  }
  d.vec3(m.gravity);
  for (double v : {m.dt, m.skin, m.skin_steps, m.skin_cap}) d.pod(v);
  d.pod(m.skin_check_local);
  d.pod(m.seed);
  d.pod(m.record_mesh_forces);
  d.pod(c.particles.size());
  for (const ParticleInit& p : c.particles) {
    d.pod(p.material);
    d.pod(p.radius);
    d.vec3(p.pos);
    d.vec3(p.vel);
    d.vec3(p.omega);
    d.pod(p.fixed);
    d.pod(p.size_class);
  }
  return d.hex();
}

std::vector<fs::path> list_checkpoints(const fs::path& out_dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::directory_iterator it(out_dir / "checkpoints", ec), end; !ec && it != end;
       it.increment(ec))
    if (it->path().extension() == k_extension && it->path().filename().string()[0] != '.')
      files.push_back(it->path());
  // Named by step, zero-padded: the names sort as the steps do.
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() > b.filename().string();
  });
  return files;
}

fs::path write_checkpoint(const fs::path& out_dir, const Case& c, const State& s,
                          const RunCounters& rc, int keep) {
  const fs::path dir = out_dir / "checkpoints";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot make " + dir.string() + ": " + ec.message());
  const fs::path file = dir / fmt::format("step_{:012}{}", s.step, k_extension);
  const fs::path tmp = dir / fmt::format(".step_{:012}{}.tmp", s.step, k_extension);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f)
    throw std::runtime_error(
        fmt::format("cannot write {}: {}", tmp.string(), std::strerror(errno)));
  try {
    Writer w(f, tmp.string());
    w.bytes(k_magic, sizeof k_magic);
    w.pod(k_format);
    w.str(k_version);
    w.str(model_fingerprint(c));
    w.str(geometry_fingerprint(c.model));
    w.str(contact_fingerprint(c.model));
    w.str(c.hash);
    w.pod(static_cast<std::uint64_t>(c.model.materials.size()));
    for (const Material& mat : c.model.materials) w.str(mat.name);
    w.pod(s.time);
    w.pod(s.step);
    state_fields(w, s);
    w.pod(static_cast<std::uint64_t>(s.factories.size()));
    for (std::size_t k = 0; k < s.factories.size(); ++k) {
      const FactoryState& fs_ = s.factories[k];
      std::ostringstream rng;
      rng << fs_.rng;  // the engine's full state, as the standard writes it
      w.str(rng.str());
      w.pod(fs_.inserted_kg);
      w.pod(fs_.inserted);
      w.vec(fs_.class_kg);
      w.vec(fs_.class_count);
      w.pod(fs_.next_batch);
      w.pod(fs_.shortfall_kg);
      w.pod(fs_.owed_from);
    }
    w.pod(static_cast<std::uint64_t>(s.sinks.size()));
    for (const SinkState& k : s.sinks) {
      w.pod(k.count);
      w.pod(k.kg);
      w.vec(k.records);
    }
    counter_fields(w, rc);
    w.str(rc.mesh_rows);
    w.str(rc.performance);
    w.str(rc.started_checkpoint);
    write_frames(w, rc.vtk_particles);
    write_frames(w, rc.vtk_walls);
    w.finish();
    if (std::fflush(f) != 0 || ::fsync(fileno(f)) != 0)
      throw std::runtime_error(
          fmt::format("cannot write {}: {} (disk full?)", tmp.string(), std::strerror(errno)));
  } catch (...) {
    std::fclose(f);
    fs::remove(tmp, ec);
    throw;
  }
  if (std::fclose(f) != 0) {
    fs::remove(tmp, ec);
    throw std::runtime_error(
        fmt::format("cannot write {}: {}", tmp.string(), std::strerror(errno)));
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
  }
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY); dfd >= 0) {
    ::fsync(dfd);  // the rename itself on disk
    ::close(dfd);
  }
  const std::vector<fs::path> all = list_checkpoints(out_dir);
  for (std::size_t k = static_cast<std::size_t>(std::max(1, keep)); k < all.size(); ++k)
    fs::remove(all[k], ec);
  return file;
}

namespace {

// The rest of a checkpoint after the State's arrays: factories, sinks, the runner's counters.
void read_tail(Reader& r, LoadedCheckpoint& out) {
  State& s = out.state;
  const auto nfac = r.pod<std::uint64_t>();
  if (nfac > r.left()) r.fail("truncated");
  s.factories.assign(nfac, FactoryState{});
  for (FactoryState& f : s.factories) {
    std::istringstream rng(r.str());
    rng >> f.rng;
    if (!rng) r.fail("a factory's random-number state does not read back");
    r.pod(f.inserted_kg);
    r.pod(f.inserted);
    r.vec(f.class_kg);
    r.vec(f.class_count);
    r.pod(f.next_batch);
    r.pod(f.shortfall_kg);
    r.pod(f.owed_from);
  }
  const auto nsink = r.pod<std::uint64_t>();
  if (nsink > r.left()) r.fail("truncated");
  s.sinks.assign(nsink, SinkState{});
  for (SinkState& k : s.sinks) {
    r.pod(k.count);
    r.pod(k.kg);
    r.vec(k.records);
  }
  RunCounters& rc = out.counters;
  counter_fields(r, rc);
  rc.mesh_rows = r.str();
  rc.performance = r.str();
  rc.started_checkpoint = r.str();
  read_frames(r, rc.vtk_particles);
  read_frames(r, rc.vtk_walls);
  if (r.left() != 0) r.fail("trailing bytes after the run's counters");
}

// A file whose bytes are not a whole checkpoint (skipped for an older one).
struct Unreadable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Header {
  std::uint32_t format = 0;
  std::string version, fingerprint, geometry, contact, hash;
  std::vector<std::string> materials;
  double time = 0.0;
};

// The file read whole, its magic and checksum verified, positioned after its header.
Reader open_checkpoint(const fs::path& file, Header& h) {
  std::string data;
  try {
    data = read_whole(file);
  } catch (const std::exception& e) {
    throw Unreadable(e.what());
  }
  const std::string name = file.string();
  std::uint64_t stored = 0;
  if (data.size() < sizeof k_magic + sizeof stored ||
      std::memcmp(data.data(), k_magic, sizeof k_magic) != 0)
    throw Unreadable(name + ": not a pelletdem checkpoint");
  std::memcpy(&stored, data.data() + data.size() - sizeof stored, sizeof stored);
  if (fnv1a(k_fnv_offset, data.data(), data.size() - sizeof stored) != stored)
    throw Unreadable(name + ": corrupted or cut short (checksum)");
  data.resize(data.size() - sizeof stored);
  Reader r(std::move(data), name);
  char magic[sizeof k_magic];
  r.bytes(magic, sizeof magic);
  h.format = r.pod<std::uint32_t>();
  h.version = r.str();
  if (h.format != k_format || h.version != k_version)
    throw std::runtime_error(fmt::format(
        "{} was written by pelletdem {} (checkpoint format {}); this is pelletdem {} (format "
        "{}), which cannot resume it: rerun the case from its start",
        name, h.version, h.format, k_version, k_format));
  h.fingerprint = r.str();
  h.geometry = r.str();
  h.contact = r.str();
  h.hash = r.str();
  const auto nmat = r.pod<std::uint64_t>();
  if (nmat > r.left()) r.fail("truncated");
  for (std::uint64_t k = 0; k < nmat; ++k) h.materials.push_back(r.str());
  r.pod(h.time);
  r.pod<std::int64_t>();  // the step (the State has it too)
  return r;
}

}  // namespace

std::optional<LoadedCheckpoint> load_checkpoint(const fs::path& out_dir, const Case& c) {
  const std::string want = model_fingerprint(c);
  std::vector<std::string> skipped;
  for (const fs::path& file : list_checkpoints(out_dir)) {
    Header h;
    std::optional<Reader> r;
    try {
      r.emplace(open_checkpoint(file, h));
    } catch (const Unreadable& e) {
      skipped.push_back(e.what());
      continue;
    }
    if (h.fingerprint != want)
      throw std::runtime_error(fmt::format(
          "{} belongs to another model (fingerprint {}, case hash {}) than {} (fingerprint {}, "
          "case hash {}): only the duration and the outputs may change between a run and its "
          "resumption; run this case into another folder",
          file.string(), h.fingerprint, h.hash, c.model.source, want, c.hash));
    LoadedCheckpoint out;
    out.file = file;
    state_fields(*r, out.state);
    read_tail(*r, out);
    out.skipped = std::move(skipped);
    return out;
  }
  if (!skipped.empty()) {
    std::string why;
    for (const auto& s : skipped) why += "\n  " + s;
    throw std::runtime_error("no valid checkpoint to resume from:" + why);
  }
  return std::nullopt;
}

LoadedCheckpoint import_checkpoint(const fs::path& file, const Case& c) {
  const Model& m = c.model;
  Header h;
  std::optional<Reader> r;
  try {
    r.emplace(open_checkpoint(file, h));
  } catch (const Unreadable& e) {
    throw std::runtime_error(std::string("--from-checkpoint: ") + e.what());
  }
  if (h.geometry != geometry_fingerprint(m))
    throw std::runtime_error(fmt::format(
        "--from-checkpoint: {} holds a bed on another geometry than {} (the walls, rolls, meshes, "
        "a faceted roll's speed or the domain differ): a run can start only from a bed on the "
        "same screen",
        file.string(), m.source));
  std::vector<std::string> names;
  for (const Material& mat : m.materials) names.push_back(mat.name);
  if (h.materials != names) {
    auto list = [](const std::vector<std::string>& v) {
      std::string t;
      for (const auto& x : v) t += (t.empty() ? "" : ", ") + x;
      return t;
    };
    throw std::runtime_error(fmt::format(
        "--from-checkpoint: {} has the materials [{}], {} has [{}]: the particles keep theirs, so "
        "the names must be the same, in the same order",
        file.string(), list(h.materials), m.source, list(names)));
  }
  if (!(h.time + 0.5 * m.dt < m.duration))
    throw std::runtime_error(fmt::format(
        "--from-checkpoint: {} is at t = {:.6g} s, and {} ends at its duration, {:.6g} s: the "
        "duration is the time the run ends at, so give a longer one (simulation.duration)",
        file.string(), h.time, m.source, m.duration));
  LoadedCheckpoint out;
  out.file = file;
  state_fields(*r, out.state);
  read_tail(*r, out);
  State& s = out.state;
  if (s.kick_pending || s.pairs_pending) r->fail("a checkpoint with a step left unfinished");
  out.counters = RunCounters{};

  // The particles, with their masses from this case's densities.
  Particles& p = s.p;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double rho = m.materials[p.material[i]].density;
    p.mass[i] = 4.0 / 3.0 * 3.14159265358979323846 * p.radius[i] * p.radius[i] * p.radius[i] * rho;
    p.inertia[i] = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
    const bool fixed = (p.flags[i] & k_fixed) != 0;
    p.inv_mass[i] = fixed ? 0.0 : 1.0 / p.mass[i];
    p.inv_inertia[i] = fixed ? 0.0 : 1.0 / p.inertia[i];
  }
  // The time on this case's step (a step of another length lands within half a step of it).
  s.step = std::llround(h.time / m.dt);
  s.time = static_cast<double>(s.step) * m.dt;
  // Contacts keep their memory (tangential springs, JKR necks, rolling springs) where the contact
  // law is the same; under another one they start afresh.
  if (h.contact != contact_fingerprint(m)) {
    for (std::size_t k = 0; k < s.pairs.history.size(); ++k) clear_memory(s.pairs, k);
    for (std::size_t k = 0; k < s.walls.history.size(); ++k) clear_memory(s.walls, k);
    if (m.rolling != RollingModel::epsd) {
      s.pairs.roll.clear();
      s.walls.roll.clear();
    }
  }
  // A new run on the old bed: its balance starts with the particles there, its sinks empty, its
  // factories owing their rate from now, with random numbers of their own seed.
  s.balance = Balance{};
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!(p.flags[i] & k_removed)) {
      s.balance.inserted += 1;
      s.balance.inserted_kg += p.mass[i];
    }
  s.sinks.assign(m.sinks.size(), SinkState{});
  s.factories.assign(m.factories.size(), FactoryState{});
  for (std::size_t f = 0; f < m.factories.size(); ++f) {
    const Factory& fac = m.factories[f];
    FactoryState& fs_ = s.factories[f];
    fs_.rng.seed(fac.seed ^ (0x9e3779b97f4a7c15ull * static_cast<std::uint64_t>(s.step + 1)));
    fs_.class_kg.assign(fac.classes.size(), 0.0);
    fs_.class_count.assign(fac.classes.size(), 0);
    fs_.next_batch = std::max(fac.start, s.time);
    fs_.owed_from = std::max(fac.start, s.time);
  }
  // Everything derived from the model is derived anew: the lists are rebuilt (carrying the
  // contacts' memory over) before the first force evaluation.
  s.needs_rebuild = true;
  s.forces_preset = false;
  s.walls_fused = false;
  s.bodies.clear();
  s.bodies_material = -1;
  s.mesh_contact_force.clear();
  s.share_timing = ShareTiming{};
  s.pairs.thread_chunks.clear();
  s.phase_seconds = {};
  s.rebuilds = 0;
  s.lists_kept = 0;
  s.walls_in_first_pass = 0;
  s.pairs_in_first_pass = 0;
  for (auto& v : s.scratch_past) v.clear();
  for (auto& v : s.scratch_past_walls) v.clear();
  return out;
}

}  // namespace pdem
