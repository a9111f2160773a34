// SPDX-License-Identifier: Apache-2.0
#include "analysis/screen_kpis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>

#include "analysis/car_bed.hpp"
#include "analysis/steady_state.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"
#include "machines/screen_info.hpp"

namespace pdem {
namespace {

enum Category { k_fines, k_product, k_coarse, k_categories };

// Mass (kg) per stream, size class and time bin.
struct Flows {
  std::vector<std::string> streams;  // sink names
  std::vector<std::string> kinds;    // their kinds
  std::vector<double> class_d;       // (nclass) diameter, mm
  std::vector<int> class_cat;        // (nclass) category
  std::vector<char> hearth;          // (nclass) 1 for a pallet car's hearth layer: not screened
  std::size_t nbin = 0;
  double bin = 0.5;                                  // s
  std::vector<std::vector<std::vector<double>>> kg;  // [stream][class][bin]
};

// Sum of kg over the streams of one kind (or one sink), classes of one category (or all: -1),
// bins [b0, b1).
double sum(const Flows& f, const std::string& who, int cat, std::size_t b0, std::size_t b1) {
  double s = 0.0;
  for (std::size_t k = 0; k < f.streams.size(); ++k) {
    if (f.kinds[k] != who && f.streams[k] != who) continue;
    for (std::size_t c = 0; c < f.class_d.size(); ++c) {
      if (cat >= 0 && f.class_cat[c] != cat) continue;
      for (std::size_t b = b0; b < b1; ++b) s += f.kg[k][c][b];
    }
  }
  return s;
}

// The screening indices as Barbabela e Silva (2017) defines them, over bins [b0, b1), per screen
// (t/h and fractions).
std::map<std::string, double> indices(const Flows& f, std::size_t b0, std::size_t b1, double scale,
                                      double feed_tph, const std::array<double, 3>& feed_frac) {
  const double hours = static_cast<double>(b1 - b0) * f.bin / 3600.0;
  auto tph = [&](const std::string& who, int cat) {
    return sum(f, who, cat, b0, b1) * 1e-3 / hours * scale;
  };
  auto ratio = [](double a, double b) {
    return b > 0.0 ? a / b : std::numeric_limits<double>::quiet_NaN();
  };
  std::map<std::string, double> k;
  const double under = tph("undersize", -1), on = tph("onsize", -1), over = tph("oversize", -1);
  const double fines_fed = feed_tph * feed_frac[k_fines];
  const double product_fed = feed_tph * feed_frac[k_product];
  k["feed_tph"] = feed_tph;
  k["undersize_tph"] = under;
  k["onsize_tph"] = on;
  k["oversize_tph"] = over;
  k["spill_tph"] = tph("spill", -1);
  k["outflow_tph"] = under + on + over + k["spill_tph"];
  k["loss_to_undersize_tph"] = tph("undersize", k_product);
  k["loss_to_oversize_tph"] = tph("oversize", k_product);
  k["total_loss_tph"] = k["loss_to_undersize_tph"] + k["loss_to_oversize_tph"];
  k["product_share_in_undersize"] = ratio(k["loss_to_undersize_tph"], under);
  k["product_share_in_oversize"] = ratio(k["loss_to_oversize_tph"], over);
  k["return_rate"] = ratio(under + over, feed_tph);
  k["undersize_return_rate"] = ratio(under, feed_tph);
  k["oversize_return_rate"] = ratio(over, feed_tph);
  k["onsize_contamination_tph"] = tph("onsize", k_fines);
  k["onsize_contamination_share"] = ratio(k["onsize_contamination_tph"], on);
  k["fines_removal_efficiency"] = ratio(tph("undersize", k_fines), fines_fed);
  k["product_screening_efficiency"] = ratio(tph("onsize", k_product), product_fed);
  k["global_screening_efficiency"] =
      k["fines_removal_efficiency"] * k["product_screening_efficiency"];
  for (std::size_t s = 0; s < f.streams.size(); ++s)
    if (f.kinds[s] == "onsize") k[f.streams[s] + "_tph"] = tph(f.streams[s], -1);
  return k;
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nullptr;
}

// A double-deck screen's indices deck by deck, from collected.csv's `through_upper` (what fell
// through the upper deck's gaps) over the window [t0, t1), per screen. The upper deck: what it
// passes onto the lower deck and what rides over its end, and its cut. The lower deck: fed what
// passed the upper deck and, under a partial upper deck, what rode over its end too; its
// undersize is the screen's, its product what of the car's load it fed.
nlohmann::json deck_indices(const std::filesystem::path& dir, const Flows& f, bool partial,
                            double t0, double t1, double scale) {
  const CsvTable c(dir / "collected.csv");
  if (!c.has("through_upper")) return nullptr;
  const std::size_t ct = c.column("t"), cs = c.column("sink"), cc = c.column("class"),
                    cm = c.column("mass_kg"), cu = c.column("through_upper");
  std::map<std::string, std::string> kind;
  for (std::size_t k = 0; k < f.streams.size(); ++k) kind[f.streams[k]] = f.kinds[k];
  // kg by [passed the upper deck][stream kind][class].
  const std::size_t nc = f.class_d.size();
  std::map<std::string, std::vector<double>> kg[2];
  for (std::size_t r = 0; r < c.rows(); ++r) {
    const double t = c.number(r, ct);
    const double cls = c.number(r, cc);
    if (t < t0 || t >= t1 || cls < 0 || static_cast<std::size_t>(cls) >= nc ||
        f.hearth[static_cast<std::size_t>(cls)])
      continue;
    const auto it = kind.find(c.text(r, cs));
    if (it == kind.end() || it->second == "spill") continue;
    auto& v = kg[c.number(r, cu) != 0.0 ? 1 : 0][it->second];
    v.resize(nc, 0.0);
    v[static_cast<std::size_t>(cls)] += c.number(r, cm);
  }
  const double per_kg = 1e-3 / ((t1 - t0) / 3600.0) * scale;  // kg in the window -> t/h
  // t/h of the pellets that passed the upper deck (1), did not (0) or either (-1), of a stream
  // kind (or all: ""), of a size category (or all: -1).
  auto tph = [&](int passed, const std::string& k, int cat) {
    double s = 0.0;
    for (int q = 0; q < 2; ++q) {
      if (passed >= 0 && q != passed) continue;
      for (const auto& [kk, v] : kg[q]) {
        if (!k.empty() && kk != k) continue;
        for (std::size_t cl = 0; cl < v.size(); ++cl)
          if (cat < 0 || f.class_cat[cl] == cat) s += v[cl];
      }
    }
    return s * per_kg;
  };
  auto ratio = [](double a, double b) {
    return finite_or_null(b > 0.0 ? a / b : std::numeric_limits<double>::quiet_NaN());
  };
  nlohmann::json upper, lower;
  const double passed = tph(1, "", -1), over = tph(0, "", -1);
  upper["feed_tph"] = passed + over;
  upper["passed_tph"] = passed;
  upper["over_end_tph"] = over;
  upper["passed_share"] = ratio(passed, passed + over);
  const std::pair<int, const char*> cats[] = {
      {k_fines, "fines"}, {k_product, "product"}, {k_coarse, "coarse"}};
  for (const auto& [cat, name] : cats)
    upper[std::string(name) + "_passed_share"] = ratio(tph(1, "", cat), tph(-1, "", cat));
  {  // Its partition: per class the share that passed, and the size half of them pass.
    std::vector<double> d, curve;
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t cl = 0; cl < nc; ++cl) {
      double a = 0.0, b = 0.0;
      for (const auto& [k, v] : kg[1])
        if (cl < v.size()) a += v[cl];
      for (const auto& [k, v] : kg[0])
        if (cl < v.size()) b += v[cl];
      if (a + b <= 0.0) continue;
      d.push_back(f.class_d[cl]);
      curve.push_back(a / (a + b));
      rows.push_back({{"class", cl}, {"diameter_mm", f.class_d[cl]}, {"passed", a / (a + b)}});
    }
    upper["partition"] = rows;
    upper["d50_mm"] = finite_or_null(cut_size(d, curve, 0.5));
  }
  // The lower deck.
  const int fed = partial ? -1 : 1;  // which pellets reach it
  const double lfeed = tph(fed, "", -1), lunder = tph(fed, "undersize", -1),
               lprod = tph(fed, "onsize", -1);
  lower["feed_tph"] = lfeed;
  lower["undersize_tph"] = lunder;
  lower["onsize_tph"] = lprod;
  lower["return_rate"] = ratio(lunder, lfeed);
  const double fre = lfeed > 0.0 ? tph(fed, "undersize", k_fines) / tph(fed, "", k_fines) : 0.0;
  const double pse = lfeed > 0.0 ? tph(fed, "onsize", k_product) / tph(fed, "", k_product) : 0.0;
  lower["fines_removal_efficiency"] = finite_or_null(fre);
  lower["product_screening_efficiency"] = finite_or_null(pse);
  lower["global_screening_efficiency"] = finite_or_null(fre * pse);
  lower["onsize_contamination_share"] = ratio(tph(fed, "onsize", k_fines), lprod);
  lower["loss_to_undersize_tph"] = tph(fed, "undersize", k_product);
  return {{"window", {{"start_s", t0}, {"end_s", t1}}},
          {"upper", upper},
          {"lower", lower},
          {"note",
           "per screen, over the steady window; from collected.csv's through_upper (a pellet "
           "seen between two upper rolls below their axes)"}};
}

}  // namespace

