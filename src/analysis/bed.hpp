// SPDX-License-Identifier: Apache-2.0
// A packed bed of spheres read layer by layer: voidage, pellet size and permeability by height,
// from the spheres' exact volumes in each horizontal slab of a measuring window.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace pdem {

struct BedOptions {
  Vec3 box_min, box_max;  // m, the measuring window (x, y) and the bed's extent in z
  double slab = 0.01;     // m, height of each layer; the last one may be thinner
  // Permeability (Kozeny-Carman) and pressure drop (Ergun), both with the Sauter mean diameter
  // of the layer's solids: K = eps^3 (phi d)^2 / (72 tau^2 (1 - eps)^2), tau = (1/eps)^zeta.
  double sphericity = 1.0;           // phi, 1 for spheres
  double tortuosity_exponent = 0.5;  // zeta (Bruggeman: tau = eps^-1/2)
  double gas_velocity = 1.0;         // m/s, superficial, through the bed
  double gas_viscosity = 1.81e-5;    // Pa s (air at 20 C)
  double gas_density = 1.2;          // kg/m^3
};

// One layer, z_low <= z < z_high. Sizes are of the solids in it by volume: each sphere counts
// with the part of its volume inside the layer.
struct BedLayer {
  double z_low = 0.0, z_high = 0.0;  // m
  double voidage = 0.0;              // 1 - solids volume / layer volume
  double solids_m3 = 0.0;
  int spheres = 0;  // spheres with some volume in the layer
  // Diameters, m (NaN where the layer holds no solids): volume-weighted mean, Sauter mean d32
  // (volume over surface, what drag and permeability see), and d10/d50/d90 of the solids'
  // volume by size.
  double d_mean = 0.0, d32 = 0.0, d10 = 0.0, d50 = 0.0, d90 = 0.0;
  double permeability_m2 = 0.0;   // Kozeny-Carman
  double pressure_drop_pa = 0.0;  // Ergun, over the layer's height
};

struct BedAnalysis {
  std::vector<BedLayer> layers;  // bottom up
  int spheres = 0;               // with some of their volume in the window
  double voidage = 0.0;          // of the whole window, box_min.z to box_max.z
  double d32 = 0.0, d50 = 0.0;   // m, of all the solids in the window
  // Segregation: the volume-weighted standard deviation of the layers' mean sizes over the
  // bed's mean size (0 for a bed mixed alike at every height), and the upper third's mean size
  // over the lower third's (by solids volume; > 1 when the coarse pellets lie on top).
  double segregation_index = 0.0;
  double top_bottom_size_ratio = 0.0;
  double permeability_m2 = 0.0;   // Kozeny-Carman of the bed as one layer
  double pressure_drop_pa = 0.0;  // Ergun, the layers in series
};

// Volume of a sphere of radius r centred at height zc between the planes z = a and z = b
// (a <= b): exact, from spherical caps.
double sphere_slab_volume(double zc, double r, double a, double b);

// Kozeny-Carman permeability (m^2) and Ergun pressure gradient (Pa/m) of a bed of voidage eps
// and particle diameter d.
double kozeny_carman_permeability(double eps, double d, const BedOptions& o);
double ergun_pressure_gradient(double eps, double d, const BedOptions& o);

// Area of the disc of radius rho centred at the origin inside the rectangle [x0, x1] x [y0, y1].
double disc_rectangle_area(double rho, double x0, double x1, double y0, double y1);

// Volume of the sphere (centre c, radius r) inside the box [lo, hi]: exact where the box's sides
// do not cut it (spherical caps), otherwise the disc-rectangle area integrated over height by
// Gauss-Legendre between the heights where the cross-section meets a side or a corner, each
// piece mapped so that its ends' (distance)^(3/2) behaviour is smooth: to about 1e-9 of the
// sphere's volume.
double sphere_box_volume(const Vec3& c, double r, const Vec3& lo, const Vec3& hi);

// The bed in the window: every sphere with the part of its volume inside the window and each
// layer (sphere_box_volume), so the solids are exact whatever the window cuts. A sphere counts
// in `spheres` and in the sizes when some of it lies inside. Throws std::invalid_argument on an
// empty window, a slab <= 0 or spans of different lengths.
BedAnalysis analyse_bed(std::span<const Vec3> centres, std::span<const double> radii,
                        const BedOptions& options);

// bed_profile.csv: one row per layer, and bed.json: the whole bed, the options and the layers.
std::string bed_profile_csv(const BedAnalysis& bed);
std::string bed_json(const BedAnalysis& bed, const BedOptions& options, const std::string& source);

}  // namespace pdem
