// SPDX-License-Identifier: Apache-2.0
// Triangle-mesh walls: STL reading, topology, prescribed motion and the narrow phase.
//
// Conventions used throughout:
// - Side i of a triangle {v0, v1, v2} joins corner i and corner (i + 1) % 3, so side 0 is v0-v1,
//   side 1 is v1-v2 and side 2 is v2-v0; edge_of[t][i] is the edge of side i.
// - The face normal of a triangle is the right-hand normal of its winding, (v1 - v0) x (v2 - v0)
//   normalised: the vertices run counter-clockwise seen from the side it points to. The normals
//   stored in an STL file are ignored.
#include "geometry/mesh.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace pdem {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// ---------------------------------------------------------------------------------------------
// Closest point of a triangle

enum class Feature : std::uint8_t { kFace, kEdge, kVertex };

struct Closest {
  Vec3 q;           // nearest point of the triangle
  Feature feature;  // where q lies
  int index;        // side (kEdge) or corner (kVertex) of q; 0 for kFace
};

// Nearest point of segment p0-p1 (side `side` of a triangle whose corners are side, side + 1) to x.
Closest closest_on_side(const Vec3& p0, const Vec3& p1, int side, const Vec3& x) {
  const Vec3 d = p1 - p0;
  const double len2 = norm2(d);
  const double s = len2 > 0.0 ? dot(x - p0, d) / len2 : 0.0;
  if (s <= 0.0) return {p0, Feature::kVertex, side};
  if (s >= 1.0) return {p1, Feature::kVertex, (side + 1) % 3};
  return {p0 + d * s, Feature::kEdge, side};
}

// A triangle without area (never produced by read_stl or make_cylinder_mesh, but a mesh built by
// hand may hold one): the nearest of its three sides.
Closest closest_degenerate(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& x) {
  const Vec3 corner[3] = {a, b, c};
  Closest best{};
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const Closest cl = closest_on_side(corner[i], corner[(i + 1) % 3], i, x);
    const double d2 = norm2(x - cl.q);
    if (d2 < best_d2) best_d2 = d2, best = cl;
  }
  return best;
}

// Nearest point of triangle abc to x, with the feature (face interior, side, corner) it lies on.
// The plane around the triangle is split into the seven regions whose nearest points are the
// face, the three sides and the three corners; each test below uses the projections of x - corner
// on the two side directions leaving corner a.
Closest closest_on_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& x) {
  const Vec3 u = b - a;  // side 0 direction
  const Vec3 w = c - a;  // reversed side 2 direction
  if (norm2(cross(u, w)) == 0.0) return closest_degenerate(a, b, c, x);

  const Vec3 xa = x - a;
  const double ua = dot(u, xa), wa = dot(w, xa);
  if (ua <= 0.0 && wa <= 0.0) return {a, Feature::kVertex, 0};

  const Vec3 xb = x - b;
  const double ub = dot(u, xb), wb = dot(w, xb);
  if (ub >= 0.0 && wb <= ub) return {b, Feature::kVertex, 1};

  // Signed area-like coordinate of the projection against side a-b.
  const double area_c = ua * wb - ub * wa;
  if (area_c <= 0.0 && ua >= 0.0 && ub <= 0.0) {
    const double s = ua / (ua - ub);
    return {a + u * s, Feature::kEdge, 0};
  }

  const Vec3 xc = x - c;
  const double uc = dot(u, xc), wc = dot(w, xc);
  if (wc >= 0.0 && uc <= wc) return {c, Feature::kVertex, 2};

  const double area_b = uc * wa - ua * wc;  // against side c-a
  if (area_b <= 0.0 && wa >= 0.0 && wc <= 0.0) {
    const double s = wa / (wa - wc);
    return {a + w * s, Feature::kEdge, 2};
  }

  const double area_a = ub * wc - uc * wb;  // against side b-c
  const double along_b = wb - ub, along_c = uc - wc;
  if (area_a <= 0.0 && along_b >= 0.0 && along_c >= 0.0) {
    const double s = along_b / (along_b + along_c);
    return {b + (c - b) * s, Feature::kEdge, 1};
  }

  // Inside: barycentric coordinates from the three area coordinates.
  const double total = area_a + area_b + area_c;
  const double sb = area_b / total, sc = area_c / total;
  return {a + u * sb + w * sc, Feature::kFace, 0};
}

