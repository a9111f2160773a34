// SPDX-License-Identifier: Apache-2.0
// The report page of one run: the case, flows, partition, indices, mass balance, run time and a
// picture of the screen.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>

#include "io/csv_table.hpp"
#include "report/pages.hpp"
#include "report/snapshot.hpp"

namespace pdem::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string text_of(const json& j, const std::string& key, const std::string& fallback = "–") {
  if (!j.contains(key)) return fallback;
  const json& v = j[key];
  return v.is_string() ? esc(v.get<std::string>()) : json_html(v);
}

// The feed as the factory inserted it: classes, sizes, mass by category.
std::vector<std::pair<std::string, std::string>> feed_facts(const fs::path& dir, const json& sc) {
  std::vector<std::pair<std::string, std::string>> f;
  if (sc.contains("feed_tph")) f.emplace_back("rate", num(sc["feed_tph"]) + " t/h per screen");
  const double w = sc.value("width_m", 0.0), sw = sc.value("simulated_width_m", 0.0);
  if (sc.contains("feed_tph") && w > 0 && sw > 0)
    f.emplace_back("simulated", num(sc["feed_tph"].get<double>() * sw / w / 3.6) + " kg/s over " +
                                    num(sw) + " m");
  if (!fs::exists(dir / "classes.csv")) return f;
  const CsvTable t(dir / "classes.csv");
  const std::size_t cd = t.column("diameter_mm");
  const std::size_t ckg = t.has("inserted_kg") ? t.column("inserted_kg") : t.column("diameter_mm");
  const double fines = sc.value("fines_below_mm", 8.0), coarse = sc.value("coarse_above_mm", 18.0);
  double dlo = 1e300, dhi = 0, kg = 0, cat[3] = {0, 0, 0};
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const double d = t.number(r, cd), m = t.has("inserted_kg") ? t.number(r, ckg) : 0.0;
    dlo = std::min(dlo, d);
    dhi = std::max(dhi, d);
    kg += m;
    cat[d < fines ? 0 : d > coarse ? 2 : 1] += m;
  }
  if (t.rows() == 0) return f;
  f.emplace_back("size classes",
                 fmt::format("{} from {} to {} mm", t.rows(), num(dlo, 3), num(dhi, 3)));
  if (kg > 0)
    f.emplace_back("inserted", fmt::format("{} kg: fines {} %, product {} %, coarse {} %", num(kg),
                                           num(100 * cat[0] / kg, 3), num(100 * cat[1] / kg, 3),
                                           num(100 * cat[2] / kg, 3)));
  return f;
}

