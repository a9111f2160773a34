// SPDX-License-Identifier: Apache-2.0
#include "scene/size_distribution.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pdem {
namespace {

[[noreturn]] void bad_curve(const std::string& what) {
  throw std::invalid_argument("size distribution: " + what);
}

// PCHIP end slope (Fritsch-Carlson shape-preserving three-point formula).
double end_slope(double h0, double h1, double d0, double d1) {
  double m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
  auto sign = [](double v) { return (v > 0.0) - (v < 0.0); };
  if (sign(m) != sign(d0)) {
    m = 0.0;
  } else if (sign(d0) != sign(d1) && std::fabs(m) > 3.0 * std::fabs(d0)) {
    m = 3.0 * d0;
  }
  return m;
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size() && std::isfinite(out);
}

}  // namespace

double uniform_open01(std::mt19937_64& rng) {
  // (k + 0.5) / 2^53 with k the top 53 bits: exact in double, never 0 or 1.
  const std::uint64_t k = rng() >> 11;
  return (static_cast<double>(k) + 0.5) * 0x1.0p-53;
}

SizeDistribution::SizeDistribution(std::vector<PassingPoint> points, double min_d_mm,
                                   double max_d_mm)
    : pts_(std::move(points)), min_d_(min_d_mm), max_d_(max_d_mm) {
  if (pts_.size() < 2) bad_curve("a curve needs at least two points");
  for (const auto& p : pts_) {
    if (!std::isfinite(p.diameter_mm) || p.diameter_mm <= 0.0)
      bad_curve("diameters must be finite and > 0");
    if (!std::isfinite(p.passing_pct) || p.passing_pct < 0.0 || p.passing_pct > 100.0)
      bad_curve("passing must lie in [0, 100] %");
  }
  std::sort(pts_.begin(), pts_.end(), [](const PassingPoint& a, const PassingPoint& b) {
    return a.diameter_mm < b.diameter_mm;
  });
  for (std::size_t k = 1; k < pts_.size(); ++k) {
    if (pts_[k].diameter_mm == pts_[k - 1].diameter_mm) bad_curve("repeated diameter");
    if (pts_[k].passing_pct < pts_[k - 1].passing_pct)
      bad_curve("passing must not decrease as the diameter grows");
  }
  if (!std::isfinite(min_d_) || !std::isfinite(max_d_) || !(min_d_ < max_d_))
    bad_curve("the cut needs min_d < max_d");
  if (min_d_ < pts_.front().diameter_mm || max_d_ > pts_.back().diameter_mm)
    bad_curve("the cut must lie within the curve's diameters (no extrapolation)");

  const std::size_t n = pts_.size();
  x_.resize(n);
  y_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    x_[k] = std::log(pts_[k].diameter_mm);
    y_[k] = pts_[k].passing_pct;
  }
  // PCHIP slopes (Fritsch & Carlson 1980; weighted harmonic mean of Fritsch & Butland 1984): the
  // interpolant is monotone on every interval, so the CDF it defines never decreases.
  std::vector<double> h(n - 1), del(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    h[k] = x_[k + 1] - x_[k];
    del[k] = (y_[k + 1] - y_[k]) / h[k];
  }
  m_.assign(n, 0.0);
  if (n == 2) {
    m_[0] = m_[1] = del[0];
  } else {
    for (std::size_t k = 1; k + 1 < n; ++k) {
      if (del[k - 1] > 0.0 && del[k] > 0.0) {
        const double w1 = 2.0 * h[k] + h[k - 1], w2 = h[k] + 2.0 * h[k - 1];
        m_[k] = (w1 + w2) / (w1 / del[k - 1] + w2 / del[k]);
      }
    }
    m_[0] = end_slope(h[0], h[1], del[0], del[1]);
    m_[n - 1] = end_slope(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
  }
  p_min_ = passing_pct(min_d_);
  p_max_ = passing_pct(max_d_);
  if (!(p_max_ > p_min_)) bad_curve("no mass between the cut diameters");
}

double SizeDistribution::eval(std::size_t seg, double x) const {
  const double hk = x_[seg + 1] - x_[seg];
  const double t = (x - x_[seg]) / hk, t2 = t * t, t3 = t2 * t;
  return (2.0 * t3 - 3.0 * t2 + 1.0) * y_[seg] + (t3 - 2.0 * t2 + t) * hk * m_[seg] +
         (-2.0 * t3 + 3.0 * t2) * y_[seg + 1] + (t3 - t2) * hk * m_[seg + 1];
}

