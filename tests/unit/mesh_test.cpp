// SPDX-License-Identifier: Apache-2.0
// Triangle-mesh walls: STL reading (ASCII and binary), topology, motion, point-triangle distance,
// the narrow-phase feature rule and the faceted cylinder. Expected values come from independent
// computations (hand-made lists, clamping to a rectangle, brute force over all triangles).
#include "geometry/mesh.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace pdem {
namespace {

using Tri = std::array<Vec3, 3>;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// ---------------------------------------------------------------------------------------------
// Test data written at run time

// Per process, so that test runs in parallel build trees do not share files.
std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("pdem_mesh_test_" + std::to_string(::getpid()) + "_" + name);
}

std::string fmt_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string ascii_stl(const std::vector<Tri>& tris, const std::string& name = "test part") {
  std::string s = "solid " + name + "\n";
  for (const Tri& t : tris) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (const Vec3& p : t) {
      s += "      vertex " + fmt_num(p.x) + " " + fmt_num(p.y) + " " + fmt_num(p.z) + "\n";
    }
    s += "    endloop\n  endfacet\n";
  }
  s += "endsolid " + name + "\n";
  return s;
}

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xFFu);
}

void put_f32(std::string& s, double v) {
  put_u32(s, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
}

// Binary STL; the header starts with "solid" on purpose (as some exporters write it).
std::string binary_stl(const std::vector<Tri>& tris, std::uint32_t stated_count,
                       const std::string& header = "solid binary written by mesh_test") {
  std::string s = header;
  s.resize(80, ' ');
  put_u32(s, stated_count);
  for (const Tri& t : tris) {
    for (int i = 0; i < 3; ++i) put_f32(s, 0.0);  // normal
    for (const Vec3& p : t) {
      put_f32(s, p.x);
      put_f32(s, p.y);
      put_f32(s, p.z);
    }
    s += std::string(2, '\0');
  }
  return s;
}

std::filesystem::path write_file(const std::string& name, const std::string& content) {
  const auto path = temp_path(name);
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

// Unit cube [0,1]^3, two triangles per face, outward winding.
std::vector<Tri> cube_triangles() {
  const auto p = [](int i) {
    return Vec3{static_cast<double>(i & 1), static_cast<double>((i >> 1) & 1),
                static_cast<double>((i >> 2) & 1)};
  };
  // Corners of each face counter-clockwise seen from outside.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Tri> tris;
  for (const auto& f : faces) {
    tris.push_back({p(f[0]), p(f[1]), p(f[2])});
    tris.push_back({p(f[0]), p(f[2]), p(f[3])});
  }
  return tris;
}

// Signed volume enclosed by a closed mesh (positive for outward winding), measured from a vertex
// so that a far placement costs no precision.
double signed_volume(const MeshWall& m) {
  const Vec3 o = m.vertices[0];
  double v = 0.0;
  for (const auto& t : m.triangles) {
    v += dot(m.vertices[t[0]] - o, cross(m.vertices[t[1]] - o, m.vertices[t[2]] - o)) / 6.0;
  }
  return v;
}

std::string read_error(const std::filesystem::path& path) {
  try {
    read_stl(path.string(), 1.0, Vec3{});
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

void expect_cube(const MeshWall& m, const std::vector<Tri>& written) {
  ASSERT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(m.edge_tris.size(), 18u);
  // Same triangles, same order, same corner order.
  for (std::size_t t = 0; t < 12; ++t) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(m.vertices[m.triangles[t][i]], written[t][i]);
  }
  // The eight corners once each.
  std::set<std::array<double, 3>> corners;
  for (const Vec3& v : m.vertices) corners.insert({v.x, v.y, v.z});
  EXPECT_EQ(corners.size(), 8u);
  for (const auto& e : m.edge_tris) EXPECT_NE(e[1], kNone);  // closed: two triangles per edge
  EXPECT_EQ(m.vertex_tri_begin.back(), 36u);
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Reading

TEST(MeshStl, AsciiRoundTripOfACube) {
  const auto cube = cube_triangles();
  const auto path = write_file("cube_ascii.stl", ascii_stl(cube));
  const MeshWall m = read_stl(path.string(), 1.0, Vec3{});
  std::filesystem::remove(path);
  expect_cube(m, cube);
  EXPECT_EQ(m.name, path.stem().string());
}

TEST(MeshStl, BinaryRoundTripOfACubeWhoseHeaderStartsWithSolid) {
  const auto cube = cube_triangles();
  const auto path = write_file("cube_binary.stl", binary_stl(cube, 12));
  ASSERT_EQ(std::filesystem::file_size(path), 84u + 50u * 12u);
  const MeshWall m = read_stl(path.string(), 1.0, Vec3{});
  std::filesystem::remove(path);
  expect_cube(m, cube);
}

TEST(MeshStl, WeldsEqualNumbersWrittenDifferentlyAndAcceptsLooseFormatting) {
  // Tetrahedron; "1", "1.0", "+1.0e0" and "10e-1" are the same number; uppercase keywords, a name
  // with spaces, CRLF line ends and a second solid.
  const std::string text =
      "SOLID my part 7\r\n"
      "facet normal 0 0 -1\r\n outer loop\r\n vertex 0 0 0\r\n vertex 0 1.0 0\r\n"
      " vertex 1 0 0\r\n endloop\r\nendfacet\r\n"
      "facet normal 0 -1 0\r\n outer loop\r\n vertex 0.0 0 0\r\n vertex +1.0e0 0 0\r\n"
      " vertex 0 0 1\r\n endloop\r\nendfacet\r\n"
      "endsolid my part 7\r\n"
      "solid second\r\n"
      "FACET NORMAL -1 0 0\r\n OUTER LOOP\r\n VERTEX 0 0 0\r\n VERTEX 0 0 10e-1\r\n"
      " VERTEX 0 1 0\r\n ENDLOOP\r\nENDFACET\r\n"
      "facet normal 1 1 1\n outer loop\n vertex 1 0 0\n vertex 0 1 0\n vertex 0 0 1\n"
      " endloop\nendfacet\n"
      "endsolid\n";
  const auto path = write_file("tetra.stl", text);
  const MeshWall m = read_stl(path.string(), 1.0, Vec3{});
  std::filesystem::remove(path);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 4u);
  EXPECT_EQ(m.edge_tris.size(), 6u);
  EXPECT_NEAR(signed_volume(m), 1.0 / 6.0, 1e-15);
}

TEST(MeshStl, ScaleThenRotateAboutZThenTranslate) {
  const auto cube = cube_triangles();
  const auto path = write_file("cube_placed.stl", ascii_stl(cube));
  const Vec3 shift{1.0, -2.0, 3.0};
  for (const double deg : {90.0, 30.0, -135.0}) {
    const MeshWall m = read_stl(path.string(), 0.001, shift, deg);
    const double c = std::cos(deg * std::numbers::pi / 180.0);
    const double s = std::sin(deg * std::numbers::pi / 180.0);
    ASSERT_EQ(m.triangles.size(), 12u);
    for (std::size_t t = 0; t < 12; ++t) {
      for (int i = 0; i < 3; ++i) {
        const Vec3 p = cube[t][i] * 0.001;
        const Vec3 expected = Vec3{c * p.x - s * p.y, s * p.x + c * p.y, p.z} + shift;
        const Vec3 got = m.vertices[m.triangles[t][i]];
        EXPECT_NEAR(got.x, expected.x, 1e-15);
        EXPECT_NEAR(got.y, expected.y, 1e-15);
        EXPECT_NEAR(got.z, expected.z, 1e-15);
      }
    }
    EXPECT_NEAR(signed_volume(m), 1e-9, 1e-20);  // a rotation keeps the winding outward
  }
  std::filesystem::remove(path);
}

TEST(MeshStl, DropsZeroAreaAndRepeatedTriangles) {
  auto tris = cube_triangles();
  tris.push_back({Vec3{0, 0, 0}, Vec3{0, 0, 0}, Vec3{1, 1, 1}});        // two equal corners
  tris.push_back({Vec3{0, 0, 0}, Vec3{0.5, 0.5, 0.5}, Vec3{1, 1, 1}});  // collinear
  tris.push_back({tris[3][1], tris[3][2], tris[3][0]});                 // repeat of triangle 3
  tris.push_back({tris[5][0], tris[5][2], tris[5][1]});                 // repeat, flipped
  const auto path = write_file("cube_degenerate.stl", binary_stl(tris, 16));
  const MeshWall m = read_stl(path.string(), 1.0, Vec3{});
  std::filesystem::remove(path);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(m.vertices.size(), 8u);  // the midpoint (1/2, 1/2, 1/2) is used by no triangle left
  EXPECT_EQ(m.edge_tris.size(), 18u);
}

TEST(MeshStl, MalformedFilesThrowNamingTheFile) {
  struct Case {
    std::string name, content, expect;
  };
  const std::string facet_start = "solid s\nfacet normal 0 0 1\nouter loop\n";
  std::vector<Case> cases = {
      {"empty.stl", "", "empty"},
      {"no_solid.stl", "facet normal 0 0 1\n", "line 1: expected 'solid'"},
      {"short_loop.stl", facet_start + "vertex 0 0 0\nvertex 1 0 0\nendloop\n",
       "line 6: expected 'vertex', found 'endloop'"},
      {"bad_number.stl", facet_start + "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 zero\n",
       "line 6: expected a number, found 'zero'"},
      {"inf.stl", facet_start + "vertex 0 0 0\nvertex 1 0 inf\n", "line 5"},
      {"truncated.stl",
       facet_start + "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n",
       "expected 'facet' or 'endsolid', found the end of the file"},
      {"no_triangles.stl", "solid s\nendsolid s\n", "no triangles"},
      {"all_degenerate.stl",
       facet_start + "vertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\nendloop\nendfacet\nendsolid\n",
       "degenerate"},
  };
  // Binary that lost its last triangle: the size no longer matches the count.
  auto two = cube_triangles();
  two.resize(2);
  std::string cut = binary_stl(two, 2, "exported by some CAD");
  cut.resize(cut.size() - 50);
  cases.push_back({"cut_binary.stl", cut, "needs 184"});
  // Binary with a NaN coordinate.
  two[1][2].y = std::numeric_limits<double>::quiet_NaN();
  cases.push_back({"nan_binary.stl", binary_stl(two, 2), "non-finite"});

  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto path = write_file(c.name, c.content);
    const std::string msg = read_error(path);
    std::filesystem::remove(path);
    EXPECT_TRUE(contains(msg, path.string())) << msg;
    EXPECT_TRUE(contains(msg, c.expect)) << msg;
  }
  const auto missing = temp_path("does_not_exist.stl");
  std::filesystem::remove(missing);
  EXPECT_TRUE(contains(read_error(missing), missing.string()));
}

// ---------------------------------------------------------------------------------------------
// Topology

MeshWall square_mesh() {
  MeshWall m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  build_topology(m);
  return m;
}

TEST(MeshTopology, EdgesAreNumberedByVertexPairAndBoundaryEdgesHaveOneTriangle) {
  const MeshWall m = square_mesh();
  // Pairs in order: (0,1) (0,2) (0,3) (1,2) (2,3).
  using E = std::array<std::uint32_t, 3>;
  EXPECT_EQ(m.edge_of[0], (E{0, 3, 1}));
  EXPECT_EQ(m.edge_of[1], (E{1, 4, 2}));
  using P = std::array<std::uint32_t, 2>;
  const std::vector<P> edge_tris = {{0, kNone}, {0, 1}, {1, kNone}, {0, kNone}, {1, kNone}};
  EXPECT_EQ(m.edge_tris, edge_tris);
  EXPECT_EQ(m.vertex_tri_begin, (std::vector<std::uint32_t>{0, 2, 3, 5, 6}));
  EXPECT_EQ(m.vertex_tris, (std::vector<std::uint32_t>{0, 1, 0, 0, 1, 1}));
}

// ---------------------------------------------------------------------------------------------
// Point-triangle distance

// Independent exact distance: inside the prism over the triangle it is the height above the
// plane, otherwise the nearest of the three sides.
double reference_distance(const Tri& t, const Vec3& x) {
  const Vec3 n = normalized(cross(t[1] - t[0], t[2] - t[0]));
  const double h = dot(x - t[0], n);
  const Vec3 p = x - n * h;
  bool inside = true;
  for (int i = 0; i < 3; ++i) {
    if (dot(cross(t[(i + 1) % 3] - t[i], p - t[i]), n) < 0.0) inside = false;
  }
  if (inside) return std::fabs(h);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const Vec3 a = t[i], d = t[(i + 1) % 3] - t[i];
    const double s = std::clamp(dot(x - a, d) / norm2(d), 0.0, 1.0);
    best = std::min(best, norm(x - (a + d * s)));
  }
  return best;
}

TEST(MeshDistance, MatchesAnIndependentFormulaAndBruteForceSampling) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto rv = [&] { return Vec3{u(rng), u(rng), u(rng)}; };
  constexpr int kGrid = 200;
  for (int trial = 0; trial < 30; ++trial) {
    MeshWall m;
    m.vertices = {rv(), rv(), rv()};
    if (trial == 0) m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 0.001, 0}};  // a sliver
    m.triangles = {{0, 1, 2}};
    build_topology(m);
    const Tri t = {m.vertices[0], m.vertices[1], m.vertices[2]};
    const double longest = std::max({norm(t[1] - t[0]), norm(t[2] - t[1]), norm(t[0] - t[2])});
    for (int k = 0; k < 10; ++k) {
      const Vec3 x = rv() * 1.5;
      const double d = triangle_distance(m, m.vertices, 0, x);
      EXPECT_NEAR(d, reference_distance(t, x), 1e-12);
      double sampled = std::numeric_limits<double>::infinity();
      for (int i = 0; i <= kGrid; ++i) {
        for (int j = 0; i + j <= kGrid; ++j) {
          const double a = static_cast<double>(i) / kGrid, b = static_cast<double>(j) / kGrid;
          const Vec3 p = t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b;
          sampled = std::min(sampled, norm(x - p));
        }
      }
      EXPECT_GE(sampled, d - 1e-12);            // nothing on the triangle is nearer
      EXPECT_LE(sampled, d + longest / kGrid);  // and the nearest point is found
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Narrow phase and the feature rule

std::vector<std::uint32_t> candidates(const MeshWall& m, const std::vector<Vec3>& v, const Vec3& x,
                                      double reach) {
  std::vector<std::uint32_t> c;
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    if (triangle_distance(m, v, t, x) <= reach) c.push_back(t);
  }
  return c;
}

