// SPDX-License-Identifier: Apache-2.0
#include "io/vtk_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "io/markup.hpp"

namespace pdem {

namespace {

namespace fs = std::filesystem;

constexpr double k_two_pi = 6.283185307179586476925286766559;

// --- Atomic, buffered, little-endian file output ---------------------------------------------

// Writes to <path>.tmp; commit() closes it and renames it over <path>. Dropped without commit(),
// the temporary is removed.
class AtomicFile {
 public:
  explicit AtomicFile(fs::path path) : path_(std::move(path)), tmp_(path_) {
    tmp_ += ".tmp";
    f_ = std::fopen(tmp_.c_str(), "wb");
    if (!f_) fail("cannot open");
    buf_.reserve(k_buffer);
  }
  ~AtomicFile() {
    if (f_) {
      std::fclose(f_);
      std::error_code ec;
      fs::remove(tmp_, ec);
    }
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void text(std::string_view s) {
    if (buf_.size() + s.size() > k_buffer) flush();
    buf_.insert(buf_.end(), s.begin(), s.end());
  }
  // One value in little-endian byte order.
  template <class T>
  void put(T v) {
    if (buf_.size() + sizeof(T) > k_buffer) flush();
    std::array<char, sizeof(T)> b;
    std::memcpy(b.data(), &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(b.begin(), b.end());
    buf_.insert(buf_.end(), b.begin(), b.end());
    written_ += sizeof(T);
  }
  // Bytes given to put() so far (the appended-data checks compare it with the declared sizes).
  std::uint64_t written() const { return written_; }

  void commit() {
    flush();
    const bool ok = std::fflush(f_) == 0 && !std::ferror(f_);
    const bool closed = std::fclose(f_) == 0;
    f_ = nullptr;
    if (!ok || !closed) {
      std::error_code ec;
      fs::remove(tmp_, ec);
      fail("cannot write");
    }
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec) {
      fs::remove(tmp_, ec);
      throw std::runtime_error(
          fmt::format("cannot rename {} to {}: {}", tmp_.string(), path_.string(), ec.message()));
    }
  }

 private:
  static constexpr std::size_t k_buffer = std::size_t{1} << 20;

  void flush() {
    if (buf_.empty()) return;
    if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size()) fail("cannot write");
    buf_.clear();
  }
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(
        fmt::format("{} {}: {}", what, tmp_.string(), std::strerror(errno ? errno : EIO)));
  }

  fs::path path_, tmp_;
  std::FILE* f_ = nullptr;
  std::vector<char> buf_;
  std::uint64_t written_ = 0;
};

// --- VTK XML PolyData with raw appended data --------------------------------------------------

template <class T>
constexpr const char* vtk_type() {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, std::int64_t> ||
                std::is_same_v<T, std::int32_t> || std::is_same_v<T, std::uint32_t> ||
                std::is_same_v<T, std::uint16_t>);
  if constexpr (std::is_same_v<T, double>)
    return "Float64";
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return "Int64";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "Int32";
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return "UInt32";
  else
    return "UInt16";
}

// The arrays of one file: their XML tags (with offsets into the appended data) and the code that
// writes their values, in the same order.
class Appended {
 public:
  // Declare an array of n tuples of ncomp values of T; emit must put() exactly n * ncomp values.
  template <class T>
  std::string array(std::string_view name, int ncomp, std::uint64_t n,
                    std::function<void(AtomicFile&)> emit, bool field_data = false) {
    const std::uint64_t bytes = n * static_cast<std::uint64_t>(ncomp) * sizeof(T);
    std::string tag = fmt::format(R"(<DataArray type="{}" Name="{}")", vtk_type<T>(), name);
    if (ncomp != 1) tag += fmt::format(R"( NumberOfComponents="{}")", ncomp);
    if (field_data) tag += fmt::format(R"( NumberOfTuples="{}")", n);
    tag += fmt::format(R"( format="appended" offset="{}"/>)", offset_);
    blocks_.push_back({bytes, std::move(emit)});
    offset_ += sizeof(std::uint64_t) + bytes;
    return tag;
  }

