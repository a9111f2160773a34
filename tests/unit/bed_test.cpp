// SPDX-License-Identifier: Apache-2.0
// The bed analysis against what is known without it: the packing fractions of the simple cubic
// and face-centred cubic lattices (pi/6 and pi/(3 sqrt 2)) for slabs cut at arbitrary heights,
// a sphere's volume from its caps, a bed of fine spheres under coarse ones, and the Ergun and
// Kozeny-Carman values worked out by hand.
#include "analysis/bed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

namespace {

using pdem::Vec3;

struct Spheres {
  std::vector<Vec3> c;
  std::vector<double> r;
};

// A cubic lattice of side `a` (basis in cell units), cells i, j in [-2, n + 2) and k in [0, nz),
// shifted across by (ox, oy) cells so that no centre falls on the window's sides.
Spheres lattice(double a, double radius, const std::vector<Vec3>& basis, int n, int nz, double ox,
                double oy, double z0 = 0.0) {
  Spheres s;
  for (int i = -2; i < n + 2; ++i)
    for (int j = -2; j < n + 2; ++j)
      for (int k = 0; k < nz; ++k)
        for (const Vec3& b : basis) {
          s.c.push_back({(i + b.x + ox) * a, (j + b.y + oy) * a, z0 + (k + b.z) * a});
          s.r.push_back(radius);
        }
  return s;
}

TEST(Bed, SphereVolumeFromItsCaps) {
  const double r = 0.006;
  EXPECT_NEAR(pdem::sphere_slab_volume(0.0, r, -1.0, 1.0), 4.0 / 3.0 * M_PI * r * r * r, 1e-18);
  EXPECT_NEAR(pdem::sphere_slab_volume(0.0, r, 0.0, 1.0), 2.0 / 3.0 * M_PI * r * r * r, 1e-18);
  // A cap of height h: pi h^2 (3r - h) / 3.
  const double h = 0.0017;
  EXPECT_NEAR(pdem::sphere_slab_volume(0.0, r, r - h, 1.0), M_PI * h * h * (3 * r - h) / 3.0,
              1e-18);
  EXPECT_EQ(pdem::sphere_slab_volume(0.0, r, r, 2 * r), 0.0);
  // Cut anywhere, the slabs add up to the sphere.
  double sum = 0.0;
  for (double z = -0.0071; z < 0.007; z += 0.00123)
    sum += pdem::sphere_slab_volume(0.0004, r, z, z + 0.00123);
  EXPECT_NEAR(sum, 4.0 / 3.0 * M_PI * r * r * r, 1e-15);
}

TEST(Bed, SphereInsideABoxCutBySidesAndCorners) {
  const double r = 0.006, v = 4.0 / 3.0 * M_PI * r * r * r;
  const Vec3 c{0.01, 0.02, 0.03};
  const Vec3 far_lo{-1, -1, -1}, far_hi{1, 1, 1};
  EXPECT_NEAR(pdem::sphere_box_volume(c, r, far_lo, far_hi), v, 1e-15);
  // Centred on a side: half; on an edge along z: a quarter; on a corner of the box: an eighth.
  EXPECT_NEAR(pdem::sphere_box_volume(c, r, {c.x, -1, -1}, far_hi), v / 2, 1e-12 * v);
  EXPECT_NEAR(pdem::sphere_box_volume(c, r, {c.x, c.y, -1}, far_hi), v / 4, 1e-12 * v);
  EXPECT_NEAR(pdem::sphere_box_volume(c, r, c, far_hi), v / 8, 1e-12 * v);
  // A side at distance e from the centre cuts off a cap of height r - e: pi h^2 (3r - h) / 3.
  for (const double e : {0.0011, 0.0037, 0.0059}) {
    const double h = r - e;
    EXPECT_NEAR(pdem::sphere_box_volume(c, r, far_lo, {c.x + e, 1, 1}),
                v - M_PI * h * h * (3 * r - h) / 3.0, 1e-9 * v)
        << e;
    // The same side across y.
    EXPECT_NEAR(pdem::sphere_box_volume(c, r, {-1, c.y - e, -1}, far_hi),
                v - M_PI * h * h * (3 * r - h) / 3.0, 1e-9 * v);
  }
  // Outside, or touching only: nothing.
  EXPECT_EQ(pdem::sphere_box_volume(c, r, {c.x + r, -1, -1}, far_hi), 0.0);
  // The disc in a rectangle: a quarter disc, a half, the whole.
  EXPECT_NEAR(pdem::disc_rectangle_area(1.0, 0.0, 2.0, 0.0, 2.0), M_PI / 4, 1e-14);
  EXPECT_NEAR(pdem::disc_rectangle_area(1.0, -2.0, 2.0, -0.3, 2.0),
              M_PI - (std::acos(0.3) - 0.3 * std::sqrt(1 - 0.09)), 1e-14);
  EXPECT_NEAR(pdem::disc_rectangle_area(1.0, -2.0, 2.0, -2.0, 2.0), M_PI, 1e-14);
}

TEST(Bed, AnyWindowAgreesWithMonteCarloOnARandomBed) {
  // 400 non-overlapping spheres of 4-8 mm placed at random in a 60 mm cube; a window that cuts
  // through many of them; the voidage against the share of 200 000 random points in no sphere.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Spheres s;
  while (s.c.size() < 400) {
    const double r = 0.002 + 0.002 * u(rng);
    const Vec3 p{0.06 * u(rng), 0.06 * u(rng), 0.06 * u(rng)};
    bool free = true;
    for (std::size_t k = 0; k < s.c.size() && free; ++k)
      free = pdem::norm(p - s.c[k]) >= r + s.r[k];
    if (free) {
      s.c.push_back(p);
      s.r.push_back(r);
    }
  }
  pdem::BedOptions o;
  o.box_min = {0.0113, 0.0071, 0.0097};
  o.box_max = {0.0487, 0.0523, 0.0451};
  o.slab = 0.0118;
  const pdem::BedAnalysis bed = pdem::analyse_bed(s.c, s.r, o);
  const int n = 200000;
  int in = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3 x{o.box_min.x + (o.box_max.x - o.box_min.x) * u(rng),
                 o.box_min.y + (o.box_max.y - o.box_min.y) * u(rng),
                 o.box_min.z + (o.box_max.z - o.box_min.z) * u(rng)};
    for (std::size_t q = 0; q < s.c.size(); ++q)
      if (pdem::norm2(x - s.c[q]) < s.r[q] * s.r[q]) {
        ++in;
        break;
      }
  }
  const double solid = static_cast<double>(in) / n;
  const double sigma = std::sqrt(solid * (1.0 - solid) / n);
  EXPECT_NEAR(1.0 - bed.voidage, solid, 4.0 * sigma) << "Monte Carlo " << solid;
  EXPECT_GT(solid, 0.2);  // the window holds a bed, not a few spheres
}

