// SPDX-License-Identifier: Apache-2.0
// Designed experiments: terms, reading the results table, coding the factors.
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>

#include "analysis/doe.hpp"

namespace pdem {

int term_order(Term t) {
  return std::popcount(t);
}

std::string term_name(Term t) {
  if (t == 0) return "Constant";
  std::string s;
  for (int j = 0; j < k_max_factors; ++j)
    if (t & (Term{1} << j)) s += static_cast<char>('A' + j);
  return s;
}

bool term_less(Term a, Term b) {
  if (term_order(a) != term_order(b)) return term_order(a) < term_order(b);
  return term_name(a) < term_name(b);
}

void sort_terms(std::vector<Term>& terms) {
  std::sort(terms.begin(), terms.end(), term_less);
}

std::vector<Term> parse_terms(const std::string& text, int nfactors) {
  std::vector<Term> terms;
  std::string token;
  auto finish = [&] {
    if (token.empty()) return;
    Term t = 0;
    for (char c : token) {
      if (c == '*' || c == ':') continue;
      const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      if (u < 'A' || u > 'Z')
        throw DoeError(fmt::format("term '{}': '{}' is not a factor letter", token, c));
      const int j = u - 'A';
      if (j >= nfactors)
        throw DoeError(fmt::format("term '{}': there is no factor {} ({} factors, A to {})", token,
                                   u, nfactors, static_cast<char>('A' + nfactors - 1)));
      if (t & (Term{1} << j))
        throw DoeError(fmt::format(
            "term '{}': factor {} appears twice (two-level factors have no square terms)", token,
            u));
      t |= Term{1} << j;
    }
    if (t == 0) throw DoeError(fmt::format("term '{}' names no factor", token));
    if (std::find(terms.begin(), terms.end(), t) != terms.end())
      throw DoeError(fmt::format("term {} is given twice", term_name(t)));
    terms.push_back(t);
    token.clear();
  };
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c)) || c == ',' || c == '+')
      finish();
    else
      token += c;
  }
  finish();
  if (terms.empty()) throw DoeError("--terms names no term");
  sort_terms(terms);
  return terms;
}

namespace {

// A field as it may be shown in a message: printable ASCII kept, other bytes as \xNN, at most
// 40 characters (a binary file's bytes must not reach the terminal).
std::string printable(const std::string& f) {
  std::string out;
  for (const char ch : f) {
    if (out.size() >= 40) return out + "...";
    const auto u = static_cast<unsigned char>(ch);
    out += u >= 0x20 && u < 0x7f ? std::string(1, ch) : fmt::format("\\x{:02x}", u);
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Splits one CSV line; fields may be quoted ("a, b" with "" for a quote). Returns false for an
// unterminated quote.
bool split_csv(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"' && trim(field).empty()) {
      quoted = was_quoted = true;
      field.clear();
    } else if (c == ',') {
      fields.push_back(was_quoted ? field : trim(field));
      field.clear();
      was_quoted = false;
    } else if (!(was_quoted && std::isspace(static_cast<unsigned char>(c)))) {
      field += c;
    }
  }
  fields.push_back(was_quoted ? field : trim(field));
  return !quoted;
}

}  // namespace

