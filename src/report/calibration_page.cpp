// SPDX-License-Identifier: Apache-2.0
// The calibration page: a `pelletdem calibrate --out DIR` folder (calibration.json and one run
// folder per rig and parameter set). The rigs against the laboratory as a table, then a chart
// per rig from the files the rigs leave: the pile profile with its fitted flank, the drum's
// cross-section with shoulder and toe marked, the force against deformation with the Hertz fit,
// the bench's pile along the flow.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "io/csv_table.hpp"
#include "report/pages.hpp"

namespace pdem::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Each parameter set's colour in every chart of the page.
constexpr const char* k_hm_colour = "#1f6fb2";
constexpr const char* k_jkr_colour = "#c0392b";

const char* model_colour(const std::string& model) {
  return model == "hertz_mindlin" ? k_hm_colour : k_jkr_colour;
}

json model_scale() {
  return {{"domain", {"hertz_mindlin", "hertz_mindlin_jkr"}},
          {"range", {k_hm_colour, k_jkr_colour}}};
}

// Rows of calibration.json with the given test (prefix), by run folder.
std::vector<json> rows_of(const json& cal, const std::string& test_prefix) {
  std::vector<json> out;
  for (const auto& r : cal.value("rigs", json::array()))
    if (r.value("test", std::string()).rfind(test_prefix, 0) == 0) out.push_back(r);
  return out;
}

std::set<std::string> folders_of(const std::vector<json>& rows) {
  std::set<std::string> out;
  for (const auto& r : rows)
    if (r.contains("run_folder")) out.insert(r["run_folder"].get<std::string>());
  return out;
}

std::string model_of(const std::vector<json>& rows, const std::string& folder) {
  for (const auto& r : rows)
    if (r.value("run_folder", std::string()) == folder) return r.value("model", std::string());
  return {};
}

double value_of(const std::vector<json>& rows, const std::string& folder,
                const std::string& quantity, const std::string& key = "simulated") {
  for (const auto& r : rows)
    if (r.value("run_folder", std::string()) == folder && r.value("quantity", "") == quantity &&
        r.contains(key) && r[key].is_number())
      return r[key].get<double>();
  return NAN;
}

void summary_table(Page& page, const json& cal) {
  Table t;
  t.header = {"test",   "quantity",   "model", "simulated", "spread",
              "target", "difference", "unit",  "run",       "note"};
  t.numeric = {false, false, false, true, true, true, true, false, false, false};
  for (const auto& r : cal.value("rigs", json::array())) {
    const std::string folder = r.value("run_folder", std::string());
    t.rows.push_back({esc(r.value("test", "")), esc(r.value("quantity", "")),
                      esc(r.value("model", "")), num(r.value("simulated", json())),
                      num(r.value("spread", json()), 3), num(r.value("target", json())),
                      num(r.value("difference", json()), 3), esc(r.value("unit", "")),
                      folder.empty()
                          ? std::string()
                          : "<a href=\"" + esc(folder) + "/report.html\">" + esc(folder) + "</a>",
                      esc(r.value("note", ""))});
  }
  page.html(t.html());
}

// The pile's surface (pile_profile.csv) against the radius, the bins its flank fits used
// marked, and the flank the mean angle gives through their centroid.
void pile_charts(Page& page, const fs::path& dir, const json& cal) {
  const auto rows = rows_of(cal, "angle_of_repose");
  json points = json::array(), lines = json::array();
  for (const std::string& folder : folders_of(rows)) {
    const fs::path f = dir / folder / "pile_profile.csv";
    if (!fs::exists(f)) continue;
    const std::string model = model_of(rows, folder);
    const CsvTable t(f);
    const std::size_t cr = t.column("r_m"), ch = t.column("h_m"), cf = t.column("flank");
    double sx = 0.0, sy = 0.0, lo = 1e300, hi = -1e300;
    int n = 0;
    for (std::size_t k = 0; k < t.rows(); ++k) {
      const double r = 1e3 * t.number(k, cr), h = 1e3 * t.number(k, ch);
      const bool flank = t.number(k, cf) != 0.0;
      points.push_back({{"r", r}, {"h", h}, {"model", model}, {"flank", flank ? "fitted" : "no"}});
      if (flank) sx += r, sy += h, ++n, lo = std::min(lo, r), hi = std::max(hi, r);
    }
    const double angle = value_of(rows, folder, "angle");
    if (n > 0 && std::isfinite(angle)) {
      const double slope = -std::tan(angle * std::numbers::pi / 180.0);
      const double r0 = sx / n, h0 = sy / n;
      for (double r : {lo, hi})
        lines.push_back({{"r", r},
                         {"h", h0 + slope * (r - r0)},
                         {"model", model},
                         {"label", fmt::format("{} {:.1f}°", model, angle)}});
    }
  }
  if (points.empty()) return;
  page.section("pile", "Angle of repose: the pile's profile");
  const json x = {{"field", "r"}, {"type", "quantitative"}, {"title", "radius from the axis (mm)"}};
  const json y = {{"field", "h"}, {"type", "quantitative"}, {"title", "height (mm)"}};
  const json colour = {{"field", "model"}, {"type", "nominal"}, {"scale", model_scale()}};
  json layers = json::array();
  // The fitted bins solid, the rest faint (two layers: opacity by a nominal field warns).
  for (const bool fitted : {false, true})
    layers.push_back(
        {{"data", {{"values", points}}},
         {"transform",
          {{{"filter", fitted ? "datum.flank == 'fitted'" : "datum.flank != 'fitted'"}}}},
         {"mark",
          {{"type", "point"}, {"filled", true}, {"size", 18}, {"opacity", fitted ? 0.9 : 0.25}}},
         {"encoding", {{"x", x}, {"y", y}, {"color", colour}}}});
  if (!lines.empty())
    layers.push_back({{"data", {{"values", lines}}},
                      {"mark", {{"type", "line"}, {"strokeWidth", 2.5}}},
                      {"encoding",
                       {{"x", x},
                        {"y", y},
                        {"color", colour},
                        {"detail", {{"field", "label"}}},
                        {"tooltip", {{"field", "label"}}}}}});
  page.chart("pile-profile", vl({{"width", 640}, {"height", 300}, {"layer", layers}}),
             "The measured surface in every azimuth sector (faint: outside 30-80 % of the "
             "height, not fitted); the lines are the mean angle through the fitted bins.");
}

