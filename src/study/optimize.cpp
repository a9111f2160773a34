// SPDX-License-Identifier: Apache-2.0
#include "study/optimize.hpp"

#include <fmt/format.h>
#include <nlopt.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "analysis/doe_stats.hpp"

namespace pdem {
namespace {

constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();

// The model's columns (constant, then terms) at coded settings z; with `grad`, d column / d z_j.
std::vector<double> model_row(const ModelFit& fit, const std::vector<double>& z) {
  std::vector<double> x;
  for (const auto& e : fit.estimates) {
    double v = 1;
    for (std::size_t j = 0; j < z.size(); ++j)
      if (e.term & (Term{1} << j)) v *= z[j];
    x.push_back(v);
  }
  return x;
}

double model_value(const ModelFit& fit, const std::vector<double>& z, double* grad,
                   const std::vector<int>& vars) {
  double y = 0;
  for (const auto& e : fit.estimates) {
    double v = e.coef;
    for (std::size_t j = 0; j < z.size(); ++j)
      if (e.term & (Term{1} << j)) v *= z[j];
    y += v;
  }
  if (grad)
    for (std::size_t q = 0; q < vars.size(); ++q) {
      const auto j = static_cast<std::size_t>(vars[q]);
      double g = 0;
      for (const auto& e : fit.estimates) {
        if (!(e.term & (Term{1} << j))) continue;
        double v = e.coef;
        for (std::size_t i = 0; i < z.size(); ++i)
          if (i != j && (e.term & (Term{1} << i))) v *= z[i];
        g += v;
      }
      grad[q] = g;
    }
  return y;
}

struct Problem {
  const std::vector<ResponseModel>* models;
  std::vector<int> vars;  // factors searched over (the others stay at 0)
  std::size_t k = 0;
  int evaluations = 0;
  std::vector<double> z(const double* x) const {
    std::vector<double> out(k, 0.0);
    for (std::size_t q = 0; q < vars.size(); ++q) out[static_cast<std::size_t>(vars[q])] = x[q];
    return out;
  }
};

struct Objective {
  Problem* p;
  std::size_t model;
};

struct Constraint {
  Problem* p;
  std::size_t model;
  Limit limit;
};

extern "C" double objective_fn(unsigned, const double* x, double* grad, void* data) {
  auto* o = static_cast<Objective*>(data);
  ++o->p->evaluations;
  return model_value((*o->p->models)[o->model].analysis.fit, o->p->z(x), grad, o->p->vars);
}

// NLopt constraints read g(x) <= 0: value - limit for an upper limit, limit - value for a lower.
extern "C" double constraint_fn(unsigned n, const double* x, double* grad, void* data) {
  auto* c = static_cast<Constraint*>(data);
  const double v =
      model_value((*c->p->models)[c->model].analysis.fit, c->p->z(x), grad, c->p->vars);
  if (grad && !c->limit.upper)
    for (unsigned q = 0; q < n; ++q) grad[q] = -grad[q];
  return c->limit.upper ? v - c->limit.value : c->limit.value - v;
}

}  // namespace

ResponseModel fit_response_model(const DoeData& data, const DoeOptions& options) {
  ResponseModel m;
  m.name = data.response;
  m.analysis = analyze_doe(data, options);
  const ModelFit& fit = m.analysis.fit;
  const CodedDesign& d = m.analysis.design;
  const std::size_t p = fit.estimates.size(), n = d.runs();
  Eigen::MatrixXd x(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(p));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < p; ++c)
      x(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) =
          term_value(d, fit.estimates[c].term, i);
  const Eigen::MatrixXd xtx = x.transpose() * x;
  const Eigen::MatrixXd inv =
      xtx.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(xtx.rows(), xtx.cols()));
  for (std::size_t r = 0; r < p; ++r)
    for (std::size_t c = 0; c < p; ++c)
      m.xtx_inv.push_back(inv(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)));
  m.sigma = k_nan;
  m.df = k_nan;
  m.sigma_from = "none";
  if (fit.df_error > 0 && std::isfinite(fit.s)) {
    m.sigma = fit.s;
    m.df = fit.df_error;
    m.sigma_from = "S";
  } else if (m.analysis.lenth && m.analysis.lenth->pse > 0) {
    m.sigma = m.analysis.lenth->pse * std::sqrt(static_cast<double>(n)) / 2;
    m.df = m.analysis.lenth->df;
    m.sigma_from = "Lenth PSE";
  }
  return m;
}

