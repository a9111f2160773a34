// SPDX-License-Identifier: Apache-2.0
// Designed-experiment analysis: two-level factorial models fitted by least squares, Minitab-style.
//
// Factors are lettered A, B, C, ... in the order given and coded -1/+1 from each column's low and
// high values (0 at centre points). A term is a set of factors (AC = the product of the coded A and
// C columns); its effect is twice its coefficient, the change from the low to the high level.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pdem {

// A mistake in the input or in the request (a missing column, an aliased term): the CLI exits 2.
class DoeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A model term as a set of factors: bit j is factor j (letter 'A' + j); 0 is the constant.
using Term = std::uint32_t;
inline constexpr int k_max_factors = 26;

int term_order(Term t);
std::string term_name(Term t);  // "Constant", "A", "AC", letters in factor order
// Minitab's order: by order, then by letters (A B C AB AC BC ABC).
bool term_less(Term a, Term b);
void sort_terms(std::vector<Term>& terms);
// "A C D AC AD", "A, C, A*C": letters name factors (either case); throws DoeError.
std::vector<Term> parse_terms(const std::string& text, int nfactors);

// The columns of a results table that an analysis uses.
struct DoeData {
  std::string source;                  // where the data came from, for messages
  std::string response;                // response column name
  std::vector<std::string> factors;    // factor column names (k), in letter order
  std::vector<std::vector<double>> x;  // factor values (k)(n), uncoded
  std::vector<double> y;               // response (n)
};

// Reads a CSV with a header row (blank lines and lines starting with '#' are skipped). Throws
// DoeError naming the file, line and column of the first bad value.
DoeData read_doe_csv(const std::filesystem::path& file, const std::string& response,
                     const std::vector<std::string>& factors);

// How one factor's values map to coded units: z = (x - centre) / half_range.
struct FactorCoding {
  std::string name;
  char letter = 'A';
  double low = -1, high = 1;
  int n_low = 0, n_high = 0, n_centre = 0, n_other = 0;  // runs at each kind of level
  double centre() const { return 0.5 * (low + high); }
  double half_range() const { return 0.5 * (high - low); }
  double code(double x) const { return (x - centre()) / half_range(); }
};

struct CodedDesign {
  std::vector<FactorCoding> factors;   // (k)
  std::vector<std::vector<double>> z;  // coded factor values (k)(n)
  std::vector<double> y;               // response (n)
  std::size_t runs() const { return y.size(); }
  int nfactors() const { return static_cast<int>(factors.size()); }
};

// Throws DoeError for a factor with a single value, or a data set without runs.
CodedDesign code_design(const DoeData& data);

// The model column of `term` at run i: the product of its factors' coded values (1 for the
// constant).
double term_value(const CodedDesign& d, Term term, std::size_t i);

// Coefficients table row; NaN where a value is undefined (no error df, the constant's effect).
struct TermEstimate {
  Term term = 0;
  double effect, coef, se_coef, t, p;
};

// One ANOVA line. kind: model, group (Linear, 2-Way Interactions, ...), term, error, lack_of_fit,
// pure_error, total. F and p test the adjusted SS against the residual mean square (lack of fit
// against pure error).
struct AnovaRow {
  std::string source, kind;
  int df = 0;
  double seq_ss, adj_ss, adj_ms, f, p;
};

struct ModelFit {
  std::vector<Term> terms;              // without the constant, in term order
  std::vector<TermEstimate> estimates;  // the constant, then `terms`
  std::size_t n = 0;                    // runs
  int df_model = 0, df_error = 0;       // df_error = n - 1 - df_model
  int design_points = 0;                // distinct settings of the factors in the model
  int df_lack_of_fit = 0, df_pure_error = 0;
  double sst = 0, sse = 0, ss_lack_of_fit = 0, ss_pure_error = 0;
  double s, press, r2, r2_adj, r2_pred;             // NaN where undefined (s without error df)
  std::vector<double> fitted, residuals, leverage;  // (n); leverage = hat-matrix diagonal
  std::vector<AnovaRow> anova;
};

// Least squares fit of the constant plus `terms` (sorted here). Throws DoeError naming the first
// term that is aliased with (a combination of) the ones before it.
ModelFit fit_model(const CodedDesign& d, std::vector<Term> terms);

// The full model the data can estimate: every term up to `max_order` (0: all factors), in term
// order, kept when its column is independent of the ones kept before it. Terms dropped for that go
// to `aliased` (when not null).
std::vector<Term> estimable_terms(const CodedDesign& d, int max_order, std::vector<Term>* aliased);

// Lenth's method for a model without error df.
struct LenthStats {
  int m = 0;                 // number of effects
  double s0 = 0;             // 1.5 median |effect|
  double pse = 0;            // pseudo standard error of an effect
  double df = 0;             // m / 3
  double t_crit = 0;         // t(1 - alpha/2, m/3)
  double me = 0;             // margin of error, t_crit * PSE
  double sme = 0;            // simultaneous margin of error, t(gamma, m/3) * PSE
  std::vector<double> t, p;  // (m) effect / PSE and its two-sided p from t with m/3 df
};
LenthStats lenth_stats(const std::vector<double>& effects, double alpha);