  // The <AppendedData> element: per array its byte count (UInt64) then its values.
  void write(AtomicFile& f) const {
    f.text("  <AppendedData encoding=\"raw\">\n   _");
    for (const Block& b : blocks_) {
      f.put<std::uint64_t>(b.bytes);
      const std::uint64_t start = f.written();
      b.emit(f);
      if (f.written() - start != b.bytes)
        throw std::logic_error("vtk_writer: an array wrote a different size than declared");
    }
    f.text("\n  </AppendedData>\n</VTKFile>\n");
  }

 private:
  struct Block {
    std::uint64_t bytes;
    std::function<void(AtomicFile&)> emit;
  };
  std::vector<Block> blocks_;
  std::uint64_t offset_ = 0;
};

constexpr std::string_view k_header =
    "<?xml version=\"1.0\"?>\n"
    "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
    "header_type=\"UInt64\">\n"
    "  <PolyData>\n";

std::string time_value(Appended& a, double time) {
  return "    <FieldData>\n      " +
         a.array<double>(
             "TimeValue", 1, 1, [time](AtomicFile& f) { f.put(time); }, true) +
         "\n    </FieldData>\n";
}

// Cells of one point count each (verts of 1, triangles of 3): connectivity 0..n*size-1 in order,
// offsets = end of each cell.
void cell_arrays(Appended& a, std::string& xml, std::uint64_t ncell, std::int64_t size,
                 std::function<void(AtomicFile&)> connectivity) {
  xml += "        " +
         a.array<std::int64_t>("connectivity", 1, ncell * static_cast<std::uint64_t>(size),
                               std::move(connectivity)) +
         "\n";
  xml += "        " + a.array<std::int64_t>("offsets", 1, ncell, [ncell, size](AtomicFile& f) {
    for (std::uint64_t c = 1; c <= ncell; ++c) f.put(static_cast<std::int64_t>(c) * size);
  }) + "\n";
}

void put_vec(AtomicFile& f, const Vec3& v) {
  f.put(v.x);
  f.put(v.y);
  f.put(v.z);
}

// --- Wall tessellation ------------------------------------------------------------------------

struct Surface {
  std::vector<Vec3> points;
  std::vector<std::array<std::int64_t, 3>> tris;
  std::vector<std::int32_t> wall_id, wall_kind, wall_index;  // (ntri)

  std::int64_t add_point(const Vec3& p) {
    points.push_back(p);
    return static_cast<std::int64_t>(points.size()) - 1;
  }
  void add_tri(std::int64_t a, std::int64_t b, std::int64_t c, std::int64_t id, int kind,
               std::size_t index) {
    tris.push_back({a, b, c});
    wall_id.push_back(static_cast<std::int32_t>(id));
    wall_kind.push_back(kind);
    wall_index.push_back(static_cast<std::int32_t>(index));
  }
  // Quad a, b, c, d counter-clockwise seen from outside: triangles (a, b, c) and (a, c, d).
  void add_quad(const std::array<Vec3, 4>& q, std::int64_t id, int kind, std::size_t index) {
    const std::int64_t p0 = add_point(q[0]), p1 = add_point(q[1]), p2 = add_point(q[2]),
                       p3 = add_point(q[3]);
    add_tri(p0, p1, p2, id, kind, index);
    add_tri(p0, p2, p3, id, kind, index);
  }
};

enum WallKind : int { k_plane = 0, k_rect = 1, k_box = 2, k_cylinder = 3, k_mesh = 4 };

// A unit vector normal to the unit vector n: the coordinate axis least aligned with n, made
// tangential.
Vec3 perpendicular(const Vec3& n) {
  int a = 0;
  for (int c = 1; c < 3; ++c)
    if (std::fabs(n[c]) < std::fabs(n[a])) a = c;
  Vec3 e;
  e[a] = 1.0;
  return normalized(tangential(e, n));
}