Vec3 face_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  return normalized(cross(b - a, c - a));
}

double longest_side(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::sqrt(std::max({norm2(b - a), norm2(c - b), norm2(a - c)}));
}

// Unit rotation axis of a motion (zero when the motion has none).
Vec3 unit_axis(const MeshMotion& m) {
  return normalized(m.axis);
}

// ---------------------------------------------------------------------------------------------
// STL parsing

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("STL file '" + path + "': " + what);
}

[[noreturn]] void fail_line(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error("STL file '" + path + "', line " + std::to_string(line) + ": " + what);
}

bool is_space(char ch) {
  return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '\f' || ch == '\v';
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char ca = a[i], cb = b[i];
    if (ca >= 'A' && ca <= 'Z') ca = static_cast<char>(ca - 'A' + 'a');
    if (cb >= 'A' && cb <= 'Z') cb = static_cast<char>(cb - 'A' + 'a');
    if (ca != cb) return false;
  }
  return true;
}

// Whitespace-separated words of an ASCII STL with their line numbers.
class Tokens {
 public:
  Tokens(std::string_view text, const std::string& path) : text_(text), path_(path) {}

  // The next word, or an empty view at the end of the text.
  std::string_view next() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }

  // Skip the rest of the current line (the name after "solid" or "endsolid").
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }

  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }

  int line() const { return line_; }

  void expect(std::string_view keyword) {
    const std::string_view word = next();
    if (!iequals(word, keyword)) {
      fail_line(path_, line_, "expected '" + std::string(keyword) + "', found " + describe(word));
    }
  }

  double number(bool finite) {
    std::string_view word = next();
    if (word.empty()) fail_line(path_, line_, "expected a number, found the end of the file");
    std::string_view digits = word;
    if (digits.size() > 1 && digits.front() == '+') digits.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec != std::errc() || end != digits.data() + digits.size()) {
      fail_line(path_, line_, "expected a number, found '" + std::string(word) + "'");
    }
    if (finite && !std::isfinite(value)) {
      fail_line(path_, line_, "vertex coordinate '" + std::string(word) + "' is not finite");
    }
    return value;
  }

  static std::string describe(std::string_view word) {
    return word.empty() ? std::string("the end of the file") : "'" + std::string(word) + "'";
  }

 private:
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  const std::string& path_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

// Corners of all facets in file order, three per facet.
std::vector<Vec3> parse_ascii(std::string_view text, const std::string& path,
                              const std::string& not_binary) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // BOM
  Tokens tok(text, path);
  std::vector<Vec3> corners;
  {
    const std::string_view first = tok.next();
    if (!iequals(first, "solid")) {
      fail_line(
          path, tok.line(),
          "expected 'solid' (ASCII STL), found " + Tokens::describe(first) + "; " + not_binary);
    }
    tok.skip_line();
  }
  while (true) {
    const std::string_view word = tok.next();
    if (iequals(word, "facet")) {
      tok.expect("normal");
      for (int i = 0; i < 3; ++i) tok.number(false);  // the stored normal is not used
      tok.expect("outer");
      tok.expect("loop");
      for (int k = 0; k < 3; ++k) {
        tok.expect("vertex");
        Vec3 p;
        for (int i = 0; i < 3; ++i) p[i] = tok.number(true);
        corners.push_back(p);
      }
      tok.expect("endloop");
      tok.expect("endfacet");
    } else if (iequals(word, "endsolid")) {
      tok.skip_line();
      if (tok.at_end()) break;
      tok.expect("solid");  // several solids in one file
      tok.skip_line();
    } else {
      fail_line(path, tok.line(),
                "expected 'facet' or 'endsolid', found " + Tokens::describe(word));
    }
  }
  return corners;
}

