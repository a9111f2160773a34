// SPDX-License-Identifier: Apache-2.0
// ParaView output (io/vtk_writer): three particle frames and three wall frames of every wall type
// are read back with VTK's own XML reader (tests/regression/read_vtk.py, VTK from python3-paraview)
// and compared value by value with what was written; the same input gives the same bytes; the .pvd
// collection is complete after every frame; wrong expectations make the reader check fail.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/vtk_writer.hpp"
#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using pdem::Vec3;

std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("pdem_vtk_output_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

json vec(const Vec3& v) {
  return json::array({v.x, v.y, v.z});
}

// A Python that can import VTK: $PDEM_PYTHON, else python3 on PATH, else Debian's own (a pyenv
// or venv python3 earlier on PATH does not see Debian's VTK). Empty when none can.
std::string python_with_vtk(std::string& tried) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("PDEM_PYTHON")) candidates.emplace_back(env);
  candidates.emplace_back("python3");
  candidates.emplace_back("/usr/bin/python3");
  for (const std::string& py : candidates) {
    tried += " " + py;
    const std::string cmd = sh_quote(py) + " -c 'import vtkmodules.vtkIOXML' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return py;
  }
  return {};
}

// Run read_vtk.py on dir against `expected`; returns its exit status and leaves its output in log.
int read_back(const fs::path& dir, const fs::path& expected, std::string& log) {
  std::string tried;
  const std::string py = python_with_vtk(tried);
  if (py.empty()) {
    log = "no Python can import VTK (tried" + tried +
          "): install the Debian package python3-paraview (scripts/setup does), or point "
          "PDEM_PYTHON at a python3 that has it";
    return -1;
  }
  const fs::path out = dir / (expected.stem().string() + ".log");
  const std::string cmd =
      fmt::format("{} {} {} {} >{} 2>&1", sh_quote(py),
                  sh_quote((fs::path(PDEM_SOURCE_DIR) / "tests/regression/read_vtk.py").string()),
                  sh_quote(dir.string()), sh_quote(expected.string()), sh_quote(out.string()));
  const int rc = std::system(cmd.c_str());
  log = cmd + "\n" + pdem::test::read_text(out);
  return rc;
}

// --- Particles with known values ---------------------------------------------------------------

// Frame f: n particles stored in a scrambled id order, every value a function of (id, f). Ids are
// sparse and include the largest UInt32 values; materials include the largest UInt16.
pdem::Particles make_particles(std::size_t n, int f) {
  pdem::Particles p;
  p.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j = (k * 137 + 11) % n;  // storage slot k holds the j-th id (137 coprime)
    const std::uint32_t id = j + 3 >= n ? 4294967295u - static_cast<std::uint32_t>(n - 1 - j)
                                        : static_cast<std::uint32_t>(3 * j + 7);
    const double s = static_cast<double>(id % 1000) + 0.1 * f;
    p.id[k] = id;
    p.material[k] = id % 50 == 0 ? std::uint16_t{65535} : static_cast<std::uint16_t>(id % 3);
    p.size_class[k] = id % 7 == 0 ? -1 : static_cast<std::int32_t>(id % 5);
    p.radius[k] = 0.004 + 0.004 * std::fmod(s * 0.6180339887498949, 1.0);
    p.mass[k] = 1.0;
    p.pos[k] = {0.01 * std::sin(s), -0.02 * std::cos(1.3 * s), 1e-3 * s};
    p.vel[k] = {std::sin(2.0 * s) / 3.0, -1.0 / (s + 1.0), 1e-17 * s};
    p.omega[k] = {100.0 * std::cos(s), -7.5, s * s};
    p.force[k] = {-9.81 * s, 1e300 / (s + 1.0), -std::sqrt(s)};
  }
  return p;
}

