// SPDX-License-Identifier: Apache-2.0
// Designed experiments: distributions, Lenth's pseudo standard error, normal scores.
#include "analysis/doe_stats.hpp"

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <numeric>

namespace pdem {
namespace {

constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

// Ranks 1..m of `values`, ties given their mean rank.
std::vector<double> mean_ranks(const std::vector<double>& values) {
  const std::size_t m = values.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> rank(m);
  for (std::size_t i = 0; i < m;) {
    std::size_t j = i;
    while (j + 1 < m && values[order[j + 1]] == values[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + j) + 1;  // mean of ranks i+1 .. j+1
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    i = j + 1;
  }
  return rank;
}

}  // namespace

double t_two_sided_p(double t, double df) {
  if (std::isnan(t) || !(df > 0)) return k_nan;
  if (std::isinf(t)) return 0;
  return 2 * boost::math::cdf(boost::math::complement(boost::math::students_t(df), std::abs(t)));
}

double t_quantile(double q, double df) {
  return boost::math::quantile(boost::math::students_t(df), q);
}

double f_upper_p(double f, double df1, double df2) {
  if (std::isnan(f) || !(df1 > 0) || !(df2 > 0)) return k_nan;
  if (std::isinf(f)) return 0;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f(df1, df2), f));
}

bool IndependenceTest::add(const std::vector<double>& column) {
  Eigen::VectorXd v =
      Eigen::Map<const Eigen::VectorXd>(column.data(), static_cast<Eigen::Index>(column.size()));
  const double norm0 = v.norm();
  if (!(norm0 > 0)) return false;
  for (int pass = 0; pass < 2; ++pass)  // twice is enough (Giraud et al., "twice is enough")
    for (const auto& q : basis_) v -= q.dot(v) * q;
  const double norm = v.norm();
  if (norm <= 1e-9 * norm0) return false;
  basis_.push_back(v / norm);
  return true;
}

std::vector<std::string> names_of(const std::vector<Term>& terms) {
  std::vector<std::string> out;
  for (Term t : terms) out.push_back(term_name(t));
  return out;
}

// Lenth, R. V. (1989), "Quick and easy analysis of unreplicated factorials", Technometrics 31(4),
// 469-473, as Minitab documents it ("Methods and formulas for the effects plots in Analyze
// Factorial Design", Lenth's pseudo standard error; support.minitab.com): s0 = 1.5 median|c_j|,
// PSE = 1.5 median{|c_j| : |c_j| < 2.5 s0}, ME = t(1 - alpha/2, m/3) PSE. The simultaneous margin
// of error uses Lenth's gamma = (1 + (1 - alpha)^(1/m)) / 2.
LenthStats lenth_stats(const std::vector<double>& effects, double alpha) {
  LenthStats l;
  l.m = static_cast<int>(effects.size());
  if (l.m == 0) throw DoeError("Lenth's method needs at least one effect");
  std::vector<double> abs_c;
  for (double c : effects) abs_c.push_back(std::abs(c));
  l.s0 = 1.5 * median(abs_c);
  std::vector<double> small;
  for (double c : abs_c)
    if (c < 2.5 * l.s0) small.push_back(c);
  l.pse = small.empty() ? 0.0 : 1.5 * median(small);
  l.df = l.m / 3.0;
  l.t_crit = t_quantile(1 - alpha / 2, l.df);
  l.me = l.t_crit * l.pse;
  const double gamma = 0.5 * (1 + std::pow(1 - alpha, 1.0 / l.m));
  l.sme = t_quantile(gamma, l.df) * l.pse;
  for (double c : effects) {
    const double t =
        l.pse > 0 ? c / l.pse
                  : (c == 0 ? k_nan : std::copysign(std::numeric_limits<double>::infinity(), c));
    l.t.push_back(t);
    l.p.push_back(t_two_sided_p(t, l.df));
  }
  return l;
}

// Blom's plotting positions (i - 3/8) / (m + 1/4), which Minitab's NSCORES uses (ties: the score
// of the mean rank).
std::vector<double> normal_scores(const std::vector<double>& values) {
  const auto rank = mean_ranks(values);
  const double m = static_cast<double>(values.size());
  const boost::math::normal_distribution<> z;
  std::vector<double> out;
  for (double r : rank) out.push_back(boost::math::quantile(z, (r - 0.375) / (m + 0.25)));
  return out;
}

// The same positions P_i on the half-normal distribution of |value|: Phi^-1((1 + P_i) / 2).
std::vector<double> half_normal_scores(const std::vector<double>& values) {
  std::vector<double> abs_v;
  for (double v : values) abs_v.push_back(std::abs(v));
  const auto rank = mean_ranks(abs_v);
  const double m = static_cast<double>(values.size());
  const boost::math::normal_distribution<> z;
  std::vector<double> out;
  for (double r : rank)
    out.push_back(boost::math::quantile(z, 0.5 * (1 + (r - 0.375) / (m + 0.25))));
  return out;
}

}  // namespace pdem