// The drum's cross-section at the end of each mill run: the pellets (y, z), the mantle, and the
// shoulder and toe (angles from the top in the direction of turning).
void mill_charts(Page& page, const fs::path& dir, const json& cal) {
  const auto rows = rows_of(cal, "tumbling_");
  bool any = false;
  for (const std::string& folder : folders_of(rows)) {
    const fs::path f = dir / folder / "particles.csv";
    const double radius = value_of(rows, folder, "shoulder_angle", "drum_radius_m");
    if (!fs::exists(f) || !std::isfinite(radius)) continue;
    const CsvTable t(f);
    const std::size_t ct = t.column("t"), cy = t.column("y"), cz = t.column("z"),
                      cr = t.column("radius");
    if (t.rows() == 0) continue;
    const double t_end = t.number(t.rows() - 1, ct);
    json pellets = json::array();
    for (std::size_t k = 0; k < t.rows(); ++k)
      if (t.number(k, ct) == t_end)
        pellets.push_back({{"y", 1e3 * t.number(k, cy)},
                           {"z", 1e3 * t.number(k, cz)},
                           {"d", 2e3 * t.number(k, cr)}});
    const double rpm = value_of(rows, folder, "shoulder_angle", "rpm");
    const double sense = std::isfinite(rpm) && rpm < 0.0 ? -1.0 : 1.0;
    auto at = [&](double deg) {
      const double a = deg * std::numbers::pi / 180.0;
      return std::pair<double, double>{-sense * 1e3 * radius * std::sin(a),
                                       1e3 * radius * std::cos(a)};
    };
    json mantle = json::array();
    for (int k = 0; k <= 96; ++k) {
      const auto [yy, zz] = at(360.0 * k / 96.0);
      mantle.push_back({{"y", yy}, {"z", zz}, {"k", k}});
    }
    json marks = json::array();
    const double shoulder = value_of(rows, folder, "shoulder_angle");
    const double toe = value_of(rows, folder, "shoulder_angle", "toe_angle");
    for (const auto& [name, deg] : {std::pair<std::string, double>{"shoulder", shoulder},
                                    std::pair<std::string, double>{"toe", toe}}) {
      if (!std::isfinite(deg)) continue;
      const auto [yy, zz] = at(deg);
      marks.push_back({{"y", yy}, {"z", zz}, {"label", fmt::format("{} {:.0f}°", name, deg)}});
    }
    if (!any) page.section("mill", "Tumbling mill: the drum's cross-section");
    any = true;
    const double lim = 1.1e3 * radius;
    const json x = {{"field", "y"},
                    {"type", "quantitative"},
                    {"title", "y (mm)"},
                    {"scale", {{"domain", {-lim, lim}}}}};
    const json y = {{"field", "z"},
                    {"type", "quantitative"},
                    {"title", "z (mm)"},
                    {"scale", {{"domain", {-lim, lim}}}}};
    json layers = json::array();
    layers.push_back({{"data", {{"values", mantle}}},
                      {"mark", {{"type", "line"}, {"color", "#888"}}},
                      {"encoding", {{"x", x}, {"y", y}, {"order", {{"field", "k"}}}}}});
    layers.push_back({{"data", {{"values", pellets}}},
                      {"mark", {{"type", "circle"}, {"opacity", 0.7}}},
                      {"encoding",
                       {{"x", x},
                        {"y", y},
                        {"size", {{"field", "d"}, {"type", "quantitative"}, {"legend", nullptr}}},
                        {"color", {{"value", model_colour(model_of(rows, folder))}}}}}});
    if (!marks.empty()) {
      layers.push_back({{"data", {{"values", marks}}},
                        {"mark",
                         {{"type", "point"},
                          {"shape", "diamond"},
                          {"size", 160},
                          {"filled", true},
                          {"color", "#222"}}},
                        {"encoding", {{"x", x}, {"y", y}, {"tooltip", {{"field", "label"}}}}}});
      layers.push_back({{"data", {{"values", marks}}},
                        {"mark", {{"type", "text"}, {"dx", 10}, {"align", "left"}}},
                        {"encoding", {{"x", x}, {"y", y}, {"text", {{"field", "label"}}}}}});
    }
    page.chart("mill-" + folder, vl({{"width", 320}, {"height", 320}, {"layer", layers}}),
               fmt::format("{}: the pellets at {:.2f} s seen along the drum's axis; shoulder and "
                           "toe are the means over the tables.",
                           folder, t_end));
  }
}