double cut_size(const std::vector<double>& d, const std::vector<double>& curve, double level) {
  for (std::size_t k = 0; k + 1 < d.size(); ++k) {
    const double a = curve[k], b = curve[k + 1];
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    if ((a - level) * (b - level) <= 0.0 && a != b) {
      const double t = (level - a) / (b - a);
      return std::exp(std::log(d[k]) + t * (std::log(d[k + 1]) - std::log(d[k])));
    }
    if (a == level) return d[k];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json stream_size_distribution(const std::vector<double>& d,
                                        const std::vector<double>& lower,
                                        const std::vector<double>& upper,
                                        const std::vector<double>& kg) {
  std::vector<std::size_t> order(d.size());
  for (std::size_t c = 0; c < d.size(); ++c) order[c] = c;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return d[a] < d[b]; });
  double total = 0.0;
  for (const double m : kg) total += m;
  nlohmann::json j;
  j["mass_kg"] = total;
  nlohmann::json rows = nlohmann::json::array();
  // The cumulative passing curve: 0 below the finest class, each class's mass added across its
  // bounds (linear in log d, as the classes were cut), flat between classes.
  std::vector<std::pair<double, double>> curve;  // (size mm, passing fraction)
  double below = 0.0;
  for (const std::size_t c : order) {
    const double frac = total > 0.0 ? kg[c] / total : 0.0;
    curve.emplace_back(lower[c], below);
    below += frac;
    curve.emplace_back(upper[c], below);
    rows.push_back({{"class", c},
                    {"diameter_mm", d[c]},
                    {"lower_mm", lower[c]},
                    {"upper_mm", upper[c]},
                    {"mass_fraction", frac},
                    {"passing_upper_pct", 100.0 * below}});
  }
  j["classes"] = rows;
  auto passing = [&](double x) {  // at size x (mm)
    if (curve.empty() || x <= curve.front().first) return 0.0;
    for (std::size_t k = 1; k < curve.size(); ++k)
      if (x <= curve[k].first) {
        const auto [x0, p0] = curve[k - 1];
        const auto [x1, p1] = curve[k];
        if (!(x1 > x0)) return p1;
        return p0 + (p1 - p0) * std::log(x / x0) / std::log(x1 / x0);
      }
    return curve.back().second;
  };
  auto size_at = [&](double p) {  // the size at which the curve reaches p
    for (std::size_t k = 1; k < curve.size(); ++k)
      if (curve[k].second >= p && curve[k].second > curve[k - 1].second) {
        const auto [x0, p0] = curve[k - 1];
        const auto [x1, p1] = curve[k];
        return std::exp(std::log(x0) + (p - p0) / (p1 - p0) * std::log(x1 / x0));
      }
    return std::numeric_limits<double>::quiet_NaN();
  };
  if (total > 0.0) {
    j["d10_mm"] = size_at(0.1);
    j["d50_mm"] = size_at(0.5);
    j["d90_mm"] = size_at(0.9);
    // The ranges a pelletizing plant and its reduction reactors ask for.
    j["share_8_16mm"] = passing(16.0) - passing(8.0);
    j["share_9_5_12_5mm"] = passing(12.5) - passing(9.5);
  } else {
    for (const char* k : {"d10_mm", "d50_mm", "d90_mm", "share_8_16mm", "share_9_5_12_5mm"})
      j[k] = nullptr;
  }
  return j;
}

