// SPDX-License-Identifier: Apache-2.0
// The pallet car's bed from particle snapshots, against what is known without the program: the
// simple cubic lattice's voidage 1 - pi/6 in every layer and its height, a periodic slice's spheres
// counted whole across its boundaries, and the windows' mean and Student-t interval worked out by
// hand for two lattices of different packing.
#include "analysis/car_bed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using pdem::Vec3;

constexpr double k_a = 0.012;     // lattice spacing, m
constexpr double k_floor = -0.5;  // m
constexpr double k_width = 8 * k_a;

// A simple cubic lattice of `layers` planes standing on the floor, across the slice [0, width)
// shifted by 0.3 spacing (so spheres cross both periodic boundaries; each is listed once, at its
// wrapped position) and along x over [x0, x1).
void lattice(std::vector<Vec3>& c, std::vector<double>& r, double radius, int layers, double x0,
             double x1) {
  for (double x = x0 + 0.5 * k_a; x < x1; x += k_a)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < layers; ++k) {
        const double y = std::fmod((j + 0.3) * k_a + 0.5 * k_a, k_width);
        c.push_back({x, y, k_floor + (k + 0.5) * k_a});
        r.push_back(radius);
      }
}

pdem::CarBedSpec spec() {
  pdem::CarBedSpec s;
  s.floor_z = k_floor;
  s.window_x0 = 1.0 + 0.25 * k_a;  // the windows cut the spheres: a lattice is exact anyway
  s.window_length = 5 * k_a;
  s.windows = 3;
  s.y_min = 0.0;
  s.y_max = k_width;
  s.periodic_y = true;
  s.bed.slab = k_a;
  return s;
}

TEST(CarBed, PeriodicImagesMakeTheSliceWhole) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> c;
  std::vector<double> r;
  double total = 0.0;
  for (int i = 0; i < 200; ++i) {
    c.push_back({u(rng), k_width * u(rng), 0.2 * u(rng)});
    r.push_back(0.003 + 0.006 * u(rng));
    total += 4.0 / 3.0 * M_PI * std::pow(r.back(), 3);
  }
  pdem::add_periodic_images(c, r, 0.0, k_width);
  EXPECT_GT(c.size(), 200u);  // some crossed a boundary
  double inside = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i)
    inside += pdem::sphere_box_volume(c[i], r[i], {-1.0, 0.0, -1.0}, {2.0, k_width, 1.0});
  EXPECT_NEAR(inside / total, 1.0, 1e-9);
}

TEST(CarBed, ALatticeOnTheFloorReadsItsVoidageLayerByLayerAndItsHeight) {
  std::vector<Vec3> c;
  std::vector<double> r;
  lattice(c, r, 0.5 * k_a, 6, 0.9, 1.3);
  pdem::add_periodic_images(c, r, 0.0, k_width);
  const pdem::CarBedSpec s = spec();
  const auto w = pdem::measure_car_bed(c, r, 5.0, k_floor + 8 * k_a, s);
  ASSERT_EQ(w.size(), 3u);
  const double eps = 1.0 - M_PI / 6.0;  // simple cubic
  for (const auto& win : w) {
    ASSERT_EQ(win.layered.layers.size(), 8u);
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(win.layered.layers[k].voidage, eps, 1e-9) << k;
    EXPECT_NEAR(win.layered.layers[6].voidage, 1.0, 1e-12);  // above the bed: empty
    EXPECT_NEAR(win.bed_height, 6 * k_a, 1e-12);
    EXPECT_NEAR(win.bed.voidage, eps, 1e-9);
    EXPECT_NEAR(win.bed.segregation_index, 0.0, 1e-12);
    EXPECT_NEAR(win.bed.top_bottom_size_ratio, 1.0, 1e-12);
    EXPECT_NEAR(win.x_max - win.x_min, 5 * k_a, 1e-15);
  }
  // Without the images a periodic slice loses the parts beyond its boundaries.
  std::vector<Vec3> c1;
  std::vector<double> r1;
  lattice(c1, r1, 0.5 * k_a, 6, 0.9, 1.3);
  const auto w1 = pdem::measure_car_bed(c1, r1, 5.0, k_floor + 8 * k_a, s);
  EXPECT_GT(w1[0].layered.layers[0].voidage, eps + 0.01);
}