// What read_vtk.py must find in a particle frame: the rows by ascending id.
json particle_frame(const pdem::Particles& p, double time, const std::string& file) {
  std::map<std::uint32_t, std::size_t> by_id;
  for (std::size_t k = 0; k < p.size(); ++k) by_id[p.id[k]] = k;
  json f = {{"time", time}, {"file", file}, {"n", p.size()}};
  for (const char* key : {"points", "radius", "velocity", "angular_velocity", "force", "id",
                          "material", "class", "diameter_mm", "category"})
    f[key] = json::array();
  for (const auto& [id, k] : by_id) {
    f["points"].push_back(vec(p.pos[k]));
    f["radius"].push_back(p.radius[k]);
    f["velocity"].push_back(vec(p.vel[k]));
    f["angular_velocity"].push_back(vec(p.omega[k]));
    f["force"].push_back(vec(p.force[k]));
    f["id"].push_back(id);
    f["material"].push_back(p.material[k]);
    f["class"].push_back(p.size_class[k]);
    f["diameter_mm"].push_back(2e3 * p.radius[k]);
    // the series' categories: fines below 10 mm, coarse above 14 mm (write_all())
    const double d = 2.0 * p.radius[k];
    f["category"].push_back(d < 0.010 ? 0 : (d > 0.014 ? 2 : 1));
  }
  return f;
}

// --- Walls of every type ---------------------------------------------------------------------

struct Scene {
  std::vector<pdem::PlaneWall> planes;
  std::vector<pdem::RectWall> rects;
  std::vector<pdem::BoxWall> boxes;
  std::vector<pdem::CylinderWall> cylinders;
  std::vector<pdem::MeshWall> meshes;
  Vec3 domain_min{0.0, 0.0, 0.0}, domain_max{0.4, 0.3, 0.5};
  int facets = 48;
};

