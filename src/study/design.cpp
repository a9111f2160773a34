// SPDX-License-Identifier: Apache-2.0
#include "study/design.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <random>

namespace pdem {
namespace {

constexpr std::size_t k_max_runs = 1u << 16;

std::string roman(int n) {
  static const char* const r[] = {"", "I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X"};
  return n >= 0 && n <= 10 ? r[n] : std::to_string(n);
}

int letter_index(char c, int k, const std::string& text) {
  const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (u < 'A' || u > 'Z')
    throw DoeError(fmt::format("generator '{}': '{}' is not a factor letter", text, c));
  const int j = u - 'A';
  if (j >= k)
    throw DoeError(fmt::format("generator '{}': there is no factor {} ({} factors, A to {})", text,
                               u, k, static_cast<char>('A' + k - 1)));
  return j;
}

// "E = ABCD", "E=-A*B*C*D", "D = +ABC".
Generator parse_generator(const std::string& text, int k) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw DoeError(fmt::format("generator '{}' must look like \"E = ABCD\"", text));
  Generator g;
  int lhs = -1;
  for (char c : text.substr(0, eq)) {
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    if (lhs >= 0)
      throw DoeError(fmt::format("generator '{}': the left side is one factor letter", text));
    lhs = letter_index(c, k, text);
  }
  if (lhs < 0) throw DoeError(fmt::format("generator '{}' names no generated factor", text));
  g.factor = lhs;
  bool sign_seen = false, letter_seen = false;
  for (char c : text.substr(eq + 1)) {
    if (std::isspace(static_cast<unsigned char>(c)) || c == '*') continue;
    if ((c == '-' || c == '+') && !sign_seen && !letter_seen) {
      sign_seen = true;
      if (c == '-') g.sign = -1;
      continue;
    }
    const int j = letter_index(c, k, text);
    if (g.word & (Term{1} << j))
      throw DoeError(
          fmt::format("generator '{}': factor {} appears twice", text, static_cast<char>('A' + j)));
    if (j == lhs)
      throw DoeError(fmt::format("generator '{}': a factor cannot generate itself", text));
    g.word |= Term{1} << j;
    letter_seen = true;
  }
  if (g.word == 0) throw DoeError(fmt::format("generator '{}' has an empty right side", text));
  return g;
}

std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = std::mt19937_64::max() - std::mt19937_64::max() % n;
  std::uint64_t x;
  do x = rng();
  while (x >= limit);
  return x % n;
}

}  // namespace

std::vector<int> permutation(std::size_t n, std::uint64_t seed) {
  std::vector<int> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<int>(i);
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(p[i - 1], p[uniform_below(rng, i)]);
  return p;
}