// A run folder as a screen run with a car leaves it: run.json's screen.car and particles.csv.
TEST(CarBed, TheRunsSnapshotsGiveTheMeanBedWithItsInterval) {
  const fs::path dir = fs::path(testing::TempDir()) / "car_bed_run";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const pdem::CarBedSpec s = spec();
  nlohmann::json run;
  run["screen"]["car"] = {{"floor_z_m", s.floor_z},
                          {"window_x0_m", s.window_x0},
                          {"window_length_m", s.window_length},
                          {"windows", s.windows},
                          {"y_min_m", s.y_min},
                          {"y_max_m", s.y_max},
                          {"periodic_y", true},
                          {"slab_m", s.bed.slab},
                          {"measure_from_s", 4.0},
                          {"measure_interval_s", 3.0},
                          {"gas_velocity_m_s", 1.0},
                          {"gas_viscosity_pa_s", 1.81e-5},
                          {"gas_density_kg_m3", 1.2},
                          {"sphericity", 1.0},
                          {"tortuosity_exponent", 0.5},
                          {"particles_csv", "particles.csv"}};
  std::ofstream(dir / "run.json") << run.dump(2);
  // t = 2: before measure_from; t = 5: measured; t = 6: too soon after it; t = 9: measured, its
  // spheres 0.95 of the spacing (solids 0.95^3 of the lattice's).
  std::ofstream csv(dir / "particles.csv");
  csv << "t,id,x,y,z,radius\n";
  const std::pair<double, double> snaps[] = {
      {2.0, 0.3 * k_a}, {5.0, 0.5 * k_a}, {6.0, 0.2 * k_a}, {9.0, 0.475 * k_a}};
  for (const auto& [t, radius] : snaps) {
    std::vector<Vec3> c;
    std::vector<double> r;
    lattice(c, r, radius, 6, 0.9, 1.3);
    for (std::size_t i = 0; i < c.size(); ++i)
      csv << t << ',' << i << ',' << c[i].x << ',' << c[i].y << ',' << c[i].z << ',' << r[i]
          << '\n';
  }
  csv.close();
  const nlohmann::json b = pdem::car_bed(dir);
  EXPECT_EQ(b["snapshots"].get<int>(), 2);
  EXPECT_EQ(b["windows"].get<int>(), 6);
  EXPECT_DOUBLE_EQ(b["first_snapshot_s"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(b["last_snapshot_s"].get<double>(), 9.0);
  // Three windows at 1 - pi/6, three at 1 - 0.95^3 pi/6: mean and t(0.975, 5) s / sqrt(6).
  const double e1 = 1.0 - M_PI / 6.0, e2 = 1.0 - 0.857375 * M_PI / 6.0;
  const double mean = 0.5 * (e1 + e2);
  const double sd = std::sqrt(6.0 * 0.25 * (e2 - e1) * (e2 - e1) / 5.0);
  EXPECT_NEAR(b["voidage"].get<double>(), mean, 1e-9);
  EXPECT_NEAR(b["voidage_ci95"].get<double>(), 2.570581835636 * sd / std::sqrt(6.0), 1e-9);
  EXPECT_NEAR(b["bed_height_m"].get<double>(), 6 * k_a, 1e-12);
  EXPECT_NEAR(b["bed_height_m_ci95"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(b["d50_mm"].get<double>(), 0.5 * (12.0 + 11.4), 1e-6);
  // The files: the profile by height above the floor, its first columns as `pelletdem bed`'s.
  const std::string profile = pdem::test::read_text(dir / "bed_profile.csv");
  EXPECT_EQ(profile.rfind("z_low_m,z_high_m,voidage,voidage_ci95,", 0), 0u) << profile;
  const auto bed = nlohmann::json::parse(pdem::test::read_text(dir / "bed.json"));
  ASSERT_GE(bed["layers"].size(), 6u);
  EXPECT_NEAR(bed["layers"][0]["z_low_m"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(bed["layers"][2]["voidage"].get<double>(), mean, 1e-9);
  EXPECT_EQ(bed["windows"].size(), 6u);
  // Nothing to measure: a clear error.
  run["screen"]["car"]["measure_from_s"] = 20.0;
  std::ofstream(dir / "run.json") << run.dump(2);
  EXPECT_THROW(pdem::car_bed(dir), std::runtime_error);
}

}  // namespace
