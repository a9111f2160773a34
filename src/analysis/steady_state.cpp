// SPDX-License-Identifier: Apache-2.0
#include "analysis/steady_state.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>

namespace pdem {

SteadyWindow mser(const std::vector<double>& series, std::size_t batch) {
  SteadyWindow w;
  const std::size_t m = series.size() / batch;
  if (m < 4) return w;  // too short to judge
  std::vector<double> b(m, 0.0);
  for (std::size_t k = 0; k < m; ++k) {
    for (std::size_t q = 0; q < batch; ++q) b[k] += series[k * batch + q];
    b[k] /= static_cast<double>(batch);
  }
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_d = 0;
  // Truncations over the first half only (White 1997): near the end a few batches that happen to
  // agree give a tiny statistic, which made a stationary series look unsettled (base_slice300:
  // flat from 18 s, minimum at the last two batches).
  const std::size_t last = m / 2;
  for (std::size_t d = 0; d <= last; ++d) {
    double mean = 0.0;
    for (std::size_t k = d; k < m; ++k) mean += b[k];
    const double n = static_cast<double>(m - d);
    mean /= n;
    double ss = 0.0;
    for (std::size_t k = d; k < m; ++k) ss += (b[k] - mean) * (b[k] - mean);
    const double stat = ss / (n * n);
    if (stat < best) best = stat, best_d = d;
  }
  w.first = best_d * batch;
  w.steady = best_d < last;  // a minimum on the boundary: still falling, never settled
  w.mser = best;
  return w;
}

double ci95_half_width(const std::vector<double>& v) {
  const std::size_t k = v.size();
  if (k < 2) return 0.0;
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(k);
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double sd = std::sqrt(ss / static_cast<double>(k - 1));
  const boost::math::students_t t(static_cast<double>(k - 1));
  return boost::math::quantile(boost::math::complement(t, 0.025)) * sd /
         std::sqrt(static_cast<double>(k));
}

}  // namespace pdem
