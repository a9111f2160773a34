// SPDX-License-Identifier: Apache-2.0
// The report page of a study: the design with its results, the factorial analysis of every
// response, the optimisation and the comparison of designs.
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <map>

#include "report/pages.hpp"

namespace pdem::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Where `doe optimize` and `doe compare` leave their results, then other names they might take.
constexpr const char* k_optimize_files[] = {"optimize/optimum.json", "optimum.json",
                                            "optimize.json", "optimization.json"};
constexpr const char* k_compare_files[] = {"compare.json", "compare/compare.json",
                                           "comparison.json"};

// One `doe analyze` output folder.
struct Analysis {
  std::string response;
  fs::path dir;
  json analysis, charts;  // charts: null when charts.json is missing
};

std::vector<Analysis> find_analyses(const fs::path& dir) {
  std::vector<fs::path> dirs;
  if (fs::exists(dir / "analysis.json")) dirs.push_back(dir);
  if (fs::exists(dir / "analysis" / "analysis.json")) dirs.push_back(dir / "analysis");
  std::vector<fs::path> subs;
  if (fs::is_directory(dir / "analysis"))
    for (const auto& e : fs::directory_iterator(dir / "analysis"))
      if (e.is_directory() && fs::exists(e.path() / "analysis.json")) subs.push_back(e.path());
  std::sort(subs.begin(), subs.end());
  dirs.insert(dirs.end(), subs.begin(), subs.end());
  std::vector<Analysis> out;
  for (const auto& d : dirs) {
    Analysis a;
    a.dir = d;
    a.analysis = read_json(d / "analysis.json").value_or(json::object());
    a.charts = read_json(d / "charts.json").value_or(json());
    a.response = a.analysis.value("response", d.filename().string());
    out.push_back(std::move(a));
  }
  return out;
}

// A CSV file with a header row; blank and '#' lines skipped, double quotes group a field.
std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  const auto text = read_text(file);
  if (!text) return rows;
  std::size_t p = 0;
  while (p < text->size()) {
    std::size_t e = text->find('\n', p);
    if (e == std::string::npos) e = text->size();
    std::string line = text->substr(p, e - p);
    p = e + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos ||
        line[line.find_first_not_of(" \t")] == '#')
      continue;
    std::vector<std::string> f(1);
    bool quoted = false;
    for (std::size_t k = 0; k < line.size(); ++k) {
      const char c = line[k];
      if (quoted && c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
        f.back() += '"';
        ++k;
      } else if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        f.emplace_back();
      } else {
        f.back() += c;
      }
    }
    for (auto& s : f) {
      const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
      s = a == std::string::npos ? "" : s.substr(a, b - a + 1);
    }
    rows.push_back(std::move(f));
  }
  return rows;
}

bool is_run_dir(const fs::path& d) {
  return fs::is_directory(d) && (fs::exists(d / "run.json") || fs::exists(d / "report.html"));
}

bool is_number(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return *end == '\0';
}

void design_section(Page& page, const fs::path& dir, const std::vector<Analysis>& analyses) {
  const auto rows = read_csv(dir / "results.csv");
  if (rows.empty()) return;
  page.section("design", "Design and results");
  std::map<std::string, std::string> factor_of;  // column -> "A"
  std::vector<std::string> responses;
  for (const auto& a : analyses) {
    responses.push_back(a.response);
    for (const auto& f : a.analysis.value("factors", json::array()))
      factor_of[f.value("name", std::string())] = f.value("letter", std::string());
  }
  const auto& head = rows.front();
  Table t;
  for (const auto& h : head) {
    if (factor_of.count(h))
      t.header.push_back("<span title=\"factor\">" + esc(factor_of[h]) + ": " + esc(h) + "</span>");
    else if (std::find(responses.begin(), responses.end(), h) != responses.end())
      t.header.push_back("<b title=\"response\">" + esc(h) + "</b>");
    else
      t.header.push_back(esc(h));
  }
  t.numeric.assign(head.size(), true);
  for (std::size_t r = 1; r < rows.size(); ++r) {
    std::vector<std::string> row;
    for (std::size_t c = 0; c < head.size(); ++c) {
      const std::string v = c < rows[r].size() ? rows[r][c] : "";
      if (!is_number(v) && !v.empty()) t.numeric[c] = false;
      // A run folder links to that run's report: a cell naming one, or the std_order of
      // runs/run_<std_order>/ (the study runner's layout).
      std::string folder = !is_number(v) ? v : head[c] == "std_order" ? "runs/run_" + v : "";
      if (folder.empty() || folder.find("..") != std::string::npos || !is_run_dir(dir / folder))
        folder.clear();
      row.push_back(folder.empty() ? esc(v)
                                   : "<a href=\"" + esc(fs::path(folder).generic_string()) +
                                         "/report.html\">" + esc(v) + "</a>");
    }
    t.rows.push_back(row);
  }
  page.html(t.html());
  page.html("<p class=\"caption\">" + std::to_string(rows.size() - 1) +
            " runs from results.csv. Factor columns carry their letter, responses are in bold; a "
            "run folder links to its own report.</p>");
}