std::uint32_t read_u32_le(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

std::vector<Vec3> parse_binary(std::string_view data, std::uint32_t count,
                               const std::string& path) {
  std::vector<Vec3> corners;
  corners.reserve(3 * static_cast<std::size_t>(count));
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  for (std::uint32_t t = 0; t < count; ++t) {
    const unsigned char* rec = bytes + 84 + 50 * static_cast<std::size_t>(t);
    for (int k = 0; k < 3; ++k) {
      Vec3 p;
      for (int i = 0; i < 3; ++i) {
        // 12 bytes of normal, then 12 per corner; little-endian IEEE floats.
        const float f = std::bit_cast<float>(read_u32_le(rec + 12 + 12 * k + 4 * i));
        if (!std::isfinite(f)) {
          fail(path, "triangle " + std::to_string(t) + " has a non-finite vertex coordinate");
        }
        p[i] = static_cast<double>(f);
      }
      corners.push_back(p);
    }
  }
  return corners;
}

bool less_xyz(const Vec3& a, const Vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// Cosine and sine of an angle in degrees, exact at multiples of 90.
std::pair<double, double> cos_sin_deg(double deg) {
  const double quarter = deg / 90.0;
  if (std::isfinite(quarter) && std::floor(quarter) == quarter && std::fabs(quarter) < 1e15) {
    const long long k = ((static_cast<long long>(quarter) % 4) + 4) % 4;
    constexpr double c[4] = {1.0, 0.0, -1.0, 0.0};
    constexpr double s[4] = {0.0, 1.0, 0.0, -1.0};
    return {c[k], s[k]};
  }
  const double rad = deg * std::numbers::pi / 180.0;
  return {std::cos(rad), std::sin(rad)};
}

}  // namespace

// ---------------------------------------------------------------------------------------------

MeshWall read_stl(const std::string& path, double scale, const Vec3& translate,
                  double rotate_z_deg) {
  if (!(std::isfinite(scale) && scale > 0.0)) {
    throw std::invalid_argument("STL file '" + path + "': scale must be positive and finite");
  }
  if (!std::isfinite(rotate_z_deg) || !std::isfinite(translate.x) || !std::isfinite(translate.y) ||
      !std::isfinite(translate.z)) {
    throw std::invalid_argument("STL file '" + path + "': placement must be finite");
  }

  std::string data;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open STL file '" + path + "'");
    std::ostringstream buf;
    buf << in.rdbuf();
    if (in.bad()) fail(path, "read error");
    data = std::move(buf).str();
  }
  if (data.empty()) fail(path, "the file is empty");

  // Binary when the size matches the triangle count in the header (a binary header may also
  // start with "solid", so the first word decides nothing).
  std::vector<Vec3> corners;
  std::string not_binary;
  if (data.size() >= 84) {
    const std::uint32_t count =
        read_u32_le(reinterpret_cast<const unsigned char*>(data.data()) + 80);
    const std::uint64_t expected = 84 + 50 * static_cast<std::uint64_t>(count);
    if (data.size() == expected) {
      corners = parse_binary(data, count, path);
    } else {
      not_binary = "not a binary STL either (" + std::to_string(data.size()) +
                   " bytes, but the header's count of " + std::to_string(count) +
                   " triangles needs " + std::to_string(expected) + ")";
    }
  } else {
    not_binary = "not a binary STL either (" + std::to_string(data.size()) +
                 " bytes, shorter than the 84-byte header)";
  }
  if (!not_binary.empty()) corners = parse_ascii(data, path, not_binary);
  if (corners.empty()) fail(path, "contains no triangles");
  if (corners.size() / 3 >= kNone) fail(path, "too many triangles");

  for (Vec3& p : corners) p *= scale;

  // Weld equal coordinates: sort the corners by (x, y, z, position in the file); a group of equal
  // coordinates becomes one vertex, numbered in the order of its first appearance in the file.
  const std::size_t nc = corners.size();
  std::vector<std::uint32_t> order(nc);
  for (std::size_t i = 0; i < nc; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (less_xyz(corners[a], corners[b])) return true;
    if (less_xyz(corners[b], corners[a])) return false;
    return a < b;
  });
  std::vector<std::uint32_t> first(nc);  // first corner with the same coordinates
  for (std::size_t g = 0; g < nc;) {
    std::size_t h = g + 1;
    while (h < nc && corners[order[h]] == corners[order[g]]) ++h;
    for (std::size_t k = g; k < h; ++k) first[order[k]] = order[g];
    g = h;
  }
  std::vector<std::uint32_t> welded(nc);
  std::vector<Vec3> unique;
  for (std::size_t i = 0; i < nc; ++i) {
    if (first[i] == i) {
      welded[i] = static_cast<std::uint32_t>(unique.size());
      unique.push_back(corners[i]);
    } else {
      welded[i] = welded[first[i]];
    }
  }

  // Drop triangles without area (up to rounding) and repeats of a triangle already kept.
  std::vector<std::array<std::uint32_t, 3>> tris;
  tris.reserve(nc / 3);
  for (std::size_t t = 0; t < nc / 3; ++t) {
    const std::array<std::uint32_t, 3> v = {welded[3 * t], welded[3 * t + 1], welded[3 * t + 2]};
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) continue;
    const Vec3 &a = unique[v[0]], &b = unique[v[1]], &c = unique[v[2]];
    const double l = longest_side(a, b, c);
    if (norm(cross(b - a, c - a)) <= 1e-12 * l * l) continue;
    tris.push_back(v);
  }
  {
    std::vector<std::array<std::uint32_t, 3>> keys(tris.size());
    std::vector<std::uint32_t> idx(tris.size());
    for (std::size_t t = 0; t < tris.size(); ++t) {
      keys[t] = tris[t];
      std::sort(keys[t].begin(), keys[t].end());
      idx[t] = static_cast<std::uint32_t>(t);
    }
    std::sort(idx.begin(), idx.end(), [&](std::uint32_t a, std::uint32_t b) {
      return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
    });
    std::vector<char> keep(tris.size(), 1);
    for (std::size_t k = 1; k < idx.size(); ++k) {
      if (keys[idx[k]] == keys[idx[k - 1]]) keep[idx[k]] = 0;
    }
    std::size_t out = 0;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      if (keep[t]) tris[out++] = tris[t];
    }
    tris.resize(out);
  }
  if (tris.empty()) fail(path, "contains only degenerate (zero-area) triangles");

  // Keep only the vertices that a triangle uses, in their order.
  std::vector<std::uint32_t> renumber(unique.size(), kNone);
  for (const auto& tri : tris) {
    for (std::uint32_t v : tri) renumber[v] = 0;
  }
  MeshWall mesh;
  mesh.name = std::filesystem::path(path).stem().string();
  const auto [cz, sz] = cos_sin_deg(rotate_z_deg);
  for (std::size_t v = 0; v < unique.size(); ++v) {
    if (renumber[v] == kNone) continue;
    renumber[v] = static_cast<std::uint32_t>(mesh.vertices.size());
    const Vec3& p = unique[v];
    mesh.vertices.push_back(Vec3{cz * p.x - sz * p.y, sz * p.x + cz * p.y, p.z} + translate);
  }
  mesh.triangles.reserve(tris.size());
  for (const auto& tri : tris) {
    mesh.triangles.push_back({renumber[tri[0]], renumber[tri[1]], renumber[tri[2]]});
  }
  build_topology(mesh);
  update_motion_bounds(mesh);
  return mesh;
}

