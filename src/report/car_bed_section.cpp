// SPDX-License-Identifier: Apache-2.0
// The run page's section on the bed a roller feeder lays on the pallet car (bed.json,
// bed_section.csv): the bed's figures, voidage and pellet size by height, permeability and
// pressure drop layer by layer, and the formed bed cut across the middle of the width.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "io/csv_table.hpp"
#include "report/html.hpp"
#include "report/pages.hpp"

namespace pdem::report {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

std::string pm(const json& o, const std::string& key, int sig = 4, double f = 1.0) {
  const json v = o.value(key, json()), c = o.value(key + "_ci95", json());
  if (!v.is_number()) return "–";
  std::string s = num(f * v.get<double>(), sig);
  if (c.is_number()) s += " ± " + num(f * c.get<double>(), 2);
  return s;
}

// Pellet diameter (mm) to a colour from blue (fine) through green to red (coarse), over [lo, hi].
std::string size_colour(double d, double lo, double hi) {
  const double t = std::clamp(hi > lo ? (d - lo) / (hi - lo) : 0.5, 0.0, 1.0);
  const int r = static_cast<int>(std::lround(255 * std::clamp(2.0 * t - 0.6, 0.0, 1.0)));
  const int g = static_cast<int>(std::lround(200 * (1.0 - std::fabs(2.0 * t - 1.0)) + 40));
  const int b = static_cast<int>(std::lround(255 * std::clamp(1.2 - 2.0 * t, 0.0, 1.0)));
  return fmt::format("#{:02x}{:02x}{:02x}", r, g, b);
}

// The formed bed cut by the plane across the middle of the width, to scale (bed_section.csv).
std::string section_svg(const CsvTable& t, const json& bed, const json& car, double* lo_mm,
                        double* hi_mm) {
  const std::size_t cx = t.column("x_m"), cz = t.column("z_m"), cr = t.column("cut_radius_m"),
                    cd = t.column("diameter_mm");
  if (t.rows() == 0) return {};
  double x0 = 1e300, x1 = -1e300, z1 = -1e300, lo = 1e300, hi = 0.0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    x0 = std::min(x0, t.number(i, cx) - t.number(i, cr));
    x1 = std::max(x1, t.number(i, cx) + t.number(i, cr));
    z1 = std::max(z1, t.number(i, cz) + t.number(i, cr));
    lo = std::min(lo, t.number(i, cd));
    hi = std::max(hi, t.number(i, cd));
  }
  const double floor = bed.value("floor_z_m", 0.0);
  x0 = std::min(x0, car.value("x_start_m", x0));
  x1 = std::max(x1, car.value("x_end_m", x1));
  const double width_px = 1000.0, px = width_px / (x1 - x0);
  const double height_px = (z1 - floor) * px + 30.0;
  auto X = [&](double x) { return (x - x0) * px; };
  auto Y = [&](double z) { return (z1 - z) * px + 10.0; };
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {0:.0f} {1:.0f}\" width=\"{0:.0f}\" "
      "height=\"{1:.0f}\" font-family=\"sans-serif\" font-size=\"12\"><rect width=\"{0:.0f}\" "
      "height=\"{1:.0f}\" fill=\"white\"/>",
      width_px, height_px);
  // The measuring windows, shaded.
  const double wx0 = car.value("window_x0_m", x0), wl = car.value("window_length_m", 0.0);
  const int nw = car.value("windows", 0);
  for (int k = 0; k < nw; ++k)
    s += fmt::format(
        "<rect x=\"{:.1f}\" y=\"0\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\" "
        "fill-opacity=\"0.08\" stroke=\"#999\" stroke-dasharray=\"4 3\"/>",
        X(wx0 + k * wl), wl * px, Y(floor), k % 2 ? "#1f4e9c" : "#9c1f4e");
  for (std::size_t i = 0; i < t.rows(); ++i)
    s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.2f}\" fill=\"{}\"/>",
                     X(t.number(i, cx)), Y(t.number(i, cz)), t.number(i, cr) * px,
                     size_colour(t.number(i, cd), lo, hi));
  s += fmt::format(
      "<line x1=\"0\" y1=\"{0:.1f}\" x2=\"{1:.0f}\" y2=\"{0:.1f}\" stroke=\"#6b4f2a\" "
      "stroke-width=\"3\"/>",
      Y(floor), width_px);
  s += fmt::format(
      "<text x=\"4\" y=\"{:.1f}\" fill=\"#6b4f2a\">the car's floor, moving → (x from {:.3f} to "
      "{:.3f} m)</text></svg>",
      Y(floor) + 16, x0, x1);
  *lo_mm = lo;
  *hi_mm = hi;
  return s;
}

}  // namespace