Prediction predict(const ResponseModel& m, const std::vector<double>& z, double alpha) {
  const ModelFit& fit = m.analysis.fit;
  const std::vector<double> x = model_row(fit, z);
  Prediction p{model_value(fit, z, nullptr, {}), k_nan, k_nan, k_nan};
  if (!std::isfinite(m.sigma)) return p;
  double q = 0;
  for (std::size_t r = 0; r < x.size(); ++r)
    for (std::size_t c = 0; c < x.size(); ++c) q += x[r] * m.xtx_inv[r * x.size() + c] * x[c];
  p.se = m.sigma * std::sqrt(std::max(0.0, q));
  const double t = t_quantile(1 - alpha / 2, m.df);
  p.lo = p.value - t * p.se;
  p.hi = p.value + t * p.se;
  return p;
}

Limit parse_limit(const std::string& text) {
  for (const char* op : {"<=", ">=", "<", ">"}) {
    const auto pos = text.find(op);
    if (pos == std::string::npos) continue;
    Limit l;
    l.response = text.substr(0, pos);
    while (!l.response.empty() && l.response.back() == ' ') l.response.pop_back();
    while (!l.response.empty() && l.response.front() == ' ') l.response.erase(0, 1);
    l.upper = op[0] == '<';
    const std::string v = text.substr(pos + std::char_traits<char>::length(op));
    char* end = nullptr;
    l.value = std::strtod(v.c_str(), &end);
    while (end && *end == ' ') ++end;
    if (l.response.empty() || v.empty() || !end || *end != '\0' || !std::isfinite(l.value))
      throw DoeError(
          fmt::format("limit '{}' must look like RESPONSE<=VALUE or RESPONSE>=VALUE", text));
    return l;
  }
  throw DoeError(fmt::format("limit '{}' must look like RESPONSE<=VALUE or RESPONSE>=VALUE", text));
}

Optimum optimize_models(const std::vector<ResponseModel>& models, std::size_t objective,
                        bool maximize, const std::vector<std::size_t>& limit_models,
                        const std::vector<Limit>& limits) {
  Optimum best;
  const std::size_t k = static_cast<std::size_t>(models.at(objective).analysis.design.nfactors());
  best.in_use.assign(k, false);
  std::vector<std::size_t> used{objective};
  used.insert(used.end(), limit_models.begin(), limit_models.end());
  for (std::size_t m : used)
    for (const auto& e : models.at(m).analysis.fit.estimates)
      for (std::size_t j = 0; j < k; ++j)
        if (e.term & (Term{1} << j)) best.in_use[j] = true;
  Problem prob;
  prob.models = &models;
  prob.k = k;
  for (std::size_t j = 0; j < k; ++j)
    if (best.in_use[j]) prob.vars.push_back(static_cast<int>(j));
  const auto n = static_cast<unsigned>(prob.vars.size());

  // Starts: every corner and the centre (or fixed pseudo-random points for many factors).
  std::vector<std::vector<double>> starts;
  if (n <= 10) {
    for (std::uint32_t c = 0; c < (1u << n); ++c) {
      std::vector<double> x(n);
      for (unsigned q = 0; q < n; ++q) x[q] = (c >> q) & 1 ? 1.0 : -1.0;
      starts.push_back(x);
    }
  } else {
    std::mt19937_64 rng(1);
    for (int s = 0; s < 256; ++s) {
      std::vector<double> x(n);
      for (auto& v : x) v = 2.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53 - 1.0;
      starts.push_back(x);
    }
  }
  starts.push_back(std::vector<double>(n, 0.0));

  Objective obj{&prob, objective};
  std::vector<Constraint> cons;
  for (std::size_t i = 0; i < limits.size(); ++i)
    cons.push_back({&prob, limit_models.at(i), limits[i]});
  auto violation = [&](const std::vector<double>& x) {
    double v = 0;
    for (auto& c : cons) {
      const double g = constraint_fn(n, x.data(), nullptr, &c);
      v = std::max(v, g / (1e-9 * (1 + std::abs(c.limit.value))));
    }
    return v;  // <= 1: feasible to 1e-9 of the limit's scale
  };
  bool have = false;
  double best_value = 0, best_violation = 0;
  std::vector<double> best_x(n, 0.0);
  auto consider = [&](std::vector<double> x) {
    for (auto& v : x) {
      v = std::clamp(v, -1.0, 1.0);
      if (std::abs(std::abs(v) - 1) < 1e-9) v = v < 0 ? -1.0 : 1.0;
      if (std::abs(v) < 1e-12) v = 0;
    }
    const double f = model_value(models[objective].analysis.fit, prob.z(x.data()), nullptr, {});
    const double viol = violation(x);
    const bool feas = viol <= 1, best_feas = best_violation <= 1;
    bool better;
    if (!have)
      better = true;
    else if (feas != best_feas)
      better = feas;
    else if (!feas)
      better = viol < best_violation;
    else
      better = maximize ? f > best_value + 1e-12 * (1 + std::abs(best_value))
                        : f < best_value - 1e-12 * (1 + std::abs(best_value));
    if (better) {
      have = true;
      best_value = f;
      best_violation = viol;
      best_x = x;
    }
  };
  for (const auto& s : starts) {
    consider(s);
    if (n == 0) break;
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, n);
    const std::vector<double> lb(n, -1.0), ub(n, 1.0);
    nlopt_set_lower_bounds(opt, lb.data());
    nlopt_set_upper_bounds(opt, ub.data());
    if (maximize)
      nlopt_set_max_objective(opt, objective_fn, &obj);
    else
      nlopt_set_min_objective(opt, objective_fn, &obj);
    for (auto& c : cons)
      nlopt_add_inequality_constraint(opt, constraint_fn, &c,
                                      1e-10 * (1 + std::abs(c.limit.value)));
    nlopt_set_xtol_abs1(opt, 1e-12);
    nlopt_set_ftol_rel(opt, 1e-14);
    nlopt_set_maxeval(opt, 1000);
    std::vector<double> x = s;
    double f = 0;
    const nlopt_result r = nlopt_optimize(opt, x.data(), &f);
    nlopt_destroy(opt);
    if (r > 0 || r == NLOPT_ROUNDOFF_LIMITED) consider(x);
  }
  best.starts = static_cast<int>(starts.size());
  best.evaluations = prob.evaluations;
  best.z = prob.z(best_x.data());
  best.objective = best_value;
  best.feasible = best_violation <= 1;
  best.violation = 0;
  for (auto& c : cons)
    best.violation = std::max(best.violation, constraint_fn(n, best_x.data(), nullptr, &c));
  return best;
}