void build_topology(MeshWall& mesh) {
  const std::size_t nv = mesh.vertices.size();
  const std::size_t nt = mesh.triangles.size();
  if (nv >= kNone || 3 * nt >= kNone) throw std::invalid_argument("mesh too large");
  for (const auto& tri : mesh.triangles) {
    for (std::uint32_t v : tri) {
      if (v >= nv) {
        throw std::invalid_argument("mesh '" + mesh.name + "': triangle vertex index " +
                                    std::to_string(v) + " out of range");
      }
    }
  }

  // Edges: all triangle sides sorted by (smaller vertex, larger vertex, triangle, side); equal
  // vertex pairs are one edge, numbered in that order.
  struct Side {
    std::uint32_t lo, hi, tri, side;
  };
  std::vector<Side> sides;
  sides.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    for (std::uint32_t i = 0; i < 3; ++i) {
      const std::uint32_t a = tri[i], b = tri[(i + 1) % 3];
      sides.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(t), i});
    }
  }
  std::sort(sides.begin(), sides.end(), [](const Side& a, const Side& b) {
    if (a.lo != b.lo) return a.lo < b.lo;
    if (a.hi != b.hi) return a.hi < b.hi;
    if (a.tri != b.tri) return a.tri < b.tri;
    return a.side < b.side;
  });
  mesh.edge_of.assign(nt, {kNone, kNone, kNone});
  mesh.edge_tris.clear();
  for (std::size_t k = 0; k < sides.size(); ++k) {
    const Side& s = sides[k];
    if (k == 0 || s.lo != sides[k - 1].lo || s.hi != sides[k - 1].hi) {
      mesh.edge_tris.push_back({s.tri, kNone});
    } else if (mesh.edge_tris.back()[1] == kNone && mesh.edge_tris.back()[0] != s.tri) {
      // A third triangle of a non-manifold edge is not listed here (mesh_hits finds all the
      // triangles of an edge through its vertices).
      mesh.edge_tris.back()[1] = s.tri;
    }
    mesh.edge_of[s.tri][s.side] = static_cast<std::uint32_t>(mesh.edge_tris.size() - 1);
  }

  // Triangles around each vertex, ascending.
  mesh.vertex_tri_begin.assign(nv + 1, 0);
  for (const auto& tri : mesh.triangles) {
    for (int i = 0; i < 3; ++i) {
      const bool repeat = (i > 0 && tri[i] == tri[0]) || (i > 1 && tri[i] == tri[1]);
      if (!repeat) ++mesh.vertex_tri_begin[tri[i] + 1];
    }
  }
  for (std::size_t v = 0; v < nv; ++v) mesh.vertex_tri_begin[v + 1] += mesh.vertex_tri_begin[v];
  mesh.vertex_tris.assign(mesh.vertex_tri_begin[nv], 0);
  std::vector<std::uint32_t> fill(mesh.vertex_tri_begin.begin(), mesh.vertex_tri_begin.end() - 1);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    for (int i = 0; i < 3; ++i) {
      const bool repeat = (i > 0 && tri[i] == tri[0]) || (i > 1 && tri[i] == tri[1]);
      if (!repeat) mesh.vertex_tris[fill[tri[i]]++] = static_cast<std::uint32_t>(t);
    }
  }
}

