// SPDX-License-Identifier: Apache-2.0
#include "report/screen_drawing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "report/html.hpp"
#include "report/pages.hpp"

namespace pdem::report {
namespace {

constexpr double k_pi = 3.14159265358979323846;

struct P {
  double x, z;  // world x (horizontal, downhill positive) and z (up), m
};
P operator+(P a, P b) {
  return {a.x + b.x, a.z + b.z};
}
P operator-(P a, P b) {
  return {a.x - b.x, a.z - b.z};
}
P operator*(P a, double s) {
  return {a.x * s, a.z * s};
}

struct Roll {
  P c;
  double r;
};

// What the drawing needs of the model, in the side view (looking along +y, across the screen).
struct Scene {
  std::vector<Roll> rolls;        // the lower deck's (the one with the chutes), downhill
  std::vector<Roll> upper_rolls;  // an upper deck's, downhill
  double upper_theta = 0.0;
  P upper_normal{0.0, 1.0};
  bool car = false;
  P floor_a, floor_b, back_top;  // the pallet car's floor and its upstream plate's top
  struct Box {
    P lo, hi;
    std::string colour;
  };
  std::vector<Box> chutes;
  P belt_tail, belt_head, plate_a, plate_b;
  double theta = 0.0;  // deck inclination, rad
  P down, normal;      // deck frame: downhill along the deck, and out of it
};

Scene scene_of(const Model& m, const ScreenInfo& s) {
  Scene sc;
  sc.theta = s.inclination_deg * k_pi / 180.0;
  sc.down = {std::cos(sc.theta), -std::sin(sc.theta)};
  sc.normal = {std::sin(sc.theta), std::cos(sc.theta)};
  // The builder adds the lower deck's rolls first, then the upper deck's, before any other wall.
  std::vector<Roll> all;
  for (const auto& c : m.cylinders) all.push_back({{c.center.x, c.center.z}, c.radius});
  for (const auto& mesh : m.meshes) {  // faceted rolls built as meshes: their bounding circle
    if (mesh.vertices.empty()) continue;
    P c{0, 0};
    for (const auto& v : mesh.vertices) c = c + P{v.x, v.z};
    c = c * (1.0 / static_cast<double>(mesh.vertices.size()));
    double r = 0.0;
    for (const auto& v : mesh.vertices) r = std::max(r, std::hypot(v.x - c.x, v.z - c.z));
    all.push_back({c, r});
  }
  const auto nl = std::min(all.size(), static_cast<std::size_t>(std::max(0, s.rolls)));
  const auto nu = std::min(all.size() - nl, static_cast<std::size_t>(s.upper_deck.rolls));
  sc.rolls.assign(all.begin(), all.begin() + static_cast<long>(nl));
  sc.upper_rolls.assign(all.begin() + static_cast<long>(nl),
                        all.begin() + static_cast<long>(nl + nu));
  auto downhill = [](const Roll& a, const Roll& b) { return a.c.x < b.c.x; };
  std::sort(sc.rolls.begin(), sc.rolls.end(), downhill);
  std::sort(sc.upper_rolls.begin(), sc.upper_rolls.end(), downhill);
  sc.upper_theta = s.upper_deck.inclination_deg * k_pi / 180.0;
  sc.upper_normal = {std::sin(sc.upper_theta), std::cos(sc.upper_theta)};
  if (s.car.present && !sc.rolls.empty()) {
    sc.car = true;
    sc.floor_a = {s.car.x_start, s.car.floor_z};
    sc.floor_b = {s.car.x_end, s.car.floor_z};
    const Roll& l = sc.rolls.back();
    sc.back_top = {s.car.x_start, std::max(s.car.floor_z, l.c.z - l.r - 0.005)};
  }
  std::map<std::string, std::string> colour;
  int onsize = 0;
  for (const auto& st : s.streams)
    colour[st.sink] = stream_colour(st.kind, st.kind == "onsize" ? onsize++ : 0);
  for (const auto& sink : m.sinks)
    for (const auto& b : sink.boxes)
      sc.chutes.push_back({{b.min.x, b.min.z}, {b.max.x, b.max.z}, colour[sink.name]});
  const double beta = s.belt_angle_deg * k_pi / 180.0;
  const P dir{std::cos(beta), std::sin(beta)}, belt_n{-std::sin(beta), std::cos(beta)};
  sc.belt_head = {s.belt_head_x, s.belt_head_z};
  sc.belt_tail = sc.belt_head - dir * s.belt_length;
  sc.plate_a = sc.belt_tail;
  sc.plate_b = sc.belt_tail + belt_n * 0.2;
  return sc;
}

// World (x, z) to pixels in a box of the page.
struct View {
  double x0, z1;  // world corner at the box's top left
  double px;      // pixels per metre
  double left, top, w, h;
  double X(double x) const { return left + (x - x0) * px; }
  double Y(double z) const { return top + (z1 - z) * px; }
};

std::string f1(double v) {
  return fmt::format("{:.1f}", v);
}

void line(std::string& svg, const View& v, P a, P b, const std::string& style) {
  svg += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" {}/>", f1(v.X(a.x)),
                     f1(v.Y(a.z)), f1(v.X(b.x)), f1(v.Y(b.z)), style);
}

void text(std::string& svg, double x, double y, const std::string& t,
          const std::string& extra = "") {
  svg += fmt::format("<text x=\"{}\" y=\"{}\" {}>{}</text>", f1(x), f1(y), extra, esc(t));
}

// An arrow-headed dimension line between two world points, its label at the middle.
void dimension(std::string& svg, const View& v, P a, P b, const std::string& label, double dx,
               double dy, const std::string& anchor = "middle") {
  line(svg, v, a, b,
       "stroke=\"#1f4e9c\" stroke-width=\"1.2\" marker-start=\"url(#pd-arrow)\" "
       "marker-end=\"url(#pd-arrow)\"");
  const P mid = (a + b) * 0.5;
  text(svg, v.X(mid.x) + dx, v.Y(mid.z) + dy, label,
       "fill=\"#1f4e9c\" text-anchor=\"" + anchor + "\"");
}

// The screen itself in view `v`: chutes (down to `chute_depth` below the roll axes), rolls, belt.
void draw_screen(std::string& svg, const Scene& sc, const View& v, double chute_floor,
                 const std::string& clip) {
  svg += "<g clip-path=\"url(#" + clip + ")\">";
  for (const auto& b : sc.chutes) {
    const double lo = std::max(b.lo.z, chute_floor);
    if (b.hi.z <= lo) continue;
    svg += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"0.22\"/>",
        f1(v.X(b.lo.x)), f1(v.Y(b.hi.z)), f1((b.hi.x - b.lo.x) * v.px), f1((b.hi.z - lo) * v.px),
        b.colour);
  }
  auto roll = [&](const Roll& r) {
    svg += fmt::format(
        "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"#c8c8c8\" stroke=\"#555\" "
        "stroke-width=\"{}\"/>",
        f1(v.X(r.c.x)), f1(v.Y(r.c.z)), fmt::format("{:.2f}", r.r * v.px),
        v.px > 1000 ? "1.2" : "0.6");
  };
  for (const auto& r : sc.upper_rolls) roll(r);
  if (sc.car) {
    line(svg, v, sc.floor_a, sc.floor_b, "stroke=\"#6b4f2a\" stroke-width=\"4\"");
    line(svg, v, sc.floor_a, sc.back_top, "stroke=\"#6b4f2a\" stroke-width=\"2\"");
  }
  for (const auto& r : sc.rolls) roll(r);
  line(svg, v, sc.belt_tail, sc.belt_head,
       "stroke=\"#333\" stroke-width=\"" + std::string(v.px > 1000 ? "6" : "4") +
           "\" stroke-linecap=\"round\"");
  line(svg, v, sc.plate_a, sc.plate_b, "stroke=\"#333\" stroke-width=\"2\"");
  svg += "</g>";
}