std::string term_name(const std::string& letters, const std::map<char, std::string>& names) {
  std::string s;
  for (char c : letters) {
    const auto it = names.find(c);
    s += (s.empty() ? "" : " × ") + (it == names.end() ? std::string(1, c) : it->second);
  }
  return s;
}

void response_section(Page& page, const Analysis& a, std::size_t k) {
  const json& j = a.analysis;
  const std::string id = fmt::format("response-{}", k);
  page.section(id, "Response: " + a.response);
  std::map<char, std::string> names;
  std::string legend;
  for (const auto& f : j.value("factors", json::array())) {
    const std::string l = f.value("letter", std::string());
    if (!l.empty()) names[l[0]] = f.value("name", std::string());
    legend += (legend.empty() ? "" : ", ") +
              fmt::format("{} = {} ({} → {})", l, f.value("name", std::string()),
                          num(f.value("low", json())), num(f.value("high", json())));
  }
  const json model = j.value("model", json::object()), sum = j.value("summary", json::object());
  std::string removed;
  for (const auto& r : model.value("removed", json::array()))
    removed += (removed.empty() ? "" : ", ") + r.value("term", std::string()) + " (p " +
               num(r.value("p", json()), 3) + ")";
  const double alpha = j.value("options", json::object()).value("alpha", 0.05);
  const bool lenth = j.contains("lenth") && !j["lenth"].is_null();
  page.html(facts(
      {{"factors", esc(legend)},
       {"model", json_html(model.value("terms", json::array()))},
       {"dropped (backward elimination)", removed.empty() ? "–" : esc(removed)},
       {"aliased", json_html(model.value("aliased", json::array()))},
       {"runs", json_html(j.value("runs", json()))},
       {"S, R², R² adj, R² pred",
        fmt::format("{}, {}, {}, {}", num(sum.value("S", json())), pct(sum.value("R2", json())),
                    pct(sum.value("R2_adj", json())), pct(sum.value("R2_pred", json())))},
       {"significance",
        lenth
            ? fmt::format("Lenth's method (no error df): PSE {}, ME {}",
                          num(j["lenth"].value("pse", json())), num(j["lenth"].value("me", json())))
            : fmt::format("t tests on {} error df, α = {}",
                          json_html(j.value("df", json::object()).value("error", json())),
                          num(alpha))},
       {"source",
        esc(fs::relative(a.dir / "analysis.json", a.dir.parent_path()).generic_string())}}));
  if (j.contains("equation"))
    page.html("<pre class=\"eq\">" + esc(j["equation"].value("text", std::string())) + "</pre>");
  for (const auto& w : j.value("warnings", json::array())) page.note(w.get<std::string>());

  // Coded coefficients; Lenth's p and activity where there is no error.
  std::map<std::string, json> lenth_of;
  if (lenth)
    for (const auto& e : j["lenth"].value("effects", json::array()))
      lenth_of[e.value("term", std::string())] = e;
  Table t;
  t.header = {"term", "", "effect", "coef", "SE coef", lenth ? "effect / PSE" : "t", "p"};
  t.numeric = {false, false, true, true, true, true, true};
  for (const auto& r : j.value("terms", json::array())) {
    const std::string term = r.value("term", std::string());
    json p = r.value("p", json()), tv = r.value("t", json());
    if (lenth && lenth_of.count(term)) {
      p = lenth_of[term].value("p", json());
      tv = lenth_of[term].value("t", json());
    }
    const bool sig =
        term != "Constant" && (lenth ? lenth_of.count(term) && lenth_of[term].value("active", false)
                                     : p.is_number() && p.get<double>() < alpha);
    const std::string open = sig ? "<span class=\"sig\">" : "", close = sig ? "</span>" : "";
    t.rows.push_back({open + esc(term) + close,
                      term == "Constant" ? "" : esc(term_name(term, names)),
                      num(r.value("effect", json())), num(r.value("coef", json())),
                      num(r.value("se_coef", json())), num(tv), open + num(p, 3) + close});
  }
  page.html("<h3>Coded coefficients</h3>" + t.html());
  if (j.contains("anova") && !j["anova"].empty()) {
    Table an;
    an.header = {"source", "DF", "Seq SS", "Adj SS", "Adj MS", "F", "p"};
    an.numeric = {false, true, true, true, true, true, true};
    for (const auto& r : j["anova"]) {
      const std::string kind = r.value("kind", std::string());
      const std::string pad = kind == "term"    ? "&nbsp;&nbsp;&nbsp;&nbsp;"
                              : kind == "group" ? "&nbsp;&nbsp;"
                                                : "";
      an.rows.push_back({pad + esc(r.value("source", std::string())),
                         json_html(r.value("df", json())), num(r.value("seq_ss", json())),
                         num(r.value("adj_ss", json())), num(r.value("adj_ms", json())),
                         num(r.value("F", json())), num(r.value("p", json()), 3)});
    }
    page.html("<details><summary>Analysis of variance</summary>" + an.html() +
              "<p class=\"caption\">" + esc(j.value("anova_ss", std::string())) + "</p></details>");
  }
  if (const auto text = read_text(a.dir / "summary.txt"))
    page.html("<details><summary>Session window (summary.txt)</summary><pre class=\"eq\">" +
              esc(*text) + "</pre></details>");
  if (a.charts.is_null()) {
    page.text("No charts.json next to analysis.json: no charts for this response.");
    return;
  }
  const std::string r = a.response;
  auto add = [&](const std::string& name, const json& spec, const std::string& caption) {
    if (!spec.is_null()) page.chart(id + "-" + name, spec, caption);
  };
  add("pareto", pareto_chart(a.charts, j),
      "Terms: " + legend + ". Bars past the red line are significant.");
  page.html("<div class=\"grid\">");
  add("normal", normal_chart(a.charts, "normal"), "");
  add("half-normal", normal_chart(a.charts, "half_normal"), "");
  page.html("</div>");
  add("main", main_effects_chart(a.charts, r), "");
  add("interactions", interaction_chart(a.charts, r), "");
  add("cube", cube_chart(a.charts, r), "");
}