DoeData read_doe_csv(const std::filesystem::path& file, const std::string& response,
                     const std::vector<std::string>& factors) {
  const std::string src = file.string();
  std::ifstream in(file);
  if (!in) throw DoeError(src + ": cannot open the results table");
  if (factors.empty()) throw DoeError("no factor given (--factor COLUMN)");
  if (static_cast<int>(factors.size()) > k_max_factors)
    throw DoeError(
        fmt::format("{} factors given; at most {} can be lettered", factors.size(), k_max_factors));
  std::vector<std::string> wanted = factors;
  wanted.push_back(response);
  for (std::size_t a = 0; a < wanted.size(); ++a)
    for (std::size_t b = a + 1; b < wanted.size(); ++b)
      if (wanted[a] == wanted[b])
        throw DoeError(
            fmt::format("column '{}' is named twice among the factors and response", wanted[a]));

  DoeData d;
  d.source = src;
  d.response = response;
  d.factors = factors;
  d.x.resize(factors.size());
  std::vector<std::string> header, fields;
  std::vector<std::size_t> col(wanted.size());  // column of each wanted name
  std::string line;
  int lineno = 0, header_line = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    if (!split_csv(line, fields))
      throw DoeError(fmt::format("{}:{}: unterminated quoted field", src, lineno));
    if (header_line == 0) {
      header_line = lineno;
      header = fields;
      for (std::size_t w = 0; w < wanted.size(); ++w) {
        const auto it = std::find(header.begin(), header.end(), wanted[w]);
        if (it == header.end())
          throw DoeError(fmt::format("{}:{}: no column '{}' in the header (columns: {})", src,
                                     lineno, wanted[w], fmt::join(header, ", ")));
        if (std::find(it + 1, header.end(), wanted[w]) != header.end())
          throw DoeError(fmt::format("{}:{}: column '{}' appears twice in the header", src, lineno,
                                     wanted[w]));
        col[w] = static_cast<std::size_t>(it - header.begin());
      }
      continue;
    }
    if (fields.size() != header.size())
      throw DoeError(fmt::format("{}:{}: {} fields, but the header (line {}) has {}", src, lineno,
                                 fields.size(), header_line, header.size()));
    for (std::size_t w = 0; w < wanted.size(); ++w) {
      const std::string& f = fields[col[w]];
      const std::string where =
          fmt::format("{}:{}: column {} '{}'", src, lineno, col[w] + 1, wanted[w]);
      if (f.empty()) throw DoeError(where + " is empty");
      double v = 0;
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
      if (ec != std::errc() || end != f.data() + f.size() || !std::isfinite(v))
        throw DoeError(fmt::format("{}: '{}' is not a finite number", where, printable(f)));
      // Sums of squares of the values must stay finite in double precision.
      if (std::fabs(v) > 1e150)
        throw DoeError(
            fmt::format("{}: {} is too large to analyse (|value| up to 1e150)", where, f));
      if (w < factors.size())
        d.x[w].push_back(v);
      else
        d.y.push_back(v);
    }
  }
  if (header_line == 0) throw DoeError(src + ": empty file (no header row)");
  if (d.y.empty()) throw DoeError(src + ": no data rows after the header");
  return d;
}

CodedDesign code_design(const DoeData& data) {
  const std::size_t n = data.y.size();
  if (n < 2)
    throw DoeError(fmt::format("{}: {} run; an analysis needs at least 2", data.source, n));
  if (data.x.size() != data.factors.size() || data.factors.empty() ||
      static_cast<int>(data.factors.size()) > k_max_factors)
    throw DoeError("code_design: inconsistent factor columns");
  CodedDesign d;
  d.y = data.y;
  for (std::size_t j = 0; j < data.factors.size(); ++j) {
    const auto& x = data.x[j];
    if (x.size() != n) throw DoeError("code_design: factor and response lengths differ");
    FactorCoding f;
    f.name = data.factors[j];
    f.letter = static_cast<char>('A' + j);
    f.low = *std::min_element(x.begin(), x.end());
    f.high = *std::max_element(x.begin(), x.end());
    if (!(f.high > f.low))
      throw DoeError(fmt::format("{}: factor {} ('{}') has the single value {} in all {} runs",
                                 data.source, f.letter, f.name, f.low, n));
    std::vector<double> z(n);
    constexpr double tol = 1e-9;
    for (std::size_t i = 0; i < n; ++i) {
      z[i] = f.code(x[i]);
      if (std::abs(z[i] + 1) < tol) {
        z[i] = -1;
        ++f.n_low;
      } else if (std::abs(z[i] - 1) < tol) {
        z[i] = 1;
        ++f.n_high;
      } else if (std::abs(z[i]) < tol) {
        z[i] = 0;
        ++f.n_centre;
      } else {
        ++f.n_other;
      }
    }
    d.factors.push_back(f);
    d.z.push_back(std::move(z));
  }
  return d;
}

double term_value(const CodedDesign& d, Term term, std::size_t i) {
  double v = 1;
  for (int j = 0; j < d.nfactors(); ++j)
    if (term & (Term{1} << j)) v *= d.z[j][i];
  return v;
}

}  // namespace pdem