struct Used {
  std::uint32_t tri;
  WallHit hit;
};

std::vector<Used> used_hits(const MeshWall& m, const Vec3& x, double reach, double t = 0.0) {
  std::vector<Vec3> v;
  mesh_pose(m, t, v);
  const auto c = candidates(m, v, x, reach);
  std::vector<WallHit> hits(c.size());
  std::vector<std::uint8_t> use(c.size(), 7);
  mesh_hits(m, v, t, x, reach, c, hits, use);
  std::vector<Used> out;
  for (std::size_t k = 0; k < c.size(); ++k) {
    EXPECT_TRUE(use[k] == 0 || use[k] == 1);
    if (use[k]) out.push_back({c[k], hits[k]});
  }
  return out;
}

void expect_vec(const Vec3& got, const Vec3& want, double tol) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

TEST(MeshHits, FlatSquareIsTouchedOnceOnAFace) {
  const MeshWall m = square_mesh();
  const auto used = used_hits(m, {0.7, 0.2, 0.1}, 0.5);
  ASSERT_EQ(used.size(), 1u);
  EXPECT_EQ(used[0].tri, 0u);
  expect_vec(used[0].hit.n, {0, 0, 1}, 1e-15);
  EXPECT_NEAR(used[0].hit.dist, 0.1, 1e-15);
  // The other triangle was a candidate (its nearest point is on the diagonal).
  std::vector<Vec3> v;
  mesh_pose(m, 0.0, v);
  EXPECT_EQ(candidates(m, v, {0.7, 0.2, 0.1}, 0.5).size(), 2u);
}