void case_section(Page& page, const fs::path& dir, const json& run) {
  page.section("case", "The case");
  const json sc = run.value("screen", json::object());
  std::string h = "<div class=\"grid\">";
  if (!sc.empty()) {
    std::string sections;
    for (const auto& s : sc.value("sections", json::array()))
      sections += (sections.empty() ? "" : ", ") + esc(s.value("name", std::string()));
    h += "<div><h3>Screen</h3>" +
         facts({{"deck", fmt::format("{} rolls over {} m at {}°", text_of(sc, "rolls"),
                                     num(sc.value("deck_length_m", json()), 4),
                                     num(sc.value("inclination_deg", json()), 3))},
                {"width",
                 fmt::format("{} m; simulated {} m ({} domain)", num(sc.value("width_m", json())),
                             num(sc.value("simulated_width_m", json())), text_of(sc, "domain"))},
                {"sections", sections},
                {"size classes", fmt::format("fines &lt; {} mm, coarse &gt; {} mm",
                                             num(sc.value("fines_below_mm", json()), 3),
                                             num(sc.value("coarse_above_mm", json()), 3))},
                {"sector", "× " + num(sc.value("sector_factor", json())) + " screens"}}) +
         "</div>";
    h += "<div><h3>Feed</h3>" + facts(feed_facts(dir, sc)) + "</div>";
  }
  const double dt = run.value("dt", 0.0);
  const json contact = run.value("contact", json::object());
  h += "<div><h3>Physics</h3>" +
       facts({{"contact model", contact.empty()
                                    ? std::string("(not in run.json)")
                                    : text_of(contact, "model") + ", rolling resistance " +
                                          text_of(contact, "rolling")},
              {"time step", fmt::format("{} s ({} % of the Rayleigh time)", num(dt, 3),
                                        num(100 * run.value("dt_fraction_of_rayleigh", 0.0), 3))},
              {"duration",
               fmt::format("{} s simulated of {} s", num(run.value("simulated_time", json())),
                           num(run.value("duration", json())))},
              {"neighbour skin", num(1e3 * run.value("skin", 0.0), 3) + " mm"},
              {"flow bins", num(run.value("streams_interval", json())) + " s"},
              {"case file", text_of(run, "case") + " (hash " + text_of(run, "case_hash") + ")"}}) +
       "</div></div>\n";
  page.html(h);
  if (contact.contains("materials")) {
    Table mt;
    mt.header = {"material", "density (kg/m³)", "Poisson", "G (MPa)", "E (MPa)"};
    mt.numeric = {false, true, true, true, true};
    for (const auto& mat : contact["materials"])
      mt.rows.push_back({text_of(mat, "name"), num(mat.value("density", json())),
                         num(mat.value("poisson", json())),
                         num(1e-6 * mat.value("shear_modulus", 0.0)),
                         num(1e-6 * mat.value("youngs_modulus", 0.0))});
    Table it;
    it.header = {"pair", "restitution", "μs", "μr", "γ (J/m²)", "E* (MPa)"};
    it.numeric = {false, true, true, true, true, true};
    for (const auto& in : contact.value("interactions", json::array())) {
      std::string pair;
      for (const auto& nm : in.value("pair", json::array()))
        pair += (pair.empty() ? "" : " – ") + esc(nm.get<std::string>());
      it.rows.push_back(
          {pair, num(in.value("restitution", json())), num(in.value("static_friction", json())),
           num(in.value("rolling_friction", json())), num(in.value("surface_energy", json())),
           num(1e-6 * in.value("e_star", 0.0))});
    }
    page.html("<h3>Materials and interactions</h3>" + mt.html() + it.html());
  }
  if (!sc.contains("sections")) return;
  Table t;
  t.header = {"section",   "stream", "length (m)",  "built (m)",
              "gaps (mm)", "rolls",  "roll Ø (mm)", "rpm"};
  t.numeric = {false, false, true, true, false, true, true, true};
  for (const auto& s : sc["sections"]) {
    std::map<double, int> gaps;
    for (const auto& g : s.value("gaps_mm", json::array()))
      gaps[std::round(g.get<double>() * 1e3) / 1e3]++;
    std::string g;
    for (const auto& [v, n] : gaps)
      g += (g.empty() ? "" : ", ") + fmt::format("{} × {}", n, num(v, 3));
    t.rows.push_back({text_of(s, "name"), text_of(s, "stream"), num(s.value("length_m", json())),
                      num(s.value("built_length_m", json())), g, text_of(s, "rolls"),
                      num(s.value("roll_diameter_mm", json())), num(s.value("speed_rpm", json()))});
  }
  page.html(t.html());
  if (const auto svg = read_text(dir / "screen.svg"); svg && svg->starts_with("<svg"))
    page.html("<figure>" + *svg +
              "</figure><p class=\"caption\">The screen as the case builds it (screen.svg, "
              "written at the run's start): sections, gaps, the feed's drop and head offset.</p>");
}

// Label and unit of each index of kpis.json, in the order they are listed.
struct Index {
  const char* key;
  const char* label;
};
constexpr Index k_indices[] = {
    {"feed_tph", "Feed"},
    {"undersize_tph", "Undersize"},
    {"onsize_tph", "On-size (product stream)"},
    {"car_tph", "Onto the pallet car (the feeder's product)"},
    {"oversize_tph", "Oversize"},
    {"spill_tph", "Spill"},
    {"outflow_tph", "Outflow, all chutes"},
    {"loss_to_undersize_tph", "Product lost to undersize"},
    {"loss_to_oversize_tph", "Product lost to oversize"},
    {"total_loss_tph", "Product lost (under + over)"},
    {"product_share_in_undersize", "Product share of the undersize"},
    {"product_share_in_oversize", "Product share of the oversize"},
    {"return_rate", "Return rate (under + over) / feed"},
    {"undersize_return_rate", "Undersize / feed"},
    {"oversize_return_rate", "Oversize / feed"},
    {"onsize_contamination_tph", "Fines in on-size"},
    {"onsize_contamination_share", "Fines share of the on-size"},
    {"fines_removal_efficiency", "Fines removal efficiency FRE"},
    {"product_screening_efficiency", "Product screening efficiency PSE"},
    {"global_screening_efficiency", "Global screening efficiency GSE = FRE × PSE"},
};

