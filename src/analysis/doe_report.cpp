// SPDX-License-Identifier: Apache-2.0
// Designed experiments: analysis.json, charts.json, terms.csv and the printed summary.
#include "analysis/doe_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace pdem {
namespace {

using nlohmann::json;

json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

// "temp*conc" for AC; "Constant" for the constant.
std::string uncoded_name(const CodedDesign& d, Term t) {
  if (t == 0) return "Constant";
  std::string s;
  for (int j = 0; j < d.nfactors(); ++j)
    if (t & (Term{1} << j))
      s += (s.empty() ? "" : "*") + d.factors[static_cast<std::size_t>(j)].name;
  return s;
}

json term_list(const std::vector<Term>& terms) {
  json out = json::array();
  for (Term t : terms) out.push_back(term_name(t));
  return out;
}

json effect_points(const std::vector<EffectPoint>& pts, bool with_score) {
  json out = json::array();
  for (const auto& p : pts) {
    json j = {{"term", term_name(p.term)},
              {"effect", num(p.effect)},
              {"value", num(p.value)},
              {"significant", p.significant}};
    if (with_score) j["score"] = num(p.score);
    out.push_back(j);
  }
  return out;
}

}  // namespace

json doe_analysis_json(const DoeAnalysis& a) {
  const CodedDesign& d = a.design;
  const ModelFit& f = a.fit;
  json j;
  j["source"] = a.source;
  j["response"] = a.response;
  j["runs"] = d.runs();
  j["factors"] = json::array();
  for (const auto& fc : d.factors)
    j["factors"].push_back({{"letter", std::string(1, fc.letter)},
                            {"name", fc.name},
                            {"low", fc.low},
                            {"high", fc.high},
                            {"centre", fc.centre()},
                            {"half_range", fc.half_range()},
                            {"runs_low", fc.n_low},
                            {"runs_high", fc.n_high},
                            {"runs_centre", fc.n_centre},
                            {"runs_other", fc.n_other}});
  j["options"] = {{"terms", a.options.terms.empty() ? json(nullptr) : json(a.options.terms)},
                  {"max_order", a.options.max_order},
                  {"reduce", a.options.reduce},
                  {"alpha", a.options.alpha},
                  {"hierarchy", a.options.hierarchy}};
  json removed = json::array();
  for (const auto& s : a.removed)
    removed.push_back({{"term", term_name(s.term)}, {"p", num(s.p)}, {"df_error", s.df_error}});
  j["model"] = {{"start_terms", term_list(a.start_terms)},
                {"aliased", term_list(a.aliased)},
                {"removed", removed},
                {"terms", term_list(f.terms)}};
  j["terms"] = json::array();
  for (const auto& e : f.estimates)
    j["terms"].push_back({{"term", term_name(e.term)},
                          {"effect", num(e.effect)},
                          {"coef", num(e.coef)},
                          {"se_coef", num(e.se_coef)},
                          {"t", num(e.t)},
                          {"p", num(e.p)}});
  j["summary"] = {{"S", num(f.s)},
                  {"PRESS", num(f.press)},
                  {"R2", num(f.r2)},
                  {"R2_adj", num(f.r2_adj)},
                  {"R2_pred", num(f.r2_pred)}};
  j["df"] = {{"model", f.df_model},
             {"error", f.df_error},
             {"lack_of_fit", f.df_lack_of_fit},
             {"pure_error", f.df_pure_error},
             {"total", static_cast<int>(f.n) - 1},
             {"design_points", f.design_points}};
  j["anova"] = json::array();
  for (const auto& r : f.anova)
    j["anova"].push_back({{"source", r.source},
                          {"kind", r.kind},
                          {"df", r.df},
                          {"seq_ss", num(r.seq_ss)},
                          {"adj_ss", num(r.adj_ss)},
                          {"adj_ms", num(r.adj_ms)},
                          {"F", num(r.f)},
                          {"p", num(r.p)}});
  j["anova_ss"] =
      "F and p test the adjusted SS (each term last, as Minitab does); sequential SS add the "
      "terms in table order; they agree for orthogonal designs";
  if (a.lenth) {
    const auto& l = *a.lenth;
    json eff = json::array();
    for (std::size_t k = 0; k < f.terms.size(); ++k)
      eff.push_back({{"term", term_name(f.terms[k])},
                     {"effect", num(f.estimates[k + 1].effect)},
                     {"t", num(l.t[k])},
                     {"p", num(l.p[k])},
                     {"active", std::abs(f.estimates[k + 1].effect) > l.me}});
    j["lenth"] = {{"m", l.m},          {"s0", num(l.s0)},         {"pse", num(l.pse)},
                  {"df", num(l.df)},   {"t_crit", num(l.t_crit)}, {"me", num(l.me)},
                  {"sme", num(l.sme)}, {"effects", eff}};
  } else {
    j["lenth"] = nullptr;
  }
  if (a.curvature) {
    const auto& c = *a.curvature;
    j["curvature"] = {{"n_factorial", c.n_factorial},
                      {"n_centre", c.n_centre},
                      {"mean_factorial", num(c.mean_factorial)},
                      {"mean_centre", num(c.mean_centre)},
                      {"ss", num(c.ss)},
                      {"df", 1},
                      {"df_pure_error", c.df_pure_error},
                      {"ms_pure_error", num(c.ms_pure_error)},
                      {"F", num(c.f)},
                      {"p", num(c.p)}};
  } else {
    j["curvature"] = nullptr;
  }
  json eq = json::array();
  for (const auto& u : a.equation)
    eq.push_back({{"term", uncoded_name(d, u.term)},
                  {"letters", u.term == 0 ? "" : term_name(u.term)},
                  {"coef", num(u.coef)}});
  j["equation"] = {{"text", doe_equation_text(a)}, {"terms", eq}};
  j["warnings"] = a.warnings;
  return j;
}

