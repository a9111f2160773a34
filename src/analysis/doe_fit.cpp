// SPDX-License-Identifier: Apache-2.0
// Designed experiments: least squares fit, ANOVA, estimable terms, backward elimination.
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "analysis/doe.hpp"
#include "analysis/doe_stats.hpp"

namespace pdem {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();

MatrixXd model_matrix(const CodedDesign& d, const std::vector<Term>& terms) {
  const auto n = static_cast<Eigen::Index>(d.runs());
  MatrixXd x(n, static_cast<Eigen::Index>(terms.size() + 1));
  for (Eigen::Index i = 0; i < n; ++i) {
    x(i, 0) = 1;
    for (std::size_t c = 0; c < terms.size(); ++c)
      x(i, static_cast<Eigen::Index>(c + 1)) = term_value(d, terms[c], static_cast<std::size_t>(i));
  }
  return x;
}

double sse_of(const MatrixXd& x, const VectorXd& y) {
  if (x.cols() == 0) return y.squaredNorm();
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(x);
  return (y - x * qr.solve(y)).squaredNorm();
}

// The columns of x whose flag in `keep` is set.
MatrixXd columns(const MatrixXd& x, const std::vector<bool>& keep) {
  MatrixXd out(x.rows(), static_cast<Eigen::Index>(std::count(keep.begin(), keep.end(), true)));
  Eigen::Index c = 0;
  for (std::size_t j = 0; j < keep.size(); ++j)
    if (keep[j]) out.col(c++) = x.col(static_cast<Eigen::Index>(j));
  return out;
}

std::string group_name(int order) {
  return order == 1 ? "Linear" : fmt::format("{}-Way Interactions", order);
}

}  // namespace

// ---- fit ----

