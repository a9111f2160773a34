// SPDX-License-Identifier: Apache-2.0
// Designed experiments: the data behind the effects, factorial and cube plots.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "analysis/doe.hpp"
#include "analysis/doe_stats.hpp"

namespace pdem {
namespace {
constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();
}

// Effects plots follow Minitab: with error df, standardised effects (t) with the reference line
// at t(1 - alpha/2, df_error) and significance by p < alpha; without, Lenth's PSE: the Pareto
// chart shows |effect| / PSE against t(1 - alpha/2, m/3), the normal plots show the effects
// themselves, and an effect is significant when |effect| > ME. The factorial plots use data means.
Charts make_charts(const DoeAnalysis& a, const std::vector<int>& cube) {
  const CodedDesign& d = a.design;
  const ModelFit& fit = a.fit;
  Charts c;
  c.alpha = a.options.alpha;
  c.lenth = a.lenth.has_value();
  if (c.lenth) {
    c.df = a.lenth->df;
    c.t_crit = a.lenth->t_crit;
  } else if (fit.df_error > 0) {
    c.df = fit.df_error;
    c.t_crit = t_quantile(1 - c.alpha / 2, c.df);
  }
  if (c.lenth || fit.df_error > 0) {
    std::vector<EffectPoint> pts;
    for (std::size_t k = 1; k < fit.estimates.size(); ++k) {
      const auto& e = fit.estimates[k];
      EffectPoint p;
      p.term = e.term;
      p.effect = e.effect;
      if (c.lenth) {
        p.value = a.lenth->t[k - 1];
        p.significant = std::abs(e.effect) > a.lenth->me;
      } else {
        p.value = e.t;
        p.significant = e.p < c.alpha;
      }
      pts.push_back(p);
    }
    c.pareto = pts;
    for (auto& p : c.pareto) p.value = std::abs(p.value);
    std::stable_sort(c.pareto.begin(), c.pareto.end(),
                     [](const EffectPoint& x, const EffectPoint& y) { return x.value > y.value; });
    c.normal = pts;
    if (c.lenth)
      for (auto& p : c.normal) p.value = p.effect;
    std::vector<double> values;
    for (const auto& p : c.normal) values.push_back(p.value);
    const auto z = normal_scores(values);
    const auto hz = half_normal_scores(values);
    c.half_normal = c.normal;
    for (std::size_t k = 0; k < c.normal.size(); ++k) {
      c.normal[k].score = z[k];
      c.half_normal[k].score = hz[k];
      c.half_normal[k].value = std::abs(c.half_normal[k].value);
    }
    std::stable_sort(c.normal.begin(), c.normal.end(),
                     [](const EffectPoint& x, const EffectPoint& y) { return x.value < y.value; });
    std::stable_sort(c.half_normal.begin(), c.half_normal.end(),
                     [](const EffectPoint& x, const EffectPoint& y) { return x.value < y.value; });
  }

  const std::size_t n = d.runs();
  for (double v : d.y) c.grand_mean += v / static_cast<double>(n);
  for (int j = 0; j < d.nfactors(); ++j) {
    const auto& f = d.factors[static_cast<std::size_t>(j)];
    const auto& z = d.z[static_cast<std::size_t>(j)];
    std::map<double, std::pair<double, int>> by_level;  // coded level -> (sum, runs)
    for (std::size_t i = 0; i < n; ++i) {
      by_level[z[i]].first += d.y[i];
      ++by_level[z[i]].second;
    }
    MainEffectMeans m;
    m.factor = j;
    for (const auto& [zl, sn] : by_level)
      m.levels.push_back({f.centre() + zl * f.half_range(), zl, sn.first / sn.second, sn.second});
    c.main_effects.push_back(m);
  }
  for (int ja = 0; ja < d.nfactors(); ++ja)
    for (int jb = ja + 1; jb < d.nfactors(); ++jb) {
      InteractionMeans m{ja, jb, {{0, 0}, {0, 0}}, {{0, 0}, {0, 0}}};
      const auto& za = d.z[static_cast<std::size_t>(ja)];
      const auto& zb = d.z[static_cast<std::size_t>(jb)];
      for (std::size_t i = 0; i < n; ++i) {
        if (std::abs(za[i]) != 1 || std::abs(zb[i]) != 1) continue;
        const int ia = za[i] > 0, ib = zb[i] > 0;
        m.mean[ia][ib] += d.y[i];
        ++m.n[ia][ib];
      }
      for (int ia = 0; ia < 2; ++ia)
        for (int ib = 0; ib < 2; ++ib)
          m.mean[ia][ib] = m.n[ia][ib] > 0 ? m.mean[ia][ib] / m.n[ia][ib] : k_nan;
      c.interactions.push_back(m);
    }

  c.cube_factors = cube;
  const std::size_t corners = std::size_t{1} << cube.size();
  for (std::size_t corner = 0; corner < corners; ++corner) {
    CubeCorner cc;
    std::vector<double> zpoint(static_cast<std::size_t>(d.nfactors()), 0.0);
    for (std::size_t s = 0; s < cube.size(); ++s) {
      const int sign = (corner >> s) & 1 ? 1 : -1;  // first factor fastest: standard order
      cc.signs.push_back(sign);
      zpoint[static_cast<std::size_t>(cube[s])] = sign;
    }
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      bool at = true;
      for (std::size_t s = 0; s < cube.size(); ++s)
        at = at && d.z[static_cast<std::size_t>(cube[s])][i] == cc.signs[s];
      if (!at) continue;
      sum += d.y[i];
      ++cc.n;
    }
    cc.mean = cc.n > 0 ? sum / cc.n : k_nan;
    cc.fitted = predict_coded(fit, zpoint);
    c.cube.push_back(cc);
  }
  return c;
}

}  // namespace pdem
