// SPDX-License-Identifier: Apache-2.0
// Searching fitted factorial models for the settings that maximise (or minimise) one response,
// optionally subject to limits on others, within the factor ranges (coded [-1, 1]), with NLopt;
// and the prediction's uncertainty at the optimum.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "analysis/doe.hpp"

namespace pdem {

struct ResponseModel {
  std::string name;
  DoeAnalysis analysis;
  std::vector<double> xtx_inv;  // (X'X)^-1 of the model's columns (constant, terms), row-major
  double sigma;                 // residual standard deviation, NaN when there is none
  double df;                    // its degrees of freedom
  std::string sigma_from;       // "S" (error df), "Lenth PSE" (saturated model) or "none"
};

// Fits like `doe analyze` (same options). With error degrees of freedom sigma is S; for a
// saturated two-level model it is Lenth's PSE turned into a run's standard deviation, PSE * sqrt(n)
// / 2 (an effect of an orthogonal +-1 design has variance 4 sigma^2 / n), on m/3 df.
ResponseModel fit_response_model(const DoeData& data, const DoeOptions& options);

// The model's mean at coded settings z, with its standard error sigma * sqrt(x0' (X'X)^-1 x0) and
// the 100(1 - alpha) % confidence interval from Student t (NaN where sigma is undefined).
struct Prediction {
  double value, se, lo, hi;
};
Prediction predict(const ResponseModel& m, const std::vector<double>& z, double alpha = 0.05);

// "onsize_contamination_tph<=2.5" (or >=, <, >): a limit on a response.
struct Limit {
  std::string response;
  bool upper = true;  // response <= value; false: response >= value
  double value = 0;
};
Limit parse_limit(const std::string& text);  // throws DoeError

struct Optimum {
  std::vector<double> z;     // coded settings of all k factors (factors in no model: 0)
  std::vector<bool> in_use;  // the factor appears in the objective's or a limit's model
  double objective = 0;      // the objective model's value there
  bool feasible = false;     // every limit holds (to 1e-9 of its scale)
  double violation = 0;      // the largest limit excess (0 when feasible)
  int starts = 0, evaluations = 0;
};

// models[objective] is maximised (or minimised) with models[limit_models[i]] held to limits[i].
// Two-level models are multilinear: without limits their optimum is a corner of the box, and
// every corner (up to 10 factors in use, else 256 points drawn from a fixed seed) and the centre
// start a local search (NLopt SLSQP with exact gradients); the best feasible point wins.
Optimum optimize_models(const std::vector<ResponseModel>& models, std::size_t objective,
                        bool maximize, const std::vector<std::size_t>& limit_models,
                        const std::vector<Limit>& limits);

// Derivative-free search over coded settings in [-1, 1]^n of an expensive function (a simulation
// per call): NLopt COBYLA from the centre, with limits as constraints g(z) <= 0. `f` returns the
// objective and the constraint values; evaluations stop after max_evals.
struct DirectResult {
  std::vector<double> z;
  double objective = 0;
  bool feasible = false;
  int evaluations = 0;
  std::string stop;  // NLopt's reason
};
using DirectFunction = std::function<std::vector<double>(const std::vector<double>& z)>;
DirectResult optimize_direct(int n, const DirectFunction& f, std::size_t constraints, bool maximize,
                             int max_evals);

}  // namespace pdem