nlohmann::json plant_comparison(const nlohmann::json& plant, const nlohmann::json& kpis) {
  const double inf = std::numeric_limits<double>::infinity();
  auto number = [](const nlohmann::json& o, const char* key) {
    return o.contains(key) && o[key].is_number() ? o[key].get<double>()
                                                 : std::numeric_limits<double>::quiet_NaN();
  };
  nlohmann::json figs = nlohmann::json::array();
  for (const auto& pf : plant.value("figures", nlohmann::json::array())) {
    const std::string key = pf.value("key", std::string());
    // An index of the "screen" block, or <stream>_<figure> of "size_distributions".
    double sim = std::numeric_limits<double>::quiet_NaN(), ci = 0.0;
    bool has_ci = false;
    if (kpis["screen"].contains(key)) {
      sim = number(kpis["screen"], key.c_str());
      ci = number(kpis["screen_ci95"], key.c_str());
      has_ci = std::isfinite(ci);
    } else {
      for (const char* fig : k_stream_size_figures) {
        const std::string suffix = std::string("_") + fig;
        if (key.size() <= suffix.size() || !key.ends_with(suffix)) continue;
        const std::string stream = key.substr(0, key.size() - suffix.size());
        if (kpis.contains("size_distributions") && kpis["size_distributions"].contains(stream))
          sim = number(kpis["size_distributions"][stream], fig);
      }
    }
    const double value = number(pf, "value");
    double low = number(pf, "low"), high = number(pf, "high");
    if (!std::isfinite(low) && !std::isfinite(high)) {
      low = high = value;  // a figure without a band
    } else {
      if (!std::isfinite(low)) low = -inf;
      if (!std::isfinite(high)) high = inf;
    }
    const double h = has_ci ? ci : 0.0;
    std::string verdict = "undefined";
    if (std::isfinite(sim)) verdict = sim < low ? "below" : sim > high ? "above" : "within";
    figs.push_back({{"key", key},
                    {"plant_value", pf["value"]},
                    {"plant_low", pf["low"]},
                    {"plant_high", pf["high"]},
                    {"note", pf.value("note", std::string())},
                    {"simulated", finite_or_null(sim)},
                    {"simulated_ci95", has_ci ? nlohmann::json(ci) : nlohmann::json(nullptr)},
                    {"verdict", verdict},
                    {"interval_reaches_plant",
                     std::isfinite(sim) ? nlohmann::json(sim + h >= low && sim - h <= high)
                                        : nlohmann::json(nullptr)}});
  }
  return {{"source", plant.value("source", std::string())}, {"figures", figs}};
}