double SizeDistribution::slope(std::size_t seg, double x) const {
  const double hk = x_[seg + 1] - x_[seg];
  const double t = (x - x_[seg]) / hk, t2 = t * t;
  return ((6.0 * t2 - 6.0 * t) * (y_[seg] - y_[seg + 1])) / hk +
         (3.0 * t2 - 4.0 * t + 1.0) * m_[seg] + (3.0 * t2 - 2.0 * t) * m_[seg + 1];
}

double SizeDistribution::passing_pct(double d_mm) const {
  if (!(d_mm > pts_.front().diameter_mm)) return y_.front();
  if (!(d_mm < pts_.back().diameter_mm)) return y_.back();
  const double x = std::log(d_mm);
  const auto it = std::upper_bound(x_.begin(), x_.end(), x);
  const std::size_t seg =
      std::min<std::size_t>(static_cast<std::size_t>(it - x_.begin()) - 1, x_.size() - 2);
  // Rounding could step a hair outside the node values; the interpolant itself never does.
  return std::clamp(eval(seg, x), y_[seg], y_[seg + 1]);
}

double SizeDistribution::cdf(double d_mm) const {
  if (!(d_mm > min_d_)) return 0.0;
  if (!(d_mm < max_d_)) return 1.0;
  return std::clamp((passing_pct(d_mm) - p_min_) / (p_max_ - p_min_), 0.0, 1.0);
}

double SizeDistribution::quantile(double u) const {
  if (!(u > 0.0)) return min_d_;
  if (!(u < 1.0)) return max_d_;
  const double target = p_min_ + u * (p_max_ - p_min_);
  // First node at or above the target: the root lies in the interval just below it, where
  // y[seg] < target <= y[seg + 1] (so the interval is not flat).
  const auto it = std::lower_bound(y_.begin(), y_.end(), target);
  const std::size_t j =
      std::clamp<std::size_t>(static_cast<std::size_t>(it - y_.begin()), 1, y_.size() - 1);
  const std::size_t seg = j - 1;
  double lo = std::max(x_[seg], std::log(min_d_));
  double hi = std::min(x_[seg + 1], std::log(max_d_));
  // Safeguarded Newton on the monotone cubic: keep the bracket [lo, hi] around the root.
  double x = 0.5 * (lo + hi);
  for (int it_count = 0; it_count < 100; ++it_count) {
    const double f = eval(seg, x) - target;
    if (f == 0.0) break;
    if (f < 0.0) {
      lo = x;
    } else {
      hi = x;
    }
    const double df = slope(seg, x);
    double next = df > 0.0 ? x - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool done =
        std::fabs(next - x) <= 1e-15 * std::fabs(x) || hi - lo <= 1e-15 * std::fabs(x);
    x = next;
    if (done) break;
  }
  return std::clamp(std::exp(x), min_d_, max_d_);
}

double SizeDistribution::sample(std::mt19937_64& rng) const {
  return quantile(uniform_open01(rng));
}

double SizeDistribution::sample_by_mass(std::mt19937_64& rng) const {
  // Rejection from the curve's own density: keep d with probability (min_d / d)^3 <= 1, so the
  // kept diameters have count density ~ f(d) / d^3 and mass density ~ f(d). The acceptance rate is
  // at least (min_d / max_d)^3 > 0.
  for (;;) {
    const double d = sample(rng);
    const double r = min_d_ / d;
    if (uniform_open01(rng) < r * r * r) return d;
  }
}