void update_motion_bounds(MeshWall& mesh) {
  const Vec3 k = unit_axis(mesh.motion);
  double r2 = 0.0;
  for (const Vec3& p : mesh.vertices) {
    r2 = std::max(r2, norm2(tangential(p - mesh.motion.axis_point, k)));
  }
  mesh.max_radius_from_axis = std::sqrt(r2);
}

void mesh_pose(const MeshWall& mesh, double t, std::vector<Vec3>& vertices_now) {
  const MeshMotion& m = mesh.motion;
  const Vec3 k = unit_axis(m);
  const double tm = m.moved(t);
  const Vec3 shift = m.velocity * tm;
  vertices_now.resize(mesh.vertices.size());
  const double angle = m.omega * tm;
  if (angle == 0.0 || norm2(k) == 0.0) {
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      vertices_now[i] = mesh.vertices[i] + shift;
    return;
  }
  // Rodrigues: R r = r cos + (k x r) sin + k (k . r)(1 - cos), r measured from the axis point.
  const double c = std::cos(angle), s = std::sin(angle);
  const Vec3 centre = m.axis_point + shift;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3 r = mesh.vertices[i] - m.axis_point;
    vertices_now[i] = centre + r * c + cross(k, r) * s + k * (dot(k, r) * (1.0 - c));
  }
}

double triangle_distance(const MeshWall& mesh, std::span<const Vec3> vertices_now,
                         std::uint32_t tri, const Vec3& x) {
  const auto& v = mesh.triangles[tri];
  const Closest cl =
      closest_on_triangle(vertices_now[v[0]], vertices_now[v[1]], vertices_now[v[2]], x);
  return norm(x - cl.q);
}

