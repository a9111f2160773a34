// SPDX-License-Identifier: Apache-2.0
// The run page's look at the bed along the deck: where each stream passes (collected.csv), the
// bed's depth and speed over the rolls (the ParaView frames), and the size distribution of every
// stream (collected.csv), all over the steady window of kpis.json.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "io/csv_table.hpp"
#include "report/pages.hpp"
#include "report/vtp.hpp"

namespace pdem::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The roll centres along the deck (x' downhill from the first roll's centre, the builder's deck
// frame), from run.json's sections: each gap adds a roll half a diameter plus the gap plus half
// a diameter on. Their diameters beside them.
struct Rolls {
  std::vector<double> x, d;
};
Rolls roll_centres(const json& screen) {
  Rolls r;
  for (const auto& sec : screen.value("sections", json::array())) {
    const double d = 1e-3 * sec.value("roll_diameter_mm", 0.0);
    if (r.x.empty()) r.x.push_back(0.0), r.d.push_back(d);
    for (const auto& g : sec.value("gaps_mm", json::array())) {
      r.x.push_back(r.x.back() + 0.5 * r.d.back() + 1e-3 * g.get<double>() + 0.5 * d);
      r.d.push_back(d);
    }
  }
  return r;
}

// The window of kpis.json, else the whole run.
std::pair<double, double> window_of(const json& kpis, const json& run) {
  if (kpis.contains("window"))
    return {kpis["window"].value("start_s", 0.0), kpis["window"].value("end_s", 1e300)};
  return {0.0, run.value("simulated_time", 1e300)};
}

}  // namespace

json passing_chart(const CsvTable& t, const json& run, const json& kpis) {
  if (!run.contains("screen")) return nullptr;
  const json& screen = run["screen"];
  const Rolls rolls = roll_centres(screen);
  if (rolls.x.size() < 2) return nullptr;
  const double c = std::cos(screen.value("inclination_deg", 0.0) * std::numbers::pi / 180.0);
  const auto [t0, t1] = window_of(kpis, run);
  std::map<std::string, std::string> kinds;
  for (const auto& [sink, kind] : streams_of(run)) kinds[sink] = kind;
  const std::size_t ct = t.column("t"), cs = t.column("sink"), cm = t.column("mass_kg"),
                    cx = t.column("x");
  std::map<std::pair<std::string, std::size_t>, double> kg;  // (sink, gap) -> kg
  double t_lo = 1e300, t_hi = -1e300;
  for (std::size_t k = 0; k < t.rows(); ++k) {
    const double tk = t.number(k, ct);
    if (tk < t0 || tk > t1) continue;
    t_lo = std::min(t_lo, tk), t_hi = std::max(t_hi, tk);
    const std::string& sink = t.text(k, cs);
    const auto kind = kinds.find(sink);
    if (kind == kinds.end() || (kind->second != "undersize" && kind->second != "onsize")) continue;
    // The pellet fell about straight down from the deck: x' where the roll tops' line is above x.
    const double xd = t.number(k, cx) / c;
    const auto it = std::upper_bound(rolls.x.begin(), rolls.x.end(), xd);
    if (it == rolls.x.begin() || it == rolls.x.end()) continue;
    kg[{sink, static_cast<std::size_t>(it - rolls.x.begin() - 1)}] += t.number(k, cm);
  }
  const double span = std::min(t1, run.value("simulated_time", t1)) - t0;
  if (kg.empty() || !(span > 0.0)) return nullptr;
  const double scale = tph_per_kg_s(screen) / span;
  json values = json::array();
  for (const auto& [key, m] : kg) {
    const std::size_t g = key.second;
    values.push_back({{"x0", rolls.x[g]},
                      {"x1", rolls.x[g + 1]},
                      {"gap", static_cast<int>(g + 1)},
                      {"stream", key.first},
                      {"tph", m * scale}});
  }
  return vl(
      {{"width", 720},
       {"height", 220},
       {"data", {{"values", values}}},
       {"mark", {{"type", "rect"}, {"opacity", 0.85}}},
       {"encoding",
        {{"x",
          {{"field", "x0"},
           {"type", "quantitative"},
           {"title", "along the deck from the first roll (m)"}}},
         {"x2", {{"field", "x1"}}},
         {"y",
          {{"field", "tph"},
           {"type", "quantitative"},
           {"title", "passing (t/h per screen)"},
           {"stack", true}}},
         {"color", {{"field", "stream"}, {"type", "nominal"}}},
         {"tooltip",
          {{{"field", "gap"}}, {{"field", "stream"}}, {{"field", "tph"}, {"format", ".3g"}}}}}}});
}

