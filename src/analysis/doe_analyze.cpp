// SPDX-License-Identifier: Apache-2.0
// Designed experiments: the analysis as a whole, the uncoded equation, the curvature test.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>

#include "analysis/doe.hpp"
#include "analysis/doe_stats.hpp"

namespace pdem {
namespace {

constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();

bool is_hierarchical(const std::vector<Term>& terms) {
  for (Term t : terms)
    for (Term s = (t - 1) & t; s != 0; s = (s - 1) & t)  // every proper, non-empty subset
      if (std::find(terms.begin(), terms.end(), s) == terms.end()) return false;
  return true;
}

std::vector<int> cube_factors(const std::string& letters, int k) {
  std::vector<int> out;
  if (letters.empty()) {
    for (int j = 0; j < std::min(k, 3); ++j) out.push_back(j);
    return out;
  }
  for (char c : letters) {
    if (c == ',' || std::isspace(static_cast<unsigned char>(c))) continue;
    const int j = std::toupper(static_cast<unsigned char>(c)) - 'A';
    if (j < 0 || j >= k)
      throw DoeError(fmt::format("--cube: '{}' is not one of the factors A to {}", c,
                                 static_cast<char>('A' + k - 1)));
    if (std::find(out.begin(), out.end(), j) != out.end())
      throw DoeError(fmt::format("--cube: factor {} is named twice", c));
    out.push_back(j);
  }
  if (out.empty() || out.size() > 3) throw DoeError("--cube takes one to three factor letters");
  return out;
}

}  // namespace

// y = sum_T b_T prod_{j in T} z_j with z_j = a_j x_j + d_j, a_j = 1/half_range_j,
// d_j = -centre_j/half_range_j. Expanding each product over the subsets S of T gives the uncoded
// monomial prod_{j in S} x_j the coefficient b_T prod_{j in S} a_j prod_{j in T\S} d_j.
std::vector<UncodedTerm> uncoded_equation(const CodedDesign& d, const ModelFit& fit) {
  std::map<Term, double> acc;
  for (const auto& e : fit.estimates) {
    const Term t = e.term;
    for (Term s = t;; s = (s - 1) & t) {
      double c = e.coef;
      for (int j = 0; j < d.nfactors(); ++j) {
        if (!(t & (Term{1} << j))) continue;
        const auto& f = d.factors[static_cast<std::size_t>(j)];
        c *= (s & (Term{1} << j)) ? 1 / f.half_range() : -f.centre() / f.half_range();
      }
      acc[s] += c;
      if (s == 0) break;
    }
  }
  std::vector<UncodedTerm> out;
  for (const auto& [t, c] : acc) out.push_back({t, c});
  std::sort(out.begin(), out.end(),
            [](const UncodedTerm& a, const UncodedTerm& b) { return term_less(a.term, b.term); });
  return out;
}

namespace {
double product(Term t, const std::vector<double>& v) {
  double p = 1;
  for (std::size_t j = 0; j < v.size(); ++j)
    if (t & (Term{1} << j)) p *= v[j];
  return p;
}
}  // namespace

double predict_coded(const ModelFit& fit, const std::vector<double>& z) {
  double y = 0;
  for (const auto& e : fit.estimates) y += e.coef * product(e.term, z);
  return y;
}

double predict_uncoded(const std::vector<UncodedTerm>& eq, const std::vector<double>& x) {
  double y = 0;
  for (const auto& u : eq) y += u.coef * product(u.term, x);
  return y;
}

// Montgomery, Design and Analysis of Experiments, chapter 6 (the 2^k design: addition of centre
// points): SS_curvature = n_F n_C (ybar_F - ybar_C)^2 / (n_F + n_C), one df.
std::optional<Curvature> curvature_test(const CodedDesign& d) {
  Curvature c;
  double sum_f = 0, sum_c = 0;
  std::map<std::vector<double>, std::vector<double>> groups;
  for (std::size_t i = 0; i < d.runs(); ++i) {
    bool factorial = true, centre = true;
    std::vector<double> key;
    for (const auto& z : d.z) {
      factorial = factorial && std::abs(z[i]) == 1;
      centre = centre && z[i] == 0;
      key.push_back(z[i]);
    }
    groups[key].push_back(d.y[i]);
    if (factorial) {
      ++c.n_factorial;
      sum_f += d.y[i];
    } else if (centre) {
      ++c.n_centre;
      sum_c += d.y[i];
    }
  }
  if (c.n_factorial == 0 || c.n_centre == 0) return std::nullopt;
  c.mean_factorial = sum_f / c.n_factorial;
  c.mean_centre = sum_c / c.n_centre;
  const double nf = c.n_factorial, nc = c.n_centre;
  c.ss = nf * nc * std::pow(c.mean_factorial - c.mean_centre, 2) / (nf + nc);
  double ss_pe = 0;
  for (const auto& [key, ys] : groups) {
    double mean = 0;
    for (double v : ys) mean += v / static_cast<double>(ys.size());
    for (double v : ys) ss_pe += (v - mean) * (v - mean);
  }
  c.df_pure_error = static_cast<int>(d.runs() - groups.size());
  c.ms_pure_error = c.df_pure_error > 0 ? ss_pe / c.df_pure_error : k_nan;
  c.f = c.ss / c.ms_pure_error;
  c.p = f_upper_p(c.f, 1, c.df_pure_error);
  return c;
}

DoeAnalysis analyze_doe(const DoeData& data, const DoeOptions& options) {
  if (!(options.alpha > 0 && options.alpha < 1))
    throw DoeError(fmt::format("--alpha {} is not between 0 and 1", options.alpha));
  if (options.max_order < 0) throw DoeError("--max-order must not be negative");
  DoeAnalysis a;
  a.source = data.source;
  a.response = data.response;
  a.options = options;
  a.design = code_design(data);
  const CodedDesign& d = a.design;
  for (const auto& f : d.factors)
    if (f.n_other > 0)
      a.warnings.push_back(fmt::format(
          "factor {} ('{}') has {} runs at values other than its low ({}), centre ({}) and high "
          "({}) levels; they enter the model at their coded values",
          f.letter, f.name, f.n_other, f.low, f.centre(), f.high));
  const std::vector<int> cube = cube_factors(options.cube, d.nfactors());

  if (!options.terms.empty()) {
    a.start_terms = parse_terms(options.terms, d.nfactors());
    if (options.max_order > 0) a.warnings.push_back("--max-order is ignored with --terms");
  } else {
    a.start_terms = estimable_terms(d, options.max_order, &a.aliased);
    if (!a.aliased.empty()) {
      const std::size_t shown = std::min<std::size_t>(a.aliased.size(), 20);
      a.warnings.push_back(fmt::format(
          "{} terms cannot be estimated from these runs (aliased with terms kept) and are left "
          "out: {}{}",
          a.aliased.size(),
          fmt::join(names_of({a.aliased.begin(), a.aliased.begin() + static_cast<long>(shown)}),
                    " "),
          shown < a.aliased.size() ? " ..." : ""));
    }
  }
  std::vector<Term> terms = a.start_terms;
  if (options.reduce) {
    const Elimination e = backward_eliminate(d, terms, options.alpha, options.hierarchy);
    a.removed = e.steps;
    terms = e.terms;
  }
  a.fit = fit_model(d, terms);
  if (!is_hierarchical(a.fit.terms))
    a.warnings.push_back(
        "the model is not hierarchical (a term's lower-order parts are missing); the uncoded "
        "equation then holds monomials that are not model terms");
  if (a.fit.df_error == 0 && !a.fit.terms.empty()) {
    std::vector<double> effects;
    for (std::size_t c = 1; c < a.fit.estimates.size(); ++c)
      effects.push_back(a.fit.estimates[c].effect);
    a.lenth = lenth_stats(effects, options.alpha);
  }
  a.equation = uncoded_equation(d, a.fit);
  a.curvature = curvature_test(d);
  a.charts = make_charts(a, cube);
  return a;
}

}  // namespace pdem
