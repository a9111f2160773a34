// SPDX-License-Identifier: Apache-2.0
#include "cli/screen_output.hpp"

#include <fmt/format.h>

#include "analysis/screen_kpis.hpp"

namespace pdem {

void print_screen_summary(const Model& m, const ScreenInfo& s) {
  fmt::print(
      "screen: {} rolls over {:.3f} m, {} domain {:.3f} m wide, feed {:.4g} t/h per screen "
      "({:.4g} kg/s simulated)\n",
      s.rolls, s.deck_length, s.domain, s.simulated_width, s.feed_tph,
      m.factories.front().mass_rate);
  for (const auto& sec : s.sections)
    fmt::print(
        "  {:<12} -> {:<10} {:2d} gaps, {:.3f} m of {:.3f} m, rolls {:.1f} mm at {:.0f} rpm\n",
        sec.name, sec.stream, sec.rolls, sec.built_length, sec.length, 1e3 * sec.roll_diameter,
        sec.speed_rpm);
  if (s.upper_deck.present) {
    const UpperDeckInfo& u = s.upper_deck;
    fmt::print(
        "upper deck ({}): {} rolls over {:.3f} m at {:.4g} deg, {:.3f} m above the lower "
        "deck, from {:.3f} m along it\n",
        u.kind, u.rolls, u.deck_length, u.inclination_deg, u.height, u.start);
    for (const auto& sec : u.sections)
      fmt::print(
          "  {:<12} -> lower deck {:2d} gaps, {:.3f} m of {:.3f} m, rolls {:.1f} mm at {:.0f} "
          "rpm\n",
          sec.name, sec.rolls, sec.built_length, sec.length, 1e3 * sec.roll_diameter,
          sec.speed_rpm);
  }
  if (s.car.present) {
    const CarInfo& c = s.car;
    fmt::print(
        "pallet car: {:.4g} m/s (nominal bed {:.3g} m), floor {:.3f} m long at z = {:.3f} m; "
        "bed measured in {} windows of {:.3g} m from x = {:.3f} m, from {:.3g} s every "
        "{:.3g} s\n",
        c.speed, c.bed_height, c.x_end - c.x_start, c.floor_z, c.windows, c.window_length,
        c.window_x0, c.measure_from, c.measure_interval);
  }
}

int report_screen_kpis(const std::filesystem::path& dir) {
  std::string warning;
  const nlohmann::json k = screen_kpis(dir, &warning);
  const auto& w = k["window"];
  fmt::print("steady window {:.1f}-{:.1f} s ({}){}\n", w["start_s"].get<double>(),
             w["end_s"].get<double>(), w["method"].get<std::string>(),
             w["steady"].get<bool>() ? "" : "  ** NOT STEADY **");
  if (!k.contains("screen")) {
    fmt::print(stderr, "warning: {}\n", warning);
    return 1;
  }
  const auto& s = k["screen"];
  const auto& ci = k["screen_ci95"];
  auto line = [&](const char* key, const char* label, const char* unit, double factor) {
    if (!s.contains(key)) return;
    const auto& v = s[key];
    const auto& c = ci[key];
    if (v.is_null()) {
      fmt::print("  {:<34} {:>10}\n", label, "n/a");
      return;
    }
    std::string err = c.is_null() ? "" : fmt::format(" ± {:.3g}", factor * c.get<double>());
    fmt::print("  {:<34} {:>10.4g}{} {}\n", label, factor * v.get<double>(), err, unit);
  };
  fmt::print("indices per screen (95 % confidence from batch means):\n");
  line("feed_tph", "feed", "t/h", 1.0);
  line("undersize_tph", "undersize", "t/h", 1.0);
  line("onsize_tph", "on-size (product stream)", "t/h", 1.0);
  line("oversize_tph", "oversize", "t/h", 1.0);
  line("total_loss_tph", "product lost (under + over)", "t/h", 1.0);
  line("onsize_contamination_tph", "fines in on-size", "t/h", 1.0);
  line("return_rate", "return rate", "%", 100.0);
  line("fines_removal_efficiency", "fines removal efficiency FRE", "%", 100.0);
  line("product_screening_efficiency", "product screening efficiency PSE", "%", 100.0);
  line("global_screening_efficiency", "global screening efficiency GSE", "%", 100.0);
  const auto& p = k["partition"];
  if (!p["undersize_d50_mm"].is_null())
    fmt::print("  undersize cut d50 {:.2f} mm, Ecart probable {:.2f} mm\n",
               p["undersize_d50_mm"].get<double>(),
               p["undersize_ep_mm"].is_null() ? 0.0 : p["undersize_ep_mm"].get<double>());
  if (k.contains("size_distributions")) {  // what each stream is made of, as a sieve reads it
    const auto& psd = k["size_distributions"];
    auto mm = [](const nlohmann::json& v) {
      return v.is_null() ? std::string("n/a") : fmt::format("{:.2f}", v.get<double>());
    };
    auto pct = [](const nlohmann::json& v) {
      return v.is_null() ? std::string("n/a") : fmt::format("{:.1f} %", 100.0 * v.get<double>());
    };
    fmt::print("stream sizes (d10 / d50 / d90 mm; share 8-16 mm, 9.5-12.5 mm):\n");
    for (const auto& [key, label] :
         {std::pair{"feed", "feed"}, std::pair{"undersize", "undersize"},
          std::pair{"onsize", "on-size"}, std::pair{"oversize", "oversize"}}) {
      if (!psd.contains(key)) continue;
      const auto& q = psd[key];
      fmt::print("  {:<10} {:>6} / {:>6} / {:>6}   {:>7}, {:>7}\n", label, mm(q["d10_mm"]),
                 mm(q["d50_mm"]), mm(q["d90_mm"]), pct(q["share_8_16mm"]),
                 pct(q["share_9_5_12_5mm"]));
    }
  }
  if (k.contains("plant_comparison")) {  // the case's [screen.plant] figures beside the run's
    const auto& pc = k["plant_comparison"];
    const std::string src = pc.value("source", std::string());
    fmt::print("against the plant{}:\n", src.empty() ? "" : " (" + src + ")");
    for (const auto& f : pc["figures"]) {
      const std::string key = f["key"];
      // Fractions in %, flows and sizes as they are.
      const bool frac = !(key.ends_with("_tph") || key.ends_with("_mm"));
      const double u = frac ? 100.0 : 1.0;
      const char* unit = frac ? "%" : key.ends_with("_mm") ? "mm" : "t/h";
      auto num = [&](const nlohmann::json& v, int digits = 4) {
        return v.is_number() ? fmt::format("{:.{}g}", u * v.get<double>(), digits) : std::string();
      };
      std::string plant = num(f["plant_value"]);
      if (!f["plant_low"].is_null() || !f["plant_high"].is_null()) {
        const std::string lo = num(f["plant_low"]), hi = num(f["plant_high"]);
        const std::string band = lo.empty() ? "<= " + hi : hi.empty() ? ">= " + lo : lo + "-" + hi;
        plant += plant.empty() ? band : " (" + band + ")";
      }
      std::string sim = f["simulated"].is_null() ? "n/a" : num(f["simulated"]);
      if (!f["simulated_ci95"].is_null()) sim += " ± " + num(f["simulated_ci95"], 3);
      fmt::print("  {:<30} {:>15} {:<3}  plant {:<24} {}\n", key, sim, unit, plant + " " + unit,
                 f["verdict"].get<std::string>());
    }
  }
  if (k.contains("crushed") && k["crushed"]["count_run"].get<int>() > 0) {
    const auto& c = k["crushed"];
    fmt::print(
        "crushed in the nips: {} pellets in the window ({:.3g} t/h per screen), {} in the run "
        "({:.3g} kg simulated; run.json \"crushed\")\n",
        c["count"].get<int>(), c["tph"].get<double>(), c["count_run"].get<int>(),
        c["kg_run"].get<double>());
  }
  if (k.contains("decks") && k["decks"].is_object()) {  // a double deck, deck by deck
    const auto& u = k["decks"]["upper"];
    const auto& l = k["decks"]["lower"];
    auto pc = [](const nlohmann::json& v) {
      return v.is_number() ? fmt::format("{:.1f} %", 100.0 * v.get<double>()) : std::string("n/a");
    };
    fmt::print(
        "upper deck: {:.4g} t/h through its gaps onto the lower deck, {:.4g} t/h over its end "
        "({} of the fines, {} of the product, {} of the coarse passed; cut d50 {})\n",
        u["passed_tph"].get<double>(), u["over_end_tph"].get<double>(), pc(u["fines_passed_share"]),
        pc(u["product_passed_share"]), pc(u["coarse_passed_share"]),
        u["d50_mm"].is_number() ? fmt::format("{:.2f} mm", u["d50_mm"].get<double>()) : "n/a");
    fmt::print(
        "lower deck: fed {:.4g} t/h, undersize {:.4g} t/h, product {:.4g} t/h; return {}, FRE {}, "
        "PSE {}, fines in its product {}\n",
        l["feed_tph"].get<double>(), l["undersize_tph"].get<double>(),
        l["onsize_tph"].get<double>(), pc(l["return_rate"]), pc(l["fines_removal_efficiency"]),
        pc(l["product_screening_efficiency"]), pc(l["onsize_contamination_share"]));
  }
  if (k.contains("bed") && k["bed"].is_object()) {  // the pallet car's bed (bed.json)
    const auto& b = k["bed"];
    auto pm = [&](const char* key, double f, const char* fmt_num) {
      const auto& v = b[key];
      const auto& c = b[std::string(key) + "_ci95"];
      if (v.is_null()) return std::string("n/a");
      std::string out = fmt::format(fmt::runtime(fmt_num), f * v.get<double>());
      if (!c.is_null()) out += " ± " + fmt::format(fmt::runtime(fmt_num), f * c.get<double>());
      return out;
    };
    fmt::print(
        "the bed on the pallet car ({} windows in {} snapshots, {:.4g}-{:.4g} s; 95 % "
        "intervals over the windows):\n",
        b["windows"].get<int>(), b["snapshots"].get<int>(), b["first_snapshot_s"].get<double>(),
        b["last_snapshot_s"].get<double>());
    fmt::print("  height {} m (solids {} m deep), voidage {}, d50 {} mm, d32 {} mm\n",
               pm("bed_height_m", 1.0, "{:.3f}"), pm("solids_depth_m", 1.0, "{:.3f}"),
               pm("voidage", 1.0, "{:.4f}"), pm("d50_mm", 1.0, "{:.2f}"),
               pm("d32_mm", 1.0, "{:.2f}"));
    fmt::print("  segregation index {}, upper third's mean size / lower third's {}\n",
               pm("segregation_index", 1.0, "{:.3f}"), pm("top_bottom_size_ratio", 1.0, "{:.3f}"));
    fmt::print(
        "  permeability {} m2 (Kozeny-Carman), pressure drop {} Pa at {:.3g} m/s (Ergun) "
        "-> {}/bed.json\n",
        pm("permeability_m2", 1.0, "{:.4g}"), pm("pressure_drop_pa", 1.0, "{:.4g}"),
        b["gas_velocity_m_s"].get<double>(), dir.string());
  }
  fmt::print("sector (x{}): on-size {:.4g} t/h, product lost {:.4g} t/h -> {}/kpis.json\n",
             k["sector_factor"].get<double>(), k["sector"]["onsize_tph"].get<double>(),
             k["sector"]["total_loss_tph"].get<double>(), dir.string());
  if (!warning.empty()) {
    fmt::print(stderr, "warning: {}\n", warning);
    return 1;
  }
  return 0;
}

}  // namespace pdem
