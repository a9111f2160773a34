// SPDX-License-Identifier: Apache-2.0
// The charts of a run page: mass flow per stream against time, partition curves.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "io/csv_table.hpp"
#include "report/pages.hpp"

namespace pdem::report {

namespace fs = std::filesystem;
using nlohmann::json;

double tph_per_kg_s(const json& screen) {
  const double w = screen.value("width_m", 0.0), sw = screen.value("simulated_width_m", 0.0);
  return 3.6 * (w > 0.0 && sw > 0.0 ? w / sw : 1.0);
}

std::vector<std::pair<std::string, std::string>> streams_of(const json& run) {
  std::vector<std::pair<std::string, std::string>> s;
  if (run.contains("screen") && run["screen"].contains("streams"))
    for (const auto& st : run["screen"]["streams"])
      s.emplace_back(st.value("sink", ""), st.value("kind", ""));
  return s;
}

namespace {

// Vega-Lite colour scale for the given streams: domain in order, fixed colours.
json stream_scale(const std::vector<std::pair<std::string, std::string>>& streams,
                  const std::vector<std::string>& shown) {
  json domain = json::array(), range = json::array();
  int on = 0;
  for (const auto& name : shown) {
    std::string kind = name;
    for (const auto& [sink, k] : streams)
      if (sink == name) kind = k;
    domain.push_back(name);
    range.push_back(stream_colour(kind, kind == "onsize" ? on++ : 0));
  }
  return {{"domain", domain}, {"range", range}};
}

}  // namespace

std::string stream_colour(const std::string& kind, int onsize_rank) {
  if (kind == "undersize") return "#8c6d31";
  if (kind == "oversize") return "#c0392b";
  if (kind == "spill") return "#7f7f7f";
  if (kind == "onsize") {
    static const char* greens[] = {"#1a9850", "#66bd63", "#006837", "#a6d96a", "#2b8cbe"};
    return greens[onsize_rank % 5];
  }
  return "#1f6fb2";
}

std::vector<long> hearth_classes(const json& run) {
  std::vector<long> out;
  if (run.contains("screen") && run["screen"].contains("car"))
    for (const auto& c : run["screen"]["car"].value("hearth_classes", json::array()))
      out.push_back(c.get<long>());
  return out;
}

json flow_chart(const fs::path& dir, const json& run, const json& kpis) {
  if (!fs::exists(dir / "streams.csv")) return nullptr;
  const CsvTable t(dir / "streams.csv");
  const std::size_t c0 = t.column("t_start"), c1 = t.column("t_end"), cs = t.column("sink"),
                    cm = t.column("mass_kg"), cc = t.column("class");
  const std::vector<long> hearth = hearth_classes(run);
  // kg per (bin, sink).
  std::map<std::pair<double, double>, std::map<std::string, double>> kg;
  std::vector<std::string> sinks;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    if (std::find(hearth.begin(), hearth.end(), std::lround(t.number(r, cc))) != hearth.end())
      continue;
    const std::string& sink = t.text(r, cs);
    kg[{t.number(r, c0), t.number(r, c1)}][sink] += t.number(r, cm);
    if (std::find(sinks.begin(), sinks.end(), sink) == sinks.end()) sinks.push_back(sink);
  }
  if (kg.empty()) return nullptr;
  const json screen = run.value("screen", json::object());
  const double scale = tph_per_kg_s(screen);
  auto streams = streams_of(run);
  std::vector<std::string> shown;
  for (const auto& [sink, kind] : streams)
    if (std::find(sinks.begin(), sinks.end(), sink) != sinks.end()) shown.push_back(sink);
  for (const auto& s : sinks)
    if (std::find(shown.begin(), shown.end(), s) == shown.end()) shown.push_back(s);
  // Spill only when something spilled.
  json values = json::array(), totals = json::array();
  std::set<std::string> nonzero;
  for (const auto& [bin, m] : kg)
    for (const auto& [s, v] : m)
      if (v > 0.0) nonzero.insert(s);
  std::erase_if(shown, [&](const std::string& s) {
    for (const auto& [sink, kind] : streams)
      if (sink == s && kind == "spill") return !nonzero.count(s);
    return false;
  });
  for (const auto& [bin, m] : kg) {
    const double dt = bin.second - bin.first;
    if (dt <= 1e-9) continue;
    const double mid = 0.5 * (bin.first + bin.second);
    double total = 0.0;
    for (const auto& s : shown) {
      const auto it = m.find(s);
      const double v = it == m.end() ? 0.0 : it->second / dt * scale;
      total += v;
      values.push_back({{"t", mid}, {"stream", s}, {"tph", v}});
    }
    totals.push_back({{"t", mid}, {"tph", total}});
  }
  const json x = {{"field", "t"}, {"type", "quantitative"}, {"title", "time (s)"}};
  json layers = json::array();
  std::string subtitle = "t/h per whole screen, per time bin";
  if (kpis.contains("window")) {
    const json& w = kpis["window"];
    layers.push_back({{"data",
                       {{"values", json::array({{{"start", w.value("start_s", 0.0)},
                                                 {"end", w.value("end_s", 0.0)},
                                                 {"label", "steady window"}}})}}},
                      {"mark", {{"type", "rect"}, {"color", "#1f6fb2"}, {"opacity", 0.1}}},
                      {"encoding",
                       {{"x", {{"field", "start"}, {"type", "quantitative"}}},
                        {"x2", {{"field", "end"}}},
                        {"tooltip", json::array({{{"field", "label"}},
                                                 {{"field", "start"}, {"title", "from (s)"}},
                                                 {{"field", "end"}, {"title", "to (s)"}}})}}}});
    subtitle += "; shaded: the steady window " + num(w.value("start_s", 0.0), 3) + "–" +
                num(w.value("end_s", 0.0), 3) + " s (" + w.value("method", std::string("?")) +
                (w.value("steady", true) ? ")" : ", NOT steady)");
  }
  layers.push_back(
      {{"data", {{"values", values}}},
       {"mark", {{"type", "line"}, {"point", {{"size", 14}}}, {"strokeWidth", 1.8}}},
       {"encoding",
        {{"x", x},
         {"y", {{"field", "tph"}, {"type", "quantitative"}, {"title", "t/h per screen"}}},
         {"color",
          {{"field", "stream"},
           {"type", "nominal"},
           {"title", "stream"},
           {"scale", stream_scale(streams, shown)}}},
         {"tooltip", json::array({{{"field", "stream"}},
                                  {{"field", "t"}, {"title", "bin centre (s)"}},
                                  {{"field", "tph"}, {"title", "t/h"}, {"format", ".4g"}}})}}}});
  layers.push_back(
      {{"data", {{"values", totals}}},
       {"mark",
        {{"type", "line"}, {"color", "#333"}, {"strokeDash", {5, 3}}, {"strokeWidth", 1.2}}},
       {"encoding",
        {{"x", x},
         {"y", {{"field", "tph"}, {"type", "quantitative"}}},
         {"tooltip",
          json::array({{{"field", "tph"}, {"title", "all streams (t/h)"}, {"format", ".4g"}}})}}}});
  if (screen.contains("feed_tph")) {
    const json feed = json::array(
        {{{"feed", screen["feed_tph"]}, {"label", "feed " + num(screen["feed_tph"]) + " t/h"}}});
    layers.push_back({{"data", {{"values", feed}}},
                      {"mark", {{"type", "rule"}, {"color", "#1f6fb2"}, {"strokeDash", {2, 2}}}},
                      {"encoding", {{"y", {{"field", "feed"}, {"type", "quantitative"}}}}}});
    layers.push_back(
        {{"data", {{"values", feed}}},
         {"mark",
          {{"type", "text"},
           {"align", "left"},
           {"dx", 4},
           {"dy", -6},
           {"color", "#1f6fb2"},
           {"x", 0}}},
         {"encoding",
          {{"y", {{"field", "feed"}, {"type", "quantitative"}}}, {"text", {{"field", "label"}}}}}});
  }
  return vl({{"title", {{"text", "Mass flow per stream"}, {"subtitle", subtitle}}},
             {"width", 880},
             {"height", 300},
             {"layer", layers}});
}