Scene make_scene() {
  Scene s;
  pdem::PlaneWall floor;
  floor.point = {0.1, 0.1, 0.0};
  floor.normal = {0.0, 0.0, 1.0};
  s.planes.push_back(floor);
  pdem::PlaneWall slope;
  slope.point = {0.4, 0.0, 0.2};
  slope.normal = {-0.6, 0.0, 0.8};
  s.planes.push_back(slope);
  pdem::RectWall belt;
  belt.center = {0.2, 0.15, 0.1};
  belt.normal = {0.0, 0.0, 1.0};
  belt.u = {1.0, 0.0, 0.0};
  belt.half_u = 0.15;
  belt.half_v = 0.05;
  s.rects.push_back(belt);
  pdem::RectWall side;
  side.center = {0.0, 0.15, 0.25};
  side.normal = {1.0, 0.0, 0.0};
  side.u = {0.0, 0.6, 0.8};
  side.half_u = 0.1;
  side.half_v = 0.2;
  s.rects.push_back(side);
  pdem::BoxWall block;
  block.min = {0.3, 0.2, 0.0};
  block.max = {0.35, 0.3, 0.12};
  s.boxes.push_back(block);
  pdem::CylinderWall roll;
  roll.center = {0.2, 0.15, 0.3};
  roll.axis = {0.0, 1.0, 0.0};
  roll.radius = 0.04;
  roll.half_length = 0.12;
  roll.omega = 2.5;
  s.cylinders.push_back(roll);
  pdem::CylinderWall tilted;
  tilted.center = {0.1, 0.1, 0.4};
  tilted.axis = {0.48, 0.6, 0.64};
  tilted.radius = 0.02;
  tilted.half_length = 0.03;
  tilted.omega = -40.0;
  s.cylinders.push_back(tilted);
  pdem::MeshWall tet;  // a tetrahedron, moving
  tet.name = "tet";
  tet.vertices = {{0.05, 0.05, 0.05}, {0.1, 0.05, 0.05}, {0.05, 0.1, 0.05}, {0.05, 0.05, 0.1}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  s.meshes.push_back(tet);
  pdem::MeshWall chute;  // an open two-triangle chute, still
  chute.name = "chute";
  chute.vertices = {{0.0, 0.0, 0.3}, {0.1, 0.0, 0.3}, {0.1, 0.1, 0.35}, {0.0, 0.1, 0.35}};
  chute.triangles = {{0, 1, 2}, {0, 2, 3}};
  s.meshes.push_back(chute);
  return s;
}

// The tetrahedron's vertices at time t (translated, as a mesh_pose would do).
std::vector<Vec3> tet_now(const pdem::MeshWall& tet, double t) {
  std::vector<Vec3> v = tet.vertices;
  for (Vec3& x : v) x += Vec3{0.2, -0.1, 0.05} * t;
  return v;
}

// What read_vtk.py must find in a wall frame.
json wall_frame(const Scene& s, const std::vector<std::vector<Vec3>>& now, double time,
                const std::string& file, const pdem::VtkWalls& w) {
  json f = {{"time", time}, {"file", file}};
  json ids = json::array(), kinds = json::array(), index = json::array();
  std::int32_t id = 0;
  const auto add = [&](int kind, std::size_t i, std::size_t ntri, bool per_triangle) {
    for (std::size_t t = 0; t < ntri; ++t) {
      ids.push_back(per_triangle ? id++ : id);
      kinds.push_back(kind);
      index.push_back(i);
    }
    if (!per_triangle) ++id;
  };
  f["planes"] = json::array();
  for (std::size_t i = 0; i < s.planes.size(); ++i) {
    const auto& p = s.planes[i];
    const Vec3 c = *w.plane_center;
    const Vec3 sq = c - p.normal * dot(c - p.point, p.normal);
    f["planes"].push_back({{"point", vec(p.point)},
                           {"normal", vec(p.normal)},
                           {"size", w.plane_size},
                           {"square_center", vec(sq)}});
    add(0, i, 2, false);
  }
  f["rects"] = json::array();
  for (std::size_t i = 0; i < s.rects.size(); ++i) {
    const auto& r = s.rects[i];
    f["rects"].push_back({{"center", vec(r.center)},
                          {"normal", vec(r.normal)},
                          {"u", vec(r.u)},
                          {"half_u", r.half_u},
                          {"half_v", r.half_v}});
    add(1, i, 2, false);
  }
  f["boxes"] = json::array();
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    f["boxes"].push_back({{"min", vec(s.boxes[i].min)}, {"max", vec(s.boxes[i].max)}});
    add(2, i, 12, false);
  }
  f["cylinders"] = json::array();
  for (std::size_t i = 0; i < s.cylinders.size(); ++i) {
    const auto& c = s.cylinders[i];
    f["cylinders"].push_back({{"center", vec(c.center)},
                              {"axis", vec(c.axis)},
                              {"radius", c.radius},
                              {"half_length", c.half_length},
                              {"omega", c.omega},
                              {"facets", s.facets}});
    add(3, i, 4 * static_cast<std::size_t>(s.facets), false);
  }
  f["meshes"] = json::array();
  for (std::size_t i = 0; i < s.meshes.size(); ++i) {
    json tris = json::array(), verts = json::array();
    for (const auto& t : s.meshes[i].triangles) tris.push_back({t[0], t[1], t[2]});
    for (const Vec3& v : now[i].empty() ? s.meshes[i].vertices : now[i]) verts.push_back(vec(v));
    f["meshes"].push_back({{"triangles", tris}, {"vertices_now", verts}});
    add(4, i, s.meshes[i].triangles.size(), true);
  }
  f["triangles"] = ids.size();
  f["wall_id"] = ids;
  f["wall_kind"] = kinds;
  f["wall_index"] = index;
  return f;
}