TEST(MeshHits, FlatSquareIsTouchedOnceOnTheSharedDiagonal) {
  const MeshWall m = square_mesh();
  for (const double s : {0.4, 0.5, 0.9}) {
    const auto used = used_hits(m, {s, s, 0.1}, 0.2);
    ASSERT_EQ(used.size(), 1u);
    expect_vec(used[0].hit.n, {0, 0, 1}, 1e-15);
    EXPECT_NEAR(used[0].hit.dist, 0.1, 1e-15);
  }
}

TEST(MeshHits, FlatSquareIsTouchedOnceAtASharedVertex) {
  const MeshWall m = square_mesh();
  {  // beyond the corner (0,0,0): both triangles' nearest point is that vertex
    const auto used = used_hits(m, {-0.03, -0.04, 0.12}, 0.2);
    ASSERT_EQ(used.size(), 1u);
    expect_vec(used[0].hit.n, Vec3{-0.03, -0.04, 0.12} / 0.13, 1e-15);
    EXPECT_NEAR(used[0].hit.dist, 0.13, 1e-15);
  }
  {  // beyond the corner (1,1,0)
    const auto used = used_hits(m, {1.03, 1.04, 0.12}, 0.2);
    ASSERT_EQ(used.size(), 1u);
    expect_vec(used[0].hit.n, Vec3{0.03, 0.04, 0.12} / 0.13, 1e-14);
    EXPECT_NEAR(used[0].hit.dist, 0.13, 1e-15);
  }
  {  // straight above the shared corner
    const auto used = used_hits(m, {0.0, 0.0, 0.1}, 0.2);
    ASSERT_EQ(used.size(), 1u);
    expect_vec(used[0].hit.n, {0, 0, 1}, 1e-15);
    EXPECT_NEAR(used[0].hit.dist, 0.1, 1e-15);
  }
}