std::string clip_rect(const std::string& id, const View& v) {
  return fmt::format(
      "<clipPath id=\"{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>", id,
      f1(v.left), f1(v.top), f1(v.w), f1(v.h));
}

std::string frame(const View& v, const std::string& title) {
  std::string s = fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>",
      f1(v.left), f1(v.top), f1(v.w), f1(v.h));
  s += fmt::format("<text x=\"{}\" y=\"{}\" font-weight=\"bold\">{}</text>", f1(v.left + 6),
                   f1(v.top + 16), esc(title));
  return s;
}

std::string mm(double metres) {
  return fmt::format("{:.4g}", 1e3 * metres);
}

// A section's gaps as "24 × 8.8 mm + 6 × 14 mm".
std::string gaps_text(const ScreenSection& sec) {
  std::string gaps;
  std::map<double, int> count;
  for (double g : sec.gaps) ++count[g];
  for (const auto& [g, n] : count)
    gaps += (gaps.empty() ? "" : " + ") + fmt::format("{} × {} mm", n, mm(g));
  return gaps;
}

}  // namespace

std::string screen_drawing_svg(const Model& m, const ScreenInfo& s, double width_px) {
  if (!s.present) return {};
  const Scene sc = scene_of(m, s);
  if (sc.rolls.empty()) return {};
  const Roll& first = sc.rolls.front();
  const Roll& last = sc.rolls.back();
  const double pad = 20.0;

  // Main view: the whole deck with the belt, chutes shown 0.15 m below the lowest roll.
  double x0 = std::min(sc.belt_tail.x, first.c.x - first.r) - 0.15;
  double x1 = last.c.x + last.r + 0.45;
  double z_top = std::max({sc.belt_head.z, sc.plate_b.z, first.c.z + first.r}) + 0.30;
  double z_bot = last.c.z - last.r - 0.25;
  if (!sc.upper_rolls.empty()) {
    const Roll& u = sc.upper_rolls.back();
    x1 = std::max(x1, u.c.x + u.r + 0.45);
    z_top = std::max(z_top, sc.upper_rolls.front().c.z + sc.upper_rolls.front().r + 0.30);
  }
  if (sc.car) {
    x1 = std::max(x1, sc.floor_b.x + 0.15);
    z_bot = std::min(z_bot, sc.floor_a.z - 0.12);
  }
  View main{x0, z_top, (width_px - 2 * pad) / (x1 - x0), pad, pad + 28, width_px - 2 * pad, 0};
  main.h = (z_top - z_bot) * main.px;

  // Insets: the feed end, and one gap of the first section.
  const double inset_w = 0.5 * (width_px - 3 * pad);
  const double fx0 = std::min(sc.belt_head.x, first.c.x - first.r) - 0.12;
  const double fx1 = first.c.x + first.r + 0.22;
  const double fz1 = sc.belt_head.z + 0.07;
  const double inset_h = 340.0;
  const double fz0 = first.c.z - first.r - 0.05;
  View feed{fx0,
            fz1,
            std::min(inset_w / (fx1 - fx0), inset_h / (fz1 - fz0)),
            pad,
            main.top + main.h + pad,
            inset_w,
            inset_h};
  // The fifth gap, or the first on a short screen (a screen has at least two rolls).
  const std::size_t ia = sc.rolls.size() > 6 ? 4 : 0;
  const Roll& a = sc.rolls[ia];
  const Roll& b = sc.rolls[std::min(ia + 1, sc.rolls.size() - 1)];
  // Centred on the gap, scaled so both rolls fit.
  const double gz1 = std::max(a.c.z, b.c.z) + a.r + 0.035,
               gz0 = std::min(a.c.z, b.c.z) - a.r - 0.03;
  const double gpx = std::min(inset_w / (b.c.x - a.c.x + 2 * a.r + 0.04), inset_h / (gz1 - gz0));
  const double gmid = 0.5 * (a.c.x + b.c.x);
  View gap{gmid - 0.5 * inset_w / gpx, gz1, gpx, 2 * pad + inset_w, feed.top, inset_w, inset_h};
  const double height = feed.top + feed.h + 70;

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"pdem-screen-drawing\" "
      "viewBox=\"0 0 {0} {1}\" width=\"{0}\" height=\"{1}\" font-family=\"sans-serif\" "
      "font-size=\"12\">",
      f1(width_px), f1(height));
  svg +=
      "<defs><marker id=\"pd-arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" "
      "markerWidth=\"7\" markerHeight=\"7\" orient=\"auto-start-reverse\">"
      "<path d=\"M0,0 L10,5 L0,10 z\" fill=\"#1f4e9c\"/></marker>" +
      clip_rect("pd-clip-main", main) + clip_rect("pd-clip-feed", feed) +
      clip_rect("pd-clip-gap", gap) + "</defs>";
  svg += fmt::format("<rect width=\"{}\" height=\"{}\" fill=\"white\"/>", f1(width_px), f1(height));
  double deck_len = s.deck_length;
  text(svg, pad, pad + 12,
       fmt::format("{}: {} rolls over {:.3f} m, inclined {:.4g}°, {:.4g} m wide ({} domain, "
                   "{:.4g} m simulated); feed {:.4g} t/h per screen",
                   m.name, s.rolls, deck_len, s.inclination_deg, s.width, s.domain,
                   s.simulated_width, s.feed_tph),
       "font-weight=\"bold\" font-size=\"13\"");

  // --- Main view -----------------------------------------------------------------------------
  svg += frame(main, "");
  draw_screen(svg, sc, main, z_bot, "pd-clip-main");
  // Sections: a bracket parallel to the deck above its rolls, labelled with gaps and length.
  {
    std::size_t k = 0;
    int onsize = 0;
    for (std::size_t q = 0; q < s.sections.size(); ++q) {
      const ScreenSection& sec = s.sections[q];
      const Roll& r0 = sc.rolls[std::min(k, sc.rolls.size() - 1)];
      k += static_cast<std::size_t>(sec.rolls);
      const Roll& r1 = sc.rolls[std::min(k, sc.rolls.size() - 1)];
      // (Under the rolls where an upper deck stands above them.)
      const double lift =
          (0.07 + 0.15 * static_cast<double>(q % 2)) * (sc.upper_rolls.empty() ? 1.0 : -1.0);
      const double side = sc.upper_rolls.empty() ? 1.0 : -1.0;
      const P p0 = r0.c + sc.normal * (side * r0.r + lift),
              p1 = r1.c + sc.normal * (side * r1.r + lift);
      std::string kind = "onsize";
      for (const auto& st : s.streams)
        if (st.sink == sec.stream) kind = st.kind;
      const std::string col = stream_colour(kind, kind == "onsize" ? onsize++ : 0);
      line(svg, main, p0, p1, "stroke=\"" + col + "\" stroke-width=\"3\"");
      for (const P& e : {p0, p1})
        line(svg, main, e - sc.normal * 0.02, e + sc.normal * 0.02,
             "stroke=\"" + col + "\" stroke-width=\"2\"");
      const std::string gaps = gaps_text(sec);
      const P mid = (p0 + p1) * 0.5;
      const double ang = sc.theta * 180.0 / k_pi;  // SVG turns clockwise: down the deck
      svg += fmt::format(
          "<text transform=\"translate({},{}) rotate({:.2f})\" text-anchor=\"middle\" "
          "fill=\"{}\"><tspan x=\"0\" dy=\"{}\">{}{}: gaps {}</tspan><tspan x=\"0\" "
          "dy=\"14\">{:.3f} m, Ø {} mm, {:.4g} rpm</tspan></text>",
          f1(main.X(mid.x)), f1(main.Y(mid.z)), ang, col, side > 0.0 ? "-20" : "16", esc(sec.name),
          sec.stream == sec.name ? std::string() : " → " + esc(sec.stream), esc(gaps),
          sec.built_length, mm(sec.roll_diameter), sec.speed_rpm);
    }
  }
  // The upper deck's sections: a bracket above its rolls (what passes falls onto the lower deck).
  if (!sc.upper_rolls.empty()) {
    std::size_t k = 0;
    for (const ScreenSection& sec : s.upper_deck.sections) {
      const Roll& r0 = sc.upper_rolls[std::min(k, sc.upper_rolls.size() - 1)];
      k += static_cast<std::size_t>(sec.rolls);
      const Roll& r1 = sc.upper_rolls[std::min(k, sc.upper_rolls.size() - 1)];
      const P p0 = r0.c + sc.upper_normal * (r0.r + 0.07),
              p1 = r1.c + sc.upper_normal * (r1.r + 0.07);
      const std::string col = "#555";
      line(svg, main, p0, p1, "stroke=\"" + col + "\" stroke-width=\"3\"");
      const std::string gaps = gaps_text(sec);
      const P mid = (p0 + p1) * 0.5;
      svg += fmt::format(
          "<text transform=\"translate({},{}) rotate({:.2f})\" text-anchor=\"middle\" "
          "fill=\"{}\"><tspan x=\"0\" dy=\"-20\">upper deck ({}), {}: gaps {}</tspan><tspan "
          "x=\"0\" dy=\"14\">{:.3f} m, Ø {} mm, {:.4g} rpm; what passes falls onto the lower "
          "deck</tspan></text>",
          f1(main.X(mid.x)), f1(main.Y(mid.z)), sc.upper_theta * 180.0 / k_pi, col,
          esc(s.upper_deck.kind), esc(sec.name), esc(gaps), sec.built_length, mm(sec.roll_diameter),
          sec.speed_rpm);
    }
  }
  // The feed, and the oversize or the pallet car.
  text(svg, main.X(sc.belt_tail.x), main.Y(sc.belt_tail.z) + 18,
       fmt::format("feed belt {:.3g} m/s at {:.3g}°", s.belt_speed, s.belt_angle_deg));
  if (sc.car)
    text(
        svg, main.X(sc.floor_a.x) + 8, main.Y(sc.floor_a.z) + 18,
        fmt::format("pallet car {:.3g} m/s →, nominal bed {:.3g} m", s.car.speed, s.car.bed_height),
        "fill=\"#6b4f2a\"");
  else
    text(svg, main.X(last.c.x + last.r) + 8, main.Y(last.c.z - last.r) + 36, "oversize →",
         "fill=\"" + stream_colour("oversize", 0) + "\"");
  // Inclination, past the deck's end: the roll tops' line carried on downhill beside a
  // horizontal, with the angle between them.
  {
    const P top_last = last.c + sc.normal * last.r;
    const double len = 0.40, r = 0.28 * main.px;
    line(svg, main, top_last, top_last + sc.down * len,
         "stroke=\"#1f4e9c\" stroke-dasharray=\"5 3\"");
    line(svg, main, top_last, top_last + P{len, 0.0},
         "stroke=\"#1f4e9c\" stroke-dasharray=\"5 3\"");
    const double cx = main.X(top_last.x), cy = main.Y(top_last.z);
    svg += fmt::format("<path d=\"M{},{} A{},{} 0 0 1 {},{}\" fill=\"none\" stroke=\"#1f4e9c\"/>",
                       f1(cx + r), f1(cy), f1(r), f1(r), f1(cx + r * std::cos(sc.theta)),
                       f1(cy + r * std::sin(sc.theta)));
    text(svg, cx + r + 6, cy + 0.5 * r * std::sin(sc.theta) + 4,
         fmt::format("{:.4g}°", s.inclination_deg), "fill=\"#1f4e9c\"");
  }
  // Axes: x along the ground (downhill), z up, y across the screen (the rolls' axes).
  {
    const double ox = main.left + 30, oy = main.top + main.h - 24;
    auto arrow = [&](double x2, double y2) {
      svg += fmt::format(
          "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#1f4e9c\" stroke-width=\"1.4\" "
          "marker-end=\"url(#pd-arrow)\"/>",
          f1(ox), f1(oy), f1(x2), f1(y2));
    };
    arrow(ox + 40, oy);
    arrow(ox, oy - 40);
    text(svg, ox + 44, oy + 4, "x", "fill=\"#1f4e9c\"");
    text(svg, ox - 4, oy - 46, "z", "fill=\"#1f4e9c\"");
    svg += fmt::format(
        "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"none\" stroke=\"#1f4e9c\"/><circle cx=\"{}\" "
        "cy=\"{}\" r=\"1.2\" fill=\"#1f4e9c\"/>",
        f1(ox), f1(oy), f1(ox), f1(oy));
    text(svg, ox + 8, oy + 16,
         fmt::format("y across the screen, along the roll axes (into the page); origin: the "
                     "first roll's top"),
         "fill=\"#1f4e9c\"");
  }
  // Chutes legend.
  {
    double lx = 0.0;
    const double ly = main.top + 20;
    double items = 0.0;
    for (const auto& st : s.streams) items += 24 + 7.0 * static_cast<double>(st.sink.size());
    lx = main.left + main.w - std::max(items, 330.0) - 8;
    text(svg, lx, ly - 16, "chutes under the gaps (the gap's section's stream):");
    int onsize = 0;
    for (const auto& st : s.streams) {
      const std::string col = stream_colour(st.kind, st.kind == "onsize" ? onsize++ : 0);
      svg += fmt::format(
          "<rect x=\"{}\" y=\"{}\" width=\"10\" height=\"10\" fill=\"{}\" fill-opacity=\"0.5\"/>",
          f1(lx), f1(ly - 9), col);
      text(svg, lx + 14, ly, st.sink);
      lx += 24 + 7.0 * static_cast<double>(st.sink.size());
    }
  }

  // --- Inset: the feed end -------------------------------------------------------------------
  svg += frame(feed, "the feed end");
  draw_screen(svg, sc, feed, first.c.z - first.r - 0.05, "pd-clip-feed");
  {
    // The deck the feed lands on: the upper one where there is one.
    const bool on_upper = !sc.upper_rolls.empty();
    const Roll& fed = on_upper ? sc.upper_rolls.front() : first;
    const P fed_n = on_upper ? sc.upper_normal : sc.normal;
    const P fed_down = on_upper ? P{std::cos(sc.upper_theta), -std::sin(sc.upper_theta)} : sc.down;
    const P top = fed.c + fed_n * fed.r;  // its first roll's top
    // drop: from the belt's head straight down to the deck plane (the rolls' tops).
    const P foot = top + fed_down * s.head_offset;
    dimension(svg, feed, sc.belt_head, foot, fmt::format("drop {:.3g} m", s.drop), -8, 0, "end");
    line(svg, feed, foot - fed_down * 0.05, foot + fed_down * 0.25,
         "stroke=\"#1f4e9c\" stroke-dasharray=\"4 3\"");
    // head_offset: along the deck from the first roll's top to the foot of the drop.
    const P o = top + fed_n * 0.03, f = foot + fed_n * 0.03;
    line(svg, feed, top, o, "stroke=\"#1f4e9c\"");
    line(svg, feed, foot, f, "stroke=\"#1f4e9c\"");
    dimension(svg, feed, o, f, fmt::format("head_offset {:.3g} m", s.head_offset), 0, -8);
    text(svg, feed.X(sc.belt_head.x) - 8, feed.Y(sc.belt_head.z) - 8, "belt's head",
         "text-anchor=\"end\"");
    text(svg, feed.X(fed.c.x), feed.Y(fed.c.z) + 4, on_upper ? "upper roll 1" : "roll 1",
         on_upper ? "text-anchor=\"middle\" font-size=\"10\"" : "text-anchor=\"middle\"");
  }

  // --- Inset: one gap ------------------------------------------------------------------------
  svg += frame(gap, fmt::format("a gap of the first section ({})",
                                s.sections.empty() ? "" : s.sections.front().name));
  draw_screen(svg, sc, gap, std::min(a.c.z, b.c.z) - a.r - 0.05, "pd-clip-gap");
  {
    // The gap: the clear distance between the two rolls along the line of their axes.
    const P u = (b.c - a.c) * (1.0 / std::hypot(b.c.x - a.c.x, b.c.z - a.c.z));
    const P g0 = a.c + u * a.r, g1 = b.c - u * b.r;
    const double g = std::hypot(g1.x - g0.x, g1.z - g0.z);
    dimension(svg, gap, g0, g1, "", 0, 0);
    text(svg, gap.X(0.5 * (g0.x + g1.x)), gap.Y(0.5 * (g0.z + g1.z)) + 28,
         fmt::format("gap {} mm", mm(g)), "fill=\"#1f4e9c\" text-anchor=\"middle\"");
    const P d0 = a.c - sc.normal * a.r, d1 = a.c + sc.normal * a.r;
    dimension(svg, gap, d0, d1, fmt::format("Ø {} mm", mm(2 * a.r)), 8, 0, "start");
    text(svg, gap.X(b.c.x), gap.Y(b.c.z) + 4,
         fmt::format("pitch {} mm", mm(std::hypot(b.c.x - a.c.x, b.c.z - a.c.z))),
         "text-anchor=\"middle\"");
    if (!s.sections.empty())
      text(svg, gap.left + 8, gap.top + gap.h - 10,
           fmt::format("the rolls turn at {:.4g} rpm, their tops moving downhill",
                       s.sections.front().speed_rpm));
  }
  text(svg, pad, height - 30,
       "Side view across the screen (looking along the roll axes), to scale; drawn by pelletdem "
       "from the case as it builds it.",
       "fill=\"#555\"");
  svg += "</svg>";
  return svg;
}

}  // namespace pdem::report