bool is_flow(const std::string& key) {
  return key.size() > 4 && key.ends_with("_tph");
}

void indices_section(Page& page, const json& k) {
  page.section("indices", "Indices");
  if (!k.contains("screen")) {
    page.note("kpis.json holds no indices (no steady window could be found).");
    return;
  }
  const json& s = k["screen"];
  const json ci = k.value("screen_ci95", json::object()),
             sector = k.value("sector", json::object());
  const double factor = k.value("sector_factor", 1.0);
  Table t;
  t.header = {"index", "per screen", "± 95 %", "unit", "per sector (× " + num(factor) + ")"};
  t.numeric = {false, true, true, false, true};
  std::vector<std::string> keys;
  for (const auto& i : k_indices) {
    keys.emplace_back(i.key);
    if (std::string(i.key) == "onsize_tph")  // each on-size chute after the total
      for (const auto& [name, v] : s.items())
        if (is_flow(name) && name.starts_with("onsize_") && name != "onsize_tph" &&
            name != "onsize_contamination_tph")
          keys.push_back(name);
  }
  for (const auto& [name, v] : s.items())
    if (std::find(keys.begin(), keys.end(), name) == keys.end()) keys.push_back(name);
  for (const auto& key : keys) {
    if (!s.contains(key)) continue;
    std::string label = key;
    for (const auto& i : k_indices)
      if (key == i.key) label = i.label;
    if (label == key && key.starts_with("onsize_"))
      label = "&nbsp;&nbsp;chute " + esc(key.substr(0, key.size() - 4));
    const bool flow = is_flow(key);
    const json c = ci.value(key, json());
    t.rows.push_back({label == key ? esc(key) : label, flow ? num(s[key]) : pct(s[key]),
                      c.is_number() ? (flow ? num(c, 2) : num(100 * c.get<double>(), 2)) : "–",
                      flow ? "t/h" : "%",
                      flow ? num(sector.value(key, json())) : pct(sector.value(key, json()))});
  }
  page.html(t.html());
  page.html("<p class=\"caption\">95 % confidence half-widths from " +
            num(k.value("window", json::object()).value("batches", json())) +
            " batch means over the steady window (Student t). Sector: flows × " + num(factor) +
            " identical screens, fractions unchanged.</p>");
  if (k.contains("decks") && k["decks"].is_object()) {  // a double deck, deck by deck
    const json& u = k["decks"]["upper"];
    const json& l = k["decks"]["lower"];
    page.html("<h3>Deck by deck</h3>");
    Table d;
    d.header = {"", "upper deck", "lower deck"};
    d.numeric = {false, true, true};
    d.rows = {
        {"fed (t/h)", num(u.value("feed_tph", json())), num(l.value("feed_tph", json()))},
        {"through its gaps (t/h)", num(u.value("passed_tph", json())),
         num(l.value("undersize_tph", json()))},
        {"over its end (t/h)", num(u.value("over_end_tph", json())),
         num(l.value("onsize_tph", json()))},
        {"fines passed", pct(u.value("fines_passed_share", json())),
         pct(l.value("fines_removal_efficiency", json()))},
        {"product passed", pct(u.value("product_passed_share", json())),
         pct(json(1.0 - l.value("product_screening_efficiency", 1.0)))},
        {"cut d50 (mm)", num(u.value("d50_mm", json()), 3), "–"},
        {"fines in what rides over", "–", pct(l.value("onsize_contamination_share", json()))}};
    page.html(d.html());
    page.html(
        "<p class=\"caption\">Over the steady window, per screen, from collected.csv's "
        "through_upper. The lower deck is fed what passed the upper deck (and, under a partial "
        "upper deck, what rode over its end); its gaps take the fines (its FRE), what rides "
        "over its end goes onto the car.</p>");
  }
}