TEST(MeshHits, BeyondABoundaryEdgeNearADiagonalEndIsTouchedOnce) {
  // x is beyond side (0,0)-(1,0) of triangle 0 near the corner; triangle 1's nearest point is on
  // the diagonal, inside reach. Only the boundary edge may push.
  const MeshWall m = square_mesh();
  const Vec3 x{0.1, -0.05, 0.02};
  std::vector<Vec3> v;
  mesh_pose(m, 0.0, v);
  ASSERT_LT(triangle_distance(m, v, 1, x), 0.12);
  const auto used = used_hits(m, x, 0.12);
  ASSERT_EQ(used.size(), 1u);
  EXPECT_EQ(used[0].tri, 0u);
  expect_vec(used[0].hit.n, normalized(Vec3{0, -0.05, 0.02}), 1e-15);
  EXPECT_NEAR(used[0].hit.dist, std::sqrt(0.05 * 0.05 + 0.02 * 0.02), 1e-15);
}

TEST(MeshHits, CentreOnTheFaceGetsTheWindingNormal) {
  MeshWall m = square_mesh();
  auto used = used_hits(m, {0.7, 0.2, 0.0}, 0.1);
  ASSERT_EQ(used.size(), 1u);
  expect_vec(used[0].hit.n, {0, 0, 1}, 0.0);
  EXPECT_EQ(used[0].hit.dist, 0.0);
  for (auto& t : m.triangles) std::swap(t[1], t[2]);  // reversed winding
  build_topology(m);
  used = used_hits(m, {0.7, 0.2, 0.0}, 0.1);
  ASSERT_EQ(used.size(), 1u);
  expect_vec(used[0].hit.n, {0, 0, -1}, 0.0);
  // Below the square the normal points down whatever the winding.
  used = used_hits(m, {0.7, 0.2, -0.05}, 0.1);
  ASSERT_EQ(used.size(), 1u);
  expect_vec(used[0].hit.n, {0, 0, -1}, 1e-15);
  EXPECT_NEAR(used[0].hit.dist, 0.05, 1e-15);
}

