// SPDX-License-Identifier: Apache-2.0
// Experimental designs: two-level full factorials 2^k, fractions 2^(k-p) from generators with their
// alias structure, general full factorials, centre points, replicates and a randomised run order.
//
// Factors are lettered A, B, C, ... in order. Standard (Yates) order: the first factor changes
// fastest (run 1 = all low, run 2 = A high, ...); in a fraction the generated factors follow from
// the base factors' signs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analysis/doe.hpp"

namespace pdem {

struct DesignSpec {
  std::vector<int> levels;              // number of levels of each factor (2: two-level)
  std::vector<std::string> generators;  // e.g. "E = ABCD", "D = -ABC" (a fraction); none: full
  bool general = false;                 // general full factorial (any factor may have > 2 levels)
  int centre_points = 0;                // two-level designs: runs with every factor at its centre
  int replicates = 1;                   // the factorial part repeated this many times
  bool randomize = true;
  std::uint64_t seed = 1;
};

// A generated factor: its column is sign * the product of the base factors in `word`.
struct Generator {
  int factor = 0;
  Term word = 0;
  int sign = 1;
};

// A word of the defining relation, I = sign * word.
struct SignedWord {
  Term word = 0;
  int sign = 1;
};

struct DesignRun {
  int std_order = 0;  // 1-based
  int run_order = 0;  // 1-based, randomised when asked
  int replicate = 1;  // 1-based; 0 for centre points
  bool centre = false;
  // Two-level designs: coded -1/+1 (0 at centre points); general designs: the level index 0..n-1.
  std::vector<double> coded;
};

struct Design {
  std::string type;  // "full", "fractional" or "general"
  int k = 0, p = 0;  // factors; generated factors (2^(k-p) corner runs)
  std::vector<int> levels;
  std::vector<Generator> generators;
  std::vector<SignedWord> defining_relation;  // the 2^p - 1 words other than I, in term order
  int resolution = 0;                         // shortest word; 0 for a full factorial
  int corner_runs = 0;                        // runs in one replicate of the factorial part
  int replicates = 1, centre_points = 0;
  std::uint64_t seed = 0;
  bool randomized = false;
  std::vector<DesignRun> runs;  // in standard order
  std::string summary() const;  // "2^(5-1) fractional factorial, resolution V, 16 runs"
};

// Throws DoeError for a generator that names an unknown factor, a generated factor on a right-hand
// side, a word that confounds main effects, too many factors, or levels a design cannot take.
Design make_design(const DesignSpec& spec);

// One alias chain: the effects that share a column, each with the sign of its alias relation to
// the first (the chain's lowest term in Minitab's order). The chain of the constant is the
// defining relation (I + ABCDE).
struct AliasChain {
  std::vector<SignedWord> terms;
};
// Every chain of a two-level design (for a full factorial each chain is one term), in the order
// of their first terms; terms of an order above max_order (0: no limit) are left out of a chain,
// and chains left empty are dropped.
std::vector<AliasChain> alias_structure(const Design& d, int max_order = 0);
std::string alias_text(const std::vector<AliasChain>& chains);  // "I + ABCDE\nA + BCDE\n..."

// A permutation of 0..n-1 drawn from `seed`, the same on every platform (Fisher-Yates on
// std::mt19937_64 with rejection sampling, no std:: distribution).
std::vector<int> permutation(std::size_t n, std::uint64_t seed);

}  // namespace pdem
