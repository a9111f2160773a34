// SPDX-License-Identifier: Apache-2.0
// The charts of a study page, drawn from the charts.json that `pelletdem doe analyze` writes.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "report/pages.hpp"

namespace pdem::report {

using nlohmann::json;

namespace {

constexpr const char* k_sig = "#1f6fb2";
constexpr const char* k_not = "#a9b4c0";

json significance_colour() {
  return {{"field", "significant"},
          {"type", "nominal"},
          {"title", "significant"},
          {"scale", {{"domain", {true, false}}, {"range", {k_sig, k_not}}}},
          {"legend", {{"labelExpr", "datum.value ? 'yes' : 'no'"}}}};
}

std::string values_title(const json& c) {
  return c.value("values", std::string()) == "effect" ? "effect" : "standardised effect";
}

double number_or(const json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

}  // namespace

json pareto_chart(const json& charts, const json& analysis) {
  if (!charts.contains("pareto")) return nullptr;
  const json& p = charts["pareto"];
  json bars = json::array(), order = json::array();
  for (const auto& b : p.value("bars", json::array())) {
    bars.push_back({{"term", b.value("term", std::string())},
                    {"value", std::fabs(number_or(b, "value", 0.0))},
                    {"effect", b.value("effect", json())},
                    {"significant", b.value("significant", false)}});
    order.push_back(b.value("term", std::string()));
  }
  if (bars.empty()) return nullptr;
  const double ref = number_or(p, "reference", 0.0);
  const double alpha = number_or(charts, "alpha", 0.05);
  std::string sub = fmt::format("reference line {} = t(1 − α/2 = {}, {} df)", num(ref),
                                num(1 - alpha / 2, 4), num(p.value("df", json())));
  if (charts.value("method", std::string()) == "lenth")
    sub += fmt::format("; Lenth PSE {}, ME {}, SME {} (effect units)", num(p.value("pse", json())),
                       num(p.value("margin_of_error", json())),
                       num(p.value("simultaneous_margin_of_error", json())));
  const json x = {
      {"field", "value"}, {"type", "quantitative"}, {"title", "|" + values_title(p) + "|"}};
  json layers = json::array();
  layers.push_back(
      {{"mark", {{"type", "bar"}, {"height", {{"band", 0.75}}}}},
       {"encoding",
        {{"y", {{"field", "term"}, {"type", "nominal"}, {"sort", order}, {"title", "term"}}},
         {"x", x},
         {"color", significance_colour()},
         {"tooltip",
          json::array({{{"field", "term"}},
                       {{"field", "value"}, {"format", ".4g"}, {"title", "|standardised|"}},
                       {{"field", "effect"}, {"format", ".4g"}}})}}}});
  layers.push_back(
      {{"data", {{"values", json::array({{{"ref", ref}, {"label", num(ref)}}})}}},
       {"mark",
        {{"type", "rule"}, {"color", "#c0392b"}, {"strokeDash", {5, 3}}, {"strokeWidth", 1.5}}},
       {"encoding", {{"x", {{"field", "ref"}, {"type", "quantitative"}}}}}});
  layers.push_back(
      {{"data", {{"values", json::array({{{"ref", ref}, {"label", num(ref)}}})}}},
       {"mark", {{"type", "text"}, {"color", "#c0392b"}, {"align", "left"}, {"dx", 3}, {"y", -6}}},
       {"encoding",
        {{"x", {{"field", "ref"}, {"type", "quantitative"}}}, {"text", {{"field", "label"}}}}}});
  return vl({{"title",
              {{"text", "Pareto chart of the standardised effects (" +
                            analysis.value("response", std::string("response")) + ")"},
               {"subtitle", sub}}},
             {"width", 520},
             {"height", std::min(420.0, 22.0 * static_cast<double>(bars.size()) + 20.0)},
             {"data", {{"values", bars}}},
             {"layer", layers}});
}

json normal_chart(const json& charts, const std::string& which) {
  if (!charts.contains(which)) return nullptr;
  const json& c = charts[which];
  const bool half = which == "half_normal";
  json pts = json::array();
  double lo = 0.0, hi = 0.0;  // normal scores
  for (const auto& q : c.value("points", json::array())) {
    const double v = half ? std::fabs(number_or(q, "value", 0.0)) : number_or(q, "value", 0.0);
    lo = std::min(lo, number_or(q, "score", 0.0));
    hi = std::max(hi, number_or(q, "score", 0.0));
    pts.push_back({{"term", q.value("term", std::string())},
                   {"value", v},
                   {"score", q.value("score", json())},
                   {"effect", q.value("effect", json())},
                   {"significant", q.value("significant", false)}});
  }
  if (pts.empty()) return nullptr;
  // The line of no effect, value = score x sd, over the scores of the points.
  const double sd = number_or(c, "line_sd", 1.0);
  const double pad = 0.1 * (hi - lo + 1e-12), s0 = half ? 0.0 : lo - pad, s1 = hi + pad;
  const json line =
      json::array({{{"value", s0 * sd}, {"score", s0}}, {{"value", s1 * sd}, {"score", s1}}});
  const std::string xt = (half ? "|" : "") + values_title(c) + (half ? "|" : "");
  const json x = {{"field", "value"}, {"type", "quantitative"}, {"title", xt}};
  const json y = {{"field", "score"},
                  {"type", "quantitative"},
                  {"title", half ? "half-normal score" : "normal score"}};
  json layers = json::array();
  layers.push_back({{"data", {{"values", line}}},
                    {"mark", {{"type", "line"}, {"color", "#c0392b"}, {"strokeWidth", 1.2}}},
                    {"encoding", {{"x", x}, {"y", y}}}});
  layers.push_back({{"data", {{"values", pts}}},
                    {"mark", {{"type", "point"}, {"filled", true}, {"size", 55}}},
                    {"encoding",
                     {{"x", x},
                      {"y", y},
                      {"color", significance_colour()},
                      {"tooltip", json::array({{{"field", "term"}},
                                               {{"field", "value"}, {"format", ".4g"}},
                                               {{"field", "effect"}, {"format", ".4g"}},
                                               {{"field", "score"}, {"format", ".3f"}}})}}}});
  layers.push_back(
      {{"data", {{"values", pts}}},
       {"transform", json::array({{{"filter", "datum.significant"}}})},
       {"mark", {{"type", "text"}, {"align", "left"}, {"dx", 6}, {"fontWeight", "bold"}}},
       {"encoding", {{"x", x}, {"y", y}, {"text", {{"field", "term"}}}}}});
  return vl({{"title",
              {{"text", half ? "Half-normal plot of the effects" : "Normal plot of the effects"},
               {"subtitle",
                fmt::format("line: no effect (slope 1/{}); labelled: significant", num(sd))}}},
             {"width", 380},
             {"height", 300},
             {"layer", layers}});
}

json main_effects_chart(const json& charts, const std::string& response) {
  if (!charts.contains("main_effects")) return nullptr;
  const json& m = charts["main_effects"];
  json rows = json::array(), names = json::array();
  for (const auto& f : m.value("factors", json::array())) {
    const std::string name =
        f.value("letter", std::string()) + ": " + f.value("name", std::string());
    names.push_back(name);
    for (const auto& l : f.value("levels", json::array()))
      rows.push_back({{"factor", name},
                      {"level", l.value("level", json())},
                      {"mean", l.value("mean", json())},
                      {"n", l.value("n", json())},
                      {"coded", l.value("coded", json())}});
  }
  if (rows.empty()) return nullptr;
  const json x = {{"field", "level"},
                  {"type", "quantitative"},
                  {"title", nullptr},
                  {"scale", {{"zero", false}, {"nice", false}}}};
  const json y = {{"field", "mean"},
                  {"type", "quantitative"},
                  {"title", "mean of " + response},
                  {"scale", {{"zero", false}}}};
  json layers = json::array();
  layers.push_back(
      {{"mark", {{"type", "line"}, {"point", {{"filled", true}, {"size", 50}}}, {"color", k_sig}}},
       {"encoding",
        {{"x", x},
         {"y", y},
         {"tooltip", json::array({{{"field", "factor"}},
                                  {{"field", "level"}},
                                  {{"field", "mean"}, {"format", ".4g"}},
                                  {{"field", "n"}, {"title", "runs"}}})}}}});
  if (m.contains("grand_mean") && m["grand_mean"].is_number())
    layers.push_back(
        {{"mark", {{"type", "rule"}, {"color", "#888"}, {"strokeDash", {4, 3}}}},
         {"encoding", {{"y", {{"datum", m["grand_mean"]}, {"type", "quantitative"}}}}}});
  return vl(
      {{"title",
        {{"text", "Main effects plot (data means)"},
         {"subtitle", "dashed: grand mean " + num(m.value("grand_mean", json()))}}},
       {"data", {{"values", rows}}},
       {"facet", {{"field", "factor"}, {"type", "nominal"}, {"title", nullptr}, {"sort", names}}},
       {"columns", 4},
       {"spec", {{"width", 170}, {"height", 170}, {"layer", layers}}},
       {"resolve", {{"scale", {{"x", "independent"}}}}}});
}

json interaction_chart(const json& charts, const std::string& response) {
  if (!charts.contains("interactions")) return nullptr;
  json rows = json::array(), names = json::array();
  for (const auto& p : charts["interactions"].value("pairs", json::array())) {
    const std::string name =
        fmt::format("{}{}: {} × {}", p.value("a", std::string()), p.value("b", std::string()),
                    p.value("a_name", std::string()), p.value("b_name", std::string()));
    names.push_back(name);
    const json al = p.value("a_levels", json::array()), bl = p.value("b_levels", json::array());
    const json means = p.value("means", json::array()), n = p.value("n", json::array());
    for (std::size_t i = 0; i < 2 && i < al.size(); ++i)
      for (std::size_t j = 0; j < 2 && j < bl.size(); ++j) {
        if (i >= means.size() || j >= means[i].size() || !means[i][j].is_number()) continue;
        rows.push_back({{"pair", name},
                        {"a", al[i]},
                        {"b", j == 0 ? "low" : "high"},
                        {"b_level", p.value("b_name", std::string()) + " = " + num(bl[j])},
                        {"mean", means[i][j]},
                        {"n", i < n.size() && j < n[i].size() ? n[i][j] : json()}});
      }
  }
  if (rows.empty()) return nullptr;
  const json x = {{"field", "a"},
                  {"type", "quantitative"},
                  {"title", nullptr},
                  {"scale", {{"zero", false}, {"nice", false}}}};
  return vl(
      {{"title",
        {{"text", "Interaction plots (data means)"},
         {"subtitle",
          "x: the first factor of the pair; lines: the second at its low and high level"}}},
       {"data", {{"values", rows}}},
       {"facet", {{"field", "pair"}, {"type", "nominal"}, {"title", nullptr}, {"sort", names}}},
       {"columns", 4},
       {"spec",
        {{"width", 170},
         {"height", 170},
         {"mark", {{"type", "line"}, {"point", {{"filled", true}, {"size", 45}}}}},
         {"encoding",
          {{"x", x},
           {"y",
            {{"field", "mean"},
             {"type", "quantitative"},
             {"title", "mean of " + response},
             {"scale", {{"zero", false}}}}},
           {"color",
            {{"field", "b"},
             {"type", "nominal"},
             {"title", "second factor"},
             {"scale", {{"domain", {"low", "high"}}, {"range", {"#e08214", k_sig}}}}}},
           {"tooltip", json::array({{{"field", "pair"}},
                                    {{"field", "a"}, {"title", "first factor"}},
                                    {{"field", "b_level"}, {"title", "second factor"}},
                                    {{"field", "mean"}, {"format", ".4g"}},
                                    {{"field", "n"}, {"title", "runs"}}})}}}}},
       {"resolve", {{"scale", {{"x", "independent"}}}}}});
}

json cube_chart(const json& charts, const std::string& response) {
  if (!charts.contains("cube")) return nullptr;
  const json& c = charts["cube"];
  const json factors = c.value("factors", json::array());
  const std::size_t k = factors.size();
  if (k == 0 || k > 3) return nullptr;
  // Corner (a, b, c) in coded units drawn at (a + 0.55 c, b + 0.42 c).
  auto at = [k](const json& coded) {
    double v[3] = {0, 0, 0};
    for (std::size_t i = 0; i < k && i < coded.size(); ++i) v[i] = coded[i].get<double>();
    return std::pair{v[0] + 0.55 * v[2], v[1] + 0.42 * v[2]};
  };
  json corners = json::array(), edges = json::array();
  const json list = c.value("corners", json::array());
  for (const auto& q : list) {
    const auto [x, y] = at(q["coded"]);
    std::string levels;
    for (std::size_t i = 0; i < k && i < q["levels"].size(); ++i)
      levels += (levels.empty() ? "" : ", ") + factors[i].value("name", std::string()) + " " +
                num(q["levels"][i]);
    corners.push_back(
        {{"x", x},
         {"y", y},
         {"mean", q.value("mean", json())},
         {"fitted", q.value("fitted", json())},
         {"n", q.value("n", json())},
         {"levels", levels},
         {"label", num(q.value("mean", json())) + " (" + num(q.value("fitted", json())) + ")"}});
  }
  for (std::size_t i = 0; i < list.size(); ++i)
    for (std::size_t j = i + 1; j < list.size(); ++j) {
      int differ = 0;
      for (std::size_t d = 0; d < k; ++d) differ += list[i]["coded"][d] != list[j]["coded"][d];
      if (differ != 1) continue;
      const auto [x1, y1] = at(list[i]["coded"]);
      const auto [x2, y2] = at(list[j]["coded"]);
      edges.push_back({{"x", x1}, {"y", y1}, {"x2", x2}, {"y2", y2}});
    }
  if (corners.empty()) return nullptr;
  // Factor names along the three edges that leave the (-1, -1, -1) corner.
  json labels = json::array();
  for (std::size_t i = 0; i < k; ++i) {
    const json& f = factors[i];
    const std::string t = f.value("letter", std::string()) + ": " + f.value("name", std::string()) +
                          "  " + num(f.value("low", json())) + " → " + num(f.value("high", json()));
    json mid = json::array({-1.0, -1.0, -1.0});  // C: along the lower right depth edge
    if (i == 2) mid[0] = 1.0;
    mid[i] = 0.0;
    auto [x, y] = at(mid);
    if (i == 0) y -= 0.3;
    if (i == 1) x -= 0.22;
    if (i == 2) x += 0.1, y -= 0.12;
    labels.push_back({{"x", x},
                      {"y", y},
                      {"text", t},
                      {"angle", i == 1 ? 270 : 0},
                      {"align", i == 2 ? "left" : "center"}});
  }
  const json X = {{"field", "x"},
                  {"type", "quantitative"},
                  {"axis", nullptr},
                  {"scale", {{"domain", {-2.1, 2.7}}}}};
  const json Y = {{"field", "y"},
                  {"type", "quantitative"},
                  {"axis", nullptr},
                  {"scale", {{"domain", {-1.95, 1.75}}}}};
  json layers = json::array();
  layers.push_back(
      {{"data", {{"values", edges}}},
       {"mark", {{"type", "rule"}, {"color", "#7a848f"}}},
       {"encoding", {{"x", X}, {"y", Y}, {"x2", {{"field", "x2"}}}, {"y2", {{"field", "y2"}}}}}});
  layers.push_back({{"data", {{"values", corners}}},
                    {"mark", {{"type", "point"}, {"filled", true}, {"color", k_sig}, {"size", 60}}},
                    {"encoding",
                     {{"x", X},
                      {"y", Y},
                      {"tooltip", json::array({{{"field", "levels"}},
                                               {{"field", "mean"}, {"format", ".4g"}},
                                               {{"field", "fitted"}, {"format", ".4g"}},
                                               {{"field", "n"}, {"title", "runs"}}})}}}});
  layers.push_back(
      {{"data", {{"values", corners}}},
       {"mark", {{"type", "text"}, {"dy", -11}, {"fontWeight", "bold"}, {"fontSize", 12}}},
       {"encoding", {{"x", X}, {"y", Y}, {"text", {{"field", "label"}}}}}});
  for (const auto& l : labels)
    layers.push_back({{"data", {{"values", json::array({l})}}},
                      {"mark",
                       {{"type", "text"},
                        {"angle", l["angle"]},
                        {"align", l["align"]},
                        {"color", "#3b4652"},
                        {"fontSize", 11}}},
                      {"encoding", {{"x", X}, {"y", Y}, {"text", {{"field", "text"}}}}}});
  return vl(
      {{"title",
        {{"text", "Cube plot (" + response + ")"},
         {"subtitle", "at each corner: data mean (model value, other factors at their centre)"}}},
       {"width", 440},
       {"height", 360},
       {"view", {{"stroke", nullptr}}},
       {"layer", layers}});
}

json compare_chart(const json& bars, const std::string& first) {
  return vl(
      {{"title",
        {{"text", "Differences to " + first},
         {"subtitle", "relative difference, %; outlined: beyond the combined 95 % intervals"}}},
       {"data", {{"values", bars}}},
       {"width", 640},
       {"mark", {{"type", "bar"}}},
       {"encoding",
        {{"y", {{"field", "index"}, {"type", "nominal"}, {"sort", nullptr}, {"title", nullptr}}},
         {"yOffset", {{"field", "design"}, {"type", "nominal"}}},
         {"x",
          {{"field", "relative"},
           {"type", "quantitative"},
           {"title", "difference to " + first + " (%)"}}},
         {"color", {{"field", "design"}, {"type", "nominal"}, {"title", "design"}}},
         {"stroke", {{"value", "#1d2530"}}},
         {"strokeWidth",
          {{"condition", {{"test", "datum.beyond_ci95"}, {"value", 2}}}, {"value", 0}}},
         {"tooltip",
          json::array(
              {{{"field", "index"}},
               {{"field", "design"}},
               {{"field", "relative"}, {"format", "+.3g"}, {"title", "difference (%)"}}})}}}});
}

}  // namespace pdem::report
