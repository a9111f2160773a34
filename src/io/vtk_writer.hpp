// SPDX-License-Identifier: Apache-2.0
// ParaView output: particles and walls as time series of VTK XML PolyData files (.vtp) listed in
// ParaView collections (.pvd). Open <dir>/particles.pvd and <dir>/walls.pvd in ParaView.
//
// Call sequence (e.g. in `pelletdem run`, at every output time):
//
//   VtkSeries vtk(out_dir);                   // once; creates <out_dir>/vtk/
//   std::vector<VtkMesh> meshes;              // one per mesh wall, rebuilt each frame:
//   for (std::size_t m = 0; m < model.meshes.size(); ++m)
//     meshes.push_back({&model.meshes[m], mesh_now[m]});  // current vertices (mesh_pose)
//   VtkWalls walls{model.planes, model.rects, model.boxes, model.cylinders, meshes};
//   walls.plane_size = norm(model.domain_max - model.domain_min);
//   walls.plane_center = (model.domain_min + model.domain_max) * 0.5;
//   ...
//   vtk.write_particles(state.time, state.p);  // -> vtk/particles_<k>.vtp, particles.pvd
//   vtk.write_walls(state.time, walls);        // -> vtk/walls_<k>.vtp, walls.pvd
//
// Static walls can be written once (one frame); ParaView then shows them at every time.
//
// Files:
// - <dir>/vtk/<base>_<k>.vtp, k = 0, 1, 2, ... per series: VTK XML PolyData version 1.0, raw
//   binary appended data, UInt64 block headers, little endian. A field-data array TimeValue holds
//   the frame's time, so a lone file also knows it.
// - <dir>/<base>.pvd: a Collection with one DataSet (timestep, file) per frame written so far. It
//   is rewritten after every frame through a .tmp file and a rename (and so is each .vtp before
//   it), so a killed run leaves a complete, readable series.
// The same inputs give the same bytes (no dates, hosts or addresses in the files).
//
// Particle frames: one point per particle, rows sorted by id, a vertex cell per point (ParaView
// shows points; use the Point Gaussian representation or a Glyph filter scaled by radius, factor
// 2, for spheres). Point data: radius (Float64, m), velocity, angular_velocity, force (3 x
// Float64: m/s, rad/s, N), id (UInt32), material (UInt16), class (Int32, size_class, -1: none).
//
// Wall frames: one triangle surface of all walls. Cell data: wall_id (Int32, the engine's wall
// element index: planes, rectangles, boxes, cylinders, then every triangle of every mesh, as in
// Model), wall_kind (Int32: 0 plane, 1 rectangle, 2 box, 3 cylinder, 4 mesh) and wall_index
// (Int32, index of the wall within its kind, e.g. the mesh number). Triangles face outwards
// (counter-clockwise seen from the side the normal points to).
// - plane: a square of edge plane_size in the plane, 2 triangles;
// - rectangle: 2 triangles; box: 12 triangles;
// - cylinder: display tessellation only (the engine's cylinder is exact): cylinder_facets
//   sides, each 2 triangles, and two end caps of cylinder_facets triangles each (4 x facets
//   triangles), turned by omega * time about the axis so that the rotation shows;
// - mesh: its triangles on the given current vertices.
// All files carry Float64 points and Int64 connectivity and offsets.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "geometry/mesh.hpp"
#include "geometry/walls.hpp"

namespace pdem {

// A mesh wall at the frame's time: its triangles drawn on vertices_now (size
// mesh->vertices.size(), e.g. from mesh_pose). An empty vertices_now draws the t = 0 pose
// (mesh->vertices).
struct VtkMesh {
  const MeshWall* mesh = nullptr;
  std::span<const Vec3> vertices_now;
};

// Every wall of one frame. The spans only have to live during the write call.
struct VtkWalls {
  std::span<const PlaneWall> planes;
  std::span<const RectWall> rects;
  std::span<const BoxWall> boxes;
  std::span<const CylinderWall> cylinders;
  std::span<const VtkMesh> meshes;
  double plane_size = 1.0;  // m, edge of the square drawn for each (infinite) plane
  // Centre of the squares: the projection of this point onto each plane (the domain centre gives
  // squares over the domain); none: the plane's own point.
  std::optional<Vec3> plane_center = std::nullopt;
  int cylinder_facets = 48;  // sides of the displayed cylinders, at least 3
};

// Write one particle frame / one wall frame to `path` (atomically: path.tmp, then rename).
// Throws std::runtime_error naming the file when it cannot be written, std::invalid_argument on
// inconsistent input (field sizes of p, vertex counts of meshes, cylinder_facets < 3).
// Size categories of a screen's feed, for the `category` array: 0 fines (diameter below
// fines_below), 1 product, 2 coarse (above coarse_above); m. Without them the array is -1.
struct SizeCategories {
  double fines_below = 0.0, coarse_above = 0.0;
};
void write_particles_vtp(const std::filesystem::path& path, double time, const Particles& p,
                         const SizeCategories* categories = nullptr);
void write_walls_vtp(const std::filesystem::path& path, double time, const VtkWalls& walls);

// Both series of a run, sharing one output folder. Frame numbers count per series from 0.
// Frames are listed in the order they are written: write them with increasing time.
class VtkSeries {
 public:
  // Creates <dir>/vtk/. Existing files are overwritten as frames are written, never deleted.
  explicit VtkSeries(std::filesystem::path dir, std::string particles_base = "particles",
                     std::string walls_base = "walls");

  // Write <dir>/vtk/<particles_base>_<k>.vtp, then rewrite <dir>/<particles_base>.pvd.
  // Returns the path of the .vtp.
  std::filesystem::path write_particles(double time, const Particles& p);
  // The particles' frames get a `category` array from these thresholds (a screen's).
  void set_size_categories(SizeCategories c) { categories_ = c; }
  // Write <dir>/vtk/<walls_base>_<k>.vtp, then rewrite <dir>/<walls_base>.pvd.
  std::filesystem::path write_walls(double time, const VtkWalls& walls);

  using Frames = std::vector<std::pair<double, std::string>>;  // (time, file relative to dir)
  const Frames& particle_frame_list() const { return particles_.frames; }
  const Frames& wall_frame_list() const { return walls_.frames; }
  // A resumed run's series: the frames its checkpoint knew, the .pvd indices rewritten to them.
  void restore(Frames particles, Frames walls);

  std::size_t particle_frames() const { return particles_.frames.size(); }
  std::size_t wall_frames() const { return walls_.frames.size(); }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  struct Series {
    std::string base;
    std::vector<std::pair<double, std::string>> frames;  // (time, file relative to dir_)
  };
  // vtk/<base>_<k>.vtp for the next frame k of s, relative to dir_.
  static std::filesystem::path frame_file(const Series& s);
  void write_pvd(const Series& s) const;

  std::filesystem::path dir_;
  Series particles_, walls_;
  std::optional<SizeCategories> categories_;
};

}  // namespace pdem
