// SPDX-License-Identifier: Apache-2.0
#include "machines/roller_screen.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace pdem {
namespace {

constexpr double k_pi = 3.14159265358979323846;
constexpr double k_rpm = 2.0 * k_pi / 60.0;

// Deck frame: x' downhill along the deck from the first roll's centre, z' normal to the deck with
// the roll tops at z' = 0. World: the deck frame turned by the inclination about +y, its origin
// (the first roll's top) at `origin` (the lower deck's at the world origin).
struct Deck {
  double c = 1.0, s = 0.0;
  Vec3 origin{};
  Vec3 world(double xd, double zd) const {
    return origin + Vec3{xd * c + zd * s, 0.0, -xd * s + zd * c};
  }
};

struct SectionSpec {
  std::string name, stream;
  double length = 0.0;
  std::vector<double> gaps;  // m, one per equal part of the section
  double diameter = 0.0, rpm = 0.0;
};

std::uint16_t material_or(const CaseContext& ctx, TomlReader& r, const std::string& key,
                          const std::string& fallback) {
  const std::string name = r.string(key, fallback);
  auto it = ctx.mats->find(name);
  if (it == ctx.mats->end())
    r.fail(r.has(key) ? key : "", "unknown material \"" + name + "\" for " + key,
           "define it with [[material]] or in the screen's material set");
  return it->second;
}

std::vector<double> read_gaps(TomlReader& s) {
  std::vector<double> gaps;
  if (s.has("gaps_mm")) {
    const toml::array* a = s.node("gaps_mm")->as_array();
    if (!a || a->empty()) s.fail("gaps_mm", "must be a non-empty array of gaps in mm");
    for (std::size_t k = 0; k < a->size(); ++k) {
      const auto v = a->get(k)->value<double>();
      if (!v || !a->get(k)->is_number()) s.fail("gaps_mm", "every gap must be a number (mm)");
      gaps.push_back(1e-3 * *v);
    }
    if (s.has("gap_mm")) s.fail("gap_mm", "give gap_mm or gaps_mm, not both");
  } else {
    gaps.push_back(1e-3 * s.number("gap_mm"));
  }
  for (double g : gaps)
    if (!(g > 0.0))
      s.fail(s.has("gaps_mm") ? "gaps_mm" : "gap_mm",
             fmt::format("a gap of {} mm is impossible", 1e3 * g),
             "gaps are the clear distance between neighbouring rolls, > 0");
  return gaps;
}

// [screen.plant]: what the plant measured, for the run's comparison. Every key but `source` names
// an index of kpis.json's "screen" block or a stream's size figure, and holds a number or a table
// {value, low, high, spread, note} (spread: a half-width about value).
void read_plant(TomlReader& r, ScreenInfo& info) {
  const toml::table* pt = r.table("plant");
  if (!pt) return;
  TomlReader p(*pt, r.key_path("plant"), r.file());
  info.plant_source = p.string("source", "");
  std::vector<std::string> streams{"feed", "undersize", "onsize", "oversize", "spill"};
  for (const auto& st : info.streams)
    if (std::find(streams.begin(), streams.end(), st.sink) == streams.end())
      streams.push_back(st.sink);
  auto known = [&](const std::string& key) {
    for (const char* k : k_screen_index_keys)
      if (key == k) return true;
    if (key == "spill_tph" || key == "outflow_tph") return true;
    for (const auto& st : info.streams)
      if (st.kind == "onsize" && key == st.sink + "_tph") return true;
    for (const auto& st : streams)
      for (const char* f : k_stream_size_figures)
        if (key == st + "_" + f) return true;
    return false;
  };
  auto is_fraction = [](const std::string& key) {
    return !(key.ends_with("_tph") || key.ends_with("_mm"));
  };
  for (const auto& [k, node] : *pt) {
    const std::string key(k.str());
    if (key == "source") continue;
    if (!known(key))
      p.fail(key, "is not an index of the run",
             "an index of kpis.json's \"screen\" block (return_rate, "
             "fines_removal_efficiency, ...) or <stream>_<figure> with a figure of d10_mm, d50_mm, "
             "d90_mm, share_8_16mm, share_9_5_12_5mm (onsize_share_8_16mm)");
    PlantFigure f;
    f.key = key;
    if (node.is_number()) {
      f.value = *p.node(key)->value<double>();
    } else if (const toml::table* t = node.as_table()) {
      TomlReader e(*t, p.key_path(key), r.file());
      if (e.has("value")) f.value = e.number("value");
      if (e.has("low")) f.low = e.number("low");
      if (e.has("high")) f.high = e.number("high");
      if (e.has("spread")) {
        if (!std::isfinite(f.value)) e.fail("spread", "needs a value to spread about");
        if (e.has("low") || e.has("high")) e.fail("spread", "give spread or low/high, not both");
        const double h = e.positive("spread");
        f.low = f.value - h;
        f.high = f.value + h;
      }
      f.note = e.string("note", "");
      if (!std::isfinite(f.value) && !std::isfinite(f.low) && !std::isfinite(f.high))
        e.fail("", "gives no figure", "give value, low, high or value and spread");
      if (std::isfinite(f.low) && std::isfinite(f.high) && f.low > f.high)
        e.fail("high", "is below low");
      e.finish();
    } else {
      p.fail(key, "must be a number or a table {value, low, high, spread, note}");
    }
    if (is_fraction(key))
      for (const double v : {f.value, f.low, f.high})
        if (std::isfinite(v) && (v < 0.0 || v > 1.0))
          p.fail(key, fmt::format("{} is not a fraction", v),
                 "fractions are written from 0 to 1: 11.5 % is 0.115");
    p.node(key);
    info.plant.push_back(f);
  }
  p.finish();
}

// A deck's sections from its table (`r`: [screen] or [screen.upper_deck]), in the order the
// pellets meet them. On the upper deck what passes a gap falls onto the lower deck: its sections
// have no stream of their own.
std::vector<SectionSpec> read_sections(const CaseContext& ctx, TomlReader& r, double default_d,
                                       double default_rpm, bool upper) {
  const toml::table* st = r.table("sections");
  if (!st || st->empty())
    r.fail("", "the deck has no sections",
           upper ? "add [screen.upper_deck.sections.NAME] with length and gap_mm"
                 : "add [screen.sections.undersize] with length, gap_mm (and stream)");
  std::vector<std::string> order;
  if (const toml::node* on = r.node("order")) {
    const toml::array* a = on->as_array();
    if (!a) r.fail("order", "must be an array of section names");
    for (std::size_t k = 0; k < a->size(); ++k) {
      const auto v = a->get(k)->value<std::string>();
      if (!v) r.fail("order", "must be an array of section names");
      if (!st->contains(*v)) r.fail("order", "names a section that does not exist: " + *v);
      order.push_back(*v);
    }
    if (order.size() != st->size())
      r.fail("order",
             "must list every section once (there are " + std::to_string(st->size()) + ")");
  } else {
    if (st->size() > 1)
      r.fail("", "with several sections, give their order",
             "order = [\"undersize\", \"onsize_14\", \"onsize_18\"]");
    order.push_back(std::string(st->begin()->first.str()));
  }
  TomlReader sections_r(*st, r.key_path("sections"), r.file());
  std::vector<SectionSpec> specs;
  for (const auto& name : order) {
    const toml::table* t = sections_r.table(name);
    if (!t) sections_r.fail(name, "must be a table");
    TomlReader s(*t, sections_r.key_path(name), r.file());
    SectionSpec sp;
    sp.name = name;
    if (upper && s.has("stream"))
      s.fail("stream", "the upper deck has no chutes: what passes it falls onto the lower deck");
    sp.stream = upper ? "lower_deck" : s.string("stream", name);
    sp.length = s.positive("length");
    sp.gaps = read_gaps(s);
    sp.diameter = 1e-3 * s.positive("roll_diameter_mm", 1e3 * default_d);
    sp.rpm = s.number("speed_rpm", default_rpm);
    // Values no pellet screen uses are most often a unit typed wrong (metres for millimetres).
    auto warn = [&](const std::string& key, const std::string& what) {
      if (ctx.warnings)
        ctx.warnings->push_back(fmt::format(
            "{}:{}: {}: {}", s.node(key) ? source_file(*s.node(key), r.file()) : r.file(),
            s.line_of(key), s.key_path(key), what));
    };
    for (const double g : sp.gaps)
      if (g < 2e-3 || g > 60e-3)
        warn(s.has("gaps_mm") ? "gaps_mm" : "gap_mm",
             fmt::format("a gap of {:.4g} mm: roller screens for pellets use 2 to 60 mm", 1e3 * g));
    if (sp.diameter < 30e-3 || sp.diameter > 300e-3)
      warn("roll_diameter_mm",
           fmt::format("rolls of {:.4g} mm: screens use 30 to 300 mm", 1e3 * sp.diameter));
    if (std::fabs(sp.rpm) > 400.0 || sp.rpm == 0.0)
      warn("speed_rpm",
           fmt::format("{:.4g} rpm: screens turn their rolls at 10 to 400 rpm", sp.rpm));
    const double pitch = sp.diameter + *std::max_element(sp.gaps.begin(), sp.gaps.end());
    if (sp.length / static_cast<double>(sp.gaps.size()) < pitch)
      s.fail(
          "length",
          fmt::format("{} m holds less than one pitch ({:.4g} m) per gap value", sp.length, pitch),
          "lengthen the section or give fewer gap values");
    s.finish();
    specs.push_back(sp);
  }
  sections_r.finish();
  return specs;
}

struct Roll {
  double x, d, rpm;  // deck frame: the centre's x', diameter, speed
};

// A deck's rolls in its own frame.
struct LaidDeck {
  Deck frame;
  std::vector<Roll> rolls;
  std::vector<std::size_t> first_roll;  // per section: the roll its first gap starts at
  std::vector<ScreenSection> sections;
  Vec3 centre(std::size_t k) const { return frame.world(rolls[k].x, -0.5 * rolls[k].d); }
  Vec3 top(std::size_t k) const { return frame.world(rolls[k].x, 0.0); }
};

// Rolls: a section of length L filled part by part with as many pitches as fit at each gap;
// neighbouring rolls of different diameters are spaced by the mean radius plus the gap, and
// every roll's top lies in the deck plane z' = 0.
LaidDeck lay_rolls(const std::vector<SectionSpec>& specs, const Deck& frame, TomlReader& r) {
  LaidDeck deck;
  deck.frame = frame;
  auto& rolls = deck.rolls;
  rolls.push_back({0.0, specs.front().diameter, specs.front().rpm});
  for (const auto& sp : specs) {
    ScreenSection sec;
    sec.name = sp.name;
    sec.stream = sp.stream;
    sec.length = sp.length;
    sec.roll_diameter = sp.diameter;
    sec.speed_rpm = sp.rpm;
    deck.first_roll.push_back(rolls.size() - 1);
    const double part = sp.length / static_cast<double>(sp.gaps.size());
    for (double g : sp.gaps) {
      const int n = static_cast<int>(std::floor(part / (sp.diameter + g) + 1e-9));
      for (int k = 0; k < n; ++k) {
        const Roll& prev = rolls.back();
        rolls.push_back({prev.x + 0.5 * prev.d + g + 0.5 * sp.diameter, sp.diameter, sp.rpm});
        sec.gaps.push_back(g);
      }
    }
    sec.rolls = static_cast<int>(sec.gaps.size());
    sec.built_length = rolls.back().x - rolls[deck.first_roll.back()].x;
    deck.sections.push_back(sec);
  }
  for (std::size_t k = 1; k < rolls.size(); ++k)
    if (rolls[k].x - rolls[k - 1].x < 0.5 * (rolls[k].d + rolls[k - 1].d))
      r.fail("sections", fmt::format("rolls {} and {} overlap", k - 1, k));
  return deck;
}

}  // namespace