nlohmann::json screen_kpis(const std::filesystem::path& dir, std::string* warning) {
  nlohmann::json run;
  {
    std::ifstream in(dir / "run.json");
    if (!in) throw std::runtime_error((dir / "run.json").string() + ": cannot open");
    in >> run;
  }
  if (!run.contains("screen"))
    throw std::runtime_error((dir / "run.json").string() + ": not a roller-screen run");
  // A folder still "running" is a run that goes on or was killed: its tables hold the bins it
  // finished (they and run.json are rewritten together at each bin).
  const std::string status = run.value("status", std::string("?"));
  if (status == "failed")
    throw std::runtime_error((dir / "run.json").string() + ": the run failed (" +
                             run.value("error", std::string("no reason recorded")) + ")");
  if (status != "complete" && warning)
    *warning = fmt::format("the run is {} at {:.4g} s of {:.4g} s: indices over what it did",
                           status, run.value("simulated_time", 0.0), run.value("duration", 0.0));
  const auto& sc = run["screen"];
  Flows f;
  f.bin = run.value("streams_interval", 0.5);
  const double t_end = run.value("simulated_time", 0.0);
  f.nbin = static_cast<std::size_t>(std::floor(t_end / f.bin + 1e-9));  // whole bins only
  for (const auto& s : sc["streams"]) {
    f.streams.push_back(s["sink"]);
    f.kinds.push_back(s["kind"]);
  }
  const double fines_below = sc["fines_below_mm"], coarse_above = sc["coarse_above_mm"];
  auto category = [&](double dmm) {
    return dmm < fines_below ? k_fines : (dmm > coarse_above ? k_coarse : k_product);
  };

  // Feed composition from what the factory inserted.
  const CsvTable classes(dir / "classes.csv");
  const std::size_t c_class = classes.column("class"), c_d = classes.column("diameter_mm"),
                    c_kg = classes.column("inserted_kg");
  std::array<double, 3> feed_frac{0.0, 0.0, 0.0};
  double fed = 0.0;
  // The hearth a pallet car is laid with (its factory "hearth") goes through no screen: its
  // classes count in no flow and no index.
  const bool by_factory = classes.has("factory");
  for (std::size_t r = 0; r < classes.rows(); ++r) {
    const auto c = static_cast<std::size_t>(classes.number(r, c_class));
    if (f.class_d.size() <= c) f.class_d.resize(c + 1, 0.0);
    if (f.hearth.size() <= c) f.hearth.resize(c + 1, 0);
    f.class_d[c] = classes.number(r, c_d);
    f.hearth[c] = by_factory && classes.text(r, classes.column("factory")) == "hearth";
    if (f.hearth[c]) continue;
    const double kg = classes.number(r, c_kg);
    feed_frac[category(f.class_d[c])] += kg;
    fed += kg;
  }
  for (double& x : feed_frac) x = fed > 0.0 ? x / fed : 0.0;
  for (double dmm : f.class_d) f.class_cat.push_back(category(dmm));

  const CsvTable st(dir / "streams.csv");
  const std::size_t c_t = st.column("t_start"), c_sink = st.column("sink"),
                    c_cls = st.column("class"), c_mass = st.column("mass_kg");
  f.kg.assign(f.streams.size(),
              std::vector<std::vector<double>>(f.class_d.size(), std::vector<double>(f.nbin, 0.0)));
  for (std::size_t r = 0; r < st.rows(); ++r) {
    const auto b = static_cast<std::size_t>(std::llround(st.number(r, c_t) / f.bin));
    const double cls = st.number(r, c_cls);
    if (b >= f.nbin || cls < 0 || f.hearth[static_cast<std::size_t>(cls)]) continue;
    for (std::size_t k = 0; k < f.streams.size(); ++k)
      if (st.text(r, c_sink) == f.streams[k])
        f.kg[k][static_cast<std::size_t>(cls)][b] += st.number(r, c_mass);
  }

  // Steady state: MSER-5 on the total outflow per bin; confidence from batch means.
  std::vector<double> out(f.nbin, 0.0);
  for (std::size_t b = 0; b < f.nbin; ++b)
    for (std::size_t k = 0; k < f.streams.size(); ++k)
      for (std::size_t c = 0; c < f.class_d.size(); ++c) out[b] += f.kg[k][c][b] / f.bin;
  // A run started from another's checkpoint (run.json started_from) has no bins of its own
  // before that time: the analysis begins with its first whole bin.
  std::size_t first = 0;
  if (run.contains("started_from"))
    first = std::min(f.nbin, static_cast<std::size_t>(
                                 std::ceil(run["started_from"].value("time", 0.0) / f.bin - 1e-9)));
  SteadyWindow sw = mser(std::vector<double>(out.begin() + static_cast<long>(first), out.end()));
  sw.first += first;
  std::string method = "MSER-5 on the total outflow";
  std::size_t b0 = sw.first;
  if (!sw.steady) {
    b0 = first + (f.nbin - first) / 2;
    method += "; not steady: the flows still drift, averaged over the last half";
  }
  const double scale = sc["width_m"].get<double>() / sc["simulated_width_m"].get<double>();
  const double feed_tph = sc["feed_tph"];
  nlohmann::json j;
  j["run_status"] = status;  // "complete", or how a partial run stopped
  j["window"] = {{"start_s", static_cast<double>(b0) * f.bin},
                 {"end_s", static_cast<double>(f.nbin) * f.bin},
                 {"method", method},
                 {"steady", sw.steady},
                 {"bin_s", f.bin}};
  if (f.nbin == 0 || b0 >= f.nbin) {
    if (warning)
      *warning += std::string(warning->empty() ? "" : "; ") +
                  "the run is too short for any stream statistics";
    j["window"]["steady"] = false;
    write_file_atomic(dir / "kpis.json", j.dump(2) + "\n");
    return j;
  }
  const auto k = indices(f, b0, f.nbin, scale, feed_tph, feed_frac);
  // Mass balance over the window: what leaves should match what is fed.
  const double balance = k.at("outflow_tph") / feed_tph;
  j["window"]["outflow_over_feed"] = balance;
  if (sw.steady && std::fabs(balance - 1.0) > 0.1) {
    j["window"]["steady"] = false;
    j["window"]["method"] = method + "; outflow and feed differ by more than 10 %";
  }
  const std::size_t nb = f.nbin - b0;
  const std::size_t batches = std::min<std::size_t>(10, nb);
  std::map<std::string, std::vector<double>> per_batch;
  if (batches >= 2)
    for (std::size_t q = 0; q < batches; ++q) {
      const std::size_t a = b0 + q * nb / batches, b = b0 + (q + 1) * nb / batches;
      for (const auto& [name, v] : indices(f, a, b, scale, feed_tph, feed_frac))
        per_batch[name].push_back(v);
    }
  j["window"]["batches"] = batches;
  {  // pellets crushed in a nip (run.json "crushed"): over the window, per screen, and in all
    const double t0 = static_cast<double>(b0) * f.bin, t1 = static_cast<double>(f.nbin) * f.bin;
    double kg = 0.0, kg_all = 0.0;
    int count = 0, count_all = 0;
    for (const auto& c : run.value("crushed", nlohmann::json::array())) {
      const double t = c["time"].get<double>(), mass = c["mass_kg"].get<double>();
      kg_all += mass;
      count_all += 1;
      if (t >= t0 && t < t1) {
        kg += mass;
        count += 1;
      }
    }
    j["crushed"] = {{"count", count},
                    {"kg", kg},
                    {"tph", t1 > t0 ? kg * 1e-3 / ((t1 - t0) / 3600.0) * scale : 0.0},
                    {"count_run", count_all},
                    {"kg_run", kg_all}};
  }
  const double sector = sc["sector_factor"];
  nlohmann::json screen = nlohmann::json::object(), plant = nlohmann::json::object(),
                 ci = nlohmann::json::object();
  for (const auto& [name, v] : k) {
    screen[name] = finite_or_null(v);
    const bool flow = name.size() > 4 && name.compare(name.size() - 4, 4, "_tph") == 0;
    plant[name] = finite_or_null(flow ? v * sector : v);
    ci[name] = batches >= 2 ? finite_or_null(ci95_half_width(per_batch[name])) : nullptr;
  }
  j["screen"] = screen;
  j["sector"] = plant;
  j["screen_ci95"] = ci;
  j["sector_factor"] = sector;
  j["thresholds_mm"] = {{"fines_below", fines_below}, {"coarse_above", coarse_above}};

  // Partition curves: per class, the fraction of what left the screen in the window that went
  // to each stream; the undersize cut from the curve of what did not pass the undersize gaps.
  std::vector<std::string> cols{"undersize", "onsize", "oversize", "spill"};
  for (std::size_t s = 0; s < f.streams.size(); ++s)  // each on-size chute by name, once
    if (f.kinds[s] == "onsize" && std::find(cols.begin(), cols.end(), f.streams[s]) == cols.end())
      cols.push_back(f.streams[s]);
  std::vector<double> d, coarse_u, coarse_o;
  std::string csv = "class,diameter_mm,category,feed_mass_fraction";
  for (const auto& c : cols) csv += ",to_" + c;
  csv += ",outflow_kg,undersize_d50_mm,undersize_ep_mm\n";
  // What reached each column's streams in the window, per class (kg); the feed per class and
  // the classes' bounds from classes.csv.
  std::vector<std::vector<double>> window_kg(cols.size(),
                                             std::vector<double>(f.class_d.size(), 0.0));
  for (std::size_t w = 0; w < cols.size(); ++w)
    for (std::size_t q = 0; q < f.streams.size(); ++q)
      if (f.kinds[q] == cols[w] || f.streams[q] == cols[w])
        for (std::size_t c = 0; c < f.class_d.size(); ++c)
          for (std::size_t b = b0; b < f.nbin; ++b) window_kg[w][c] += f.kg[q][c][b];
  std::vector<double> lower(f.class_d.size(), 0.0), upper(f.class_d.size(), 0.0),
      feed_kg(f.class_d.size(), 0.0);
  {
    const std::size_t c_lo = classes.column("lower_mm"), c_hi = classes.column("upper_mm");
    for (std::size_t r = 0; r < classes.rows(); ++r) {
      const auto c = static_cast<std::size_t>(classes.number(r, c_class));
      lower[c] = classes.number(r, c_lo);
      upper[c] = classes.number(r, c_hi);
      if (!f.hearth[c]) feed_kg[c] += classes.number(r, c_kg);
    }
  }
  std::vector<std::string> rows;
  for (std::size_t c = 0; c < f.class_d.size(); ++c) {
    if (f.hearth[c]) continue;
    std::vector<double> part;
    for (std::size_t w = 0; w < cols.size(); ++w) part.push_back(window_kg[w][c]);
    const double total = part[0] + part[1] + part[2] + part[3];
    const double class_feed = feed_kg[c];
    std::string row = fmt::format("{},{:.6g},{},{:.9g}", c, f.class_d[c],
                                  f.class_cat[c] == k_fines     ? "fines"
                                  : f.class_cat[c] == k_product ? "product"
                                                                : "coarse",
                                  fed > 0.0 ? class_feed / fed : 0.0);
    for (double p : part) row += total > 0.0 ? fmt::format(",{:.6g}", p / total) : std::string(",");
    row += fmt::format(",{:.9g}", total);
    rows.push_back(row);
    if (total > 0.0) {
      d.push_back(f.class_d[c]);
      coarse_u.push_back(1.0 - part[0] / total);
      coarse_o.push_back(part[2] / total);
    }
  }
  const double d50 = cut_size(d, coarse_u, 0.5), d25 = cut_size(d, coarse_u, 0.25),
               d75 = cut_size(d, coarse_u, 0.75);
  const double ep = 0.5 * (d75 - d25);
  const double o50 = cut_size(d, coarse_o, 0.5);
  // Corrected cut: the passing curve over its value for the finest class. On a deck too short
  // (or a bed too cohesive) for all the fines to pass, the passing never reaches one half and
  // d50 does not exist; d50c is then where a pellet passes half as often as the finest do.
  double d50c = std::numeric_limits<double>::quiet_NaN();
  if (!coarse_u.empty() && coarse_u.front() < 1.0) {
    std::vector<double> corrected;
    for (double c : coarse_u) corrected.push_back((1.0 - c) / (1.0 - coarse_u.front()));
    for (double& c : corrected) c = 1.0 - c;
    d50c = cut_size(d, corrected, 0.5);
  }
  for (auto& row : rows)
    csv += row + fmt::format(",{},{}\n", std::isfinite(d50) ? fmt::format("{:.6g}", d50) : "",
                             std::isfinite(ep) ? fmt::format("{:.6g}", ep) : "");
  j["partition"] = {{"undersize_d50_mm", finite_or_null(d50)},
                    {"undersize_d25_mm", finite_or_null(d25)},
                    {"undersize_d75_mm", finite_or_null(d75)},
                    {"undersize_ep_mm", finite_or_null(ep)},
                    {"undersize_imperfection", finite_or_null(ep / d50)},
                    {"undersize_d50c_mm", finite_or_null(d50c)},
                    {"oversize_d50_mm", finite_or_null(o50)}};
  write_file_atomic(dir / "partition.csv", csv);

  // The size distribution of the feed and of every stream over the window, as a sieve analysis
  // reports it: the classes' bounds are the sieves (stream_size_distribution()).
  {
    nlohmann::json psd = nlohmann::json::object();
    psd["feed"] = stream_size_distribution(f.class_d, lower, upper, feed_kg);
    for (std::size_t w = 0; w < cols.size(); ++w)
      psd[cols[w]] = stream_size_distribution(f.class_d, lower, upper, window_kg[w]);
    j["size_distributions"] = psd;
  }
  if (sc.contains("plant")) j["plant_comparison"] = plant_comparison(sc["plant"], j);
  if (sc.contains("upper_deck"))
    j["decks"] =
        deck_indices(dir, f, sc["upper_deck"].value("kind", "") == "partial",
                     static_cast<double>(b0) * f.bin, static_cast<double>(f.nbin) * f.bin, scale);
  if (sc.contains("car")) {  // the bed the decks lay on the pallet car (bed.json)
    try {
      j["bed"] = car_bed(dir, static_cast<double>(b0) * f.bin);
    } catch (const std::exception& e) {
      j["bed"] = nullptr;
      if (warning)
        *warning += std::string(warning->empty() ? "" : "; ") + "no bed measured: " + e.what();
    }
  }
  write_file_atomic(dir / "kpis.json", j.dump(2) + "\n");
  if (warning && !j["window"]["steady"].get<bool>())
    *warning += std::string(warning->empty() ? "" : "; ") +
                "the screen did not reach steady state (" +
                j["window"]["method"].get<std::string>() +
                "): indices are over the last part of the run only";
  return j;
}

}  // namespace pdem
