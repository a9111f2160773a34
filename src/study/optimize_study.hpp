// SPDX-License-Identifier: Apache-2.0
// `pelletdem optimize STUDY`: the settings of a study's factors that maximise (or minimise) one
// response, subject to limits on others, from the fitted models of its results.csv, or from
// direct simulations.
#pragma once

#include <string>
#include <vector>

#include "analysis/doe.hpp"
#include "study/study.hpp"

namespace pdem {

struct OptimizeRequest {
  std::string response = "global_screening_efficiency";  // a response (column) of the study
  bool maximize = true;
  std::vector<std::string> limits;  // "onsize_contamination_tph<=2.5"
  DoeOptions model;                 // how each response is fitted (as doe analyze)
  bool direct = false;              // simulate instead of using the models
  int max_evals = 20;               // direct: simulations at most
  int threads = 0;                  // direct: threads of each simulation
};

// Prints the optimum and the predicted (or simulated) responses; writes
// STUDY_DIR/optimize/optimum.json. Returns 0, 1 when no setting meets the limits; throws DoeError
// for a request that names an unknown response or cannot be fitted.
int optimize_study(const Study& s, const OptimizeRequest& req);

}  // namespace pdem