void build_roller_screen(const CaseContext& ctx, TomlReader& r, Model& m, ScreenInfo& info) {
  info.present = true;
  info.inclination_deg = r.number("inclination_deg", 15.0);
  if (info.inclination_deg < 0.0 || info.inclination_deg >= 60.0)
    r.fail("inclination_deg", "must lie in [0, 60) degrees");
  info.width = r.positive("width", 1.8);
  info.domain = r.string("domain", "full");
  if (info.domain == "full")
    info.simulated_width = info.width;
  else if (info.domain == "half")
    info.simulated_width = 0.5 * info.width;
  else if (info.domain == "slice")
    info.simulated_width = r.positive("slice_width");
  else
    r.fail("domain", "unknown domain \"" + info.domain + "\"", "one of full, half, slice");
  if (info.simulated_width > info.width) r.fail("slice_width", "is wider than the screen");
  info.sector_factor = r.positive("sector_factor", 11.0);
  info.fines_below = 1e-3 * r.positive("fines_below_mm", 8.0);
  info.coarse_above = 1e-3 * r.positive("coarse_above_mm", 18.0);
  if (info.coarse_above <= info.fines_below)
    r.fail("coarse_above_mm", "must exceed fines_below_mm");
  const std::uint16_t roll_mat = material_or(ctx, r, "roll_material", "steel");
  const std::uint16_t guide_mat = material_or(ctx, r, "guide_material", "steel");
  const std::uint16_t belt_mat = material_or(ctx, r, "belt_material", "rubber");
  const std::uint16_t pellet_mat = material_or(ctx, r, "pellet_material", "pellet");
  const double default_d = 1e-3 * r.positive("roll_diameter_mm", 75.0);
  const double default_rpm = r.number("speed_rpm", 80.0);

  const double w = info.simulated_width;
  const bool slice = info.domain == "slice", half = info.domain == "half";
  const double y_lo = slice ? -0.5 * w : (half ? 0.0 : -0.5 * info.width);
  const double y_hi = slice ? 0.5 * w : 0.5 * info.width;
  const double roll_len = slice ? w + 0.2 : (y_hi - y_lo);
  const double roll_y = 0.5 * (y_lo + y_hi);

  // The lower deck (the one with the chutes), and an upper one above it if the case has one.
  const double theta = info.inclination_deg * k_pi / 180.0;
  const std::vector<SectionSpec> specs = read_sections(ctx, r, default_d, default_rpm, false);
  const LaidDeck lower = lay_rolls(specs, Deck{std::cos(theta), std::sin(theta), {}}, r);
  info.sections = lower.sections;
  info.rolls = static_cast<int>(lower.rolls.size());
  info.deck_length = lower.rolls.back().x;
  const std::vector<Roll>& rolls = lower.rolls;
  const Deck& deck = lower.frame;
  std::optional<LaidDeck> upper;
  if (const toml::table* ut = r.table("upper_deck")) {
    TomlReader u(*ut, r.key_path("upper_deck"), r.file());
    UpperDeckInfo& ui = info.upper_deck;
    ui.present = true;
    ui.kind = u.string("kind");
    if (ui.kind != "partial" && ui.kind != "complete")
      u.fail("kind", "unknown upper deck \"" + ui.kind + "\"",
             "\"partial\" (its end drops onto the lower deck) or \"complete\" (it discharges "
             "beyond the lower deck's end)");
    ui.inclination_deg = u.number("inclination_deg", info.inclination_deg);
    if (ui.inclination_deg < 0.0 || ui.inclination_deg >= 60.0)
      u.fail("inclination_deg", "must lie in [0, 60) degrees");
    ui.height = u.positive("height");
    ui.start = u.number("start", 0.0);
    const double ud = 1e-3 * u.positive("roll_diameter_mm", 1e3 * default_d);
    const double urpm = u.number("speed_rpm", default_rpm);
    const std::vector<SectionSpec> uspecs = read_sections(ctx, u, ud, urpm, true);
    const double ut_theta = ui.inclination_deg * k_pi / 180.0;
    Deck frame{std::cos(ut_theta), std::sin(ut_theta), {}};
    frame.origin = deck.world(ui.start, 0.0) + Vec3{0.0, 0.0, ui.height};
    upper = lay_rolls(uspecs, frame, u);
    ui.sections = upper->sections;
    ui.rolls = static_cast<int>(upper->rolls.size());
    ui.deck_length = upper->rolls.back().x;
    ui.origin = frame.origin;
    ui.cos_incl = frame.c;
    ui.sin_incl = frame.s;
    ui.x_first = upper->rolls.front().x;
    ui.x_last = upper->rolls.back().x;
    for (const Roll& rl : upper->rolls) ui.max_diameter = std::max(ui.max_diameter, rl.d);
    // Its end drops onto the lower deck (partial) or past the lower deck's end (complete).
    const double u_end = upper->top(upper->rolls.size() - 1).x;
    const double l_end = lower.top(rolls.size() - 1).x;
    if (ui.kind == "partial" && u_end > l_end - 0.5 * rolls.back().d)
      u.fail("sections",
             fmt::format("a partial upper deck must end above the lower deck: its last roll "
                         "stands at x = {:.3f} m, the lower deck's at {:.3f} m",
                         u_end, l_end),
             "shorten the upper deck, move its start, or make it \"complete\"");
    if (ui.kind == "complete" && u_end < l_end)
      u.fail("sections",
             fmt::format("a complete upper deck discharges beyond the lower deck's end: its "
                         "last roll stands at x = {:.3f} m, the lower deck's at {:.3f} m",
                         u_end, l_end),
             "lengthen the upper deck or make it \"partial\"");
    if (ui.start < 0.0 && ctx.warnings)
      ctx.warnings->push_back(fmt::format(
          "{}:{}: {}: the upper deck starts {:.3g} m upstream of the lower deck's first roll: "
          "what passes its first gaps misses the lower deck",
          r.file(), u.line_of("start"), u.key_path("start"), -ui.start));
    u.finish();
  }

  // Exact cylinders, or (roll_facets = N) rotating N-sided rolls as a commercial code meshes them.
  const auto facets = static_cast<int>(r.integer("roll_facets", 0));
  if (facets != 0 && facets < 6) r.fail("roll_facets", "use 0 (exact cylinders) or at least 6");
  // The faceted rolls as exact prisms (the default: the same shape, at an exact cylinder's cost)
  // or as triangle meshes.
  const std::string facet_geometry = r.string("roll_facet_geometry", "prism");
  if (facet_geometry != "prism" && facet_geometry != "mesh")
    r.fail("roll_facet_geometry", "unknown roll facet geometry \"" + facet_geometry + "\"",
           "use \"prism\" (the default) or \"mesh\"");
  const bool facet_meshes = facet_geometry == "mesh";
  double zmin = 0.0;
  auto add_rolls = [&](const LaidDeck& dk) {
    for (const Roll& rl : dk.rolls) {
      CylinderWall c;
      const Vec3 ctr = dk.frame.world(rl.x, -0.5 * rl.d);
      c.center = Vec3{ctr.x, roll_y, ctr.z};
      c.axis = Vec3{0.0, 1.0, 0.0};  // +y: positive rpm turns the tops downhill (+x')
      c.radius = 0.5 * rl.d;
      c.half_length = 0.5 * roll_len;
      c.omega = rl.rpm * k_rpm;
      c.common.material = roll_mat;
      zmin = std::min(zmin, ctr.z - c.radius);
      if (facets == 0 || !facet_meshes) {  // exact cylinders, or exact N-sided prisms
        c.facets = facets;
        cylinder_frame(c.axis, c.e1, c.e2);
        m.cylinders.push_back(c);
        continue;
      }
      MeshWall mesh = make_cylinder_mesh(c.center, c.axis, c.radius, roll_len, facets);
      mesh.name = fmt::format("roll{}", m.meshes.size());
      mesh.motion.axis_point = c.center;
      mesh.motion.axis = c.axis;
      mesh.motion.omega = c.omega;
      mesh.common.material = roll_mat;
      update_motion_bounds(mesh);
      m.meshes.push_back(std::move(mesh));
    }
  };
  add_rolls(lower);
  if (upper) add_rolls(*upper);

  // The feed: a rubber belt rising towards the screen, its head `drop` above the first roll's top,
  // just upstream of it so that the pellets land on the first rolls.
  const toml::table* ft = r.table("feed");
  if (!ft) r.fail("", "the screen has no [screen.feed]", "add rate_tph and size_distribution");
  TomlReader f(*ft, r.key_path("feed"), r.file());
  info.feed_tph = f.positive("rate_tph");
  const double belt_speed = f.positive("belt_speed", 0.36);
  const double beta = f.number("belt_angle_deg", 15.0) * k_pi / 180.0;
  const double drop = f.positive("drop", 0.3);
  const double belt_len = f.positive("belt_length", 0.6);
  const double head_offset = f.number("head_offset", -0.04);  // m, along x' from the first roll
  const toml::table* sd = f.table("size_distribution");
  if (!sd) f.fail("", "missing size_distribution", "size_distribution = { cumulative_csv = ... }");
  TomlReader d(*sd, f.key_path("size_distribution"), r.file());
  Factory fac;
  fac.classes = read_size_distribution(ctx, d);
  d.finish();
  // The deck the feed lands on: the upper one where there is one.
  const LaidDeck& fed = upper ? *upper : lower;
  const Vec3 head = fed.frame.world(head_offset, 0.0) + Vec3{0.0, 0.0, drop};
  info.belt_head_x = head.x;
  info.belt_head_z = head.z;
  info.belt_angle_deg = beta * 180.0 / k_pi;
  info.belt_length = belt_len;
  info.belt_speed = belt_speed;
  info.drop = drop;
  info.head_offset = head_offset;
  const Vec3 dir{std::cos(beta), 0.0, std::sin(beta)};
  const Vec3 belt_n{-std::sin(beta), 0.0, std::cos(beta)};
  RectWall belt;
  belt.center = head - dir * (0.5 * belt_len);
  belt.center.y = roll_y;
  belt.normal = belt_n;
  belt.u = dir;
  belt.half_u = 0.5 * belt_len;
  belt.half_v = 0.5 * roll_len;
  belt.surface_velocity = dir * belt_speed;
  belt.common.material = belt_mat;
  m.rects.push_back(belt);
  RectWall plate;  // back plate across the belt's tail, square to it
  plate.normal = dir;
  plate.u = belt_n;
  plate.half_u = 0.1;
  plate.half_v = belt.half_v;
  plate.center = head - dir * belt_len + belt_n * plate.half_u;
  plate.center.y = roll_y;
  plate.common.material = belt_mat;
  m.rects.push_back(plate);
  // The pellets leave the head at the belt's speed: they must land on the rolls.
  {
    const double vz = belt_speed * std::sin(beta), g = 9.81;
    const double t = (vz + std::sqrt(vz * vz + 2.0 * g * drop)) / g;
    const double land = head.x + belt_speed * std::cos(beta) * t;
    const double first = fed.top(0).x - 0.5 * fed.rolls.front().d;
    const double last = fed.top(fed.rolls.size() - 1).x;
    if (land < first || land > last)
      f.fail("drop",
             fmt::format("the feed lands at x = {:.3f} m, off the rolls [{:.3f}, {:.3f}]", land,
                         first, last),
             "change drop, belt_speed, belt_angle_deg or head_offset");
  }
  double dmax = 0.0;
  for (const auto& c : fac.classes) dmax = std::max(dmax, c.diameter);
  if (upper) {  // the largest pellet must pass between the decks
    double clear = 1e300;
    std::size_t ku = 0, kl = 0;
    for (std::size_t a = 0; a < upper->rolls.size(); ++a)
      for (std::size_t b = 0; b < rolls.size(); ++b) {
        const double c =
            norm(upper->centre(a) - lower.centre(b)) - 0.5 * upper->rolls[a].d - 0.5 * rolls[b].d;
        if (c < clear) clear = c, ku = a, kl = b;
      }
    if (clear < 1.5 * dmax)
      r.fail("upper_deck",
             fmt::format("the decks leave {:.1f} mm between upper roll {} and lower roll {}: "
                         "the largest pellet ({:.1f} mm) needs 1.5 times its size to pass",
                         1e3 * clear, ku, kl, 1e3 * dmax),
             "raise the upper deck (height) or move it along the lower one (start)");
  }
  const Vec3 tail = head - dir * belt_len;
  // Insertion box over the belt's last stretch before the head (`insertion_length` along it):
  // a lone pellet on a belt rising at 15 degrees rolls back down it (rolling friction 0.05 on
  // rubber cannot hold it), so the feed is laid on where the belt is about to discharge it, and a
  // back plate at the tail catches any that roll back.
  const double box_len = std::min(f.positive("insertion_length", 0.25), 0.9 * belt_len);
  fac.box_min = Vec3{head.x - box_len * std::cos(beta), y_lo, 0.0};
  fac.box_max = Vec3{head.x - 0.02, y_hi, 0.0};
  fac.box_min.z = head.z + 0.6 * dmax;  // the belt's highest point under the box is its head
  fac.name = "feed";
  fac.material = pellet_mat;
  fac.box_max.z = fac.box_min.z + f.positive("insertion_height", 0.15);
  fac.mass_rate = info.feed_tph * 1000.0 / 3600.0 * (w / info.width);
  fac.start = 0.0;
  fac.stop = f.positive("stop", m.duration);
  fac.interval = f.positive("interval", 0.01);
  fac.velocity = dir * belt_speed;
  fac.seed = m.seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull;
  f.finish();
  fac.class_offset = static_cast<std::int32_t>(m.classes.size());
  {  // Gaps that no pellet of the feed can pass, or that every pellet passes.
    double dmin = 1e300, dmax_feed = 0.0, gmin = 1e300, gmax = 0.0;
    for (const auto& c : fac.classes)
      if (c.mass_fraction > 0.0) {
        dmin = std::min(dmin, c.diameter);
        dmax_feed = std::max(dmax_feed, c.diameter);
      }
    for (const auto& sp : specs)
      for (const double g : sp.gaps) gmin = std::min(gmin, g), gmax = std::max(gmax, g);
    if (ctx.warnings && dmax_feed > 0.0 && (gmax < dmin || gmin > dmax_feed))
      ctx.warnings->push_back(fmt::format(
          "{}: screen: the gaps ({:.4g} to {:.4g} mm) lie outside the feed's sizes ({:.4g} to "
          "{:.4g} mm): {}",
          r.file(), 1e3 * gmin, 1e3 * gmax, 1e3 * dmin, 1e3 * dmax_feed,
          gmax < dmin ? "no pellet can pass any gap" : "every pellet passes every gap"));
  }
  m.classes.insert(m.classes.end(), fac.classes.begin(), fac.classes.end());
  m.factories.push_back(fac);

  // The pallet car (optional): a floor moving downstream at the grate's speed from under the
  // lower deck's last roll to the exit where the bed leaves the domain.
  const std::size_t last = rolls.size() - 1;
  CarInfo& car = info.car;
  if (const toml::table* ct = r.table("car")) {
    TomlReader cr(*ct, r.key_path("car"), r.file());
    car.present = true;
    car.bed_height = cr.positive("bed_height", 0.4);
    car.floor_z = lower.top(last).z - cr.positive("drop", car.bed_height + 0.15);
    // An optional hearth layer (fired pellets laid on the grate before the green ones): laid
    // by a factory of its own where the floor starts, `hearth_lead` upstream of the last roll,
    // under the lower deck's chutes.
    car.hearth_height = cr.positive("hearth_height", 0.0, true);
    const double hearth_d = 1e-3 * cr.positive("hearth_diameter_mm", 12.5);
    const double hearth_lead = car.hearth_height > 0.0 ? cr.positive("hearth_lead", 0.3) : 0.0;
    const std::uint16_t hearth_mat =
        material_or(ctx, cr, "hearth_material", m.materials[pellet_mat].name);
    const double x_last = lower.centre(last).x;
    car.x_start = x_last - hearth_lead;
    if (car.hearth_height > 0.0 && car.x_start < lower.centre(0).x)
      cr.fail("hearth_lead", "reaches upstream of the lower deck's first roll",
              "shorten hearth_lead");
    car.discharge_x = lower.top(last).x;
    if (upper && info.upper_deck.kind == "complete")
      car.discharge_x = std::max(car.discharge_x, upper->top(upper->rolls.size() - 1).x);
    const std::uint64_t windows = cr.integer("windows", 3);
    if (windows < 1 || windows > 100) cr.fail("windows", "must be 1 to 100");
    car.windows = static_cast<int>(windows);
    car.window_length = cr.positive("window_length", 0.15);
    car.exit_margin = cr.positive("exit_margin", 0.1);
    // The bed continuing down a grate holds the bed at the car's speed; on a car this short
    // nothing would, and the falling stream would push the bed along faster than the floor
    // (the 100 mm slice of the proposed feeder: 1.1-1.4 times it, its solids 20 % short of the
    // mass balance). So the pellets over the last `hold_length` before the exit move with the
    // car, as a kinematic block.
    car.hold_length = cr.positive("hold_length", 0.5 * car.exit_margin, true);
    if (car.hold_length > car.exit_margin)
      cr.fail("hold_length", "must not reach into the measuring windows (at most exit_margin)");
    const double landing = cr.positive("landing_length", 1.5 * car.bed_height);
    const double measured = car.windows * car.window_length;
    const double need = car.discharge_x - x_last + landing + measured + car.exit_margin;
    const double length = cr.positive("length", need);
    if (length < need - 1e-9)
      cr.fail("length",
              fmt::format("{:.3f} m is shorter than the {:.3f} m the car needs: {:.3f} m to the "
                          "discharge, landing_length {:.3f} m, {} windows of {:.3f} m and "
                          "exit_margin {:.3f} m",
                          length, need, car.discharge_x - x_last, landing, car.windows,
                          car.window_length, car.exit_margin),
              "lengthen the car, or shorten landing_length, the windows or exit_margin");
    car.x_end = x_last + length;
    car.window_x0 = car.x_end - car.exit_margin - measured;
    // The grate's speed that lays the feed's product (what the lower deck's smallest gap holds
    // back) as a bed of the nominal height at a voidage of 0.4 (a loose random packing).
    double gmin = 1e300;
    for (const auto& sec : info.sections)
      for (const double g : sec.gaps) gmin = std::min(gmin, g);
    double share = 0.0;
    for (const auto& c : fac.classes)
      if (c.diameter > gmin) share += c.mass_fraction;
    const double rho = m.materials[pellet_mat].density;
    const double nominal = info.feed_tph / 3.6 * share / (rho * 0.6 * info.width * car.bed_height);
    car.speed = cr.positive("speed", nominal);
    car.slab = cr.positive("slab", 0.02);
    car.measure_interval = cr.positive("measure_interval", measured / car.speed);
    // The bed that lies in the last window was laid at the discharge (x - discharge) / v before.
    car.measure_from = cr.positive(
        "measure_from", (car.x_end - car.exit_margin - car.discharge_x) / car.speed + 2.0);
    if (car.measure_from >= m.duration)
      cr.fail("measure_from",
              fmt::format("the bed is measured from {:.3g} s, but the run lasts {:.3g} s (the car "
                          "takes {:.3g} s to carry the bed from the discharge to the windows' end)",
                          car.measure_from, m.duration,
                          (car.x_end - car.exit_margin - car.discharge_x) / car.speed),
              "lengthen simulation.duration, or shorten the car");
    car.gas_velocity = cr.positive("gas_velocity", 1.0);
    car.gas_viscosity = cr.positive("gas_viscosity", 1.81e-5);
    car.gas_density = cr.positive("gas_density", 1.2);
    car.sphericity = cr.positive("sphericity", 1.0);
    if (car.sphericity > 1.0) cr.fail("sphericity", "must lie in (0, 1]");
    car.tortuosity_exponent = cr.positive("tortuosity_exponent", 0.5, true);
    const std::uint16_t car_mat = material_or(ctx, cr, "material", "steel");
    cr.finish();
    RectWall floor;
    floor.center = Vec3{0.5 * (car.x_start + car.x_end), roll_y, car.floor_z};
    floor.normal = Vec3{0.0, 0.0, 1.0};
    floor.u = Vec3{1.0, 0.0, 0.0};
    floor.half_u = 0.5 * (car.x_end - car.x_start);
    floor.half_v = 0.5 * roll_len;
    floor.surface_velocity = Vec3{car.speed, 0.0, 0.0};
    floor.common.material = car_mat;
    m.rects.push_back(floor);
    // Its upstream end: a still plate from the floor up to under the last roll (what passes the
    // last gap falls upstream of it, what rides over the last roll downstream); with a hearth,
    // where the floor starts, a little above the hearth.
    const double plate_top = car.hearth_height > 0.0
                                 ? car.floor_z + car.hearth_height + hearth_d
                                 : lower.centre(last).z - 0.5 * rolls[last].d - 0.005;
    if (plate_top > car.floor_z) {
      RectWall back;
      back.normal = Vec3{1.0, 0.0, 0.0};
      back.u = Vec3{0.0, 0.0, 1.0};
      back.half_u = 0.5 * (plate_top - car.floor_z);
      back.half_v = 0.5 * roll_len;
      back.center = Vec3{car.x_start, roll_y, car.floor_z + back.half_u};
      back.common.material = car_mat;
      m.rects.push_back(back);
    }
    if (car.hearth_height > 0.0) {
      Factory h;
      h.name = "hearth";
      h.material = hearth_mat;
      h.classes = {SizeClass{hearth_d, hearth_d, hearth_d, 1.0}};
      // Over the first 0.1 m of the floor, up to three times the hearth's height: the pellets
      // settle onto the floor, which carries them on, at the rate of a layer of voidage 0.4.
      h.box_min = Vec3{car.x_start + 0.01, y_lo, car.floor_z};
      h.box_max = Vec3{car.x_start + 0.01 + std::max(0.1, 3.0 * hearth_d), y_hi,
                       car.floor_z + 3.0 * car.hearth_height + hearth_d};
      h.mass_rate = car.speed * car.hearth_height * w * m.materials[hearth_mat].density * 0.6;
      h.start = 0.0;
      h.stop = m.duration;
      h.interval = 0.01;
      h.velocity = Vec3{car.speed, 0.0, 0.0};
      h.seed = m.seed * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull;
      h.class_offset = static_cast<std::int32_t>(m.classes.size());
      m.classes.insert(m.classes.end(), h.classes.begin(), h.classes.end());
      m.factories.push_back(h);
    }
  }

  // Domain around belt, decks and car; periodic across the width for a slice.
  double x_hi = lower.top(last).x + 0.6;
  if (upper) x_hi = std::max(x_hi, upper->top(upper->rolls.size() - 1).x + 0.6);
  if (car.present) x_hi = std::max(x_hi, car.x_end + 0.3);
  m.domain_min =
      Vec3{tail.x - 0.1, y_lo, std::min(zmin - 0.4, car.present ? car.floor_z - 0.2 : 0.0)};
  m.domain_max = Vec3{x_hi, y_hi, std::max(head.z, fac.box_max.z) + 0.3};
  m.periodic = {false, slice, false};

  // Side guides (planes facing inwards), or a frictionless symmetry wall at mid-width.
  if (!slice) {
    PlaneWall g;
    g.material = guide_mat;
    g.point = Vec3{0.0, y_hi, 0.0};
    g.normal = Vec3{0.0, -1.0, 0.0};
    m.planes.push_back(g);
    g.point = Vec3{0.0, y_lo, 0.0};
    g.normal = Vec3{0.0, 1.0, 0.0};
    g.frictionless = half;
    m.planes.push_back(g);
  }

  // Chutes. What passes a gap is that gap's section's stream, wherever it goes next (a roll's
  // underside flings pellets upstream under it): so each gap has its own box, from one roll's
  // centre to the next, topped at the lower of the two centres, and a pellet is collected as soon
  // as it crosses the line of the roll axes. What rides over the last roll is oversize; what
  // falls before the first (off the belt) is spill.
  auto add_box = [&](const std::string& name, const std::string& kind, double x0, double x1,
                     double ztop) {
    // (Above a car, whose floor may run under the deck with a hearth on it, the boxes reach
    // 0.1 m below the axes: what falls through a gap crosses them within a step.)
    const double zbot = car.present ? std::max(m.domain_min.z, ztop - 0.1) : m.domain_min.z;
    const SinkBox box{Vec3{x0, y_lo, zbot}, Vec3{x1, y_hi, ztop}};
    for (auto& s : m.sinks)
      if (s.name == name) {
        s.boxes.push_back(box);
        return;
      }
    m.sinks.push_back({name, {box}});
    info.streams.push_back({name, kind});
  };
  auto centre = [&](std::size_t k) { return lower.centre(k); };
  add_box("spill", "spill", m.domain_min.x, centre(0).x - 0.5 * rolls[0].d,
          centre(0).z - 0.5 * rolls[0].d - 0.02);
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const std::string kind = specs[k].stream.rfind("onsize", 0) == 0 ? "onsize"
                             : specs[k].stream == "undersize"        ? "undersize"
                             : specs[k].stream == "oversize"         ? "oversize"
                                                                     : "onsize";
    const std::size_t a = lower.first_roll[k];
    const std::size_t b = k + 1 < specs.size() ? lower.first_roll[k + 1] : rolls.size() - 1;
    // Four boxes per gap, stepped down under the inclined line of the two axes (each topped at
    // the line's height at its downstream end), so a pellet is taken within a few mm of it.
    for (std::size_t q = a; q < b; ++q)
      for (int part = 0; part < 4; ++part) {
        const Vec3 c0 = centre(q), c1 = centre(q + 1);
        const double t0 = part / 4.0, t1 = (part + 1) / 4.0;
        add_box(specs[k].stream, kind, c0.x + t0 * (c1.x - c0.x), c0.x + t1 * (c1.x - c0.x),
                std::min(c0.z + t1 * (c1.z - c0.z), c0.z + t0 * (c1.z - c0.z)));
      }
  }
  // Under the first roll (between spill and the first gap) and under the last one the boxes of
  // the neighbouring streams take over: upstream of the first centre is the first gap's stream...
  add_box(specs.front().stream, "", centre(0).x - 0.5 * rolls[0].d, centre(0).x,
          centre(0).z - 0.5 * rolls[0].d);
  if (car.present) {  // what the car carries out is the product
    // Topped at the lower deck's last roll axis, as the oversize box would be: every sink box
    // lies below the decks, so the pellets on them skip the sink test (SinkIndex::z_top).
    const SinkBox box{
        Vec3{car.x_end, y_lo, m.domain_min.z},
        Vec3{m.domain_max.x, y_hi, std::max(centre(last).z, car.floor_z + 1.5 * car.bed_height)}};
    m.sinks.push_back({"car", {box}});
    info.streams.push_back({"car", "onsize"});
  } else {
    add_box("oversize", "oversize", centre(last).x, m.domain_max.x, centre(last).z);
  }
  read_plant(r, info);
}

}  // namespace pdem
