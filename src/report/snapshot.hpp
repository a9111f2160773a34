// SPDX-License-Identifier: Apache-2.0
// A picture of the screen: the last particle frame (and wall frame) of a run's ParaView output,
// drawn as inline SVG in orthographic projection, pellets coloured by size.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "report/vtp.hpp"

namespace pdem::report {

struct SnapshotOptions {
  double fines_below_mm = 8.0, coarse_above_mm = 18.0;  // marked on the colour scale
  bool plan_view = false;             // add a view from above (for screens wider than a slice)
  std::size_t max_particles = 20000;  // per view: the nearest to the viewer are drawn
  double width_px = 1100.0;
};

struct Snapshot {
  std::string svg;  // one <svg> element (views and colour scale)
  double time = 0.0;
  std::size_t particles = 0;  // in the frame
  std::size_t drawn = 0;      // in the side view
  std::filesystem::path particle_file, wall_file;
};

// Pellets as (x, y, z, diameter in mm); walls as triangles with the wall they belong to.
struct SceneFrame {
  std::vector<double> x, y, z, d_mm;
  struct Wall {
    int kind = 0, index = 0;     // wall_kind, wall_index of vtk_writer.hpp
    std::vector<double> points;  // x, y, z of its vertices
  };
  std::vector<Wall> walls;  // planes (kind 0) left out: they are unbounded
};

// Pellets of a particle frame and walls of a wall frame (empty path: no walls).
SceneFrame scene_from_vtp(const VtpFile& particles, const VtpFile* walls);

// Draws the scene; nothing when it holds no pellets.
std::optional<Snapshot> render_scene(const SceneFrame& scene, const SnapshotOptions& opt);

// The last particle frame with pellets in `run_dir`/particles.pvd, with the wall frame of the
// same time from walls.pvd. Nothing (and the reason in `why`) when there is none.
std::optional<Snapshot> render_snapshot(const std::filesystem::path& run_dir,
                                        const SnapshotOptions& opt, std::string* why);

// A short animation of the side view: the last `max_frames` particle frames of the run (at most
// `opt.max_particles` pellets each, the nearest to the viewer), pellets coloured by diameter and
// the walls of the last frame in grey, as an HTML fragment (a canvas, the frames as inline
// base64 data, a play / pause button, a slider and the frame's time) with its script separate.
// Nothing (and why) with fewer than two frames holding pellets.
struct Animation {
  std::string html, script;
  std::size_t frames = 0;
  double t0 = 0.0, t1 = 0.0;
  std::size_t bytes = 0;  // of the frames' data
};
std::optional<Animation> render_animation(const std::filesystem::path& run_dir,
                                          const SnapshotOptions& opt, std::size_t max_frames,
                                          std::string* why);

}  // namespace pdem::report