// Normal scores Phi^-1((i - 3/8)/(m + 1/4)) of the ranks (Blom, Minitab's NSCORES); ties share
// the score of their mean rank. The half-normal version scores |value| with Phi^-1((1 + P_i)/2).
std::vector<double> normal_scores(const std::vector<double>& values);
std::vector<double> half_normal_scores(const std::vector<double>& values);

struct EliminationStep {
  Term term = 0;
  double p = 0;      // its p-value when it was removed
  int df_error = 0;  // of the model it was removed from
};
struct Elimination {
  std::vector<Term> terms;  // the final model
  std::vector<EliminationStep> steps;
};
// Backward elimination: repeatedly drops the candidate term with the largest p-value while that
// p exceeds alpha. With `hierarchy`, a term is a candidate only while no higher-order term in the
// model contains it. Throws DoeError when a model on the way has no error df.
Elimination backward_eliminate(const CodedDesign& d, std::vector<Term> start, double alpha,
                               bool hierarchy);

// The fitted model in uncoded units: a sum of coef * (product of the raw factor values in term).
struct UncodedTerm {
  Term term = 0;
  double coef = 0;
};
std::vector<UncodedTerm> uncoded_equation(const CodedDesign& d, const ModelFit& fit);
double predict_coded(const ModelFit& fit, const std::vector<double>& z);  // z: (k) coded
double predict_uncoded(const std::vector<UncodedTerm>& eq, const std::vector<double>& x);  // raw

// Montgomery's single-df curvature test: factorial points (all factors at +-1) against centre
// points (all at 0), tested against pure error from all replicated points.
struct Curvature {
  int n_factorial = 0, n_centre = 0, df_pure_error = 0;
  double mean_factorial = 0, mean_centre = 0, ss = 0, ms_pure_error, f, p;
};
std::optional<Curvature> curvature_test(const CodedDesign& d);

// Data for the report's charts.
struct EffectPoint {
  Term term = 0;
  double effect = 0;
  double value = 0;  // the plotted value: standardised effect (t) or, for Lenth, the effect
  double score = 0;  // normal or half-normal score
  bool significant = false;
};
struct LevelMean {
  double level = 0, coded = 0, mean = 0;
  int n = 0;
};
struct MainEffectMeans {
  int factor = 0;
  std::vector<LevelMean> levels;  // every distinct value, ascending (centre points included)
};
struct InteractionMeans {
  int a = 0, b = 0;   // factors, a < b
  double mean[2][2];  // [a high][b high], NaN when a cell has no run
  int n[2][2];        // runs with both factors at +-1
};
struct CubeCorner {
  std::vector<int> signs;  // (cube factors) -1/+1
  double mean = 0;         // data mean (NaN without runs)
  int n = 0;
  double fitted = 0;  // the model at the corner, the other factors at 0
};
struct Charts {
  bool lenth = false;  // effects judged by Lenth's PSE (no error df)
  double alpha = 0.05;
  double t_crit = 0;                     // reference line of the Pareto chart (standardised units)
  double df = 0;                         // of t_crit: error df, or m/3
  std::vector<EffectPoint> pareto;       // |standardised effect|, largest first
  std::vector<EffectPoint> normal;       // by value, with normal scores
  std::vector<EffectPoint> half_normal;  // by |value|, with half-normal scores
  double grand_mean = 0;
  std::vector<MainEffectMeans> main_effects;
  std::vector<InteractionMeans> interactions;
  std::vector<int> cube_factors;  // up to 3
  std::vector<CubeCorner> cube;   // 2^(cube factors), first factor fastest
};

struct DoeOptions {
  std::string terms;      // empty: the full estimable model
  int max_order = 0;      // for the full model; 0: no limit
  bool reduce = false;    // backward elimination
  double alpha = 0.05;    // for elimination, significance flags and reference lines
  bool hierarchy = true;  // keep the model hierarchical while reducing
  std::string cube;       // cube-plot factors as letters ("ABC"); empty: the first three
};

struct DoeAnalysis {
  std::string source, response;
  DoeOptions options;
  CodedDesign design;
  std::vector<Term> start_terms;  // the model before elimination
  std::vector<Term> aliased;      // left out of the full model as inestimable
  std::vector<EliminationStep> removed;
  ModelFit fit;
  std::optional<LenthStats> lenth;  // when the model has no error df
  std::vector<UncodedTerm> equation;
  std::optional<Curvature> curvature;
  Charts charts;
  std::vector<std::string> warnings;
};

DoeAnalysis analyze_doe(const DoeData& data, const DoeOptions& options);
// Called by analyze_doe; cube: the cube plot's factors (indices).
Charts make_charts(const DoeAnalysis& a, const std::vector<int>& cube);

}  // namespace pdem