// A flat 3x3 plate [0,3]x[0,3] of squares with alternating diagonals: every centre within reach is
// pushed once, along the direction from its nearest point of the plate (clamping to the rectangle).
TEST(MeshHits, FlatPlateIsAlwaysTouchedOnceAlongTheNearestPoint) {
  MeshWall m;
  for (int j = 0; j <= 3; ++j) {
    for (int i = 0; i <= 3; ++i) m.vertices.push_back({double(i), double(j), 0.0});
  }
  for (std::uint32_t j = 0; j < 3; ++j) {
    for (std::uint32_t i = 0; i < 3; ++i) {
      const std::uint32_t a = 4 * j + i, b = a + 1, c = a + 5, d = a + 4;
      if ((i + j) % 2 == 0) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  }
  build_topology(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(-0.5, 3.5), uz(-0.4, 0.4);
  const double reach = 0.45;
  int tested = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 x{ux(rng), ux(rng), uz(rng)};
    const Vec3 q{std::clamp(x.x, 0.0, 3.0), std::clamp(x.y, 0.0, 3.0), 0.0};
    const double d = norm(x - q);
    if (d > reach || d < 1e-6) continue;
    ++tested;
    const auto used = used_hits(m, x, reach);
    ASSERT_EQ(used.size(), 1u) << "x = " << x.x << " " << x.y << " " << x.z;
    EXPECT_NEAR(used[0].hit.dist, d, 1e-12);
    expect_vec(used[0].hit.n, (x - q) / d, 1e-9);
  }
  EXPECT_GT(tested, 2000);
}

TEST(MeshHits, ConvexEdgeOfAFacetedCylinderIsTouchedOnce) {
  const double radius = 0.5, length = 1.0;
  const Vec3 center{0.1, 0.2, 0.3};
  const MeshWall m = make_cylinder_mesh(center, {0, 0, 1}, radius, length, 50);
  const double phi = 2.0 * std::numbers::pi * 3.0 / 50.0;  // direction of vertex 3's edge
  const Vec3 radial{std::cos(phi), std::sin(phi), 0.0};
  std::vector<Vec3> v;
  mesh_pose(m, 0.0, v);
  // Mid-length, and near both ends where a diagonal of a neighbouring side quad is within reach.
  for (const double h : {0.0, -0.45, 0.45}) {
    SCOPED_TRACE(h);
    const Vec3 x = center + radial * (radius + 0.01) + Vec3{0, 0, h};
    const double reach = 0.015;
    const auto c = candidates(m, v, x, reach);
    // near the ends a third triangle (the diagonal's) is within reach
    EXPECT_EQ(c.size(), h == 0.0 ? 2u : 3u);
    const auto used = used_hits(m, x, reach);
    ASSERT_EQ(used.size(), 1u);
    EXPECT_NEAR(used[0].hit.dist, 0.01, 1e-12);
    expect_vec(used[0].hit.n, radial, 1e-12);
  }
}

// Convex solid: every centre outside within reach is pushed once, by the nearest point of the
// whole mesh (brute force over all triangles), across faces, rim and side edges and corners.
TEST(MeshHits, ConvexPrismIsAlwaysTouchedOnceByItsNearestPoint) {
  const Vec3 center{0.0, 0.0, 0.0};
  const MeshWall m = make_cylinder_mesh(center, {1, 0, 0}, 0.5, 1.0, 8);
  std::vector<Vec3> v;
  mesh_pose(m, 0.0, v);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  const double reach = 0.2;
  int tested = 0;
  for (int k = 0; k < 6000; ++k) {
    const Vec3 x{u(rng), u(rng), u(rng)};
    bool outside = false;
    for (const auto& t : m.triangles) {
      const Vec3 n = cross(v[t[1]] - v[t[0]], v[t[2]] - v[t[0]]);
      if (dot(x - v[t[0]], n) > 0.0) outside = true;
    }
    double d = std::numeric_limits<double>::infinity();
    for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
      d = std::min(d, reference_distance(
                          {v[m.triangles[t][0]], v[m.triangles[t][1]], v[m.triangles[t][2]]}, x));
    }
    if (!outside || d > reach || d < 1e-6) continue;
    ++tested;
    const auto used = used_hits(m, x, reach);
    ASSERT_EQ(used.size(), 1u) << "x = " << x.x << " " << x.y << " " << x.z;
    EXPECT_NEAR(used[0].hit.dist, d, 1e-12);
  }
  EXPECT_GT(tested, 1000);
}