// Rectangle centre c, unit normal n, unit in-plane u, v = n x u, half sizes hu, hv.
std::array<Vec3, 4> rect_corners(const Vec3& c, const Vec3& n, const Vec3& u, double hu,
                                 double hv) {
  const Vec3 v = cross(n, u);
  return {c - u * hu - v * hv, c + u * hu - v * hv, c + u * hu + v * hv, c - u * hu + v * hv};
}

Surface tessellate(double time, const VtkWalls& w) {
  if (w.cylinder_facets < 3)
    throw std::invalid_argument(
        fmt::format("vtk_writer: cylinder_facets must be at least 3, got {}", w.cylinder_facets));
  Surface s;
  std::int64_t id = 0;  // wall element index, as Model numbers them
  for (std::size_t i = 0; i < w.planes.size(); ++i, ++id) {
    const PlaneWall& p = w.planes[i];
    const Vec3 n = normalized(p.normal);
    const Vec3 c =
        w.plane_center ? *w.plane_center - n * dot(*w.plane_center - p.point, n) : p.point;
    const double h = 0.5 * w.plane_size;
    s.add_quad(rect_corners(c, n, perpendicular(n), h, h), id, k_plane, i);
  }
  for (std::size_t i = 0; i < w.rects.size(); ++i, ++id) {
    const RectWall& r = w.rects[i];
    s.add_quad(rect_corners(r.center, r.normal, r.u, r.half_u, r.half_v), id, k_rect, i);
  }
  for (std::size_t i = 0; i < w.boxes.size(); ++i, ++id) {
    const BoxWall& b = w.boxes[i];
    std::array<std::int64_t, 8> c{};  // corner (bx, by, bz) is c[bx + 2 by + 4 bz]
    for (std::size_t k = 0; k < 8; ++k)
      c[k] = s.add_point(
          {(k & 1) ? b.max.x : b.min.x, (k & 2) ? b.max.y : b.min.y, (k & 4) ? b.max.z : b.min.z});
    // Faces -x, +x, -y, +y, -z, +z, counter-clockwise seen from outside.
    constexpr std::size_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                         {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& f : faces) {
      s.add_tri(c[f[0]], c[f[1]], c[f[2]], id, k_box, i);
      s.add_tri(c[f[0]], c[f[2]], c[f[3]], id, k_box, i);
    }
  }
  for (std::size_t i = 0; i < w.cylinders.size(); ++i, ++id) {
    const CylinderWall& cy = w.cylinders[i];
    const Vec3 a = normalized(cy.axis);
    Vec3 e1 = perpendicular(a), e2 = cross(a, e1);
    int nf = w.cylinder_facets;
    if (cy.facets > 0) {  // a faceted roll as it is, posed at the frame's time
      nf = cy.facets;
      e1 = cy.e1;
      e2 = cy.e2;
    }
    const double turn = cy.omega * time;
    const Vec3 bottom = cy.center - a * cy.half_length, top = cy.center + a * cy.half_length;
    const std::int64_t bc = s.add_point(bottom), tc = s.add_point(top);
    const std::int64_t ring0 = static_cast<std::int64_t>(s.points.size());
    for (int k = 0; k < nf; ++k) {  // ring point k: bottom at ring0 + 2k, top at ring0 + 2k + 1
      const double phi = k_two_pi * k / nf + turn;
      const Vec3 r = (e1 * std::cos(phi) + e2 * std::sin(phi)) * cy.radius;
      s.add_point(bottom + r);
      s.add_point(top + r);
    }
    for (int k = 0; k < nf; ++k) {
      const std::int64_t b0 = ring0 + 2 * k, t0 = b0 + 1;
      const std::int64_t b1 = ring0 + 2 * ((k + 1) % nf), t1 = b1 + 1;
      s.add_tri(b0, b1, t1, id, k_cylinder, i);
      s.add_tri(b0, t1, t0, id, k_cylinder, i);
      s.add_tri(tc, t0, t1, id, k_cylinder, i);
      s.add_tri(bc, b1, b0, id, k_cylinder, i);
    }
  }
  for (std::size_t i = 0; i < w.meshes.size(); ++i) {
    const VtkMesh& m = w.meshes[i];
    if (!m.mesh) throw std::invalid_argument(fmt::format("vtk_writer: mesh {} is null", i));
    std::span<const Vec3> v =
        m.vertices_now.empty() ? std::span<const Vec3>(m.mesh->vertices) : m.vertices_now;
    if (v.size() != m.mesh->vertices.size())
      throw std::invalid_argument(
          fmt::format("vtk_writer: mesh {} ('{}'): {} current vertices for {} vertices", i,
                      m.mesh->name, v.size(), m.mesh->vertices.size()));
    const std::int64_t first = static_cast<std::int64_t>(s.points.size());
    s.points.insert(s.points.end(), v.begin(), v.end());
    for (const auto& t : m.mesh->triangles) {
      for (std::uint32_t k : t)
        if (k >= v.size())
          throw std::invalid_argument(fmt::format(
              "vtk_writer: mesh {} ('{}'): vertex index {} out of range", i, m.mesh->name, k));
      s.add_tri(first + t[0], first + t[1], first + t[2], id++, k_mesh, i);
    }
  }
  return s;
}