json partition_chart(const fs::path& dir, const json& run, const json& kpis) {
  if (!fs::exists(dir / "partition.csv")) return nullptr;
  const CsvTable t(dir / "partition.csv");
  const std::size_t cd = t.column("diameter_mm");
  auto streams = streams_of(run);
  // Columns to draw: each on-size chute when there are several, else the on-size total.
  std::vector<std::string> onsize;
  for (const auto& [sink, kind] : streams)
    if (kind == "onsize" && t.has("to_" + sink)) onsize.push_back(sink);
  std::vector<std::string> shown{"undersize"};
  if (onsize.size() > 1)
    shown.insert(shown.end(), onsize.begin(), onsize.end());
  else
    shown.push_back(onsize.empty() ? "onsize" : onsize.front());
  shown.push_back("oversize");
  shown.push_back("spill");
  json values = json::array();
  double dmin = 1e300, dmax = 0.0;
  std::set<std::string> nonzero;
  for (const auto& s : shown) {
    const std::string col = "to_" + s;
    if (!t.has(col)) continue;
    const std::size_t c = t.column(col);
    for (std::size_t r = 0; r < t.rows(); ++r) {
      if (t.text(r, c).empty()) continue;
      const double d = t.number(r, cd), f = t.number(r, c);
      if (!(d > 0.0)) continue;
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
      if (f > 0.0) nonzero.insert(s);
      values.push_back({{"d", d}, {"stream", s}, {"fraction", f}});
    }
  }
  if (values.empty()) return nullptr;
  if (!nonzero.count("spill")) {
    std::erase_if(shown, [](const std::string& s) { return s == "spill"; });
    json kept = json::array();
    for (auto& v : values)
      if (v["stream"] != "spill") kept.push_back(v);
    values = kept;
  }
  const json x = {
      {"field", "d"},
      {"type", "quantitative"},
      {"title", "pellet diameter (mm, log scale)"},
      {"scale", {{"type", "log"}, {"domain", {0.95 * dmin, 1.05 * dmax}}, {"nice", false}}},
      {"axis", {{"values", {4, 5, 6, 7, 8, 9, 10, 12, 14, 16, 18, 20, 25, 30}}}}};
  json layers = json::array();
  // Gaps, one rule per distinct value.
  json gaps = json::array();
  if (run.contains("screen"))
    for (const auto& sec : run["screen"].value("sections", json::array())) {
      std::set<long long> seen;
      for (const auto& g : sec.value("gaps_mm", json::array())) {
        const double v = g.get<double>();
        if (!seen.insert(std::llround(v * 1000)).second) continue;
        gaps.push_back(
            {{"d", v},
             {"label", "gap " + num(v, 3) + " mm (" + sec.value("name", std::string()) + ")"}});
      }
    }
  if (!gaps.empty()) {
    layers.push_back({{"data", {{"values", gaps}}},
                      {"mark", {{"type", "rule"}, {"color", "#555"}, {"strokeDash", {4, 4}}}},
                      {"encoding", {{"x", x}, {"tooltip", {{"field", "label"}}}}}});
    layers.push_back({{"data", {{"values", gaps}}},
                      {"mark",
                       {{"type", "text"},
                        {"angle", 270},
                        {"align", "right"},
                        {"baseline", "bottom"},
                        {"dx", -4},
                        {"dy", -2},
                        {"y", 0},
                        {"fontSize", 10},
                        {"color", "#555"}}},
                      {"encoding", {{"x", x}, {"text", {{"field", "label"}}}}}});
  }
  std::string subtitle =
      "fraction of what left the screen in each size class, over the steady window";
  const json p = kpis.value("partition", json::object());
  json cuts = json::array();
  for (const auto& [key, label] :
       {std::pair{"undersize_d25_mm", "d25"}, std::pair{"undersize_d50_mm", "d50"},
        std::pair{"undersize_d75_mm", "d75"}})
    if (p.contains(key) && p[key].is_number())
      cuts.push_back({{"d", p[key]},
                      {"label", std::string(label) + " " + num(p[key], 3) + " mm"},
                      {"main", std::string(label) == "d50"}});
  if (!cuts.empty()) {
    json side = json::array(), main = json::array();
    for (const auto& c : cuts) (c["main"].get<bool>() ? main : side).push_back(c);
    for (const json* group : {&side, &main}) {
      json mark = {{"type", "rule"}, {"color", "#8c6d31"}, {"strokeWidth", 1.5}};
      if (group == &side) mark["strokeDash"] = {2, 3};
      layers.push_back({{"data", {{"values", *group}}},
                        {"mark", mark},
                        {"encoding", {{"x", x}, {"tooltip", {{"field", "label"}}}}}});
    }
    layers.push_back({{"data", {{"values", main}}},
                      {"mark",
                       {{"type", "text"},
                        {"align", "left"},
                        {"dx", 4},
                        {"y", 296},
                        {"fontWeight", "bold"},
                        {"color", "#8c6d31"}}},
                      {"encoding", {{"x", x}, {"text", {{"field", "label"}}}}}});
    subtitle = "undersize cut d50 " + num(p["undersize_d50_mm"], 3) + " mm, Ecart probable Ep " +
               num(p.value("undersize_ep_mm", json()), 3) + " mm (d75 − d25)/2, imperfection " +
               num(p.value("undersize_imperfection", json()), 3) + "; oversize d50 " +
               num(p.value("oversize_d50_mm", json()), 3) + " mm";
  }
  if (!p.value("undersize_d50_mm", json()).is_number()) {
    const json d50c = p.value("undersize_d50c_mm", json());
    subtitle = "no undersize cut: the passing to undersize stays below one half" +
               (d50c.is_number() ? "; corrected cut d50c " + num(d50c, 3) +
                                       " mm (half the finest class's passing)"
                                 : std::string()) +
               "; oversize d50 " + num(p.value("oversize_d50_mm", json()), 3) + " mm";
  }
  layers.push_back(
      {{"data", {{"values", values}}},
       {"mark", {{"type", "line"}, {"point", true}, {"strokeWidth", 2}}},
       {"encoding",
        {{"x", x},
         {"y",
          {{"field", "fraction"},
           {"type", "quantitative"},
           {"title", "fraction of the class"},
           {"axis", {{"format", ".0%"}}},
           {"scale", {{"domain", {0, 1}}}}}},
         {"color",
          {{"field", "stream"},
           {"type", "nominal"},
           {"title", "to stream"},
           {"scale", stream_scale(streams, shown)}}},
         {"tooltip", json::array({{{"field", "stream"}},
                                  {{"field", "d"}, {"title", "d (mm)"}, {"format", ".3g"}},
                                  {{"field", "fraction"}, {"format", ".1%"}}})}}}});
  return vl({{"title", {{"text", "Partition curves"}, {"subtitle", subtitle}}},
             {"width", 880},
             {"height", 320},
             {"layer", layers}});
}