json bed_chart(const fs::path& dir, const json& run, const json& kpis) {
  if (!run.contains("screen")) return nullptr;
  const json& screen = run["screen"];
  const Rolls rolls = roll_centres(screen);
  const auto frames = read_pvd(dir / "particles.pvd");
  if (rolls.x.size() < 2 || frames.empty()) return nullptr;
  const double th = screen.value("inclination_deg", 0.0) * std::numbers::pi / 180.0;
  const double c = std::cos(th), s = std::sin(th);
  const double width = screen.value("simulated_width_m", 0.0);
  if (!(width > 0.0)) return nullptr;
  const auto [t0, t1] = window_of(kpis, run);
  // At most 20 frames of the window, evenly spread.
  std::vector<fs::path> use;
  for (const auto& [t, f] : frames)
    if (t >= t0 && t <= t1) use.push_back(f);
  if (use.size() > 20) {
    std::vector<fs::path> thin;
    for (std::size_t k = 0; k < 20; ++k) thin.push_back(use[k * use.size() / 20]);
    use = thin;
  }
  if (use.empty()) return nullptr;
  const std::size_t npitch = rolls.x.size() - 1;
  std::vector<double> volume(npitch, 0.0), momentum(npitch, 0.0);
  std::size_t read = 0;  // frames read (one gone from the folder is left out, not fatal)
  for (const fs::path& f : use) {
    std::optional<VtpFile> vf;
    try {
      vf = read_vtp(f);
    } catch (const std::exception&) {
      continue;
    }
    const VtpFile& v = *vf;
    ++read;
    const VtpArray* pts = v.find("Points/Points");
    const VtpArray* rad = v.find("PointData/radius");
    const VtpArray* vel = v.find("PointData/velocity");
    if (!pts || !rad || !vel) return nullptr;
    for (std::size_t i = 0; i < rad->values.size(); ++i) {
      const double x = pts->values[3 * i], z = pts->values[3 * i + 2], r = rad->values[i];
      // Deck frame: x' = x cos - z sin, z' = x sin + z cos (roll tops at z' = 0).
      const double xd = x * c - z * s, zd = x * s + z * c;
      if (zd < -r) continue;  // below the roll tops: falling through a gap or in a chute
      const auto it = std::upper_bound(rolls.x.begin(), rolls.x.end(), xd);
      if (it == rolls.x.begin() || it == rolls.x.end()) continue;
      const std::size_t k = static_cast<std::size_t>(it - rolls.x.begin() - 1);
      const double vol = 4.0 / 3.0 * std::numbers::pi * r * r * r;
      volume[k] += vol;
      momentum[k] += vol * (vel->values[3 * i] * c - vel->values[3 * i + 2] * s);
    }
  }
  if (read == 0) return nullptr;
  constexpr double k_solids = 0.6;  // the bed's solids fraction assumed for its depth
  json values = json::array();
  for (std::size_t k = 0; k < npitch; ++k) {
    const double pitch = rolls.x[k + 1] - rolls.x[k];
    const double depth = volume[k] / static_cast<double>(read) / (pitch * width * k_solids);
    const double x = 0.5 * (rolls.x[k] + rolls.x[k + 1]);
    values.push_back({{"x", x}, {"what", "bed depth (mm)"}, {"value", 1e3 * depth}});
    if (volume[k] > 0.0)
      values.push_back(
          {{"x", x}, {"what", "speed along the deck (m/s)"}, {"value", momentum[k] / volume[k]}});
  }
  return vl({{"data", {{"values", values}}},
             {"facet",
              {{"row",
                {{"field", "what"},
                 {"type", "nominal"},
                 {"title", nullptr},
                 {"sort", {"bed depth (mm)", "speed along the deck (m/s)"}}}}}},
             {"resolve", {{"scale", {{"y", "independent"}}}}},
             {"spec",
              {{"width", 720},
               {"height", 140},
               {"mark", {{"type", "line"}, {"point", true}}},
               {"encoding",
                {{"x",
                  {{"field", "x"},
                   {"type", "quantitative"},
                   {"title", "along the deck from the first roll (m)"}}},
                 {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", nullptr}}},
                 {"tooltip", {{{"field", "value"}, {"format", ".3g"}}}}}}}},
             {"title", fmt::format("{} frames from {:.1f} to {:.1f} s", use.size(), t0,
                                   std::min(t1, run.value("simulated_time", t1)))}});
}

StreamSizes stream_sizes(const CsvTable& t, const json& run, const json& kpis) {
  StreamSizes out;
  if (!run.contains("screen")) return out;
  const auto [t0, t1] = window_of(kpis, run);
  const std::size_t ct = t.column("t"), cs = t.column("sink"), cm = t.column("mass_kg"),
                    cd = t.column("diameter_mm"), cc = t.column("class");
  const std::vector<long> hearth = hearth_classes(run);
  std::map<std::string, std::map<double, double>> by;  // sink -> diameter -> kg
  for (std::size_t k = 0; k < t.rows(); ++k) {
    const double tk = t.number(k, ct);
    if (tk < t0 || tk > t1) continue;
    if (std::find(hearth.begin(), hearth.end(), std::lround(t.number(k, cc))) != hearth.end())
      continue;
    // Diameters to 0.1 mm: a few hundred points per stream at most.
    by[t.text(k, cs)][std::round(10.0 * t.number(k, cd)) / 10.0] += t.number(k, cm);
  }
  // Streams in run.json's order.
  for (const auto& stream : streams_of(run)) {
    const std::string& sink = stream.first;
    const auto it = by.find(sink);
    if (it == by.end()) continue;
    StreamSizes::Row row;
    row.sink = sink;
    double total = 0.0;
    for (const auto& [d, m] : it->second) total += m;
    row.kg = total;
    double cum = 0.0;
    // d at cumulative fraction f, linear between the sizes (the smallest size below its own
    // fraction: nothing says how far below it the stream reaches).
    auto at = [&](double f) {
      double c2 = 0.0, pd = 0.0, pf = 0.0;
      bool first = true;
      for (const auto& [d, m] : it->second) {
        c2 += m / total;
        if (c2 >= f) return first ? d : pd + (d - pd) * (f - pf) / (c2 - pf);
        pd = d, pf = c2, first = false;
      }
      return pd;
    };
    for (const auto& [d, m] : it->second) {
      cum += m / total;
      row.curve.emplace_back(d, cum);
      if (d >= 8.0 && d <= 16.0) row.share_8_16 += m / total;
      if (d >= 9.5 && d <= 12.5) row.share_9_5_12_5 += m / total;
    }
    row.d10 = at(0.1), row.d50 = at(0.5), row.d90 = at(0.9);
    out.rows.push_back(row);
  }
  return out;
}

json stream_sizes_chart(const StreamSizes& sizes) {
  json values = json::array();
  for (const auto& r : sizes.rows)
    for (const auto& [d, f] : r.curve)
      values.push_back({{"d", d}, {"passing", 100.0 * f}, {"stream", r.sink}});
  if (values.empty()) return nullptr;
  return vl(
      {{"width", 640},
       {"height", 260},
       {"data", {{"values", values}}},
       {"mark", {{"type", "line"}, {"point", true}}},
       {"encoding",
        {{"x",
          {{"field", "d"},
           {"type", "quantitative"},
           {"title", "pellet diameter (mm, log scale)"},
           {"scale", {{"type", "log"}, {"nice", false}}},
           {"axis", {{"values", {4, 5, 6, 7, 8, 9, 10, 12, 14, 16, 18, 20, 25}}}}}},
         {"y",
          {{"field", "passing"},
           {"type", "quantitative"},
           {"title", "cumulative passing (% of the stream's mass)"}}},
         {"color", {{"field", "stream"}, {"type", "nominal"}}},
         {"tooltip",
          {{{"field", "stream"}}, {{"field", "d"}}, {{"field", "passing"}, {"format", ".3g"}}}}}}});
}

}  // namespace pdem::report
