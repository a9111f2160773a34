// SPDX-License-Identifier: Apache-2.0
#include "report/snapshot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "report/html.hpp"

namespace pdem::report {

namespace {

struct P2 {
  double x, y;
};

// An orthographic camera: image right, image up, and the direction towards the viewer.
struct View {
  std::array<double, 3> right, up, toward;
  std::string title;
  P2 project(double x, double y, double z) const {
    return {right[0] * x + right[1] * y + right[2] * z, up[0] * x + up[1] * y + up[2] * z};
  }
  double depth(double x, double y, double z) const {
    return toward[0] * x + toward[1] * y + toward[2] * z;
  }
};

// Convex hull (Andrew's monotone chain), counter-clockwise.
std::vector<P2> hull(std::vector<P2> p) {
  std::sort(p.begin(), p.end(), [](P2 a, P2 b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  if (p.size() < 3) return p;
  auto cross = [](P2 o, P2 a, P2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<P2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// Viridis at ten evenly spaced points.
constexpr std::array<std::array<int, 3>, 10> k_palette{{{68, 1, 84},
                                                        {72, 40, 120},
                                                        {62, 73, 137},
                                                        {49, 104, 142},
                                                        {38, 130, 142},
                                                        {31, 158, 137},
                                                        {53, 183, 121},
                                                        {110, 206, 88},
                                                        {181, 222, 43},
                                                        {253, 231, 37}}};

std::string rgb(const std::array<int, 3>& c, double toward_white, double toward_black) {
  std::array<int, 3> o{};
  for (int k = 0; k < 3; ++k) {
    double v = c[k] + (255 - c[k]) * toward_white;
    v *= 1.0 - toward_black;
    o[k] = static_cast<int>(std::lround(std::clamp(v, 0.0, 255.0)));
  }
  return fmt::format("#{:02x}{:02x}{:02x}", o[0], o[1], o[2]);
}

// Colour bins in log d between the smallest and largest pellet.
struct Scale {
  double lo = 1.0, hi = 1.0;
  int bins = 10;
  int bin(double d) const {
    if (hi <= lo) return bins / 2;
    const double t = (std::log(d) - std::log(lo)) / (std::log(hi) - std::log(lo));
    return std::clamp(static_cast<int>(t * bins), 0, bins - 1);
  }
  double edge(int k) const { return lo * std::pow(hi / lo, static_cast<double>(k) / bins); }
  double x_of(double d, double x0, double w) const {
    if (hi <= lo) return x0 + 0.5 * w;
    return x0 + w * std::clamp(std::log(d / lo) / std::log(hi / lo), 0.0, 1.0);
  }
};

struct Box {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  void add(P2 p, double r = 0.0) {
    x0 = std::min(x0, p.x - r);
    x1 = std::max(x1, p.x + r);
    y0 = std::min(y0, p.y - r);
    y1 = std::max(y1, p.y + r);
  }
};

// One view at vertical offset `top`; returns its height in pixels.
double draw_view(std::string& svg, const SceneFrame& s, const View& v, const Scale& scale,
                 const SnapshotOptions& opt, double top, std::size_t* drawn) {
  Box b;
  const std::size_t n = s.x.size();
  for (std::size_t i = 0; i < n; ++i) b.add(v.project(s.x[i], s.y[i], s.z[i]), 5e-4 * s.d_mm[i]);
  struct Poly {
    double depth;
    int kind;
    std::vector<P2> pts;
  };
  std::vector<Poly> polys;
  for (const auto& w : s.walls) {
    std::vector<P2> pts;
    double depth = 0.0;
    const std::size_t m = w.points.size() / 3;
    for (std::size_t k = 0; k < m; ++k) {
      const double* q = &w.points[3 * k];
      pts.push_back(v.project(q[0], q[1], q[2]));
      depth += v.depth(q[0], q[1], q[2]) / static_cast<double>(m);
    }
    if (pts.empty()) continue;
    polys.push_back({depth, w.kind, hull(std::move(pts))});
    for (P2 p : polys.back().pts) b.add(p);
  }
  const double title_h = 22.0, margin = 8.0;
  const double span_x = std::max(b.x1 - b.x0, 1e-6), span_y = std::max(b.y1 - b.y0, 1e-6);
  double px = (opt.width_px - 2 * margin) / span_x;  // pixels per metre
  px = std::min(px, 0.62 * opt.width_px / span_y);
  const double h = span_y * px;
  const double left = 0.5 * (opt.width_px - span_x * px);
  auto X = [&](double x) { return left + (x - b.x0) * px; };
  auto Y = [&](double y) { return top + title_h + (b.y1 - y) * px; };

  fmt::format_to(std::back_inserter(svg),
                 "<text x=\"{}\" y=\"{:.1f}\" class=\"pdem-title\">{}</text>\n", margin, top + 15.0,
                 esc(v.title));
  std::sort(polys.begin(), polys.end(),
            [](const Poly& a, const Poly& c) { return a.depth < c.depth; });
  for (const Poly& p : polys) {
    const bool roll = p.kind == 3 || p.kind == 4;
    svg +=
        roll ? "<polygon class=\"pdem-roll\" points=\"" : "<polygon class=\"pdem-wall\" points=\"";
    for (P2 q : p.pts) fmt::format_to(std::back_inserter(svg), "{:.1f},{:.1f} ", X(q.x), Y(q.y));
    svg += "\"/>\n";
  }
  // The pellets nearest the viewer (they hide the others), drawn far to near.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto nearer = [&](std::size_t a, std::size_t c) {
    return v.depth(s.x[a], s.y[a], s.z[a]) > v.depth(s.x[c], s.y[c], s.z[c]);
  };
  if (n > opt.max_particles) {
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(opt.max_particles),
                     order.end(), nearer);
    order.resize(opt.max_particles);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) { return nearer(c, a); });
  for (std::size_t i : order) {
    const P2 q = v.project(s.x[i], s.y[i], s.z[i]);
    fmt::format_to(std::back_inserter(svg),
                   "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.2f}\" class=\"p{}\"/>\n", X(q.x),
                   Y(q.y), std::max(0.5e-3 * s.d_mm[i] * px, 0.4), scale.bin(s.d_mm[i]));
  }
  if (drawn) *drawn = order.size();
  // A scale bar of a round length near a tenth of the view.
  const double target = 0.12 * span_x;
  double bar = std::pow(10.0, std::floor(std::log10(target)));
  for (double f : {5.0, 2.0})
    if (f * bar <= target) {
      bar *= f;
      break;
    }
  const double bx = opt.width_px - margin - bar * px, by = top + 12.0;
  fmt::format_to(std::back_inserter(svg),
                 "<path d=\"M{0:.1f},{1:.1f}h{2:.1f}M{0:.1f},{3:.1f}v7M{4:.1f},{3:.1f}v7\" "
                 "class=\"pdem-bar\"/><text x=\"{5:.1f}\" y=\"{6:.1f}\" class=\"pdem-small\" "
                 "text-anchor=\"middle\">{7} m</text>\n",
                 bx, by + 3.5, bar * px, by, bx + bar * px, bx + 0.5 * bar * px, by - 2.0,
                 num(bar));
  return title_h + h + margin;
}

}  // namespace

SceneFrame scene_from_vtp(const VtpFile& particles, const VtpFile* walls) {
  SceneFrame s;
  const VtpArray* pts = particles.find("Points/Points");
  const VtpArray* rad = particles.find("PointData/radius");
  if (pts && rad && pts->components == 3 && rad->tuples() == pts->tuples())
    for (std::size_t i = 0; i < pts->tuples(); ++i) {
      s.x.push_back(pts->values[3 * i]);
      s.y.push_back(pts->values[3 * i + 1]);
      s.z.push_back(pts->values[3 * i + 2]);
      s.d_mm.push_back(2e3 * rad->values[i]);
    }
  if (!walls) return s;
  const VtpArray* wp = walls->find("Points/Points");
  const VtpArray* conn = walls->find("Polys/connectivity");
  const VtpArray* offs = walls->find("Polys/offsets");
  const VtpArray* kind = walls->find("CellData/wall_kind");
  const VtpArray* index = walls->find("CellData/wall_index");
  if (!wp || !conn || !offs || !kind || !index || wp->components != 3) return s;
  const std::size_t ncell = offs->values.size(), npts = wp->tuples();
  if (kind->values.size() != ncell || index->values.size() != ncell) return s;
  std::map<std::pair<int, int>, std::vector<std::size_t>> members;  // (kind, index) -> vertices
  std::size_t start = 0;
  for (std::size_t c = 0; c < ncell; ++c) {
    const auto end = static_cast<std::size_t>(offs->values[c]);
    const int k = static_cast<int>(kind->values[c]);
    if (k != 0 && end <= conn->values.size())
      for (std::size_t q = start; q < end; ++q) {
        const auto v = static_cast<std::size_t>(conn->values[q]);
        if (v < npts) members[{k, static_cast<int>(index->values[c])}].push_back(v);
      }
    start = end;
  }
  for (auto& [key, verts] : members) {
    std::sort(verts.begin(), verts.end());
    verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
    SceneFrame::Wall w;
    w.kind = key.first;
    w.index = key.second;
    for (std::size_t v : verts)
      for (int c = 0; c < 3; ++c) w.points.push_back(wp->values[3 * v + c]);
    s.walls.push_back(std::move(w));
  }
  return s;
}

std::optional<Snapshot> render_scene(const SceneFrame& scene, const SnapshotOptions& opt) {
  if (scene.x.empty()) return std::nullopt;
  Scale scale;
  const auto [lo, hi] = std::minmax_element(scene.d_mm.begin(), scene.d_mm.end());
  scale.lo = std::max(*lo, 1e-3);
  scale.hi = std::max(*hi, scale.lo);
  if (scale.hi < 1.02 * scale.lo) scale.bins = 1;

  std::string body;
  Snapshot snap;
  snap.particles = scene.x.size();
  double y = 0.0;
  const View side{
      {1, 0, 0}, {0, 0, 1}, {0, -1, 0}, "Side view, across the screen (x: downhill, z: up)"};
  y += draw_view(body, scene, side, scale, opt, y, &snap.drawn);
  if (opt.plan_view) {
    const View plan{
        {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, "Plan view, from above (x: downhill, y: across)"};
    y += draw_view(body, scene, plan, scale, opt, y, nullptr);
  }
  // Colour scale: the bins, their edges, and the fines / coarse thresholds.
  const double x0 = 60.0, w = std::min(520.0, opt.width_px - 120.0), bar_y = y + 26.0;
  fmt::format_to(std::back_inserter(body),
                 "<text x=\"{}\" y=\"{:.1f}\" class=\"pdem-small\">pellet diameter (mm)</text>\n",
                 x0, y + 14.0);
  for (int k = 0; k < scale.bins; ++k) {
    const double a = scale.bins == 1 ? x0 : scale.x_of(scale.edge(k), x0, w);
    const double c = scale.bins == 1 ? x0 + w : scale.x_of(scale.edge(k + 1), x0, w);
    fmt::format_to(
        std::back_inserter(body),
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"12\" class=\"p{}\"/>\n", a,
        bar_y, c - a + 0.3, k);
  }
  for (int k = 0; k <= scale.bins; k += std::max(1, scale.bins / 5)) {
    const double d = scale.bins == 1 ? (k == 0 ? scale.lo : scale.hi) : scale.edge(k);
    fmt::format_to(std::back_inserter(body),
                   "<text x=\"{:.1f}\" y=\"{:.1f}\" class=\"pdem-small\" "
                   "text-anchor=\"middle\">{}</text>\n",
                   scale.bins == 1 ? (k == 0 ? x0 : x0 + w) : scale.x_of(d, x0, w), bar_y + 25.0,
                   num(d, 3));
  }
  for (const auto& [d, label] :
       {std::pair{opt.fines_below_mm, "fines <"}, std::pair{opt.coarse_above_mm, "coarse >"}})
    if (d > scale.lo && d < scale.hi) {
      const double xd = scale.x_of(d, x0, w);
      fmt::format_to(
          std::back_inserter(body),
          "<path d=\"M{0:.1f},{1:.1f}v18\" class=\"pdem-bar\"/><text x=\"{0:.1f}\" "
          "y=\"{2:.1f}\" class=\"pdem-small\" text-anchor=\"middle\">{3} {4} mm</text>\n",
          xd, bar_y - 3.0, bar_y + 38.0, esc(label), num(d, 3));
    }
  y = bar_y + 46.0;

  std::string defs = "<defs>";
  std::string css =
      ".pdem-title{font:600 13px sans-serif;fill:#1d2530}.pdem-small{font:11px sans-serif;"
      "fill:#3b4652}.pdem-roll{fill:#b4bcc5;stroke:#56606b;stroke-width:0.8}.pdem-wall{fill:#"
      "dfe3e8;"
      "fill-opacity:0.8;stroke:#7a848f;stroke-width:0.8}.pdem-bar{stroke:#1d2530;stroke-width:1.2;"
      "fill:none}";
  for (int k = 0; k < scale.bins; ++k) {
    const auto& c = k_palette[static_cast<std::size_t>(
        scale.bins == 1 ? 5 : std::lround(9.0 * k / std::max(1, scale.bins - 1)))];
    fmt::format_to(
        std::back_inserter(defs),
        "<radialGradient id=\"pdem-g{0}\" cx=\"0.36\" cy=\"0.34\" r=\"0.72\"><stop "
        "offset=\"0\" stop-color=\"{1}\"/><stop offset=\"0.55\" stop-color=\"{2}\"/><stop "
        "offset=\"1\" stop-color=\"{3}\"/></radialGradient>",
        k, rgb(c, 0.55, 0.0), rgb(c, 0.0, 0.0), rgb(c, 0.0, 0.45));
    fmt::format_to(std::back_inserter(css), ".p{0}{{fill:url(#pdem-g{0})}}", k);
  }
  defs += "</defs>";
  snap.svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"pdem-snapshot\" width=\"{0:.0f}\" "
      "height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} {1:.0f}\" role=\"img\" aria-label=\"pellets on "
      "the screen\"><style>{2}</style>{3}<rect width=\"100%\" height=\"100%\" "
      "fill=\"#ffffff\"/>\n{4}"
      "</svg>",
      opt.width_px, y, css, defs, body);
  return snap;
}

std::optional<Snapshot> render_snapshot(const std::filesystem::path& run_dir,
                                        const SnapshotOptions& opt, std::string* why) {
  const auto frames = read_pvd(run_dir / "particles.pvd");
  if (frames.empty()) {
    if (why) *why = "no particle frames (particles.pvd; set [output] vtk_interval)";
    return std::nullopt;
  }
  const auto walls = read_pvd(run_dir / "walls.pvd");
  // From the last frame back, the first with pellets in it (a few frames at most).
  for (std::size_t k = frames.size(), tries = 0; k > 0 && tries < 8; --k, ++tries) {
    const auto& [time, file] = frames[k - 1];
    const VtpFile p = read_vtp(file);
    std::optional<VtpFile> w;
    std::filesystem::path wall_file;
    for (const auto& [t, f] : walls)  // the wall frame at or just before this time
      if (t <= time + 1e-9) wall_file = f;
    if (wall_file.empty() && !walls.empty()) wall_file = walls.front().second;
    if (!wall_file.empty()) w = read_vtp(wall_file);
    auto snap = render_scene(scene_from_vtp(p, w ? &*w : nullptr), opt);
    if (!snap) continue;
    snap->time = time;
    snap->particle_file = file;
    snap->wall_file = wall_file;
    return snap;
  }
  if (why) *why = "the last particle frames hold no pellets";
  return std::nullopt;
}

namespace {

std::string base64(const std::vector<unsigned char>& b) {
  static const char* const k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((b.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < b.size(); i += 3) {
    const unsigned v = (static_cast<unsigned>(b[i]) << 16) |
                       (i + 1 < b.size() ? static_cast<unsigned>(b[i + 1]) << 8 : 0u) |
                       (i + 2 < b.size() ? static_cast<unsigned>(b[i + 2]) : 0u);
    o += k[(v >> 18) & 63];
    o += k[(v >> 12) & 63];
    o += i + 1 < b.size() ? k[(v >> 6) & 63] : '=';
    o += i + 2 < b.size() ? k[v & 63] : '=';
  }
  return o;
}

// The player: decodes each frame (per pellet x, y in tenths of a pixel as little-endian uint16,
// radius in tenths of a pixel as uint8, colour bin as uint8) and draws it over the walls.
constexpr const char* k_player = R"JS(
(function () {
  document.querySelectorAll('.pdem-anim').forEach(function (box) {
    var d = JSON.parse(box.querySelector('script[type="application/json"]').textContent);
    var cv = box.querySelector('canvas'), ctx = cv.getContext('2d');
    var frames = d.frames.map(function (f) {
      var s = atob(f.data), b = new Uint8Array(s.length);
      for (var i = 0; i < s.length; ++i) b[i] = s.charCodeAt(i);
      return { t: f.t, b: b };
    });
    var k = frames.length - 1, timer = null;
    var slider = box.querySelector('input'), label = box.querySelector('.pdem-anim-t');
    var button = box.querySelector('button');
    slider.max = frames.length - 1;
    function draw() {
      ctx.fillStyle = '#ffffff';
      ctx.fillRect(0, 0, cv.width, cv.height);
      ctx.fillStyle = '#b4bcc5';
      ctx.strokeStyle = '#56606b';
      d.walls.forEach(function (w) {
        ctx.beginPath();
        for (var i = 0; i < w.length; i += 2) ctx[i ? 'lineTo' : 'moveTo'](w[i], w[i + 1]);
        ctx.closePath();
        ctx.fill();
        ctx.stroke();
      });
      var b = frames[k].b;
      for (var i = 0; i + 6 <= b.length; i += 6) {
        var x = (b[i] | (b[i + 1] << 8)) / 10, y = (b[i + 2] | (b[i + 3] << 8)) / 10;
        ctx.fillStyle = d.colours[b[i + 5]];
        ctx.beginPath();
        ctx.arc(x, y, Math.max(b[i + 4] / 10, 0.4), 0, 2 * Math.PI);
        ctx.fill();
      }
      slider.value = k;
      label.textContent = 't = ' + frames[k].t.toFixed(2) + ' s (' + (k + 1) + ' of ' +
          frames.length + ')';
    }
    function stop() { if (timer) { clearInterval(timer); timer = null; } button.textContent = 'play'; }
    button.addEventListener('click', function () {
      if (timer) { stop(); return; }
      button.textContent = 'pause';
      timer = setInterval(function () { k = (k + 1) % frames.length; draw(); }, d.ms);
    });
    slider.addEventListener('input', function () { stop(); k = Number(slider.value); draw(); });
    draw();
  });
})();
)JS";

}  // namespace

std::optional<Animation> render_animation(const std::filesystem::path& run_dir,
                                          const SnapshotOptions& opt, std::size_t max_frames,
                                          std::string* why) {
  const auto frames = read_pvd(run_dir / "particles.pvd");
  const auto walls = read_pvd(run_dir / "walls.pvd");
  std::vector<std::pair<double, SceneFrame>> scenes;  // the last frames with pellets, in order
  for (std::size_t k = frames.size(); k > 0 && scenes.size() < max_frames; --k) {
    SceneFrame f = scene_from_vtp(read_vtp(frames[k - 1].second), nullptr);
    if (!f.x.empty()) scenes.emplace_back(frames[k - 1].first, std::move(f));
  }
  if (scenes.size() < 2) {
    if (why) *why = "fewer than two particle frames hold pellets";
    return std::nullopt;
  }
  std::reverse(scenes.begin(), scenes.end());
  // Walls: the frame at or before the last particle frame.
  std::filesystem::path wall_file;
  for (const auto& [t, f] : walls)
    if (t <= scenes.back().first + 1e-9) wall_file = f;
  SceneFrame wall_scene;
  if (!wall_file.empty()) {
    const VtpFile none, w = read_vtp(wall_file);
    wall_scene = scene_from_vtp(none, &w);
  }
  // The side view (x right, z up), the nearest pellets: the smallest y.
  Box b;
  Scale scale{1e300, 0.0, 10};
  for (const auto& [t, f] : scenes)
    for (std::size_t i = 0; i < f.x.size(); ++i) {
      b.add({f.x[i], f.z[i]}, 5e-4 * f.d_mm[i]);
      scale.lo = std::min(scale.lo, f.d_mm[i]);
      scale.hi = std::max(scale.hi, f.d_mm[i]);
    }
  std::vector<std::vector<P2>> polys;
  for (const auto& w : wall_scene.walls) {
    std::vector<P2> pts;
    for (std::size_t k = 0; k + 2 < w.points.size(); k += 3)
      pts.push_back({w.points[k], w.points[k + 2]});
    if (pts.empty()) continue;
    polys.push_back(hull(std::move(pts)));
    for (const P2& p : polys.back()) b.add(p);
  }
  if (scale.hi < 1.02 * scale.lo) scale.bins = 1;
  const double margin = 6.0, span_x = std::max(b.x1 - b.x0, 1e-6),
               span_y = std::max(b.y1 - b.y0, 1e-6);
  double px = std::min((opt.width_px - 2 * margin) / span_x, 0.55 * opt.width_px / span_y);
  px = std::min(px, 6500.0 / std::max(span_x, span_y));  // tenths of a pixel fit a uint16
  const double w_px = std::ceil(span_x * px + 2 * margin),
               h_px = std::ceil(span_y * px + 2 * margin);
  auto X = [&](double x) { return margin + (x - b.x0) * px; };
  auto Y = [&](double z) { return margin + (b.y1 - z) * px; };

  nlohmann::json data;
  data["ms"] = 450;
  nlohmann::json colours = nlohmann::json::array();
  for (int k = 0; k < scale.bins; ++k)
    colours.push_back(
        rgb(k_palette[static_cast<std::size_t>(
                scale.bins == 1 ? 5 : std::lround(9.0 * k / std::max(1, scale.bins - 1)))],
            0.0, 0.0));
  data["colours"] = colours;
  nlohmann::json wl = nlohmann::json::array();
  for (const auto& poly : polys) {
    nlohmann::json pts = nlohmann::json::array();
    for (const P2& q : poly) {
      pts.push_back(std::round(X(q.x) * 10) / 10);
      pts.push_back(std::round(Y(q.y) * 10) / 10);
    }
    wl.push_back(pts);
  }
  data["walls"] = wl;
  Animation a;
  nlohmann::json fr = nlohmann::json::array();
  for (const auto& [t, f] : scenes) {
    std::vector<std::size_t> order(f.x.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    auto nearer = [&](std::size_t p, std::size_t q) { return f.y[p] < f.y[q]; };
    if (order.size() > opt.max_particles) {
      std::nth_element(order.begin(),
                       order.begin() + static_cast<std::ptrdiff_t>(opt.max_particles), order.end(),
                       nearer);
      order.resize(opt.max_particles);
    }
    std::sort(order.begin(), order.end(),
              [&](std::size_t p, std::size_t q) { return nearer(q, p); });
    std::vector<unsigned char> bytes;
    bytes.reserve(6 * order.size());
    for (std::size_t i : order) {
      const auto qx = static_cast<unsigned>(std::clamp(std::lround(X(f.x[i]) * 10), 0L, 65535L));
      const auto qy = static_cast<unsigned>(std::clamp(std::lround(Y(f.z[i]) * 10), 0L, 65535L));
      const auto qr =
          static_cast<unsigned>(std::clamp(std::lround(0.5e-3 * f.d_mm[i] * px * 10), 1L, 255L));
      bytes.insert(
          bytes.end(),
          {static_cast<unsigned char>(qx & 255), static_cast<unsigned char>(qx >> 8),
           static_cast<unsigned char>(qy & 255), static_cast<unsigned char>(qy >> 8),
           static_cast<unsigned char>(qr), static_cast<unsigned char>(scale.bin(f.d_mm[i]))});
    }
    std::string enc = base64(bytes);
    a.bytes += enc.size();
    fr.push_back({{"t", t}, {"data", std::move(enc)}});
  }
  data["frames"] = std::move(fr);
  std::string json = data.dump();
  for (std::size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 2))
    json.replace(at, 2, "<\\/");
  a.frames = scenes.size();
  a.t0 = scenes.front().first;
  a.t1 = scenes.back().first;
  a.html = fmt::format(
      "<div class=\"pdem-anim\"><div><button type=\"button\">play</button> <input type=\"range\" "
      "min=\"0\" max=\"0\" step=\"1\" aria-label=\"frame\"> <span "
      "class=\"pdem-anim-t\"></span></div><canvas width=\"{:.0f}\" height=\"{:.0f}\" "
      "role=\"img\" aria-label=\"the bed on the screen, frame by frame\"></canvas><script "
      "type=\"application/json\">{}</script></div>",
      w_px, h_px, json);
  a.script = k_player;
  return a;
}

}  // namespace pdem::report