ModelFit fit_model(const CodedDesign& d, std::vector<Term> terms) {
  sort_terms(terms);
  for (std::size_t c = 0; c < terms.size(); ++c) {
    if (terms[c] == 0 || terms[c] >= (Term{1} << d.nfactors()))
      throw DoeError(fmt::format("term {} names a factor beyond the {} given", term_name(terms[c]),
                                 d.nfactors()));
    if (c > 0 && terms[c] == terms[c - 1])
      throw DoeError(fmt::format("term {} is given twice", term_name(terms[c])));
  }
  const std::size_t n = d.runs(), p = terms.size() + 1;
  if (n < p)
    throw DoeError(fmt::format("the constant and {} terms need at least {} runs; there are {}",
                               terms.size(), p, n));
  {
    IndependenceTest basis;
    std::vector<double> col(n);
    for (std::size_t c = 0; c < p; ++c) {
      const Term t = c == 0 ? 0 : terms[c - 1];
      for (std::size_t i = 0; i < n; ++i) col[i] = term_value(d, t, i);
      if (!basis.add(col))
        throw DoeError(fmt::format(
            "term {} cannot be estimated: its column is aliased with (a combination of) the "
            "terms before it in {}; leave it out of --terms",
            term_name(t), fmt::join(names_of(terms), " ")));
    }
  }

  const MatrixXd x = model_matrix(d, terms);
  const VectorXd y = Eigen::Map<const VectorXd>(d.y.data(), static_cast<Eigen::Index>(n));
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(x);
  VectorXd b = qr.solve(y);
  b += qr.solve(VectorXd(y - x * b));  // one step of refinement: clean digits for +-1 designs
  const VectorXd fitted = x * b;
  const VectorXd resid = y - fitted;

  ModelFit f;
  f.terms = terms;
  f.n = n;
  f.df_model = static_cast<int>(p) - 1;
  f.df_error = static_cast<int>(n - p);
  f.sst = (y.array() - y.mean()).matrix().squaredNorm();
  f.sse = resid.squaredNorm();
  const double mse = f.df_error > 0 ? f.sse / f.df_error : k_nan;
  f.s = std::sqrt(mse);

  // X P = Q R, so (X'X)^-1 = P R^-1 R^-T P' and the hat diagonal is the row norms of thin Q.
  const auto pi = static_cast<Eigen::Index>(p);
  const MatrixXd r = qr.matrixR().topLeftCorner(pi, pi).triangularView<Eigen::Upper>();
  const MatrixXd rinv = r.triangularView<Eigen::Upper>().solve(MatrixXd::Identity(pi, pi));
  const MatrixXd cov_unit =
      qr.colsPermutation() * (rinv * rinv.transpose()) * qr.colsPermutation().transpose();
  const MatrixXd q = qr.householderQ() * MatrixXd::Identity(static_cast<Eigen::Index>(n), pi);
  const VectorXd h = q.rowwise().squaredNorm();

  for (std::size_t c = 0; c < p; ++c) {
    const auto ci = static_cast<Eigen::Index>(c);
    TermEstimate e;
    e.term = c == 0 ? 0 : terms[c - 1];
    e.coef = b(ci);
    e.effect = c == 0 ? k_nan : 2 * b(ci);
    e.se_coef = f.s * std::sqrt(cov_unit(ci, ci));
    e.t = e.coef / e.se_coef;
    e.p = t_two_sided_p(e.t, f.df_error);
    f.estimates.push_back(e);
  }
  f.press = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    f.fitted.push_back(fitted(ii));
    f.residuals.push_back(resid(ii));
    f.leverage.push_back(h(ii));
    // Leave-one-out residual e_i / (1 - h_ii); undefined where a run fixes its own fit.
    if (1 - h(ii) < 1e-10)
      f.press = k_nan;
    else
      f.press += std::pow(resid(ii) / (1 - h(ii)), 2);
  }
  f.r2 = f.sst > 0 ? 1 - f.sse / f.sst : k_nan;
  f.r2_adj = f.df_error > 0 && f.sst > 0 ? 1 - mse / (f.sst / static_cast<double>(n - 1)) : k_nan;
  f.r2_pred = f.sst > 0 ? 1 - f.press / f.sst : k_nan;

  // Pure error: replicates are runs with the same settings of the factors in the model (the
  // design projected onto them, as for the reduced 2^4 of Montgomery's Example 6.2).
  Term used = 0;
  for (Term t : terms) used |= t;
  std::map<std::vector<double>, std::pair<double, std::vector<double>>> groups;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> key;
    for (int j = 0; j < d.nfactors(); ++j)
      if (used & (Term{1} << j)) key.push_back(d.z[j][i]);
    auto& g = groups[key];
    g.first += d.y[i];
    g.second.push_back(d.y[i]);
  }
  f.design_points = static_cast<int>(groups.size());
  for (const auto& [key, g] : groups) {
    const double mean = g.first / static_cast<double>(g.second.size());
    for (double v : g.second) f.ss_pure_error += (v - mean) * (v - mean);
  }
  f.df_pure_error = static_cast<int>(n) - f.design_points;
  f.df_lack_of_fit = f.df_error - f.df_pure_error;
  f.ss_lack_of_fit = std::max(0.0, f.sse - f.ss_pure_error);

  // ANOVA. Sequential SS add the terms in term order; adjusted SS drop one term (or one group)
  // from the full model. F and p use the adjusted SS, as Minitab does; for orthogonal designs
  // (two-level factorials, with or without centre points) the two coincide.
  auto row = [&](std::string source, std::string kind, int df, double seq, double adj) {
    AnovaRow a{std::move(source), std::move(kind), df, seq, adj, k_nan, k_nan, k_nan};
    a.adj_ms = df > 0 ? adj / df : k_nan;
    if (f.df_error > 0 && df > 0) {
      a.f = a.adj_ms / mse;
      a.p = f_upper_p(a.f, df, f.df_error);
    }
    return a;
  };
  std::vector<double> seq(p, 0.0), adj(p, 0.0);
  {
    std::vector<bool> keep(p, false);
    double prev = f.sst;
    for (std::size_t c = 0; c < p; ++c) {
      keep[c] = true;
      const double now = c + 1 == p ? f.sse : sse_of(columns(x, keep), y);
      seq[c] = std::max(0.0, prev - now);
      prev = now;
    }
    for (std::size_t c = 1; c < p; ++c) {
      std::vector<bool> others(p, true);
      others[c] = false;
      adj[c] = std::max(0.0, sse_of(columns(x, others), y) - f.sse);
    }
  }
  if (!terms.empty()) {
    const double ss_model = std::max(0.0, f.sst - f.sse);
    f.anova.push_back(row("Model", "model", f.df_model, ss_model, ss_model));
    for (int order = 1; order <= d.nfactors(); ++order) {
      std::vector<bool> others(p, true);
      double seq_group = 0;
      int df = 0;
      for (std::size_t c = 1; c < p; ++c)
        if (term_order(terms[c - 1]) == order) {
          others[c] = false;
          seq_group += seq[c];
          ++df;
        }
      if (df == 0) continue;
      const double adj_group = std::max(0.0, sse_of(columns(x, others), y) - f.sse);
      f.anova.push_back(row(group_name(order), "group", df, seq_group, adj_group));
      for (std::size_t c = 1; c < p; ++c)
        if (term_order(terms[c - 1]) == order)
          f.anova.push_back(row(term_name(terms[c - 1]), "term", 1, seq[c], adj[c]));
    }
  }
  f.anova.push_back(AnovaRow{"Error", "error", f.df_error, f.sse, f.sse, mse, k_nan, k_nan});
  if (f.df_pure_error > 0 && f.df_lack_of_fit > 0) {
    const double ms_lof = f.ss_lack_of_fit / f.df_lack_of_fit;
    const double ms_pe = f.ss_pure_error / f.df_pure_error;
    const double flof = ms_lof / ms_pe;
    f.anova.push_back(AnovaRow{"Lack-of-Fit", "lack_of_fit", f.df_lack_of_fit, f.ss_lack_of_fit,
                               f.ss_lack_of_fit, ms_lof, flof,
                               f_upper_p(flof, f.df_lack_of_fit, f.df_pure_error)});
    f.anova.push_back(AnovaRow{"Pure Error", "pure_error", f.df_pure_error, f.ss_pure_error,
                               f.ss_pure_error, ms_pe, k_nan, k_nan});
  }
  f.anova.push_back(
      AnovaRow{"Total", "total", static_cast<int>(n) - 1, f.sst, f.sst, k_nan, k_nan, k_nan});
  return f;
}

