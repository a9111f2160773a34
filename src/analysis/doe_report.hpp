// SPDX-License-Identifier: Apache-2.0
// Designed experiments: analysis.json, charts.json, terms.csv and the printed summary.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "analysis/doe.hpp"

namespace pdem {

nlohmann::json doe_analysis_json(const DoeAnalysis& a);  // undefined values are null
nlohmann::json doe_charts_json(const DoeAnalysis& a);
std::string doe_terms_csv(const DoeAnalysis& a);  // term,effect,coef,se_coef,t,p; empty = undefined
std::string doe_equation_text(const DoeAnalysis& a);  // "rate = 70.06 + 10.81 temp ..."
std::string doe_summary_text(const DoeAnalysis& a);   // Minitab-like tables

}  // namespace pdem