// The case's [screen.plant] figures beside the run's (kpis.json's plant_comparison).
void plant_section(Page& page, const json& kpis) {
  if (!kpis.contains("plant_comparison")) return;
  const json& pc = kpis["plant_comparison"];
  page.section("plant", "Against the plant");
  const std::string src = pc.value("source", std::string());
  if (!src.empty()) page.text("The plant's figures: " + src + ".");
  Table t;
  t.header = {"figure", "this run", "± 95 %", "plant", "plant's band", "unit", "verdict", "note"};
  t.numeric = {false, true, true, true, true, false, false, false};
  for (const auto& f : pc.value("figures", json::array())) {
    const std::string key = f.value("key", std::string());
    const bool frac = !(key.ends_with("_tph") || key.ends_with("_mm"));
    auto v = [&](const char* k) {
      const json x = f.value(k, json());
      return frac ? pct(x) : num(x);
    };
    auto bare = [&](const char* k) {  // without the % sign: the unit column says it
      std::string s = v(k);
      return frac && s.ends_with(" %") ? s.substr(0, s.size() - 2) : s;
    };
    std::string label = esc(key);
    for (const auto& i : k_indices)
      if (key == i.key) label = i.label;
    const std::string lo = bare("plant_low"), hi = bare("plant_high");
    const std::string band = lo == "–" && hi == "–" ? "–"
                             : lo == "–"            ? "≤ " + hi
                             : hi == "–"            ? "≥ " + lo
                                                    : lo + "–" + hi;
    const std::string verdict = f.value("verdict", std::string());
    const bool reaches = f.value("interval_reaches_plant", json()).is_boolean() &&
                         f["interval_reaches_plant"].get<bool>();
    t.rows.push_back({label, bare("simulated"), bare("simulated_ci95"), bare("plant_value"), band,
                      frac                   ? "%"
                      : key.ends_with("_mm") ? "mm"
                                             : "t/h",
                      verdict == "within" ? "within"
                      : verdict == "undefined"
                          ? "no value"
                          : "<b>" + esc(verdict) + "</b>" +
                                (reaches ? " (its 95 % interval reaches the band)" : ""),
                      esc(f.value("note", std::string()))});
  }
  page.html(t.html());
  if (auto c = plant_chart(kpis); !c.is_null())
    page.chart("chart-plant", c,
               "Each figure the case declares in [screen.plant]: the plant's band in green, "
               "this run's value and its 95 % interval in black.");
}

void balance_section(Page& page, const json& run, const json& kpis) {
  page.section("balance", "Mass balance");
  const json b = run.value("balance", json::object());
  if (b.empty()) {
    page.text("run.json holds no balance.");
    return;
  }
  Table t;
  t.header = {"", "pellets", "kg"};
  t.numeric = {false, true, true};
  double kg_out = 0.0;
  long long n_out = 0;
  auto row = [&](const std::string& label, const json& n, const json& kg) {
    t.rows.push_back({label, n.is_number() ? n.dump() : "–", num(kg, 6)});
  };
  row("inserted", b.value("inserted", json()), b.value("inserted_kg", json()));
  row("still in the domain", b.value("in_domain", json()), b.value("in_domain_kg", json()));
  row("lost (left the domain)", b.value("lost", json()), b.value("lost_kg", json()));
  kg_out += b.value("in_domain_kg", 0.0) + b.value("lost_kg", 0.0);
  n_out += b.value("in_domain", 0LL) + b.value("lost", 0LL);
  const json col = b.value("collected", json::object()),
             colkg = b.value("collected_kg", json::object());
  for (const auto& [sink, n] : col.items()) {
    row("collected: " + esc(sink), n, colkg.value(sink, json()));
    kg_out += colkg.value(sink, 0.0);
    n_out += n.is_number() ? n.get<long long>() : 0;
  }
  const bool crushed = b.value("crushed", 0LL) > 0;  // on a screen: pellets crushed in a nip
  if (crushed) {
    row("crushed in a nip (removed)", b.value("crushed", json()), b.value("crushed_kg", json()));
    kg_out += b.value("crushed_kg", 0.0);
    n_out += b.value("crushed", 0LL);
  }
  const double kg_in = b.value("inserted_kg", 0.0), left = kg_in - kg_out;  // rounding: 0
  t.rows.push_back(
      {crushed ? "<b>inserted − (in domain + lost + collected + crushed)</b>"
               : "<b>inserted − (in domain + lost + collected)</b>",
       "<b>" + std::to_string(b.value("inserted", 0LL) - n_out) + "</b>",
       "<b>" + num(std::fabs(left) < 1e-9 * std::max(1.0, kg_in) ? 0.0 : left, 3) + "</b>"});
  page.html(t.html());
  std::string s = b.value("exact", false) ? "Every pellet is accounted for."
                                          : "The pellet count does not balance.";
  if (kpis.contains("window") && kpis["window"].contains("outflow_over_feed"))
    s += " Over the steady window the chutes received " + pct(kpis["window"]["outflow_over_feed"]) +
         " of the feed rate.";
  page.text(s);
}

