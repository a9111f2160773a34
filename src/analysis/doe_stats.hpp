// SPDX-License-Identifier: Apache-2.0
// Designed experiments, internal: distribution helpers and the column independence test.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "analysis/doe.hpp"

namespace pdem {

double t_two_sided_p(double t, double df);  // P(|T_df| > |t|); NaN without df
double t_quantile(double q, double df);  // q-quantile of Student t with df (df may be fractional)
double f_upper_p(double f, double df1, double df2);  // P(F_{df1,df2} > f)

std::vector<std::string> names_of(const std::vector<Term>& terms);

// Grows an orthonormal basis column by column; add() refuses a column that lies (to 1e-9 of its
// norm) in the span of those accepted before.
class IndependenceTest {
 public:
  bool add(const std::vector<double>& column);
  std::size_t rank() const { return basis_.size(); }

 private:
  std::vector<Eigen::VectorXd> basis_;
};

}  // namespace pdem