template <class T>
void check_size(const BigVector<T>& v, std::size_t n, const char* name) {
  if (v.size() != n)
    throw std::invalid_argument(fmt::format(
        "vtk_writer: Particles::{} has {} entries for {} particles", name, v.size(), n));
}

}  // namespace

void write_particles_vtp(const fs::path& path, double time, const Particles& p,
                         const SizeCategories* categories) {
  const std::size_t n = p.size();
  check_size(p.radius, n, "radius");
  check_size(p.pos, n, "pos");
  check_size(p.vel, n, "vel");
  check_size(p.omega, n, "omega");
  check_size(p.force, n, "force");
  check_size(p.material, n, "material");
  check_size(p.size_class, n, "size_class");
  // Rows in id order (ties, which the engine never makes, by storage order).
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return p.id[a] != p.id[b] ? p.id[a] < p.id[b] : a < b;
  });
  const auto vec_field = [&order](const BigVector<Vec3>& v) {
    return [&order, &v](AtomicFile& f) {
      for (std::uint32_t k : order) put_vec(f, v[k]);
    };
  };
  const auto scalar_field = [&order](const auto& v) {
    return [&order, &v](AtomicFile& f) {
      for (std::uint32_t k : order) f.put(v[k]);
    };
  };

  Appended a;
  std::string xml(k_header);
  xml += time_value(a, time);
  xml += fmt::format(
      "    <Piece NumberOfPoints=\"{0}\" NumberOfVerts=\"{0}\" NumberOfLines=\"0\" "
      "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
      "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n",
      n);
  const auto row = [&xml](const std::string& tag) { xml += "        " + tag + "\n"; };
  row(a.array<double>("radius", 1, n, scalar_field(p.radius)));
  row(a.array<double>("velocity", 3, n, vec_field(p.vel)));
  row(a.array<double>("angular_velocity", 3, n, vec_field(p.omega)));
  row(a.array<double>("force", 3, n, vec_field(p.force)));
  row(a.array<std::uint32_t>("id", 1, n, scalar_field(p.id)));
  row(a.array<std::uint16_t>("material", 1, n, scalar_field(p.material)));
  row(a.array<std::int32_t>("class", 1, n, scalar_field(p.size_class)));
  // The diameter as a plant reads it, and the size category (fines / product / coarse).
  row(a.array<double>("diameter_mm", 1, n, [&order, &p](AtomicFile& f) {
    for (std::uint32_t k : order) f.put(2e3 * p.radius[k]);
  }));
  row(a.array<std::int32_t>("category", 1, n, [&order, &p, categories](AtomicFile& f) {
    for (std::uint32_t k : order) {
      const double d = 2.0 * p.radius[k];
      f.put(static_cast<std::int32_t>(!categories                    ? -1
                                      : d < categories->fines_below  ? 0
                                      : d > categories->coarse_above ? 2
                                                                     : 1));
    }
  }));
  xml += "      </PointData>\n      <Points>\n";
  row(a.array<double>("Points", 3, n, vec_field(p.pos)));
  xml += "      </Points>\n      <Verts>\n";
  cell_arrays(a, xml, n, 1, [n](AtomicFile& f) {
    for (std::size_t k = 0; k < n; ++k) f.put(static_cast<std::int64_t>(k));
  });
  xml += "      </Verts>\n    </Piece>\n  </PolyData>\n";

  AtomicFile f(path);
  f.text(xml);
  a.write(f);
  f.commit();
}

