// SPDX-License-Identifier: Apache-2.0
// The pieces of a self-contained report page: escaping, number formatting, tables, sections and
// Vega-Lite charts, and the page itself with the chart libraries inlined.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdem::report {

// Text made safe inside HTML elements and attribute values.
std::string esc(std::string_view s);

// A number for people: `sig` significant digits, no exponent between 1e-4 and 1e7, "–" for a
// missing (null, NaN) value.
std::string num(double v, int sig = 4);
std::string num(const nlohmann::json& v, int sig = 4);
// v × 100 with a % sign ("–" when missing).
std::string pct(const nlohmann::json& v, int sig = 3);
// Seconds as "1 h 02 min", "3 min 05 s", "12.3 s".
std::string duration(double seconds);

// A table; cells are HTML (escape text with esc()). Columns flagged numeric are right-aligned.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> numeric;  // per column; missing entries: text
  std::string css_class;      // extra class on <table>
  std::string html() const;
};

// A definition list of label / value (HTML) pairs, laid out as a two-column table.
std::string facts(const std::vector<std::pair<std::string, std::string>>& items);

// The three Vega libraries (minified UMD builds) read from disk, or why they are missing.
struct JsLibraries {
  std::string vega, vega_lite, vega_embed;
  std::filesystem::path dir;  // where they were found
  std::string missing;        // empty when all three were read
  bool ok() const { return missing.empty(); }
};

// Looks in $PDEM_JS_DIR when it is set (a folder holding vega.min.js, vega-lite.min.js and
// vega-embed.min.js, or a node_modules folder), else in <source dir>/node_modules.
JsLibraries find_js_libraries();

// A page under construction: sections in order, each listed in the navigation bar.
class Page {
 public:
  Page(std::string title, std::string subtitle);

  // Starts a section <h2 id=id>title</h2>.
  void section(const std::string& id, const std::string& title);
  void html(const std::string& fragment) { body_ += fragment; }
  void text(const std::string& paragraph);  // an escaped <p>
  void note(const std::string& paragraph);  // an escaped, highlighted <p>
  // A chart placeholder <div id=id class=chart> rendered by vegaEmbed from `spec` (Vega-Lite).
  void chart(const std::string& id, nlohmann::json spec, const std::string& caption = "");
  std::size_t charts() const { return specs_.size(); }
  // A script of the page's own (no library), run after the body whether or not charts are drawn.
  void script(const std::string& js) { scripts_ += js; }

  // The whole document. Without the libraries the charts are replaced by a notice.
  std::string finish(const JsLibraries& js) const;

 private:
  std::string title_, subtitle_, body_;
  std::vector<std::pair<std::string, std::string>> nav_;  // (id, title)
  nlohmann::json specs_ = nlohmann::json::object();
  std::string scripts_;
};

// Any JSON value as HTML (json_view.cpp): scalars as text (numbers to 4 digits), an array of
// objects as a table (one row each, the union of their keys as columns), an object whose values
// are objects as a side-by-side table (one column each), other objects as label / value lists.
// Objects keep their file order when read as ordered_json.
std::string json_html(const nlohmann::ordered_json& j, int depth = 0);
std::string json_html(const nlohmann::json& j);
// The JSON file with its objects in file order, or nothing when it is missing; throws naming the
// file when it is not JSON.
std::optional<nlohmann::ordered_json> read_ordered_json(const std::filesystem::path& path);

// Common Vega-Lite settings (schema, font, sizes) merged into a spec.
nlohmann::json vl(nlohmann::json spec);

// The whole file, or nothing when it cannot be read.
std::optional<std::string> read_text(const std::filesystem::path& path);
// The parsed JSON file, or nothing when it is missing; throws naming the file when it is not
// JSON.
std::optional<nlohmann::json> read_json(const std::filesystem::path& path);

}  // namespace pdem::report