// Write the whole test output into dir: three particle frames (300, 300, 350 particles), three
// wall frames, and a one-frame series of no particles and no walls. Returns the expectations.
json write_all(const fs::path& dir) {
  json particles = {{"pvd", "particles.pvd"}, {"kind", "particles"}, {"frames", json::array()}};
  json walls = {{"pvd", "walls.pvd"}, {"kind", "walls"}, {"frames", json::array()}};
  const Scene s = make_scene();
  pdem::VtkSeries vtk(dir);
  vtk.set_size_categories({0.010, 0.014});
  const double times[3] = {0.0, 0.05, 0.1 + 1.0 / 3.0};
  for (int f = 0; f < 3; ++f) {
    const pdem::Particles p = make_particles(f < 2 ? 300 : 350, f);
    const fs::path file = vtk.write_particles(times[f], p);
    particles["frames"].push_back(
        particle_frame(p, times[f], fs::relative(file, dir).generic_string()));

    std::vector<std::vector<Vec3>> now = {tet_now(s.meshes[0], times[f]), {}};
    std::vector<pdem::VtkMesh> meshes;
    for (std::size_t m = 0; m < s.meshes.size(); ++m) meshes.push_back({&s.meshes[m], now[m]});
    pdem::VtkWalls w{s.planes, s.rects, s.boxes, s.cylinders, meshes};
    w.plane_size = norm(s.domain_max - s.domain_min);
    w.plane_center = (s.domain_min + s.domain_max) * 0.5;
    w.cylinder_facets = s.facets;
    const fs::path wfile = vtk.write_walls(times[f], w);
    walls["frames"].push_back(
        wall_frame(s, now, times[f], fs::relative(wfile, dir).generic_string(), w));
  }
  EXPECT_EQ(vtk.particle_frames(), 3u);
  EXPECT_EQ(vtk.wall_frames(), 3u);

  pdem::VtkSeries empty(dir, "empty", "empty_walls");
  const pdem::Particles none;
  empty.write_particles(0.25, none);
  pdem::VtkWalls no_walls;
  no_walls.plane_center = Vec3{};
  empty.write_walls(0.25, no_walls);
  const Scene nothing{{}, {}, {}, {}, {}, {}, {}, 48};
  json e = {{"pvd", "empty.pvd"},
            {"kind", "particles"},
            {"frames", json::array({particle_frame(none, 0.25, "vtk/empty_0.vtp")})}};
  json ew = {
      {"pvd", "empty_walls.pvd"},
      {"kind", "walls"},
      {"frames", json::array({wall_frame(nothing, {}, 0.25, "vtk/empty_walls_0.vtp", no_walls)})}};
  return {{"series", json::array({particles, walls, e, ew})}};
}

void save(const json& j, const fs::path& p) {
  std::ofstream(p) << j.dump(1) << "\n";
}

TEST(VtkOutput, VtkReadsBackEveryValue) {
  const fs::path dir = fresh_dir("readback");
  const json expected = write_all(dir);
  save(expected, dir / "expected.json");
  std::string log;
  const int rc = read_back(dir, dir / "expected.json", log);
  ASSERT_NE(rc, -1) << log;
  EXPECT_EQ(rc, 0) << log;
  std::cout << log;
}

// The reader check is not vacuous: each of these wrong expectations must make it fail.
TEST(VtkOutput, ReadBackCatchesWrongValues) {
  const fs::path dir = fresh_dir("wrong");
  const json good = write_all(dir);
  struct Wrong {
    const char* what;  // also a word the reader's complaint must contain
    std::function<void(json&)> spoil;
  };
  const std::vector<Wrong> wrongs = {
      {"radius", [](json& j) { j["series"][0]["frames"][1]["radius"][17] = 0.0041; }},
      {"velocity",
       [](json& j) {
         double& v = j["series"][0]["frames"][2]["velocity"][340][1].get_ref<double&>();
         v = std::nextafter(v, 1.0);
       }},
      {"id:", [](json& j) { j["series"][0]["frames"][0]["id"][299] = 4294967294u; }},
      {"class", [](json& j) { j["series"][0]["frames"][0]["class"][3] = 9; }},
      {"points", [](json& j) { j["series"][0]["frames"][2]["n"] = 349; }},
      {"timestep", [](json& j) { j["series"][0]["frames"][1]["time"] = 0.051; }},
      {"triangles", [](json& j) { j["series"][1]["frames"][0]["triangles"] = 241; }},
      {"wall_id", [](json& j) { j["series"][1]["frames"][2]["wall_id"][0] = 1; }},
      {"turned", [](json& j) { j["series"][1]["frames"][2]["cylinders"][0]["omega"] = 2.4; }},
      {"mesh 0",
       [](json& j) { j["series"][1]["frames"][1]["meshes"][0]["vertices_now"][2][0] = 0.0; }},
  };
  for (const Wrong& w : wrongs) {
    json bad = good;
    w.spoil(bad);
    const fs::path path = dir / fmt::format("wrong_{}.json", &w - wrongs.data());
    save(bad, path);
    std::string log;
    const int rc = read_back(dir, path, log);
    ASSERT_NE(rc, -1) << log;
    EXPECT_NE(rc, 0) << "a wrong " << w.what << " passed:\n" << log;
    EXPECT_NE(log.find(w.what), std::string::npos) << "failed for another reason:\n" << log;
  }
}