void runtime_section(Page& page, const json& run) {
  page.section("runtime", "Run time and throughput");
  const double wall = run.value("wall_seconds", 0.0), sim = run.value("simulated_time", 0.0);
  const double steps = run.value("steps", 0.0);
  std::vector<std::pair<std::string, std::string>> f{
      {"status", text_of(run, "status")},
      {"wall time", duration(wall)},
      {"steps", fmt::format("{} ({} steps/s)", text_of(run, "steps"),
                            wall > 0 ? num(steps / wall, 3) : "–")},
      {"throughput", num(run.value("particle_steps_per_second", json()), 3) +
                         " particle-steps/s on " + text_of(run, "threads") + " threads"},
      {"simulated / wall time", wall > 0 ? num(sim / wall, 3) : "–"},
      {"pellets in the domain at the end", text_of(run, "particles")},
      {"neighbour list rebuilds", text_of(run, "neighbour_rebuilds")},
      {"version", text_of(run, "version")}};
  page.html("<div class=\"grid\"><div>" + facts(f) + "</div>");
  const json tm = run.value("timings", json::object());
  double total = 0.0;
  for (const auto& [k, v] : tm.items())
    if (v.is_number()) total += v.get<double>();
  if (total > 0) {
    Table t;
    t.header = {"phase", "s", "share"};
    t.numeric = {false, true, true};
    for (const auto& [k, v] : tm.items())
      if (v.is_number())
        t.rows.push_back({esc(k), num(v, 3), num(100 * v.get<double>() / total, 3) + " %"});
    page.html("<div>" + t.html() + "</div>");
  }
  page.html("</div>");
  if (run.contains("factories") && !run["factories"].empty())
    page.html(json_html(run["factories"]));
}