void write_walls_vtp(const fs::path& path, double time, const VtkWalls& walls) {
  const Surface s = tessellate(time, walls);
  const std::size_t np = s.points.size(), nt = s.tris.size();
  const auto ints = [](const std::vector<std::int32_t>& v) {
    return [&v](AtomicFile& f) {
      for (std::int32_t x : v) f.put(x);
    };
  };

  Appended a;
  std::string xml(k_header);
  xml += time_value(a, time);
  xml += fmt::format(
      "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
      "NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n"
      "      <CellData Scalars=\"wall_id\">\n",
      np, nt);
  const auto row = [&xml](const std::string& tag) { xml += "        " + tag + "\n"; };
  row(a.array<std::int32_t>("wall_id", 1, nt, ints(s.wall_id)));
  row(a.array<std::int32_t>("wall_kind", 1, nt, ints(s.wall_kind)));
  row(a.array<std::int32_t>("wall_index", 1, nt, ints(s.wall_index)));
  xml += "      </CellData>\n      <Points>\n";
  row(a.array<double>("Points", 3, np, [&s](AtomicFile& f) {
    for (const Vec3& v : s.points) put_vec(f, v);
  }));
  xml += "      </Points>\n      <Polys>\n";
  cell_arrays(a, xml, nt, 3, [&s](AtomicFile& f) {
    for (const auto& t : s.tris)
      for (std::int64_t k : t) f.put(k);
  });
  xml += "      </Polys>\n    </Piece>\n  </PolyData>\n";

  AtomicFile f(path);
  f.text(xml);
  a.write(f);
  f.commit();
}

VtkSeries::VtkSeries(fs::path dir, std::string particles_base, std::string walls_base)
    : dir_(std::move(dir)) {
  particles_.base = std::move(particles_base);
  walls_.base = std::move(walls_base);
  if (particles_.base.empty() || walls_.base.empty() || particles_.base == walls_.base)
    throw std::invalid_argument("vtk_writer: the two series need distinct, non-empty names");
  std::error_code ec;
  fs::create_directories(dir_ / "vtk", ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("cannot create {}: {}", (dir_ / "vtk").string(), ec.message()));
}

fs::path VtkSeries::frame_file(const Series& s) {
  return fs::path("vtk") / fmt::format("{}_{}.vtp", s.base, s.frames.size());
}

fs::path VtkSeries::write_particles(double time, const Particles& p) {
  const fs::path rel = frame_file(particles_);
  write_particles_vtp(dir_ / rel, time, p, categories_ ? &*categories_ : nullptr);
  particles_.frames.emplace_back(time, rel.generic_string());
  write_pvd(particles_);
  return dir_ / rel;
}

fs::path VtkSeries::write_walls(double time, const VtkWalls& walls) {
  const fs::path rel = frame_file(walls_);
  write_walls_vtp(dir_ / rel, time, walls);
  walls_.frames.emplace_back(time, rel.generic_string());
  write_pvd(walls_);
  return dir_ / rel;
}

void VtkSeries::restore(Frames particles, Frames walls) {
  particles_.frames = std::move(particles);
  walls_.frames = std::move(walls);
  write_pvd(particles_);
  write_pvd(walls_);
}

void VtkSeries::write_pvd(const Series& s) const {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <Collection>\n";
  // {} prints the shortest text that reads back as the same double.
  for (const auto& [time, file] : s.frames)
    xml += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", time,
                       markup_escape(file));
  xml += "  </Collection>\n</VTKFile>\n";
  AtomicFile f(dir_ / (s.base + ".pvd"));
  f.text(xml);
  f.commit();
}

}  // namespace pdem