TEST(VtkOutput, SameInputGivesSameBytes) {
  const fs::path a = fresh_dir("bytes_a"), b = fresh_dir("bytes_b");
  write_all(a);
  write_all(b);
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(a))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), a));
  std::size_t nb = 0;
  for (const auto& e : fs::recursive_directory_iterator(b)) nb += e.is_regular_file();
  ASSERT_EQ(files.size(), 6u + 2u + 4u);  // 6 frames, 2 empty frames, 4 .pvd
  EXPECT_EQ(nb, files.size());
  for (const fs::path& f : files)
    EXPECT_TRUE(pdem::test::read_text(a / f) == pdem::test::read_text(b / f)) << f << " differs";
}

TEST(VtkOutput, CollectionIsCompleteAfterEveryFrame) {
  const fs::path dir = fresh_dir("pvd");
  pdem::VtkSeries vtk(dir);
  for (int f = 0; f < 4; ++f) {
    vtk.write_particles(0.1 * f, make_particles(20, f));
    const std::string pvd = pdem::test::read_text(dir / "particles.pvd");
    std::size_t n = 0;
    for (auto at = pvd.find("<DataSet"); at != std::string::npos; at = pvd.find("<DataSet", at + 1))
      ++n;
    EXPECT_EQ(n, static_cast<std::size_t>(f + 1)) << pvd;
    EXPECT_NE(pvd.find(fmt::format("file=\"vtk/particles_{}.vtp\"", f)), std::string::npos) << pvd;
    EXPECT_TRUE(pvd.ends_with("</Collection>\n</VTKFile>\n")) << pvd;
    EXPECT_FALSE(fs::exists(dir / "walls.pvd"));
    for (const auto& e : fs::recursive_directory_iterator(dir))
      EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
  // Times are written so that they read back as the same doubles.
  const std::string pvd = pdem::test::read_text(dir / "particles.pvd");
  EXPECT_NE(pvd.find("timestep=\"0.1\""), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("timestep=\"0.30000000000000004\""), std::string::npos) << pvd;
}

TEST(VtkOutput, RejectsInconsistentInput) {
  const fs::path dir = fresh_dir("reject");
  pdem::VtkSeries vtk(dir);
  pdem::Particles p = make_particles(10, 0);
  p.vel.pop_back();
  EXPECT_THROW(vtk.write_particles(0.0, p), std::invalid_argument);
  const Scene s = make_scene();
  const std::vector<Vec3> three(3);
  const pdem::VtkMesh m{&s.meshes[0], three};
  pdem::VtkWalls w;
  w.meshes = std::span<const pdem::VtkMesh>(&m, 1);
  EXPECT_THROW(vtk.write_walls(0.0, w), std::invalid_argument);
  pdem::VtkWalls c;
  c.cylinders = s.cylinders;
  c.cylinder_facets = 2;
  EXPECT_THROW(vtk.write_walls(0.0, c), std::invalid_argument);
  // Nothing was listed, and no half-written file is left behind.
  EXPECT_EQ(vtk.particle_frames(), 0u);
  EXPECT_EQ(vtk.wall_frames(), 0u);
  EXPECT_FALSE(fs::exists(dir / "particles.pvd"));
  EXPECT_TRUE(fs::is_empty(dir / "vtk"));
  EXPECT_THROW(pdem::VtkSeries(dir, "same", "same"), std::invalid_argument);
}

}  // namespace