// The feature rule. All hits within reach on a triangle's face are used. A hit on an edge or vertex
// is used only when
//  (a) no triangle of that edge / around that vertex has a used face hit,
//  (b) for a vertex, no edge of that vertex is used, and the feature is not used yet, and
//  (c) no candidate triangle of that edge / around that vertex is nearer to the centre than the
//      hit (up to a relative 1e-9). The centre is then in the region of the whole surface whose
//      nearest point is that edge or vertex. Without (c) a particle beyond a boundary or convex
//      edge, near the end of that edge, also meets a diagonal of the neighbouring flat quad and is
//      pushed twice.
// Rule (c) never removes the last hit: the nearest candidate always passes it. Triangles that are
// not candidates are not considered: the caller passes all triangles within reach, and a triangle
// nearer than a hit within reach is within reach.
// A centre exactly on the surface (dist 0) gets the winding normal of the triangle reporting it.
// The triangles of an edge are found as the triangles around one endpoint that contain the other,
// so non-manifold edges with more than two triangles are handled as well.
void mesh_hits(const MeshWall& mesh, std::span<const Vec3> vertices_now, double t, const Vec3& x,
               double reach, std::span<const std::uint32_t> tris, std::span<WallHit> hits,
               std::span<std::uint8_t> use) {
  const std::size_t n = tris.size();
  if (hits.size() < n || use.size() < n) {
    throw std::invalid_argument("mesh_hits: hits and use need one entry per candidate");
  }
  if (mesh.edge_of.size() != mesh.triangles.size() ||
      mesh.vertex_tri_begin.size() != mesh.vertices.size() + 1) {
    throw std::logic_error("mesh_hits: mesh '" + mesh.name + "' has no topology");
  }
  if (vertices_now.size() != mesh.vertices.size()) {
    throw std::invalid_argument("mesh_hits: vertices_now does not match the mesh");
  }
  for (std::size_t k = 1; k < n; ++k) {
    if (tris[k] <= tris[k - 1]) {
      throw std::invalid_argument("mesh_hits: candidate triangles must be strictly ascending");
    }
  }

  const MeshMotion& m = mesh.motion;
  const bool moving = m.moving(t);
  const Vec3 spin = moving ? unit_axis(m) * m.omega : Vec3{};
  const Vec3 velocity = moving ? m.velocity : Vec3{};
  const Vec3 centre = m.axis_point + m.velocity * m.moved(t);

  thread_local std::vector<Closest> nearest;
  thread_local std::vector<std::uint32_t> used_edges, used_vertices;
  nearest.resize(n);
  used_edges.clear();
  used_vertices.clear();

  for (std::size_t k = 0; k < n; ++k) {
    const auto& v = mesh.triangles[tris[k]];
    const Vec3 &a = vertices_now[v[0]], &b = vertices_now[v[1]], &c = vertices_now[v[2]];
    nearest[k] = closest_on_triangle(a, b, c, x);
    const Vec3 r = x - nearest[k].q;
    const double d = norm(r);
    hits[k].n = d > 0.0 ? r / d : face_normal(a, b, c);
    hits[k].dist = d;
    hits[k].velocity = velocity + cross(spin, nearest[k].q - centre);
    hits[k].omega = spin;
    use[k] = 0;
  }

  // Candidate slot of triangle `tri`, or n when it is not a candidate.
  const auto slot = [&](std::uint32_t tri) {
    const auto it = std::lower_bound(tris.begin(), tris.end(), tri);
    return it != tris.end() && *it == tri ? static_cast<std::size_t>(it - tris.begin()) : n;
  };
  const auto face_used = [&](std::size_t k) {
    return k < n && use[k] && nearest[k].feature == Feature::kFace;
  };
  const auto tolerance = [&](std::size_t k) {
    const auto& v = mesh.triangles[tris[k]];
    return 1e-9 * (hits[k].dist +
                   longest_side(vertices_now[v[0]], vertices_now[v[1]], vertices_now[v[2]]));
  };
  const auto contains = [](const std::vector<std::uint32_t>& list, std::uint32_t id) {
    return std::find(list.begin(), list.end(), id) != list.end();
  };

  for (std::size_t k = 0; k < n; ++k) {
    if (nearest[k].feature == Feature::kFace && hits[k].dist <= reach) use[k] = 1;
  }

  for (std::size_t k = 0; k < n; ++k) {
    if (nearest[k].feature != Feature::kEdge || hits[k].dist > reach) continue;
    const std::uint32_t tri = tris[k];
    const int side = nearest[k].index;
    const std::uint32_t edge = mesh.edge_of[tri][side];
    if (contains(used_edges, edge)) continue;
    const std::uint32_t va = mesh.triangles[tri][side];
    const std::uint32_t vb = mesh.triangles[tri][(side + 1) % 3];
    const double limit = hits[k].dist - tolerance(k);
    bool ok = true;
    for (std::uint32_t j = mesh.vertex_tri_begin[va]; ok && j < mesh.vertex_tri_begin[va + 1];
         ++j) {
      const std::uint32_t other = mesh.vertex_tris[j];
      const auto& ov = mesh.triangles[other];
      if (ov[0] != vb && ov[1] != vb && ov[2] != vb) continue;  // not a triangle of this edge
      const std::size_t ko = slot(other);
      if (face_used(ko)) ok = false;
      if (ko < n && other != tri && hits[ko].dist < limit) ok = false;
    }
    if (!ok) continue;
    use[k] = 1;
    used_edges.push_back(edge);
  }

  for (std::size_t k = 0; k < n; ++k) {
    if (nearest[k].feature != Feature::kVertex || hits[k].dist > reach) continue;
    const std::uint32_t tri = tris[k];
    const std::uint32_t vertex = mesh.triangles[tri][nearest[k].index];
    if (contains(used_vertices, vertex)) continue;
    const double limit = hits[k].dist - tolerance(k);
    bool ok = true;
    for (std::uint32_t j = mesh.vertex_tri_begin[vertex];
         ok && j < mesh.vertex_tri_begin[vertex + 1]; ++j) {
      const std::uint32_t other = mesh.vertex_tris[j];
      const auto& ov = mesh.triangles[other];
      const std::size_t ko = slot(other);
      if (face_used(ko)) ok = false;
      for (int i = 0; i < 3; ++i) {
        // The two sides of `other` that end at `vertex`.
        if ((ov[i] == vertex || ov[(i + 1) % 3] == vertex) &&
            contains(used_edges, mesh.edge_of[other][i])) {
          ok = false;
        }
      }
      if (ko < n && other != tri && hits[ko].dist < limit) ok = false;
    }
    if (!ok) continue;
    use[k] = 1;
    used_vertices.push_back(vertex);
  }
}