Design make_design(const DesignSpec& spec) {
  Design d;
  d.k = static_cast<int>(spec.levels.size());
  d.levels = spec.levels;
  d.replicates = spec.replicates;
  d.centre_points = spec.centre_points;
  d.seed = spec.seed;
  d.randomized = spec.randomize;
  if (d.k < 1) throw DoeError("a design needs at least one factor");
  if (d.k > k_max_factors)
    throw DoeError(fmt::format("{} factors: at most {} (A to Z)", d.k, k_max_factors));
  if (spec.replicates < 1) throw DoeError("replicates must be at least 1");
  if (spec.centre_points < 0) throw DoeError("centre_points cannot be negative");
  for (int j = 0; j < d.k; ++j) {
    const int n = spec.levels[static_cast<std::size_t>(j)];
    if (n < 2)
      throw DoeError(fmt::format("factor {} has {} level(s): a factor needs two or more",
                                 static_cast<char>('A' + j), n));
    if (n != 2 && !spec.general)
      throw DoeError(
          fmt::format("factor {} has {} levels: two-level designs take two (use a general design)",
                      static_cast<char>('A' + j), n));
  }
  if (spec.general && !spec.generators.empty())
    throw DoeError("generators make a two-level fraction; a general design has none");
  if (spec.general && spec.centre_points > 0)
    throw DoeError("centre points belong to two-level designs, not general ones");

  Term generated = 0;
  for (const auto& text : spec.generators) {
    Generator g = parse_generator(text, d.k);
    if (generated & (Term{1} << g.factor))
      throw DoeError(
          fmt::format("factor {} is generated twice", static_cast<char>('A' + g.factor)));
    generated |= Term{1} << g.factor;
    d.generators.push_back(g);
  }
  for (const auto& g : d.generators)
    if (g.word & generated)
      throw DoeError(fmt::format(
          "generator {} = {}: the right side names a generated factor (use base factors only)",
          static_cast<char>('A' + g.factor), term_name(g.word)));
  d.p = static_cast<int>(d.generators.size());
  d.type = spec.general ? "general" : (d.p > 0 ? "fractional" : "full");

  // The defining relation: every product of the generators' words I = sign * (word + factor).
  for (std::uint32_t mask = 1; mask < (1u << d.p); ++mask) {
    SignedWord w{0, 1};
    for (int i = 0; i < d.p; ++i)
      if (mask & (1u << i)) {
        const auto& g = d.generators[static_cast<std::size_t>(i)];
        w.word ^= g.word | (Term{1} << g.factor);
        w.sign *= g.sign;
      }
    d.defining_relation.push_back(w);
  }
  std::sort(d.defining_relation.begin(), d.defining_relation.end(),
            [](const SignedWord& a, const SignedWord& b) { return term_less(a.word, b.word); });
  if (d.p > 0) {
    d.resolution = term_order(d.defining_relation.front().word);
    for (const auto& w : d.defining_relation)
      d.resolution = std::min(d.resolution, term_order(w.word));
    if (d.resolution < 3)
      throw DoeError(
          fmt::format("the generators alias main effects with each other (I = {}{}): "
                      "the design would have resolution {}",
                      d.defining_relation.front().sign < 0 ? "-" : "",
                      term_name(d.defining_relation.front().word), roman(d.resolution)));
  }

  std::size_t corner = 1;
  if (spec.general) {
    for (int n : d.levels) {
      corner *= static_cast<std::size_t>(n);
      if (corner > k_max_runs) break;
    }
  } else {
    corner = d.k - d.p < 31 ? std::size_t{1} << (d.k - d.p) : k_max_runs + 1;
  }
  const std::size_t total = corner * static_cast<std::size_t>(spec.replicates) +
                            static_cast<std::size_t>(spec.centre_points);
  if (corner > k_max_runs || total > k_max_runs)
    throw DoeError(fmt::format("the design has more than {} runs", k_max_runs));
  d.corner_runs = static_cast<int>(corner);

  std::vector<int> base;  // base factors, in letter order
  for (int j = 0; j < d.k; ++j)
    if (!(generated & (Term{1} << j))) base.push_back(j);
  for (int rep = 1; rep <= spec.replicates; ++rep)
    for (std::size_t i = 0; i < corner; ++i) {
      DesignRun r;
      r.replicate = rep;
      r.coded.assign(static_cast<std::size_t>(d.k), 0.0);
      if (spec.general) {
        std::size_t rest = i;  // mixed radix, the first factor fastest
        for (int j = 0; j < d.k; ++j) {
          const auto n = static_cast<std::size_t>(d.levels[static_cast<std::size_t>(j)]);
          r.coded[static_cast<std::size_t>(j)] = static_cast<double>(rest % n);
          rest /= n;
        }
      } else {
        for (std::size_t b = 0; b < base.size(); ++b)
          r.coded[static_cast<std::size_t>(base[b])] = (i >> b) & 1 ? 1.0 : -1.0;
        for (const auto& g : d.generators) {
          double v = g.sign;
          for (int j = 0; j < d.k; ++j)
            if (g.word & (Term{1} << j)) v *= r.coded[static_cast<std::size_t>(j)];
          r.coded[static_cast<std::size_t>(g.factor)] = v;
        }
      }
      d.runs.push_back(std::move(r));
    }
  for (int c = 0; c < spec.centre_points; ++c) {
    DesignRun r;
    r.replicate = 0;
    r.centre = true;
    r.coded.assign(static_cast<std::size_t>(d.k), 0.0);
    d.runs.push_back(std::move(r));
  }
  for (std::size_t i = 0; i < d.runs.size(); ++i) {
    d.runs[i].std_order = static_cast<int>(i) + 1;
    d.runs[i].run_order = static_cast<int>(i) + 1;
  }
  if (spec.randomize) {
    const std::vector<int> order = permutation(d.runs.size(), spec.seed);
    for (std::size_t r = 0; r < order.size(); ++r)
      d.runs[static_cast<std::size_t>(order[r])].run_order = static_cast<int>(r) + 1;
  }
  return d;
}