std::vector<Term> estimable_terms(const CodedDesign& d, int max_order, std::vector<Term>* aliased) {
  const int k = d.nfactors();
  const int top = max_order <= 0 ? k : std::min(max_order, k);
  const std::size_t n = d.runs();
  IndependenceTest basis;
  std::vector<double> col(n);
  auto column = [&](Term t) {
    for (std::size_t i = 0; i < n; ++i) col[i] = term_value(d, t, i);
    return col;
  };
  basis.add(column(0));
  std::vector<Term> kept;
  constexpr std::size_t k_max_listed = 4096;  // aliased terms listed, of a saturated model
  for (int order = 1; order <= top; ++order) {
    // Combinations of `order` factors in lexicographic order: the letters' order.
    std::vector<int> idx(static_cast<std::size_t>(order));
    for (int i = 0; i < order; ++i) idx[static_cast<std::size_t>(i)] = i;
    while (true) {
      Term t = 0;
      for (int j : idx) t |= Term{1} << j;
      if (basis.rank() < n && basis.add(column(t))) {
        kept.push_back(t);
      } else if (aliased) {
        if (basis.rank() == n && aliased->size() >= k_max_listed) return kept;
        aliased->push_back(t);
      } else if (basis.rank() == n) {
        return kept;
      }
      int i = order - 1;
      while (i >= 0 && idx[static_cast<std::size_t>(i)] == k - order + i) --i;
      if (i < 0) break;
      ++idx[static_cast<std::size_t>(i)];
      for (int j = i + 1; j < order; ++j)
        idx[static_cast<std::size_t>(j)] = idx[static_cast<std::size_t>(j - 1)] + 1;
    }
  }
  return kept;
}

Elimination backward_eliminate(const CodedDesign& d, std::vector<Term> start, double alpha,
                               bool hierarchy) {
  Elimination e;
  e.terms = std::move(start);
  sort_terms(e.terms);
  while (!e.terms.empty()) {
    const ModelFit fit = fit_model(d, e.terms);
    if (fit.df_error == 0)
      throw DoeError(fmt::format(
          "backward elimination needs error degrees of freedom, and the model {} has none; "
          "start from fewer terms (--terms, --max-order)",
          fmt::join(names_of(e.terms), " ")));
    std::size_t best = e.terms.size();
    double best_p = -1;
    for (std::size_t c = 0; c < e.terms.size(); ++c) {
      const Term t = e.terms[c];
      const bool contained = std::any_of(e.terms.begin(), e.terms.end(),
                                         [t](Term u) { return u != t && (u & t) == t; });
      if (hierarchy && contained) continue;
      const double pv = fit.estimates[c + 1].p;
      if (pv >= best_p) {  // ties go to the later (higher-order) term
        best = c;
        best_p = pv;
      }
    }
    if (best == e.terms.size() || !(best_p > alpha)) break;
    e.steps.push_back({e.terms[best], best_p, fit.df_error});
    e.terms.erase(e.terms.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return e;
}

}  // namespace pdem
