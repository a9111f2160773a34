// SPDX-License-Identifier: Apache-2.0
#include "scene/feed.hpp"

#include <algorithm>
#include <cmath>

#include "scene/size_distribution.hpp"

namespace pdem {

std::vector<SizeClass> discretise(const SizeDistribution& curve, int n, double scale) {
  std::vector<SizeClass> out(static_cast<std::size_t>(n));
  const double lo = std::log(curve.min_diameter_mm()), hi = std::log(curve.max_diameter_mm());
  double prev_cdf = 0.0;
  for (int k = 0; k < n; ++k) {
    const double a = lo + (hi - lo) * k / n, b = lo + (hi - lo) * (k + 1) / n;
    const double cdf_b = k + 1 == n ? 1.0 : curve.cdf(std::exp(b));
    SizeClass& c = out[static_cast<std::size_t>(k)];
    c.lower = 1e-3 * scale * std::exp(a);
    c.upper = 1e-3 * scale * std::exp(b);
    c.diameter = 1e-3 * scale * std::exp(0.5 * (a + b));
    c.mass_fraction = cdf_b - prev_cdf;
    prev_cdf = cdf_b;
  }
  return out;
}

SinkIndex index_sinks(const std::vector<Sink>& sinks) {
  SinkIndex ix;
  double lo = 1e300, hi = -1e300;
  std::size_t nbox = 0;
  for (const auto& s : sinks)
    for (const auto& b : s.boxes) {
      lo = std::min(lo, b.min.x), hi = std::max(hi, b.max.x);
      ix.z_top = std::max(ix.z_top, b.max.z);
      ++nbox;
    }
  if (nbox == 0) return ix;
  const std::size_t nbins = std::max<std::size_t>(1, 4 * nbox);
  ix.x0 = lo;
  ix.inv_w = hi > lo ? static_cast<double>(nbins) / (hi - lo) : 0.0;
  ix.bins.resize(nbins);
  ix.bin_top.assign(nbins, -1e300);
  for (std::uint32_t k = 0; k < sinks.size(); ++k)
    for (const auto& b : sinks[k].boxes) {
      const auto a = static_cast<std::size_t>(std::max(0.0, (b.min.x - lo) * ix.inv_w));
      const auto e = static_cast<std::size_t>(std::max(0.0, (b.max.x - lo) * ix.inv_w));
      for (std::size_t q = a; q <= std::min(e, nbins - 1); ++q) {
        ix.bins[q].emplace_back(k, b);
        ix.bin_top[q] = std::max(ix.bin_top[q], b.max.z);
      }
    }
  return ix;
}

}  // namespace pdem