void car_bed_section(Page& page, const fs::path& dir, const json& run, const json& kpis) {
  page.section("car-bed", "The bed on the pallet car");
  const auto bed = read_json(dir / "bed.json");
  if (!kpis.contains("bed") || !kpis["bed"].is_object() || !bed) {
    page.text(
        "No bed measured (bed.json): the run has no particle snapshot from the car's "
        "measure_from on.");
    return;
  }
  const json& b = kpis["bed"];
  const json car = run["screen"].value("car", json::object());
  page.html(facts(
      {{"bed height", pm(b, "bed_height_m", 3, 1e3) + " mm"},
       {"solids (the load as a depth of solid)", pm(b, "solids_depth_m", 3, 1e3) + " mm"},
       {"voidage", pm(b, "voidage", 4)},
       {"d50 / d32", pm(b, "d50_mm", 4) + " / " + pm(b, "d32_mm", 4) + " mm"},
       {"segregation index", pm(b, "segregation_index", 3)},
       {"upper third's mean size / lower third's", pm(b, "top_bottom_size_ratio", 3)},
       {"permeability (Kozeny–Carman)", pm(b, "permeability_m2", 4) + " m²"},
       {"pressure drop (Ergun)", pm(b, "pressure_drop_pa", 4) + " Pa at " +
                                     num(b.value("gas_velocity_m_s", json()), 3) + " m/s"},
       {"measured", fmt::format("{} windows of {} m in {} snapshots, {}–{} s",
                                b.value("windows", 0), num(car.value("window_length_m", json())),
                                b.value("snapshots", 0), num(b.value("first_snapshot_s", json())),
                                num(b.value("last_snapshot_s", json())))}}));
  page.html(
      "<p class=\"caption\">95 % intervals (Student t) over the windows. The bed reaches up to "
      "the last layer, counted from the floor, whose voidage is below " +
      num((*bed).value("surface_voidage", json()), 2) +
      "; the solids are the pellets' exact volumes in each layer and window (bed.json, "
      "bed_profile.csv).</p>");
  // Voidage and mean size by height, with their intervals; the size inside the bed only (above
  // its surface a layer holds a few pellets, some windows none, and their mean says little).
  const json surface = (*bed).value("surface_voidage", json());
  const double in_bed = surface.is_number() ? surface.get<double>() : 1.0;
  json values = json::array();
  for (const auto& l : (*bed)["layers"]) {
    const double z = 500.0 * (l["z_low_m"].get<double>() + l["z_high_m"].get<double>());
    auto add = [&](const char* what, const char* key) {
      const json v = l.value(key, json()), c = l.value(std::string(key) + "_ci95", json());
      if (!v.is_number()) return;
      const double x = v.get<double>(), h = c.is_number() ? c.get<double>() : 0.0;
      values.push_back(
          {{"height_mm", z}, {"what", what}, {"value", x}, {"lo", x - h}, {"hi", x + h}});
    };
    add("voidage", "voidage");
    const json v = l.value("voidage", json());
    if (v.is_number() && v.get<double>() < in_bed) add("mean pellet size (mm)", "d_mean_mm");
  }
  if (!values.empty())
    page.chart("chart-car-bed",
               vl({{"data", {{"values", values}}},
                   {"facet",
                    {{"column",
                      {{"field", "what"},
                       {"type", "nominal"},
                       {"title", nullptr},
                       {"sort", {"voidage", "mean pellet size (mm)"}}}}}},
                   {"resolve", {{"scale", {{"x", "independent"}}}}},
                   {"spec",
                    {{"width", 330},
                     {"height", 300},
                     {"layer",
                      {{{"mark", {{"type", "rule"}, {"color", "#999"}}},
                        {"encoding",
                         {{"x", {{"field", "lo"}, {"type", "quantitative"}, {"title", nullptr}}},
                          {"x2", {{"field", "hi"}}},
                          {"y", {{"field", "height_mm"}, {"type", "quantitative"}}}}}},
                       {{"mark", {{"type", "line"}, {"point", true}}},
                        {"encoding",
                         {{"x",
                           {{"field", "value"},
                            {"type", "quantitative"},
                            {"title", nullptr},
                            {"scale", {{"zero", false}}}}},
                          {"y",
                           {{"field", "height_mm"},
                            {"type", "quantitative"},
                            {"title", "height above the floor (mm)"}}},
                          {"order", {{"field", "height_mm"}}},
                          {"tooltip",
                           {{{"field", "height_mm"}},
                            {{"field", "value"}, {"format", ".4g"}},
                            {{"field", "lo"}, {"format", ".4g"}},
                            {{"field", "hi"}, {"format", ".4g"}}}}}}}}}}}}),
               "Layer by layer from the car's floor: the mean over the windows, grey bars the 95 % "
               "intervals.");
  Table t;
  t.header = {"height (mm)",        "voidage", "mean size (mm)", "d50 (mm)", "permeability (m²)",
              "pressure drop (Pa)", "windows"};
  t.numeric.assign(t.header.size(), true);
  for (const auto& l : (*bed)["layers"])
    t.rows.push_back(
        {num(1e3 * l["z_low_m"].get<double>(), 4) + "–" + num(1e3 * l["z_high_m"].get<double>(), 4),
         pm(l, "voidage", 4), pm(l, "d_mean_mm", 4), pm(l, "d50_mm", 4),
         num(l.value("permeability_m2", json()), 3), num(l.value("pressure_drop_pa", json()), 3),
         std::to_string(l.value("windows", 0))});
  page.html("<details><summary>bed_profile.csv, layer by layer</summary>" + t.html() +
            "</details>");
  if (fs::exists(dir / "bed_section.csv")) {
    double lo = 0.0, hi = 0.0;
    const std::string svg = section_svg(CsvTable(dir / "bed_section.csv"), *bed, car, &lo, &hi);
    if (!svg.empty())
      page.html("<figure>" + svg + "</figure><p class=\"caption\">" +
                esc(fmt::format("The bed at t = {} s cut by the plane across the middle of the "
                                "width, to scale; pellets coloured by diameter from blue ({} mm) "
                                "to red ({} mm); the measuring windows shaded.",
                                num(b.value("section_t_s", json())), num(lo, 3), num(hi, 3))) +
                "</p>");
  }
}

}  // namespace pdem::report
