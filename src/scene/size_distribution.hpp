// SPDX-License-Identifier: Apache-2.0
// Particle size distribution from a cumulative-passing sieve curve (such as the plant feed of
// Barbabela e Silva 2017, data/feed_psd_plant.csv): the curve is interpolated monotonically in
// log d (PCHIP, Fritsch-Carlson), cut to [min_d, max_d] and renormalised, and diameters are drawn
// by inverse CDF. Deterministic for a given seed on every platform: the uniform variate is our own
// mapping of std::mt19937_64's 64-bit output (the engine is fully specified by the standard;
// std::uniform_real_distribution is not).
//
// Sieve curves are mass fractions. Two ways of drawing follow from that:
//  - sample():        d distributed like the curve itself (the count of drawn particles follows
//                     the curve; their mass is skewed coarse, by d^3);
//  - sample_by_mass(): a particle population whose *mass* follows the curve (each draw of
//                     sample() is kept with probability (min_d/d)^3, so the count density is the
//                     curve's density divided by d^3): what filling a domain with "the plant feed"
//                     means.
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <vector>

namespace pdem {

// One point of a cumulative-passing curve.
struct PassingPoint {
  double diameter_mm = 0.0;  // > 0
  double passing_pct = 0.0;  // cumulative % passing (finer than diameter_mm), in [0, 100]
};

// Uniform variate in the open interval (0, 1) from the top 53 bits of one engine output.
double uniform_open01(std::mt19937_64& rng);

class SizeDistribution {
 public:
  // `points` in any order of diameter; diameters distinct, passing non-decreasing with diameter.
  // The cut [min_d_mm, max_d_mm] must lie within the curve's diameters and hold some mass.
  // Throws std::invalid_argument on bad input.
  SizeDistribution(std::vector<PassingPoint> points, double min_d_mm, double max_d_mm);

  double min_diameter_mm() const { return min_d_; }
  double max_diameter_mm() const { return max_d_; }
  // The curve as given, sorted by ascending diameter.
  const std::vector<PassingPoint>& points() const { return pts_; }

  // Interpolated % passing of the uncut curve at d (clamped to the curve's range).
  double passing_pct(double d_mm) const;
  // Fraction in [0, 1] of the cut curve finer than d: 0 at min_d, 1 at max_d.
  double cdf(double d_mm) const;
  // Inverse of cdf: the diameter (mm) with cdf(d) = u, u in [0, 1].
  double quantile(double u) const;

  // One diameter (mm) by inverse CDF: the drawn diameters follow the curve by count.
  double sample(std::mt19937_64& rng) const;
  // One diameter (mm) such that the mass of many draws follows the curve (see the file comment).
  double sample_by_mass(std::mt19937_64& rng) const;

 private:
  double eval(std::size_t seg, double x) const;   // interpolant on segment seg at x = ln d
  double slope(std::size_t seg, double x) const;  // its derivative d(passing)/d(ln d)

  std::vector<PassingPoint> pts_;
  std::vector<double> x_;  // ln d of the points
  std::vector<double> y_;  // passing % of the points
  std::vector<double> m_;  // PCHIP slopes d(passing)/d(ln d) at the points
  double min_d_ = 0.0, max_d_ = 0.0;
  double p_min_ = 0.0, p_max_ = 0.0;  // passing % at the cut diameters
};

// Reads a size curve from a CSV with one header row: two columns (diameter in mm, cumulative %
// passing), like data/feed_psd_plant.csv, or a sieve table (sieve in mm first, then columns named
// like `retained_pct` and/or `cumulative_passing_pct`), like data/feed_psd_lab.csv. From a
// retained column alone the passing at each sieve is what the finer sieves and the pan held;
// given both, they must agree. A pan row (sieve 0 mm) holds what passed the smallest sieve: it
// is no point of the curve, whose smallest sieve keeps that passing %. Blank lines are skipped.
// Throws std::runtime_error naming the file and line on any bad input (missing file, wrong
// column count, non-numbers, out-of-range or non-monotone values, retained % not adding up to
// 100, fewer than two points).
std::vector<PassingPoint> read_passing_curve_csv(const std::filesystem::path& file);

}  // namespace pdem