TEST(Bed, LatticesGiveTheirKnownVoidageForSlabsCutAnywhere) {
  pdem::BedOptions o;
  // Simple cubic, touching spheres: voidage 1 - pi/6 = 0.4764 in every slab one period high,
  // wherever it starts.
  const double a = 0.012;
  const Spheres sc = lattice(a, a / 2, {{0.5, 0.5, 0.5}}, 4, 12, 0.3137, 0.7211);
  for (const double start : {0.0, 2.371, 3.05, 4.5}) {
    o.box_min = {0.0, 0.0, start * a};
    o.box_max = {4 * a, 4 * a, (start + 5) * a};
    o.slab = a;
    const pdem::BedAnalysis bed = pdem::analyse_bed(sc.c, sc.r, o);
    ASSERT_EQ(bed.layers.size(), 5u);
    for (const auto& l : bed.layers)
      EXPECT_NEAR(l.voidage, 1.0 - M_PI / 6.0, 1e-3 * (1.0 - M_PI / 6.0)) << "from " << l.z_low;
    EXPECT_NEAR(bed.voidage, 1.0 - M_PI / 6.0, 1e-3 * (1.0 - M_PI / 6.0));
    EXPECT_NEAR(bed.d50, a, 1e-12);
    EXPECT_NEAR(bed.d32, a, 1e-12);
    EXPECT_NEAR(bed.segregation_index, 0.0, 1e-12);
    EXPECT_NEAR(bed.top_bottom_size_ratio, 1.0, 1e-12);
  }
  // Face-centred cubic, spheres touching along the face diagonals: voidage 1 - pi/(3 sqrt 2) =
  // 0.2595; along [001] its layers repeat every half cell.
  const double c = 0.02, rf = c / (2.0 * std::sqrt(2.0));
  const Spheres fcc =
      lattice(c, rf, {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}}, 3, 10, 0.19, 0.43);
  const double fcc_void = 1.0 - M_PI / (3.0 * std::sqrt(2.0));
  for (const double start : {1.0, 1.618, 2.25, 3.9}) {
    o.box_min = {0.0, 0.0, start * c};
    o.box_max = {3 * c, 3 * c, (start + 4) * c};
    o.slab = c / 2;
    const pdem::BedAnalysis bed = pdem::analyse_bed(fcc.c, fcc.r, o);
    ASSERT_EQ(bed.layers.size(), 8u);
    for (const auto& l : bed.layers)
      EXPECT_NEAR(l.voidage, fcc_void, 1e-3 * fcc_void) << "from " << l.z_low;
  }
  // A thinner slab through the equators holds more solid than one through the contacts.
  o.box_min = {0.0, 0.0, 5.45 * a};
  o.box_max = {4 * a, 4 * a, 6.05 * a};
  o.slab = 0.1 * a;
  const pdem::BedAnalysis thin = pdem::analyse_bed(sc.c, sc.r, o);
  EXPECT_LT(thin.layers.front().voidage, thin.layers.back().voidage);
}