// Every term's effect in every response; significant ones in bold.
void across_section(Page& page, const std::vector<Analysis>& analyses) {
  page.section("across", "Effects across responses");
  std::vector<std::string> terms;
  std::vector<std::map<std::string, std::pair<json, bool>>> cells;
  for (const auto& a : analyses) {
    const double alpha = a.analysis.value("options", json::object()).value("alpha", 0.05);
    std::map<std::string, bool> active;
    if (a.analysis.contains("lenth") && !a.analysis["lenth"].is_null())
      for (const auto& e : a.analysis["lenth"].value("effects", json::array()))
        active[e.value("term", std::string())] = e.value("active", false);
    auto& m = cells.emplace_back();
    for (const auto& r : a.analysis.value("terms", json::array())) {
      const std::string term = r.value("term", std::string());
      if (term == "Constant") continue;
      if (std::find(terms.begin(), terms.end(), term) == terms.end()) terms.push_back(term);
      const json p = r.value("p", json());
      m[term] = {r.value("effect", json()),
                 active.count(term) ? active[term] : p.is_number() && p.get<double>() < alpha};
    }
  }
  Table t;
  t.header = {"term"};
  for (const auto& a : analyses) t.header.push_back(esc(a.response));
  t.numeric.assign(t.header.size(), true);
  t.numeric[0] = false;
  for (const auto& term : terms) {
    std::vector<std::string> row{esc(term)};
    for (const auto& m : cells) {
      const auto it = m.find(term);
      if (it == m.end())
        row.push_back("");
      else
        row.push_back(it->second.second ? "<span class=\"sig\">" + num(it->second.first) + "</span>"
                                        : num(it->second.first));
    }
    t.rows.push_back(row);
  }
  page.html(t.html() +
            "<p class=\"caption\">Effect of each term (twice its coded coefficient); bold: "
            "significant in that response's model; empty: not in it.</p>");
}

std::optional<std::pair<std::string, nlohmann::ordered_json>> first_json(const fs::path& dir,
                                                                         const auto& names) {
  for (const char* n : names)
    if (auto j = read_ordered_json(dir / n)) return std::pair{std::string(n), *j};
  return std::nullopt;
}