DirectResult optimize_direct(int n, const DirectFunction& f, std::size_t constraints, bool maximize,
                             int max_evals) {
  struct State {
    const DirectFunction* f;
    std::map<std::vector<double>, std::vector<double>> cache;
    std::vector<double> get(unsigned dim, const double* x) {
      std::vector<double> z(x, x + dim);
      auto it = cache.find(z);
      if (it == cache.end()) it = cache.emplace(z, (*f)(z)).first;
      return it->second;
    }
  };
  struct Cons {
    State* s;
    std::size_t i;
  };
  State st{&f, {}};
  const auto un = static_cast<unsigned>(n);
  nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, un);
  const std::vector<double> lb(un, -1.0), ub(un, 1.0), step(un, 0.5);
  nlopt_set_lower_bounds(opt, lb.data());
  nlopt_set_upper_bounds(opt, ub.data());
  nlopt_set_initial_step(opt, step.data());
  auto fobj = [](unsigned dim, const double* x, double*, void* d) {
    return static_cast<State*>(d)->get(dim, x)[0];
  };
  auto fcon = [](unsigned dim, const double* x, double*, void* d) {
    auto* c = static_cast<Cons*>(d);
    return c->s->get(dim, x)[1 + c->i];
  };
  if (maximize)
    nlopt_set_max_objective(opt, fobj, &st);
  else
    nlopt_set_min_objective(opt, fobj, &st);
  std::vector<Cons> cons;
  for (std::size_t i = 0; i < constraints; ++i) cons.push_back({&st, i});
  for (auto& c : cons) nlopt_add_inequality_constraint(opt, fcon, &c, 0.0);
  nlopt_set_maxeval(opt, max_evals);
  nlopt_set_xtol_abs1(opt, 1e-3);
  std::vector<double> x(un, 0.0);
  double fx = 0;
  const nlopt_result r = nlopt_optimize(opt, x.data(), &fx);
  nlopt_destroy(opt);
  DirectResult out;
  out.stop = r == NLOPT_MAXEVAL_REACHED ? "evaluation budget reached"
             : r == NLOPT_XTOL_REACHED  ? "settings converged (1e-3 coded)"
             : r > 0                    ? "converged"
                                        : fmt::format("NLopt stopped ({})", static_cast<int>(r));
  out.evaluations = static_cast<int>(st.cache.size());
  bool have = false;  // the best feasible evaluation (or the least infeasible)
  double best_viol = 0;
  for (const auto& [z, v] : st.cache) {
    double viol = 0;
    for (std::size_t i = 0; i < constraints; ++i) viol = std::max(viol, v[1 + i]);
    const bool better =
        !have || (viol <= 0 && best_viol > 0) ||
        (viol <= 0 && best_viol <= 0 && (maximize ? v[0] > out.objective : v[0] < out.objective)) ||
        (viol > 0 && best_viol > 0 && viol < best_viol);
    if (better) {
      have = true;
      out.z = z;
      out.objective = v[0];
      best_viol = viol;
    }
  }
  out.feasible = have && best_viol <= 0;
  return out;
}

}  // namespace pdem
