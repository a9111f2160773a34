// SPDX-License-Identifier: Apache-2.0
// Designed experiments: the printed summary, laid out like Minitab's session window.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "analysis/doe_report.hpp"

namespace pdem {
namespace {

// Minitab prints '*' where a value does not exist.
std::string g(double v, int digits = 5) {
  return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : "*";
}
std::string pv(double p) {
  return std::isfinite(p) ? fmt::format("{:.3f}", p) : "*";
}
std::string f2(double v) {
  return std::isfinite(v) ? fmt::format("{:.2f}", v) : "*";
}
std::string pct(double v) {
  return std::isfinite(v) ? fmt::format("{:.2f}%", 100 * v) : "*";
}

// Columns right-aligned except the first; blank cells stay blank.
std::string table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> w;
  for (const auto& r : rows)
    for (std::size_t c = 0; c < r.size(); ++c) {
      if (w.size() <= c) w.push_back(0);
      w[c] = std::max(w[c], r[c].size());
    }
  std::string out;
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t c = 0; c < r.size(); ++c)
      line += c == 0 ? fmt::format("{:<{}}", r[c], w[c]) : fmt::format("  {:>{}}", r[c], w[c]);
    line.erase(line.find_last_not_of(' ') + 1);
    out += line + "\n";
  }
  return out;
}

}  // namespace

std::string doe_summary_text(const DoeAnalysis& a) {
  const CodedDesign& d = a.design;
  const ModelFit& f = a.fit;
  std::string s;
  std::string letters;
  for (const auto& fc : d.factors)
    letters += (letters.empty() ? "" : ", ") + std::string(1, fc.letter);
  s += fmt::format("Factorial Regression: {} versus {}\n\n", a.response, letters);
  s += fmt::format("{}: {} runs, {} distinct settings of the model's factors\n", a.source, d.runs(),
                   f.design_points);
  for (const auto& fc : d.factors)
    s += fmt::format("  {} = {}: low {}, high {}{}\n", fc.letter, fc.name, g(fc.low, 6),
                     g(fc.high, 6),
                     fc.n_centre > 0 ? fmt::format(", {} runs at the centre", fc.n_centre) : "");

  if (a.options.reduce) {
    s += fmt::format("\nBackward Elimination of Terms (alpha to remove = {}{})\n", a.options.alpha,
                     a.options.hierarchy ? ", hierarchical" : "");
    if (a.removed.empty()) s += "  no term removed\n";
    for (const auto& st : a.removed)
      s += fmt::format("  removed {:<6} p = {}\n", term_name(st.term), pv(st.p));
  }

  s += "\nCoded Coefficients\n\n";
  std::vector<std::vector<std::string>> rows{
      {"Term", "Effect", "Coef", "SE Coef", "T-Value", "P-Value"}};
  for (const auto& e : f.estimates)
    rows.push_back({term_name(e.term), e.term == 0 ? "" : g(e.effect), g(e.coef), g(e.se_coef),
                    f2(e.t), pv(e.p)});
  s += table(rows);

  s += "\nModel Summary\n\n";
  s += table({{"S", "R-sq", "R-sq(adj)", "PRESS", "R-sq(pred)"},
              {g(f.s, 6), pct(f.r2), pct(f.r2_adj), g(f.press, 6), pct(f.r2_pred)}});

  s += "\nAnalysis of Variance\n\n";
  rows = {{"Source", "DF", "Seq SS", "Adj SS", "Adj MS", "F-Value", "P-Value"}};
  for (const auto& r : f.anova) {
    const std::string indent =
        r.kind == "group" || r.kind == "lack_of_fit" || r.kind == "pure_error" ? "  "
        : r.kind == "term"                                                     ? "    "
                                                                               : "";
    const bool tested = r.kind != "error" && r.kind != "pure_error" && r.kind != "total";
    rows.push_back({indent + r.source, std::to_string(r.df), g(r.seq_ss, 6), g(r.adj_ss, 6),
                    r.kind == "total" ? "" : g(r.adj_ms, 6), tested ? f2(r.f) : "",
                    tested ? pv(r.p) : ""});
  }
  s += table(rows);

  if (a.lenth) {
    const auto& l = *a.lenth;
    s += fmt::format(
        "\nNo error degrees of freedom: Lenth's method (m = {} effects)\n"
        "  PSE = {}, t({:.3g}, {:.4g} df) = {}, ME = {}, SME = {}\n\n",
        l.m, g(l.pse), 1 - a.options.alpha / 2, l.df, g(l.t_crit, 4), g(l.me), g(l.sme));
    rows = {{"Term", "Effect", "Effect/PSE", "P-Value", "Active"}};
    for (std::size_t k = 0; k < f.terms.size(); ++k) {
      const double e = f.estimates[k + 1].effect;
      rows.push_back(
          {term_name(f.terms[k]), g(e), g(l.t[k], 4), pv(l.p[k]), std::abs(e) > l.me ? "yes" : ""});
    }
    s += table(rows);
  }
  if (a.curvature) {
    const auto& c = *a.curvature;
    s += fmt::format(
        "\nCurvature ({} factorial runs, mean {}; {} centre runs, mean {}): SS = {}, F = {}, "
        "P = {}\n",
        c.n_factorial, g(c.mean_factorial, 6), c.n_centre, g(c.mean_centre, 6), g(c.ss), f2(c.f),
        pv(c.p));
  }

  s += "\nRegression Equation in Uncoded Units\n\n" + doe_equation_text(a) + "\n";
  for (const auto& w : a.warnings) s += "\nwarning: " + w + "\n";
  return s;
}

}  // namespace pdem
