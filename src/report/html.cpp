// SPDX-License-Identifier: Apache-2.0
#include "report/html.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/markup.hpp"

#ifndef PDEM_SOURCE_DIR
#define PDEM_SOURCE_DIR ""
#endif

namespace pdem::report {

namespace fs = std::filesystem;

std::string esc(std::string_view s) {
  return markup_escape(s);
}

std::string num(double v, int sig) {
  if (!std::isfinite(v)) return "–";
  if (v == 0.0) return "0";
  const double a = std::fabs(v);
  if (a < 1e-4 || a >= 1e7) return fmt::format("{:.{}e}", v, std::max(sig - 1, 0));
  // Fixed notation with `sig` significant digits, trailing zeros dropped.
  const int digits = std::max(0, sig - 1 - static_cast<int>(std::floor(std::log10(a))));
  std::string s = fmt::format("{:.{}f}", v, digits);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

std::string num(const nlohmann::json& v, int sig) {
  return v.is_number() ? num(v.get<double>(), sig) : "–";
}

std::string pct(const nlohmann::json& v, int sig) {
  return v.is_number() ? num(100.0 * v.get<double>(), sig) + " %" : "–";
}

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "–";
  if (s < 60) return num(s, 3) + " s";
  const auto t = static_cast<long long>(std::llround(s));
  if (t < 3600) return fmt::format("{} min {:02} s", t / 60, t % 60);
  return fmt::format("{} h {:02} min", t / 3600, (t % 3600) / 60);
}

std::string Table::html() const {
  std::string h = "<table class=\"data" + (css_class.empty() ? "" : " " + css_class) + "\">";
  auto cls = [this](std::size_t c) {
    return c < numeric.size() && numeric[c] ? std::string(" class=\"n\"") : std::string();
  };
  h += "<thead><tr>";
  for (std::size_t c = 0; c < header.size(); ++c) h += "<th" + cls(c) + ">" + header[c] + "</th>";
  h += "</tr></thead><tbody>";
  for (const auto& r : rows) {
    h += "<tr>";
    for (std::size_t c = 0; c < r.size(); ++c) h += "<td" + cls(c) + ">" + r[c] + "</td>";
    h += "</tr>";
  }
  return h + "</tbody></table>\n";
}

std::string facts(const std::vector<std::pair<std::string, std::string>>& items) {
  std::string h = "<table class=\"facts\"><tbody>";
  for (const auto& [k, v] : items) h += "<tr><th>" + k + "</th><td>" + v + "</td></tr>";
  return h + "</tbody></table>\n";
}

std::optional<std::string> read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::optional<nlohmann::json> read_json(const fs::path& path) {
  const auto text = read_text(path);
  if (!text) return std::nullopt;
  try {
    return nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

namespace {

// The library as it may sit inside a <script> element: no source-map comment (nothing to
// fetch offline), no "</script" that would end the element early.
std::string inline_script(std::string js) {
  for (std::size_t p = js.find("//# sourceMappingURL="); p != std::string::npos;
       p = js.find("//# sourceMappingURL=", p)) {
    const std::size_t e = js.find('\n', p);
    js.erase(p, e == std::string::npos ? std::string::npos : e - p);
  }
  for (std::size_t p = js.find("</"); p != std::string::npos; p = js.find("</", p + 3))
    if (js.compare(p + 2, 6, "script") == 0 || js.compare(p + 2, 6, "SCRIPT") == 0)
      js.insert(p + 1, "\\");
  return js;
}

// JSON text safe inside <script type="application/json">: every '<' as \u003c.
std::string script_json(const nlohmann::json& j) {
  std::string s = j.dump();
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

constexpr const char* k_css = R"css(
:root{--ink:#1d2530;--mute:#5b6775;--line:#d5dbe2;--band:#f3f6f9;--accent:#1f6fb2;--warn:#a15c00}
*{box-sizing:border-box}
body{margin:0;font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;
color:var(--ink);background:#fff}
header{padding:18px 28px 10px;border-bottom:1px solid var(--line);background:var(--band)}
header h1{margin:0;font-size:22px}header .sub{color:var(--mute);margin-top:2px}
nav{position:sticky;top:0;z-index:5;background:#fff;border-bottom:1px solid var(--line);
padding:6px 28px;font-size:13px}
nav a{color:var(--accent);text-decoration:none;margin-right:14px;white-space:nowrap}
main{padding:6px 28px 40px;max-width:1280px}
h2{margin:26px 0 8px;font-size:18px;border-bottom:2px solid var(--accent);padding-bottom:3px}
h3{margin:18px 0 6px;font-size:15px}
table{border-collapse:collapse;margin:6px 0 10px;font-size:13px}
table.data th,table.data td{border-bottom:1px solid var(--line);padding:3px 9px;text-align:left;
vertical-align:top}
table.data thead th{background:var(--band);border-bottom:2px solid var(--line)}
table.data tbody tr:nth-child(even){background:#fafbfc}
table.facts>tbody>tr>th{text-align:left;color:var(--mute);font-weight:normal;
padding:2px 14px 2px 0;vertical-align:top}
table.facts>tbody>tr>td{padding:2px 0}
.n{text-align:right!important;font-variant-numeric:tabular-nums}
.sig{font-weight:bold}
.note{background:#fff6e5;border-left:4px solid var(--warn);padding:6px 10px}
.grid{display:flex;flex-wrap:wrap;gap:8px 36px;align-items:flex-start}
.chart{margin:8px 0 4px;min-height:40px}
.caption{color:var(--mute);font-size:12.5px;margin:0 0 12px;max-width:900px}
.nocharts{color:var(--warn);border:1px dashed var(--warn);padding:10px;font-size:13px}
body[data-charts=unavailable] .chart::before{color:var(--warn);font-size:12.5px;
content:"(a chart: it needs the Vega-Lite libraries, see the note at the top)"}
pre.eq{background:var(--band);padding:8px 10px;white-space:pre-wrap;font-size:13px}
figure{margin:8px 0}figure svg{max-width:100%;height:auto;border:1px solid var(--line)}
details summary{cursor:pointer;color:var(--accent)}
footer{color:var(--mute);font-size:12px;padding:10px 28px;border-top:1px solid var(--line)}
)css";

// Renders every chart; the page then carries data-charts = "rendered" or "failed" on <body>
// and data-rendered on each chart (the report test waits for these).
constexpr const char* k_boot = R"(
(function () {
  var specs = JSON.parse(document.getElementById('pdem-specs').textContent);
  var ids = Object.keys(specs), failed = [];
  document.body.dataset.chartsExpected = String(ids.length);
  Promise.all(ids.map(function (id) {
    var el = document.getElementById(id);
    return vegaEmbed(el, specs[id], {actions: false, renderer: 'svg'}).then(function () {
      el.dataset.rendered = '1';
    }, function (e) {
      failed.push(id);
      el.textContent = 'This chart could not be drawn: ' + e;
      console.error('chart ' + id + ': ' + e);
    });
  })).then(function () {
    document.body.dataset.charts = failed.length ? 'failed' : 'rendered';
  });
})();
)";

}  // namespace

JsLibraries find_js_libraries() {
  JsLibraries js;
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("PDEM_JS_DIR"); env && *env)
    roots.emplace_back(env);
  else if (*PDEM_SOURCE_DIR)
    roots.push_back(fs::path(PDEM_SOURCE_DIR) / "node_modules");
  const std::pair<const char*, std::string JsLibraries::*> files[] = {
      {"vega", &JsLibraries::vega},
      {"vega-lite", &JsLibraries::vega_lite},
      {"vega-embed", &JsLibraries::vega_embed}};
  for (const fs::path& root : roots) {
    js.dir = root;
    js.missing.clear();
    for (const auto& [name, member] : files) {
      const std::string file = std::string(name) + ".min.js";
      auto text = read_text(root / file);
      if (!text) text = read_text(root / name / "build" / file);
      if (text)
        js.*member = inline_script(std::move(*text));
      else
        js.missing += (js.missing.empty() ? "" : ", ") + (root / name / "build" / file).string();
    }
    if (js.ok()) return js;
  }
  if (roots.empty()) js.missing = "no PDEM_JS_DIR and no source folder compiled in";
  return js;
}

Page::Page(std::string title, std::string subtitle)
    : title_(std::move(title)), subtitle_(std::move(subtitle)) {}

void Page::section(const std::string& id, const std::string& title) {
  nav_.emplace_back(id, title);
  body_ += "<h2 id=\"" + esc(id) + "\">" + esc(title) + "</h2>\n";
}

void Page::text(const std::string& paragraph) {
  body_ += "<p>" + esc(paragraph) + "</p>\n";
}

void Page::note(const std::string& paragraph) {
  body_ += "<p class=\"note\">" + esc(paragraph) + "</p>\n";
}

void Page::chart(const std::string& id, nlohmann::json spec, const std::string& caption) {
  if (specs_.contains(id)) throw std::logic_error("report: two charts named " + id);
  body_ += "<div class=\"chart\" id=\"" + esc(id) + "\"></div>\n";
  if (!caption.empty()) body_ += "<p class=\"caption\">" + esc(caption) + "</p>\n";
  specs_[id] = std::move(spec);
}

std::string Page::finish(const JsLibraries& js) const {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta name=\"generator\" content=\"pelletdem report\">\n<title>" +
      esc(title_) + "</title>\n<style>" + k_css + "</style>\n</head>\n";
  const bool draw = js.ok() && !specs_.empty();
  h += std::string("<body data-charts=\"") +
       (specs_.empty() ? "none"
        : draw         ? "pending"
                       : "unavailable") +
       "\">\n";
  h += "<header><h1>" + esc(title_) + "</h1><div class=\"sub\">" + esc(subtitle_) +
       "</div></header>\n<nav>";
  for (const auto& [id, t] : nav_) h += "<a href=\"#" + esc(id) + "\">" + esc(t) + "</a>";
  h += "</nav>\n<main>\n";
  if (!specs_.empty() && !draw)
    h += "<p class=\"nocharts\">The charts of this report need the Vega-Lite libraries, which "
         "were not found (" +
         esc(js.missing) +
         "). Run <code>scripts/setup</code> (it installs them with <code>npm ci</code>), or set "
         "PDEM_JS_DIR, then rebuild the report with <code>pelletdem report DIR</code>. The "
         "tables below are complete.</p>\n";
  h += body_;
  h += "</main>\n<footer>Written by <code>pelletdem report</code>; self-contained (data and chart "
       "libraries inlined), works offline.</footer>\n";
  if (draw) {
    h += "<script type=\"application/json\" id=\"pdem-specs\">" + script_json(specs_) +
         "</script>\n";
    h += "<script>" + js.vega + "\n</script>\n<script>" + js.vega_lite + "\n</script>\n<script>" +
         js.vega_embed + "\n</script>\n<script>" + k_boot + "</script>\n";
  }
  if (!scripts_.empty()) h += "<script>" + scripts_ + "</script>\n";
  return h + "</body></html>\n";
}

nlohmann::json vl(nlohmann::json spec) {
  spec["$schema"] = "https://vega.github.io/schema/vega-lite/v6.json";
  nlohmann::json& c = spec["config"];
  c["font"] = "system-ui, -apple-system, Segoe UI, Roboto, DejaVu Sans, sans-serif";
  c["axis"]["labelFontSize"] = 11;
  c["axis"]["titleFontSize"] = 12;
  c["legend"]["labelFontSize"] = 11;
  c["legend"]["titleFontSize"] = 12;
  c["title"]["fontSize"] = 13;
  c["view"]["stroke"] = "#d5dbe2";
  return spec;
}

}  // namespace pdem::report