json doe_charts_json(const DoeAnalysis& a) {
  const CodedDesign& d = a.design;
  const Charts& c = a.charts;
  json j;
  j["alpha"] = c.alpha;
  const bool effects = !c.pareto.empty();
  j["method"] = !effects ? json(nullptr) : json(c.lenth ? "lenth" : "t");
  if (effects) {
    json pareto = {{"values", "standardized"},
                   {"reference", num(c.t_crit)},
                   {"df", num(c.df)},
                   {"bars", effect_points(c.pareto, false)}};
    if (c.lenth)
      pareto.update({{"pse", num(a.lenth->pse)},
                     {"margin_of_error", num(a.lenth->me)},
                     {"simultaneous_margin_of_error", num(a.lenth->sme)}});
    j["pareto"] = pareto;
    const std::string values = c.lenth ? "effect" : "standardized";
    const double sd = c.lenth ? a.lenth->pse : 1.0;
    j["normal"] = {{"values", values},
                   {"line_sd", num(sd)},
                   {"positions", "Blom: Phi^-1((i - 3/8) / (m + 1/4))"},
                   {"points", effect_points(c.normal, true)}};
    j["half_normal"] = {{"values", values},
                        {"line_sd", num(sd)},
                        {"positions", "Phi^-1((1 + (i - 3/8) / (m + 1/4)) / 2) of |value|"},
                        {"points", effect_points(c.half_normal, true)}};
  } else {
    j["pareto"] = j["normal"] = j["half_normal"] = nullptr;
  }
  json mains = json::array();
  for (const auto& m : c.main_effects) {
    const auto& f = d.factors[static_cast<std::size_t>(m.factor)];
    json levels = json::array();
    for (const auto& l : m.levels)
      levels.push_back({{"level", l.level}, {"coded", l.coded}, {"mean", l.mean}, {"n", l.n}});
    mains.push_back({{"letter", std::string(1, f.letter)}, {"name", f.name}, {"levels", levels}});
  }
  j["main_effects"] = {{"means", "data"}, {"grand_mean", c.grand_mean}, {"factors", mains}};
  json inter = json::array();
  for (const auto& m : c.interactions) {
    const auto& fa = d.factors[static_cast<std::size_t>(m.a)];
    const auto& fb = d.factors[static_cast<std::size_t>(m.b)];
    inter.push_back(
        {{"a", std::string(1, fa.letter)},
         {"b", std::string(1, fb.letter)},
         {"a_name", fa.name},
         {"b_name", fb.name},
         {"a_levels", {fa.low, fa.high}},
         {"b_levels", {fb.low, fb.high}},
         {"means",
          {{num(m.mean[0][0]), num(m.mean[0][1])}, {num(m.mean[1][0]), num(m.mean[1][1])}}},
         {"n", {{m.n[0][0], m.n[0][1]}, {m.n[1][0], m.n[1][1]}}}});
  }
  j["interactions"] = {{"layout", "means[a high][b high], runs with both factors at -1/+1"},
                       {"pairs", inter}};
  json cube_f = json::array();
  for (int f : c.cube_factors) {
    const auto& fc = d.factors[static_cast<std::size_t>(f)];
    cube_f.push_back({{"letter", std::string(1, fc.letter)},
                      {"name", fc.name},
                      {"low", fc.low},
                      {"high", fc.high}});
  }
  json corners = json::array();
  for (const auto& cc : c.cube) {
    json levels = json::array();
    for (std::size_t s = 0; s < cc.signs.size(); ++s) {
      const auto& fc = d.factors[static_cast<std::size_t>(c.cube_factors[s])];
      levels.push_back(cc.signs[s] > 0 ? fc.high : fc.low);
    }
    corners.push_back({{"coded", cc.signs},
                       {"levels", levels},
                       {"mean", num(cc.mean)},
                       {"n", cc.n},
                       {"fitted", num(cc.fitted)}});
  }
  j["cube"] = {{"factors", cube_f},
               {"fitted_at", "other factors at their centre (coded 0)"},
               {"corners", corners}};
  return j;
}

std::string doe_terms_csv(const DoeAnalysis& a) {
  // 15 significant digits: what the data support, without the last bits of rounding noise.
  auto cell = [](double v) { return std::isfinite(v) ? fmt::format("{:.15g}", v) : std::string(); };
  std::string out = "term,effect,coef,se_coef,t,p\n";
  for (const auto& e : a.fit.estimates)
    out += fmt::format("{},{},{},{},{},{}\n", term_name(e.term), cell(e.effect), cell(e.coef),
                       cell(e.se_coef), cell(e.t), cell(e.p));
  return out;
}

std::string doe_equation_text(const DoeAnalysis& a) {
  std::string s = a.response + " =";
  bool first = true;
  for (const auto& u : a.equation) {
    const std::string name = u.term == 0 ? "" : " " + uncoded_name(a.design, u.term);
    if (first)
      s += fmt::format(" {:.6g}{}", u.coef, name);
    else
      s += fmt::format(" {} {:.6g}{}", u.coef < 0 ? '-' : '+', std::abs(u.coef), name);
    first = false;
  }
  return s;
}

}  // namespace pdem