// compare.json of `doe compare`: {"columns": [{label, dir}], "rows": [{index, values,
// differences: [{label, delta, relative_percent, beyond_ci95}]}]}; any other layout as it is.
void compare_section(Page& page, const fs::path& dir, const std::string& file,
                     const nlohmann::ordered_json& c) {
  page.section("compare", "Comparison of designs");
  const auto cols = c.value("columns", nlohmann::ordered_json::array());
  const auto rows = c.value("rows", nlohmann::ordered_json::array());
  if (!cols.is_array() || !rows.is_array() || cols.empty()) {
    page.html(json_html(c) + "<p class=\"caption\">From " + esc(file) + ".</p>");
    return;
  }
  Table t;
  t.header.push_back("index");
  for (const auto& col : cols) {
    const std::string label = col.value("label", std::string()),
                      d = col.value("dir", std::string());
    fs::path rd = fs::path(d).is_absolute() ? fs::path(d) : dir / fs::path(d).filename();
    if (!is_run_dir(rd) && is_run_dir(dir / d)) rd = dir / d;
    const std::string link = fs::relative(rd, dir).generic_string();
    t.header.push_back(is_run_dir(rd) && !link.empty() && link.find("..") == std::string::npos
                           ? "<a href=\"" + esc(link) + "/report.html\">" + esc(label) + "</a>"
                           : esc(label));
  }
  t.numeric.assign(t.header.size(), true);
  t.numeric[0] = false;
  json bars = json::array();
  for (const auto& r : rows) {
    const std::string index = r.value("index", std::string());
    std::vector<std::string> row{esc(index)};
    const auto vals = r.value("values", nlohmann::ordered_json::array());
    const auto diffs = r.value("differences", nlohmann::ordered_json::array());
    for (std::size_t k = 0; k < cols.size(); ++k) {
      std::string cell = k < vals.size() ? num(json(vals[k])) : "–";
      if (k >= 1 && k - 1 < diffs.size()) {
        const auto& d = diffs[k - 1];
        const bool sig = d.value("beyond_ci95", false);
        const json rel = json(d.value("relative_percent", nlohmann::ordered_json()));
        cell += "<br><small" + std::string(sig ? " class=\"sig\"" : "") + ">" +
                num(json(d.value("delta", nlohmann::ordered_json()))) +
                (rel.is_number() ? " (" + num(rel, 3) + " %)" : "") + (sig ? " *" : "") +
                "</small>";
        if (rel.is_number())
          bars.push_back({{"index", index},
                          {"design", d.value("label", std::string())},
                          {"relative", rel},
                          {"beyond_ci95", sig}});
      }
      row.push_back(cell);
    }
    t.rows.push_back(row);
  }
  page.html(t.html() + "<p class=\"caption\">From " + esc(file) +
            ". Below each value: the difference to " + esc(cols[0].value("label", std::string())) +
            " (relative, %); bold with *: larger than the combined 95 % intervals.</p>");
  if (!bars.empty())
    page.chart(
        "chart-compare", compare_chart(bars, cols[0].value("label", std::string())),
        "Relative difference of every index to the first design; outlined bars are beyond the "
        "combined 95 % intervals.");
}

// Links to the reports of the run folders directly inside `dir` or in dir/runs.
void runs_section(Page& page, const fs::path& dir) {
  std::vector<fs::path> runs;
  for (const fs::path& root : {dir, dir / "runs"})
    if (fs::is_directory(root))
      for (const auto& e : fs::directory_iterator(root))
        if (e.is_directory() && fs::exists(e.path() / "run.json")) runs.push_back(e.path());
  if (runs.empty()) return;
  std::sort(runs.begin(), runs.end());
  page.section("runs", "Run reports");
  std::string h = "<p>";
  for (const auto& r : runs) {
    const std::string rel = fs::relative(r, dir).generic_string();
    h += "<a href=\"" + esc(rel) + "/report.html\">" + esc(rel) + "</a>" +
         (fs::exists(r / "report.html") ? "" : " (no report yet: <code>pelletdem report</code>)") +
         " &nbsp; ";
  }
  page.html(h + "</p>");
}

}  // namespace

bool is_study_dir(const fs::path& dir) {
  if (fs::exists(dir / "results.csv") || fs::exists(dir / "analysis.json") ||
      fs::exists(dir / "study.json"))
    return true;
  for (const char* n : k_optimize_files)
    if (fs::exists(dir / n)) return true;
  for (const char* n : k_compare_files)
    if (fs::exists(dir / n)) return true;
  return !find_analyses(dir).empty();
}

void build_study_page(Page& page, const fs::path& dir) {
  const auto analyses = find_analyses(dir);
  if (auto s = read_ordered_json(dir / "study.json")) {
    page.section("study", "The study");
    page.html(json_html(*s));
  }
  design_section(page, dir, analyses);
  if (analyses.empty())
    page.note("No analysis yet: run `pelletdem doe analyze` with --out " +
              (dir / "analysis" / "RESPONSE").string() + ", then rebuild this report.");
  for (std::size_t k = 0; k < analyses.size(); ++k) response_section(page, analyses[k], k);
  if (analyses.size() >= 2) across_section(page, analyses);
  if (auto o = first_json(dir, k_optimize_files)) {
    page.section("optimum", "Optimisation");
    page.html(json_html(o->second) + "<p class=\"caption\">From " + esc(o->first) + ".</p>");
  }
  if (auto c = first_json(dir, k_compare_files)) compare_section(page, dir, c->first, c->second);
  if (!fs::exists(dir / "results.csv")) runs_section(page, dir);
}

}  // namespace pdem::report