// force_deformation.csv of each compression run, with its Hertz fit.
void compression_charts(Page& page, const fs::path& dir, const json& cal) {
  const auto rows = rows_of(cal, "compression");
  json values = json::array();
  for (const std::string& folder : folders_of(rows)) {
    const fs::path f = dir / folder / "force_deformation.csv";
    if (!fs::exists(f)) continue;
    const std::string model = model_of(rows, folder);
    const CsvTable t(f);
    const std::size_t ca = t.column("alpha_m"), cf = t.column("force_N"),
                      ch = t.column("hertz_fit_N");
    for (std::size_t k = 0; k < t.rows(); ++k) {
      const double a = 1e3 * t.number(k, ca);
      if (a < 0.0) continue;
      values.push_back({{"alpha", a}, {"F", t.number(k, cf)}, {"model", model}, {"curve", "rig"}});
      values.push_back(
          {{"alpha", a}, {"F", t.number(k, ch)}, {"model", model}, {"curve", "Hertz fit"}});
    }
  }
  if (values.empty()) return;
  page.section("compression", "Compression: force against deformation");
  page.chart(
      "compression-curve",
      vl({{"width", 640},
          {"height", 300},
          {"data", {{"values", values}}},
          {"mark", {{"type", "line"}}},
          {"encoding",
           {{"x",
             {{"field", "alpha"}, {"type", "quantitative"}, {"title", "total deformation α (mm)"}}},
            {"y", {{"field", "F"}, {"type", "quantitative"}, {"title", "load (N)"}}},
            {"color", {{"field", "model"}, {"type", "nominal"}, {"scale", model_scale()}}},
            {"strokeDash",
             {{"field", "curve"},
              {"type", "nominal"},
              {"scale", {{"domain", {"rig", "Hertz fit"}}, {"range", {{1, 0}, {5, 4}}}}}}},
            {"detail", {{"field", "curve"}}}}}}),
      "The upper platen's load; dashed: F = E √d α^{3/2} / 3 with the fitted E.");
}

// bench_profile.csv of each handling-bench run: the pile's height along the flow per band.
void bench_charts(Page& page, const fs::path& dir, const json& cal) {
  const auto rows = rows_of(cal, "handling_bench");
  json values = json::array();
  for (const std::string& folder : folders_of(rows)) {
    const fs::path f = dir / folder / "bench_profile.csv";
    if (!fs::exists(f)) continue;
    const std::string model = model_of(rows, folder);
    const CsvTable t(f);
    const std::size_t cb = t.column("band"), cx = t.column("x_m"), ch = t.column("h_m");
    for (std::size_t k = 0; k < t.rows(); ++k)
      values.push_back({{"x", 1e3 * t.number(k, cx)},
                        {"h", 1e3 * t.number(k, ch)},
                        {"model", model},
                        {"series", fmt::format("{} band {}", model, t.text(k, cb))}});
  }
  if (values.empty()) return;
  page.section("bench", "Handling bench: the pile along the flow");
  page.chart("bench-profile",
             vl({{"width", 640},
                 {"height", 260},
                 {"data", {{"values", values}}},
                 {"mark", {{"type", "line"}, {"point", true}}},
                 {"encoding",
                  {{"x", {{"field", "x"}, {"type", "quantitative"}, {"title", "x (mm)"}}},
                   {"y", {{"field", "h"}, {"type", "quantitative"}, {"title", "height (mm)"}}},
                   {"color", {{"field", "model"}, {"type", "nominal"}, {"scale", model_scale()}}},
                   {"detail", {{"field", "series"}}},
                   {"tooltip", {{"field", "series"}}}}}}),
             "The highest sphere top in 20 mm bins along the flow, one line per band across it.");
}

}  // namespace

bool is_calibration_dir(const fs::path& dir) {
  return fs::exists(dir / "calibration.json");
}

void build_calibration_page(Page& page, const fs::path& dir) {
  const auto cal = read_json(dir / "calibration.json");
  if (!cal) return;
  page.section("rigs", "Rigs against the laboratory");
  page.text(
      "Every rig under each parameter set, its value with its spread, the laboratory's target "
      "and the difference; each run's own report is linked.");
  summary_table(page, *cal);
  pile_charts(page, dir, *cal);
  mill_charts(page, dir, *cal);
  compression_charts(page, dir, *cal);
  bench_charts(page, dir, *cal);
}

}  // namespace pdem::report