std::vector<PassingPoint> read_passing_curve_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open the size curve");
  auto fail = [&](std::size_t line, const std::string& what) -> void {
    throw std::runtime_error(file.string() + ":" + std::to_string(line) + ": " + what);
  };
  auto split = [](std::string_view row) {
    std::vector<std::string_view> out;
    for (;;) {
      const auto comma = row.find(',');
      out.push_back(trim(row.substr(0, comma)));
      if (comma == std::string_view::npos) return out;
      row.remove_prefix(comma + 1);
    }
  };

  // One row as read: the sieve (or diameter), and its passing and/or retained %.
  struct Row {
    std::size_t line;
    double d, passing, retained;
  };
  std::vector<Row> rows;
  std::string text;
  std::size_t line = 0;
  std::size_t ncol = 0;
  int col_passing = -1, col_retained = -1;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const std::string_view row = trim(text);
    if (row.empty()) continue;
    const auto f = split(row);
    if (ncol == 0) {  // the header
      double x = 0.0;
      bool numeric = true;
      for (const auto& c : f) numeric = numeric && parse_double(c, x);
      if (numeric) fail(line, "expected a header row (e.g. diameter_mm,cumulative_passing_pct)");
      ncol = f.size();
      if (ncol < 2)
        fail(line, "expected two comma-separated columns (diameter_mm, cumulative_passing_pct)");
      // Columns after the first named for what they hold; two columns without such names are
      // the diameter and the passing %.
      for (std::size_t k = 1; k < ncol; ++k) {
        const std::string name(f[k]);
        if (col_passing < 0 && name.find("passing") != std::string::npos)
          col_passing = static_cast<int>(k);
        if (col_retained < 0 && name.find("retained") != std::string::npos)
          col_retained = static_cast<int>(k);
      }
      if (ncol == 2 && col_retained < 0) col_passing = 1;
      if (col_passing < 0 && col_retained < 0)
        fail(line,
             "a table of more than two columns needs one named like cumulative_passing_pct or "
             "retained_pct");
      continue;
    }
    if (f.size() != ncol) {
      if (ncol == 2)
        fail(line,
             "expected two comma-separated columns (diameter_mm, cumulative_passing_pct), got \"" +
                 std::string(row) + "\"");
      fail(line, "expected " + std::to_string(ncol) +
                     " comma-separated columns as the header, got \"" + std::string(row) + "\"");
    }
    Row r{line, 0.0, -1.0, -1.0};
    if (!parse_double(f[0], r.d))
      fail(line, "diameter \"" + std::string(f[0]) + "\" is not a number");
    auto value = [&](int col, const char* what, double& out) {
      if (col < 0) return;
      if (!parse_double(f[static_cast<std::size_t>(col)], out))
        fail(line, std::string(what) + " \"" + std::string(f[static_cast<std::size_t>(col)]) +
                       "\" is not a number");
      if (out < 0.0 || out > 100.0) fail(line, std::string(what) + " must lie in [0, 100] %");
    };
    value(col_passing, "passing", r.passing);
    value(col_retained, "retained", r.retained);
    // A sieve table may end with its pan (sieve 0 mm): what passed the smallest sieve.
    const bool pan = (ncol > 2 || col_retained >= 0) && r.d == 0.0;
    if (!pan && r.d <= 0.0) fail(line, "diameter must be > 0 mm");
    if (pan && r.passing > 0.0) fail(line, "the pan (0 mm) cannot have material passing it");
    rows.push_back(r);
  }
  if (in.bad()) fail(line, "read error");
  if (ncol == 0) fail(line, "empty file: expected a header row and at least two points");

  // Sorted, one way or the other, in the file.
  int direction = 0;  // +1: diameters ascending in the file, -1: descending
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const Row &q = rows[k - 1], &r = rows[k];
    if (r.d == q.d) fail(r.line, "repeated diameter");
    const int dir = r.d > q.d ? 1 : -1;
    if (direction == 0) direction = dir;
    if (dir != direction)
      fail(r.line, "diameters must be sorted (all ascending or all descending)");
  }
  // From the retained percentages: what passes a sieve is what the finer sieves and the pan held.
  if (col_retained >= 0) {
    double total = 0.0;
    for (const Row& r : rows) total += r.retained;
    if (std::fabs(total - 100.0) > 0.5)
      fail(line, "the retained percentages add up to " + std::to_string(total) + " %, not 100");
    for (Row& r : rows) {
      double finer = 0.0;
      for (const Row& q : rows)
        if (q.d < r.d) finer += q.retained;
      finer *= 100.0 / total;
      // Both given: they must tell the same curve (to the rounding of one decimal a row).
      if (col_passing >= 0 &&
          std::fabs(finer - r.passing) > 0.05 * static_cast<double>(rows.size()))
        fail(r.line, "passing " + std::to_string(r.passing) +
                         " % does not match the retained percentages of the finer sieves (" +
                         std::to_string(finer) + " %)");
      if (col_passing < 0) r.passing = finer;
    }
  }
  std::vector<PassingPoint> pts;
  for (const Row& r : rows) {
    if (r.d == 0.0) continue;  // the pan: below the smallest sieve, not a point of the curve
    if (!pts.empty()) {
      const PassingPoint& q = pts.back();
      if ((r.passing - q.passing_pct) * (r.d > q.diameter_mm ? 1 : -1) < 0.0)
        fail(r.line, "cumulative passing must not decrease as the diameter grows");
    }
    pts.push_back({r.d, r.passing});
  }
  if (pts.size() < 2) fail(line, "a size curve needs at least two points");
  return pts;
}

}  // namespace pdem