json plant_chart(const json& kpis) {
  if (!kpis.contains("plant_comparison")) return nullptr;
  json strips = json::array();
  for (const auto& f : kpis["plant_comparison"].value("figures", json::array())) {
    const std::string key = f.value("key", std::string());
    if (!f["simulated"].is_number()) continue;
    const bool frac = !(key.ends_with("_tph") || key.ends_with("_mm"));
    const double u = frac ? 100.0 : 1.0;
    auto val = [&](const char* k) {
      return f.contains(k) && f[k].is_number() ? u * f[k].get<double>() : std::nan("");
    };
    const double sim = val("simulated"),
                 ci = std::isfinite(val("simulated_ci95")) ? val("simulated_ci95") : 0.0;
    const double value = val("plant_value");
    double lo = val("plant_low"), hi = val("plant_high");
    if (!std::isfinite(lo) && !std::isfinite(hi)) lo = hi = value;
    // The strip's extent: 0-100 % for fractions, else what the numbers span, padded.
    double x0 = frac ? 0.0
                     : std::min({sim - ci, std::isfinite(lo) ? lo : sim - ci,
                                 std::isfinite(hi) ? hi : sim - ci});
    double x1 = frac ? 100.0
                     : std::max({sim + ci, std::isfinite(lo) ? lo : sim + ci,
                                 std::isfinite(hi) ? hi : sim + ci});
    if (!frac) {
      const double pad = 0.1 * std::max(x1 - x0, 1e-3 * std::max(std::fabs(x1), 1.0));
      x0 = std::max(0.0, x0 - pad);
      x1 += pad;
    }
    const std::string unit = frac ? "%" : key.ends_with("_mm") ? "mm" : "t/h";
    json band = {{"lo", std::isfinite(lo) ? lo : x0}, {"hi", std::isfinite(hi) ? hi : x1}};
    json run = {{"sim", sim}, {"lo", sim - ci}, {"hi", sim + ci}};
    json x = {{"type", "quantitative"},
              {"scale", {{"domain", {x0, x1}}, {"nice", false}}},
              {"title", key + " (" + unit + ")"}};
    json layers = json::array();
    layers.push_back({{"data", {{"values", {band}}}},
                      {"mark", {{"type", "rect"}, {"color", "#b7dfb0"}, {"opacity", 0.8}}},
                      {"encoding",
                       {{"x", {{"field", "lo"}, {"type", "quantitative"}, {"scale", x["scale"]}}},
                        {"x2", {{"field", "hi"}}}}}});
    if (std::isfinite(value))
      layers.push_back(
          {{"data", {{"values", {{{"v", value}}}}}},
           {"mark", {{"type", "tick"}, {"color", "#2c7a2c"}, {"thickness", 3}, {"size", 30}}},
           {"encoding", {{"x", {{"field", "v"}, {"type", "quantitative"}}}}}});
    layers.push_back(
        {{"data", {{"values", {run}}}},
         {"mark", {{"type", "rule"}, {"color", "#222"}, {"strokeWidth", 2}}},
         {"encoding",
          {{"x", {{"field", "lo"}, {"type", "quantitative"}}}, {"x2", {{"field", "hi"}}}}}});
    x["field"] = "sim";
    layers.push_back(
        {{"data", {{"values", {run}}}},
         {"mark", {{"type", "point"}, {"filled", true}, {"color", "#222"}, {"size", 60}}},
         {"encoding",
          {{"x", x},
           {"tooltip",
            {{{"field", "sim"}, {"title", "this run"}, {"format", ".4g"}},
             {{"field", "lo"}, {"title", "95 % from"}, {"format", ".4g"}},
             {{"field", "hi"}, {"title", "to"}, {"format", ".4g"}}}}}}});
    strips.push_back({{"width", 700}, {"height", 36}, {"layer", layers}});
  }
  if (strips.empty()) return nullptr;
  return vl({{"title",
              {{"text", "Against the plant"},
               {"subtitle",
                "green: the plant's band (tick: its value); black: this run, 95 % "
                "interval"}}},
             {"vconcat", strips}});
}

}  // namespace pdem::report