TEST(MeshHits, InsideCornerIsTouchedOnBothFaces) {
  MeshWall m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};  // floor (normal +z) and wall x = 0 (normal +x)
  build_topology(m);
  const auto used = used_hits(m, {0.1, 0.2, 0.1}, 0.15);
  ASSERT_EQ(used.size(), 2u);
  expect_vec(used[0].hit.n, {0, 0, 1}, 1e-15);
  expect_vec(used[1].hit.n, {1, 0, 0}, 1e-15);
  EXPECT_NEAR(used[0].hit.dist, 0.1, 1e-15);
  EXPECT_NEAR(used[1].hit.dist, 0.1, 1e-15);
}

TEST(MeshHits, OutOfReachAndNonCandidatesAreNotUsed) {
  const MeshWall m = square_mesh();
  std::vector<Vec3> v;
  mesh_pose(m, 0.0, v);
  const std::vector<std::uint32_t> c = {0, 1};
  std::vector<WallHit> hits(2);
  std::vector<std::uint8_t> use(2, 1);
  mesh_hits(m, v, 0.0, {0.7, 0.2, 0.3}, 0.25, c, hits, use);
  EXPECT_EQ(use[0], 0);
  EXPECT_EQ(use[1], 0);
  EXPECT_NEAR(hits[0].dist, 0.3, 1e-15);
  // Only triangle 1 passed: its nearest point (on the diagonal) is used.
  const std::vector<std::uint32_t> c1 = {1};
  mesh_hits(m, v, 0.0, {0.7, 0.2, 0.1}, 0.5, c1, hits, use);
  EXPECT_EQ(use[0], 1);
  EXPECT_NEAR(hits[0].dist, std::sqrt(2 * 0.25 * 0.25 + 0.01), 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Motion

TEST(MeshMotionTest, QuarterTurnAboutAShiftedAxisMovesWithTheTranslation) {
  MeshWall m;
  m.vertices = {{2, 1, 0}, {1, 1, 5}, {1, 3, -1}};
  m.triangles = {{0, 1, 2}};
  m.motion.axis_point = {1, 1, 0};
  m.motion.axis = {0, 0, 1};
  m.motion.omega = std::numbers::pi / 2.0;
  m.motion.velocity = {0.5, 0, 0};
  std::vector<Vec3> v;
  mesh_pose(m, 1.0, v);
  expect_vec(v[0], {1.5, 2, 0}, 1e-15);    // (1,0,0) from the axis turns to (0,1,0)
  expect_vec(v[1], {1.5, 1, 5}, 1e-15);    // on the axis: only translated
  expect_vec(v[2], {-0.5, 1, -1}, 1e-15);  // (0,2,-1) turns to (-2,0,-1)
}

TEST(MeshMotionTest, RotationAboutAnOddAxisIsARigidTurnByOmegaT) {
  const auto cube = cube_triangles();
  MeshWall m;
  for (const Tri& t : cube) {
    for (const Vec3& p : t) m.vertices.push_back(p);
  }
  m.motion.axis = {1, 2, 2};  // not unit: the direction is what counts
  m.motion.axis_point = {0.3, -0.2, 0.1};
  m.motion.omega = 0.7;
  m.motion.velocity = {0.1, 0.2, -0.3};
  const double t = 1.3, angle = 0.7 * 1.3;
  const Vec3 k = Vec3{1, 2, 2} / 3.0;
  std::vector<Vec3> v;
  mesh_pose(m, t, v);
  const Vec3 axis_now = m.motion.axis_point + m.motion.velocity * t;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec3 r0 = m.vertices[i] - m.motion.axis_point;
    const Vec3 r1 = v[i] - axis_now;
    EXPECT_NEAR(dot(r1, k), dot(r0, k), 1e-14);  // along the axis: unchanged
    const Vec3 p0 = tangential(r0, k), p1 = tangential(r1, k);
    const double rr = norm2(p0);
    EXPECT_NEAR(norm2(p1), rr, 1e-14);                                // distance from the axis kept
    EXPECT_NEAR(dot(p0, p1), rr * std::cos(angle), 1e-14);            // turned by omega t ...
    EXPECT_NEAR(dot(cross(p0, p1), k), rr * std::sin(angle), 1e-14);  // ... right-handed
  }
}

TEST(MeshMotionTest, SurfaceVelocityIsOmegaCrossRAndMatchesThePoseDerivative) {
  MeshWall m = make_cylinder_mesh({0, 0, 0}, {0, 1, 0}, 0.4, 1.0, 12);
  m.motion.axis_point = {0.05, 0.0, -0.02};  // off the roll's own axis
  m.motion.axis = {0, 1, 0};
  m.motion.omega = 3.0;
  const double t = 0.37;
  std::vector<Vec3> v;
  mesh_pose(m, t, v);
  // A centre just outside the middle of side triangle 0 (a face hit).
  const auto& tri = m.triangles[0];
  const Vec3 q0 = (v[tri[0]] + v[tri[1]] + v[tri[2]]) / 3.0;
  const Vec3 nrm = normalized(cross(v[tri[1]] - v[tri[0]], v[tri[2]] - v[tri[0]]));
  const Vec3 x = q0 + nrm * 0.01;
  for (const Vec3 velocity : {Vec3{}, Vec3{0.2, -0.1, 0.3}}) {
    m.motion.velocity = velocity;
    mesh_pose(m, t, v);
    const Vec3 xm = x + velocity * t;
    const auto used = used_hits(m, xm, 0.02, t);
    ASSERT_EQ(used.size(), 1u);
    const WallHit& h = used[0].hit;
    EXPECT_NEAR(h.dist, 0.01, 1e-12);
    const Vec3 q = xm - h.n * h.dist;
    const Vec3 spin{0, 3.0, 0};
    expect_vec(h.omega, spin, 0.0);
    const Vec3 axis_now = m.motion.axis_point + velocity * t;
    expect_vec(h.velocity, velocity + cross(spin, q - axis_now), 1e-12);
    // The same point's velocity by central differences of the posed vertices (it is the
    // centroid of triangle 0 at every time).
    const double dt = 1e-6;
    std::vector<Vec3> va, vb;
    mesh_pose(m, t + dt, va);
    mesh_pose(m, t - dt, vb);
    Vec3 fd;
    for (int i = 0; i < 3; ++i) fd += (va[tri[i]] - vb[tri[i]]) / (2.0 * dt) / 3.0;
    expect_vec(h.velocity, fd, 1e-8);
    expect_vec(q, q0 + velocity * t, 1e-12);
  }
}

TEST(MeshMotionTest, MovesOnlyBetweenStartAndStop) {
  // A tube lifted at 0.05 m/s from t = 3 s to t = 7 s: at rest in its first pose before, at
  // rest 0.2 m higher after, its surface moving only in between (and the pose's time derivative
  // agreeing with the surface velocity there).
  MeshWall m = make_cylinder_mesh({0, 0, 0.15}, {0, 0, 1}, 0.1, 0.3, 24);
  m.motion.velocity = {0, 0, 0.05};
  m.motion.start = 3.0;
  m.motion.stop = 7.0;
  EXPECT_EQ(m.motion.moved(1.0), 0.0);
  EXPECT_EQ(m.motion.moved(5.0), 2.0);
  EXPECT_EQ(m.motion.moved(9.0), 4.0);
  std::vector<Vec3> v0, v;
  mesh_pose(m, 0.0, v0);
  for (const double t : {0.0, 2.9, 3.0}) {
    mesh_pose(m, t, v);
    for (std::size_t i = 0; i < v.size(); ++i) expect_vec(v[i], m.vertices[i], 0.0);
  }
  for (const double t : {7.0, 12.0}) {
    mesh_pose(m, t, v);
    for (std::size_t i = 0; i < v.size(); ++i)
      expect_vec(v[i], m.vertices[i] + Vec3{0, 0, 0.2}, 1e-15);
  }
  // A centre 1 cm outside the middle of side triangle 0, carried with the tube.
  for (const double t : {1.0, 5.0, 9.0}) {
    mesh_pose(m, t, v);
    const auto& tri = m.triangles[0];
    const Vec3 q0 = (v[tri[0]] + v[tri[1]] + v[tri[2]]) / 3.0;
    const Vec3 nrm = normalized(cross(v[tri[1]] - v[tri[0]], v[tri[2]] - v[tri[0]]));
    const auto used = used_hits(m, q0 + nrm * 0.01, 0.02, t);
    ASSERT_EQ(used.size(), 1u);
    expect_vec(used[0].hit.velocity, m.motion.moving(t) ? Vec3{0, 0, 0.05} : Vec3{}, 0.0);
  }
}

TEST(MeshMotionTest, MotionBoundsAreTheLargestDistanceFromTheAxis) {
  MeshWall m = make_cylinder_mesh({1, 2, 3}, {0, 0, 2}, 0.5, 1.0, 50);
  EXPECT_NEAR(m.max_radius_from_axis, 0.5, 1e-12);
  m.motion.axis_point = {1.2, 2.0, -7.0};  // parallel axis 0.2 off: the far vertex is at 0.7
  update_motion_bounds(m);
  EXPECT_NEAR(m.max_radius_from_axis, 0.7, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Faceted cylinder

TEST(MeshCylinder, ClosedOutwardPrismWithVerticesOnTheSurface) {
  const Vec3 center{0.5, -1.0, 2.0};
  const Vec3 axis = normalized(Vec3{1, 1, 0});
  const double radius = 0.3, length = 2.0;
  for (const int n : {3, 8, 50}) {
    SCOPED_TRACE(n);
    const MeshWall m = make_cylinder_mesh(center, Vec3{1, 1, 0}, radius, length, n);
    const auto un = static_cast<std::size_t>(n);
    ASSERT_EQ(m.vertices.size(), 2 * un + 2);
    ASSERT_EQ(m.triangles.size(), 4 * un);
    EXPECT_EQ(m.edge_tris.size(), 6 * un);  // Euler: V - E + F = 2
    for (const auto& e : m.edge_tris) EXPECT_NE(e[1], kNone);
    int on_rim = 0;
    for (const Vec3& p : m.vertices) {
      const Vec3 d = p - center;
      EXPECT_NEAR(std::fabs(dot(d, axis)), length / 2, 1e-12);
      const double r = norm(tangential(d, axis));
      if (r > radius / 2) {
        EXPECT_NEAR(r, radius, 1e-12);
        ++on_rim;
      }
    }
    EXPECT_EQ(on_rim, 2 * n);
    // Exact prism volume: n triangles of area r^2 sin(2 pi / n) / 2, times the length.
    const double volume = 0.5 * n * radius * radius * std::sin(2 * std::numbers::pi / n) * length;
    EXPECT_NEAR(signed_volume(m), volume, 1e-12);
    for (const auto& t : m.triangles) {  // each face looks away from the centre
      const Vec3 c = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
      const Vec3 nrm =
          cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]);
      EXPECT_GT(dot(nrm, c - center), 0.0);
    }
  }
  EXPECT_THROW(make_cylinder_mesh(center, axis, radius, length, 2), std::invalid_argument);
}

}  // namespace
}  // namespace pdem