std::string Design::summary() const {
  std::string s;
  if (type == "general") {
    for (std::size_t j = 0; j < levels.size(); ++j)
      s += fmt::format("{}{}", j ? " x " : "", levels[j]);
    s += " general full factorial";
  } else if (type == "fractional") {
    s = fmt::format("2^({}-{}) fractional factorial (1/{} fraction), resolution {}", k, p, 1 << p,
                    roman(resolution));
  } else {
    s = fmt::format("2^{} full factorial", k);
  }
  if (replicates > 1) s += fmt::format(", {} replicates", replicates);
  if (centre_points > 0)
    s += fmt::format(", {} centre point{}", centre_points, centre_points > 1 ? "s" : "");
  s += fmt::format(", {} runs", runs.size());
  s += randomized ? fmt::format(" (randomised, seed {})", seed) : " (standard order)";
  return s;
}

std::vector<AliasChain> alias_structure(const Design& d, int max_order) {
  std::vector<AliasChain> chains;
  if (d.type == "general") return chains;
  Term generated = 0;
  for (const auto& g : d.generators) generated |= Term{1} << g.factor;
  std::vector<int> base;
  for (int j = 0; j < d.k; ++j)
    if (!(generated & (Term{1} << j))) base.push_back(j);
  std::vector<SignedWord> group{{0, 1}};
  group.insert(group.end(), d.defining_relation.begin(), d.defining_relation.end());
  for (std::uint32_t i = 0; i < (1u << base.size()); ++i) {
    Term b = 0;
    for (std::size_t q = 0; q < base.size(); ++q)
      if (i & (1u << q)) b |= Term{1} << base[q];
    if (b == 0 && d.p == 0) continue;  // a full factorial has no defining relation
    std::vector<SignedWord> members;
    for (const auto& w : group) members.push_back({b ^ w.word, w.sign});
    std::sort(members.begin(), members.end(),
              [](const SignedWord& x, const SignedWord& y) { return term_less(x.word, y.word); });
    const int s0 = members.front().sign;
    AliasChain c;
    for (auto& m : members) {
      if (max_order > 0 && term_order(m.word) > max_order) continue;
      c.terms.push_back({m.word, m.sign * s0});
    }
    if (!c.terms.empty()) chains.push_back(std::move(c));
  }
  std::sort(chains.begin(), chains.end(), [](const AliasChain& x, const AliasChain& y) {
    return term_less(x.terms.front().word, y.terms.front().word);
  });
  return chains;
}

std::string alias_text(const std::vector<AliasChain>& chains) {
  std::string s;
  for (const auto& c : chains) {
    for (std::size_t i = 0; i < c.terms.size(); ++i) {
      const auto& t = c.terms[i];
      const std::string name = t.word == 0 ? "I" : term_name(t.word);
      s += i == 0 ? name : fmt::format(" {} {}", t.sign < 0 ? '-' : '+', name);
    }
    s += "\n";
  }
  return s;
}

}  // namespace pdem