TEST(Bed, FineSpheresUnderCoarseOnesAreSegregated) {
  // 8 mm spheres in six simple cubic layers from z = 0, then 16 mm ones in three layers above:
  // the same solids in every 8 mm slab, mean sizes 8 and 16 mm, so the layers' mean sizes lie
  // 4 mm either side of the bed's 12 mm, and the upper third is twice the lower third's size.
  const double s = 0.008, l = 0.016;
  Spheres bed = lattice(s, s / 2, {{0.5, 0.5, 0.5}}, 6, 6, 0.1, 0.2);
  const Spheres top = lattice(l, l / 2, {{0.5, 0.5, 0.5}}, 3, 3, 0.05, 0.1, 6 * s);
  bed.c.insert(bed.c.end(), top.c.begin(), top.c.end());
  bed.r.insert(bed.r.end(), top.r.begin(), top.r.end());
  pdem::BedOptions o;
  o.box_min = {0.0, 0.0, 0.0};
  o.box_max = {0.048, 0.048, 0.096};
  o.slab = 0.008;
  const pdem::BedAnalysis b = pdem::analyse_bed(bed.c, bed.r, o);
  ASSERT_EQ(b.layers.size(), 12u);
  EXPECT_NEAR(b.layers.front().d50, s, 1e-12);
  EXPECT_NEAR(b.layers.back().d50, l, 1e-12);
  EXPECT_NEAR(b.segregation_index, 4.0 / 12.0, 1e-9);
  EXPECT_NEAR(b.top_bottom_size_ratio, 2.0, 1e-12);
  EXPECT_EQ(b.spheres, 7 * 7 * 6 + 4 * 4 * 3);  // with those the window's sides cut
  EXPECT_GT(b.d50, s);
  EXPECT_LT(b.d50, l);
  // d32 of equal volumes of 8 and 16 mm: V / (V/8 + V/16) = 2 / (1/8 + 1/16) mm.
  EXPECT_NEAR(b.d32, 2.0 / (1.0 / s + 1.0 / l), 1e-12);
  // The profile's columns as documented.
  const std::string csv = pdem::bed_profile_csv(b);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "z_low_m,z_high_m,voidage,solids_m3,spheres,d_mean_mm,d32_mm,d10_mm,d50_mm,d90_mm,"
            "permeability_m2,pressure_drop_pa");
  const auto j = nlohmann::json::parse(pdem::bed_json(b, o, "test"));
  EXPECT_EQ(j["layers"].size(), 12u);
  EXPECT_NEAR(j["segregation_index"].get<double>(), 1.0 / 3.0, 1e-9);
}

TEST(Bed, ErgunAndKozenyCarmanAsWorkedByHand) {
  pdem::BedOptions o;  // air at 20 C, 1 m/s, spheres, Bruggeman's tortuosity
  // eps 0.4, d 12 mm: 150 mu U (0.6)^2 / (0.064 d^2) = 106.05 Pa/m, plus
  // 1.75 rho U^2 0.6 / (0.064 d) = 1640.63 Pa/m.
  EXPECT_NEAR(pdem::ergun_pressure_gradient(0.4, 0.012, o), 1746.6796875, 1e-6);
  // tau^2 = 1/0.4 = 2.5: K = 0.064 (0.012)^2 / (72 x 2.5 x 0.36) = 1.42222e-7 m^2.
  EXPECT_NEAR(pdem::kozeny_carman_permeability(0.4, 0.012, o), 1.4222222222e-7, 1e-16);
  // Sphericity 0.9, zeta 0.4, 1.5 m/s, eps 0.45, d 10.5 mm.
  o.sphericity = 0.9;
  o.tortuosity_exponent = 0.4;
  o.gas_velocity = 1.5;
  EXPECT_NEAR(pdem::ergun_pressure_gradient(0.45, 0.0105, o), 3169.2185079, 1e-6);
  EXPECT_NEAR(pdem::kozeny_carman_permeability(0.45, 0.0105, o), 1.97248311377e-7, 1e-17);
  // Ergun's viscous term is Darcy's law with Kozeny-Carman at 72 tau^2 = 150.
  o = pdem::BedOptions{};
  o.gas_velocity = 1e-5;  // creeping flow: the inertial term vanishes
  o.tortuosity_exponent = std::log(150.0 / 72.0) / (2.0 * std::log(1.0 / 0.4));
  EXPECT_NEAR(pdem::ergun_pressure_gradient(0.4, 0.012, o),
              o.gas_viscosity * o.gas_velocity / pdem::kozeny_carman_permeability(0.4, 0.012, o),
              1e-3 * pdem::ergun_pressure_gradient(0.4, 0.012, o));
}

TEST(Bed, RefusesAnEmptyWindowOrSlab) {
  pdem::BedOptions o;
  o.box_min = {0, 0, 0};
  o.box_max = {1, 0, 1};
  const std::vector<Vec3> c{{0.5, 0.5, 0.5}};
  const std::vector<double> r{0.01};
  EXPECT_THROW(pdem::analyse_bed(c, r, o), std::invalid_argument);
  o.box_max = {1, 1, 1};
  o.slab = 0.0;
  EXPECT_THROW(pdem::analyse_bed(c, r, o), std::invalid_argument);
}

}  // namespace