MeshWall make_cylinder_mesh(const Vec3& center, const Vec3& axis, double radius, double length,
                            int facets) {
  if (facets < 3) throw std::invalid_argument("make_cylinder_mesh: need at least 3 facets");
  if (!(radius > 0.0) || !(length > 0.0) || !std::isfinite(radius) || !std::isfinite(length)) {
    throw std::invalid_argument("make_cylinder_mesh: radius and length must be positive");
  }
  const Vec3 k = normalized(axis);
  if (norm2(k) == 0.0) throw std::invalid_argument("make_cylinder_mesh: zero axis");

  // Right-handed frame (e1, e2, k): start from the coordinate axis least aligned with k.
  Vec3 helper{1.0, 0.0, 0.0};
  if (std::fabs(k.y) < std::fabs(k.x) && std::fabs(k.y) <= std::fabs(k.z)) {
    helper = {0.0, 1.0, 0.0};
  } else if (std::fabs(k.z) < std::fabs(k.x) && std::fabs(k.z) < std::fabs(k.y)) {
    helper = {0.0, 0.0, 1.0};
  }
  const Vec3 e1 = normalized(tangential(helper, k));
  const Vec3 e2 = cross(k, e1);

  const auto nf = static_cast<std::uint32_t>(facets);
  const Vec3 bottom = center - k * (0.5 * length), top = center + k * (0.5 * length);
  MeshWall mesh;
  mesh.name = "cylinder";
  // Vertices: bottom ring 0..nf-1, top ring nf..2nf-1, bottom centre 2nf, top centre 2nf+1.
  mesh.vertices.resize(2 * static_cast<std::size_t>(nf) + 2);
  for (std::uint32_t i = 0; i < nf; ++i) {
    const double phi = 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(nf);
    const Vec3 radial = (e1 * std::cos(phi) + e2 * std::sin(phi)) * radius;
    mesh.vertices[i] = bottom + radial;
    mesh.vertices[nf + i] = top + radial;
  }
  const std::uint32_t cb = 2 * nf, ct = 2 * nf + 1;
  mesh.vertices[cb] = bottom;
  mesh.vertices[ct] = top;
  for (std::uint32_t i = 0; i < nf; ++i) {
    const std::uint32_t j = (i + 1) % nf;
    const std::uint32_t b0 = i, b1 = j, t0 = nf + i, t1 = nf + j;
    mesh.triangles.push_back({b0, b1, t1});  // side quad, outward winding
    mesh.triangles.push_back({b0, t1, t0});
    mesh.triangles.push_back({cb, b1, b0});  // bottom cap, normal -axis
    mesh.triangles.push_back({ct, t0, t1});  // top cap, normal +axis
  }
  mesh.motion.axis_point = center;  // a roll turns about its own axis once omega is set
  mesh.motion.axis = k;
  build_topology(mesh);
  update_motion_bounds(mesh);
  return mesh;
}

}  // namespace pdem