void picture_section(Page& page, const fs::path& dir, const json& run) {
  page.section("picture", "The screen");
  SnapshotOptions o;
  const json sc = run.value("screen", json::object());
  o.fines_below_mm = sc.value("fines_below_mm", 8.0);
  o.coarse_above_mm = sc.value("coarse_above_mm", 18.0);
  o.plan_view = !sc.empty() && sc.value("simulated_width_m", 0.0) > 0.15;
  std::string why;
  std::optional<Snapshot> snap;
  try {
    snap = render_snapshot(dir, o, &why);
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (!snap) {
    page.text("No picture: " + why + ".");
    return;
  }
  page.html("<figure>" + snap->svg + "</figure>");
  page.html(
      "<p class=\"caption\">" +
      esc(fmt::format(
          "t = {} s: {} pellets{}, orthographic projection, coloured by diameter; "
          "rolls and walls in grey (from {}{}).",
          num(snap->time), snap->particles,
          snap->drawn < snap->particles ? fmt::format(", the {} nearest drawn", snap->drawn) : "",
          fs::relative(snap->particle_file, dir).generic_string(),
          snap->wall_file.empty() ? ""
                                  : ", " + fs::relative(snap->wall_file, dir).generic_string())) +
      "</p>");
  // The bed in motion: the last frames of the side view, played in the page.
  SnapshotOptions ao = o;
  ao.max_particles = 4000;
  std::optional<Animation> anim;
  try {
    anim = render_animation(dir, ao, 12, &why);
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (!anim) return;
  page.html("<h3>The bed in motion</h3>" + anim->html);
  page.script(anim->script);
  page.html(
      "<p class=\"caption\">" +
      esc(fmt::format("The side view's last {} ParaView frames, t = {}–{} s (the {} pellets "
                      "nearest the viewer in each), coloured as above; play, or pick a frame.",
                      anim->frames, num(anim->t0), num(anim->t1), ao.max_particles)) +
      "</p>");
}

}  // namespace

void build_run_page(Page& page, const fs::path& dir, const json& run) {
  const bool screen = run.contains("screen");
  json kpis = json::object();
  if (screen) {
    if (auto k = read_json(dir / "kpis.json")) kpis = *k;
  }
  std::vector<std::string> warnings;
  if (run.value("status", std::string()) != "complete")
    warnings.push_back("The run is " + run.value("status", std::string("of unknown status")) +
                       ": the results below cover the part that ran.");
  if (kpis.contains("window") && !kpis["window"].value("steady", true))
    warnings.push_back(
        "The flows never reached a steady state; the indices are over the last half of the run.");
  if (screen && kpis.empty())
    warnings.push_back("No kpis.json: run `pelletdem kpis " + dir.string() +
                       "`, then rebuild this report.");
  for (const auto& w : run.value("warnings", json::array()))
    warnings.push_back(w.get<std::string>());
  for (const auto& w : warnings) page.note(w);

  case_section(page, dir, run);
  if (screen) plant_section(page, kpis);
  if (screen) {
    page.section("flows", "Flows");
    if (auto c = flow_chart(dir, run, kpis); !c.is_null())
      page.chart("chart-flows", c,
                 "Mass per time bin of every chute, scaled to the whole screen; dashed black: all "
                 "chutes together; dotted blue: the feed rate.");
    else
      page.text("No streams.csv.");
    page.section("partition", "Partition");
    if (auto c = partition_chart(dir, run, kpis); !c.is_null())
      page.chart("chart-partition", c,
                 "Share of each size class reporting to each stream. Dashed grey: the gaps of the "
                 "sections; brown: the undersize cut (d50 solid, d25 and d75 dotted).");
    else
      page.text(fs::exists(dir / "partition.csv")
                    ? "No partition curve: nothing left the screen over the window."
                    : "No partition.csv.");
    if (fs::exists(dir / "partition.csv")) {
      const CsvTable t(dir / "partition.csv");
      Table h;
      for (const auto& c : t.header()) h.header.push_back(esc(c));
      for (std::size_t r = 0; r < t.rows(); ++r) {
        std::vector<std::string> row;
        for (std::size_t c = 0; c < t.header().size(); ++c) {
          char* end = nullptr;
          const std::string& v = t.text(r, c);
          const double x = std::strtod(v.c_str(), &end);
          row.push_back(!v.empty() && *end == '\0' ? num(x) : esc(v));
        }
        h.rows.push_back(row);
      }
      h.numeric.assign(h.header.size(), true);
      page.html("<details><summary>partition.csv, class by class</summary>" + h.html() +
                "</details>");
    }
    page.section("deck", "Along the deck");
    std::optional<CsvTable> collected;  // read once for the passing chart and the stream sizes
    if (fs::exists(dir / "collected.csv")) collected.emplace(dir / "collected.csv");
    if (auto c = collected ? passing_chart(*collected, run, kpis) : json(); !c.is_null())
      page.chart("chart-passing", c,
                 "Where each stream passes: the mass collected under each gap over the window, "
                 "in t/h per screen, stacked by chute.");
    else
      page.text("No collected.csv.");
    if (auto c = bed_chart(dir, run, kpis); !c.is_null())
      page.chart("chart-bed", c,
                 "The bed over each roll pitch: its depth (the pellets' volume above the roll "
                 "tops over the pitch's area, at a solids fraction of 0.6) and its mean speed "
                 "along the deck, averaged over the ParaView frames of the window.");
    else
      page.text("No bed profile: no ParaView frames in the window ([output] vtk_interval).");
    page.section("sizes", "Size distribution of the streams");
    const StreamSizes sizes = collected ? stream_sizes(*collected, run, kpis) : StreamSizes{};
    if (auto c = stream_sizes_chart(sizes); !c.is_null()) {
      page.chart("chart-sizes", c,
                 "Cumulative passing of every stream collected over the window, by mass.");
      Table t;
      t.header = {"stream",   "kg collected", "d10 (mm)",   "d50 (mm)",
                  "d90 (mm)", "8–16 mm",      "9.5–12.5 mm"};
      t.numeric = {false, true, true, true, true, true, true};
      for (const auto& r : sizes.rows)
        t.rows.push_back({esc(r.sink), num(r.kg), num(r.d10, 3), num(r.d50, 3), num(r.d90, 3),
                          pct(json(r.share_8_16)), pct(json(r.share_9_5_12_5))});
      page.html(t.html());
    } else {
      page.text("No collected.csv, or nothing collected over the window.");
    }
    if (run["screen"].contains("car")) car_bed_section(page, dir, run, kpis);
    indices_section(page, kpis);
    if (kpis.contains("window")) {
      const json& w = kpis["window"];
      page.html(facts({{"steady window", num(w.value("start_s", json())) + "–" +
                                             num(w.value("end_s", json())) + " s"},
                       {"method", text_of(w, "method")},
                       {"steady", w.value("steady", false) ? "yes" : "<b>no</b>"},
                       {"time bin", num(w.value("bin_s", json())) + " s"}}));
    }
  }
  balance_section(page, run, kpis);
  runtime_section(page, run);
  picture_section(page, dir, run);
}

}  // namespace pdem::report
