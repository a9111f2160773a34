// SPDX-License-Identifier: Apache-2.0
// Finding the steady part of a time series and the uncertainty of its mean.
#pragma once

#include <cstddef>
#include <vector>

namespace pdem {

struct SteadyWindow {
  std::size_t first = 0;  // first sample of the steady part
  bool steady = false;    // false: the series drifts to its end (MSER's truncation past half)
  double mser = 0.0;      // the MSER statistic at the chosen truncation
};

// MSER-m (White 1997; m = 5 batches the samples first): the truncation that minimises the
// squared standard error of the mean of what remains, var / (n - d)^2, over the first half.
// A minimum at the half (the statistic still falling there) means the series never settled.
SteadyWindow mser(const std::vector<double>& series, std::size_t batch = 5);

// Half-width of the 95 % confidence interval of the mean of these batch values
// (Student t with k - 1 degrees of freedom); 0 when fewer than 2 values.
double ci95_half_width(const std::vector<double>& batch_values);

}  // namespace pdem
