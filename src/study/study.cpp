// SPDX-License-Identifier: Apache-2.0
#include "study/study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "io/case_error.hpp"
#include "io/toml_reader.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

int line_of(const toml::node& n) {
  return static_cast<int>(n.source().begin.line);
}

std::vector<std::string> string_list(TomlReader& r, const std::string& key) {
  std::vector<std::string> out;
  const toml::node* n = r.node(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) r.fail(key, "must be an array of strings");
  for (const auto& e : *a) {
    if (!e.is_string()) r.fail(key, "every entry must be a string");
    out.push_back(*e.value<std::string>());
  }
  return out;
}

int count(TomlReader& r, const std::string& key, int fallback, int min) {
  const toml::node* n = r.node(key);
  if (!n) return fallback;
  const auto v = n->value<std::int64_t>();
  if (!n->is_integer() || !v || *v < min || *v > 100000)
    r.fail(key, fmt::format("must be an integer of at least {}", min));
  return static_cast<int>(*v);
}

std::string default_response_name(const std::string& key) {
  std::string s = key;
  for (char& c : s)
    if (c == '.' || c == ':') c = '_';
  return s;
}

std::string set_key(const std::string& set) {
  std::string k = set.substr(0, set.find('='));
  std::string out;
  for (char c : k) {  // a[2].b and a.2.b name the same key
    if (c == ' ' || c == ']') continue;
    out += c == '[' ? '.' : c;
  }
  return out;
}

void read_design(TomlReader& root, Study& s) {
  static const toml::table empty;
  const toml::table* dt = root.table("design");
  TomlReader d(dt ? *dt : empty, "design", s.file.string());
  std::string type = d.string("type", "");
  s.spec.generators = string_list(d, "generators");
  s.spec.centre_points = count(d, "centre_points", 0, 0);
  s.spec.replicates = count(d, "replicates", 1, 1);
  s.spec.randomize = d.boolean("randomize", true);
  s.spec.seed = d.integer("seed", 1);
  const bool multi = std::any_of(s.factors.begin(), s.factors.end(),
                                 [](const StudyFactor& f) { return f.levels.size() != 2; });
  if (type.empty()) type = multi ? "general" : (s.spec.generators.empty() ? "full" : "fractional");
  if (type != "full" && type != "fractional" && type != "general")
    d.fail("type", "unknown design type \"" + type + "\"", "one of full, fractional, general");
  if (type == "fractional" && s.spec.generators.empty())
    d.fail("generators", "a fractional design needs generators",
           "e.g. generators = [\"E = ABCD\"]");
  if (type == "full" && !s.spec.generators.empty())
    d.fail("generators", "a full factorial has no generators", "use type = \"fractional\"");
  if (type != "general" && multi)
    d.fail("type", "a two-level design, but a factor has other than two levels",
           "use type = \"general\" for factors with three or more levels");
  s.spec.general = type == "general";
  d.finish();
  for (const auto& f : s.factors) s.spec.levels.push_back(static_cast<int>(f.levels.size()));
  try {
    s.design = make_design(s.spec);
  } catch (const DoeError& e) {
    throw CaseError(s.file.string(), dt ? line_of(*dt) : 0, "design", e.what());
  }
}

void read_factors(TomlReader& root, Study& s) {
  const toml::array* arr = root.array("factor");
  if (!arr || arr->empty())
    root.fail("factor", "a study needs factors",
              "add [[factor]] blocks with name, key and levels = [low, high]");
  if (arr->size() > static_cast<std::size_t>(k_max_factors))
    root.fail("factor", fmt::format("at most {} factors (A to Z)", k_max_factors));
  std::set<std::string> names, keys;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::table* t = arr->get(i)->as_table();
    if (!t) root.fail("factor", "every entry must be a table", "write [[factor]] blocks");
    TomlReader r(*t, fmt::format("factor[{}]", i), s.file.string());
    StudyFactor f;
    f.letter = static_cast<char>('A' + i);
    f.name = r.string("name");
    f.key = r.string("key");
    if (f.name.empty() || f.name.find_first_of(",\"\n") != std::string::npos)
      r.fail("name", "must be a non-empty column name without commas or quotes");
    if (f.name == "std_order" || f.name == "run_order" || !names.insert(f.name).second)
      r.fail("name", "\"" + f.name + "\" names another column already");
    if (f.key.find('=') != std::string::npos || f.key.empty())
      r.fail("key", "must be a case key such as screen.inclination_deg");
    if (!keys.insert(set_key(f.key)).second) r.fail("key", "two factors set the same key");
    const toml::array* lv = r.array("levels");
    if (!lv) r.fail("levels", "required", "levels = [low, high]");
    for (const auto& e : *lv) {
      const auto v = e.value<double>();
      if (!e.is_number() || !v || !std::isfinite(*v))
        r.fail("levels", "every level must be a number");
      f.levels.push_back(*v);
    }
    if (f.levels.size() < 2) r.fail("levels", "a factor needs two or more levels");
    for (std::size_t k = 1; k < f.levels.size(); ++k)
      if (!(f.levels[k] > f.levels[k - 1]))
        r.fail("levels", "levels must be distinct and ascending", "levels = [low, high]");
    r.finish();
    s.factors.push_back(std::move(f));
  }
}

void read_responses(TomlReader& sr, Study& s) {
  const toml::array* arr = sr.array("responses");
  if (!arr || arr->empty())
    sr.fail("responses", "a study needs responses",
            "e.g. responses = [\"global_screening_efficiency\", \"total_loss_tph\"]");
  std::set<std::string> names;
  for (const auto& f : s.factors) names.insert(f.name);
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& n = *arr->get(i);
    StudyResponse r;
    if (n.is_string()) {
      r.key = *n.value<std::string>();
      r.name = default_response_name(r.key);
    } else if (const toml::table* t = n.as_table()) {
      TomlReader tr(*t, fmt::format("study.responses[{}]", i), s.file.string());
      r.key = tr.string("key");
      r.name = tr.string("name", default_response_name(r.key));
      tr.finish();
    } else {
      sr.fail("responses", "every entry is a key or a table { name = ..., key = ... }");
    }
    if (r.key.empty() || r.key == "run:") sr.fail("responses", "an empty response key");
    if (r.name.find_first_of(",\"\n") != std::string::npos || !names.insert(r.name).second ||
        r.name == "std_order" || r.name == "run_order")
      sr.fail("responses", "response column \"" + r.name + "\" is used twice or not a name");
    s.responses.push_back(std::move(r));
  }
}

void read_analysis(TomlReader& root, Study& s) {
  static const toml::table empty;
  const toml::table* at = root.table("analysis");
  TomlReader a(at ? *at : empty, "analysis", s.file.string());
  s.analysis.terms = a.string("terms", "");
  s.analysis.max_order = count(a, "max_order", 0, 0);
  s.analysis.reduce = a.boolean("reduce", false);
  s.analysis.alpha = a.number("alpha", 0.05);
  if (!(s.analysis.alpha > 0 && s.analysis.alpha < 1)) a.fail("alpha", "must lie in (0, 1)");
  s.analysis.hierarchy = a.boolean("hierarchy", true);
  s.analysis.cube = a.string("cube", "");
  a.finish();
}

}  // namespace

Study load_study(const fs::path& file, const std::vector<std::string>& cli_sets,
                 const std::string& out) {
  Study s;
  s.file = file;
  toml::table doc;
  try {
    doc = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    if (!fs::exists(file)) throw CaseError(file.string(), 0, "", "cannot open the study file");
    throw CaseError(file.string(), static_cast<int>(e.source().begin.line), "",
                    std::string("not valid TOML: ") + std::string(e.description()));
  }
  TomlReader root(doc, "", file.string());
  const toml::table* st = root.table("study");
  if (!st) root.fail("", "missing [study] table", "add [study] with base and responses");
  TomlReader sr(*st, "study", file.string());
  s.name = sr.string("name", file.stem().string());
  const std::string base = sr.string("base");
  s.base_case = fs::absolute(file).parent_path() / base;
  if (!fs::is_regular_file(s.base_case))
    sr.fail("base", "base case not found: " + s.base_case.string(),
            "paths are relative to the study file");
  s.base_case = s.base_case.lexically_normal();
  s.dir = out.empty() ? fs::path(sr.string("out", "out/" + s.name)) : fs::path(out);
  if (sr.has("duration_s")) s.duration_s = sr.positive("duration_s");
  s.sets = string_list(sr, "set");
  for (const auto& o : s.sets)
    if (o.find('=') == std::string::npos || o.front() == '=')
      sr.fail("set", "\"" + o + "\": an override must look like key.path=value");
  s.sets.insert(s.sets.end(), cli_sets.begin(), cli_sets.end());
  s.analyze = sr.boolean("analyze", false);
  read_factors(root, s);
  read_responses(sr, s);
  sr.finish();
  read_design(root, s);
  read_analysis(root, s);
  root.finish();
  for (const auto& o : s.sets)
    for (const auto& f : s.factors)
      if (set_key(o) == set_key(f.key))
        throw CaseError(file.string(), 0, f.key,
                        "\"" + o + "\" sets the key of factor " + f.letter + " (" + f.name + ")",
                        "a factor's levels come from the design");
  return s;
}

std::string format_level(double v) {
  return fmt::format("{}", v);
}

std::vector<StudyRun> plan_runs(const Study& s) {
  std::vector<StudyRun> runs;
  const bool general = s.design.type == "general";
  for (const auto& d : s.design.runs) {
    StudyRun r;
    r.std_order = d.std_order;
    r.run_order = d.run_order;
    r.replicate = d.replicate;
    r.centre = d.centre;
    r.dir = s.dir / "runs" / fmt::format("run_{}", d.std_order);
    if (s.duration_s) r.overrides.push_back("simulation.duration=" + format_level(*s.duration_s));
    r.overrides.insert(r.overrides.end(), s.sets.begin(), s.sets.end());
    for (std::size_t j = 0; j < s.factors.size(); ++j) {
      const StudyFactor& f = s.factors[j];
      const double c = d.coded[j];
      const double v = general  ? f.levels[static_cast<std::size_t>(c)]
                       : c == 0 ? 0.5 * (f.low() + f.high())
                       : c < 0  ? f.low()
                                : f.high();
      r.values.push_back(v);
      r.overrides.push_back(f.key + "=" + format_level(v));
    }
    runs.push_back(std::move(r));
  }
  return runs;
}

std::string design_csv(const Study& s, const std::vector<StudyRun>& runs) {
  std::string t = "std_order,run_order,replicate,centre_point";
  for (const auto& f : s.factors) t += "," + f.name;
  for (const auto& f : s.factors) t += fmt::format(",coded_{}", f.letter);
  t += "\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const StudyRun& r = runs[i];
    t += fmt::format("{},{},{},{}", r.std_order, r.run_order, r.replicate, r.centre ? 1 : 0);
    for (double v : r.values) t += "," + format_level(v);
    for (double c : s.design.runs[i].coded) t += "," + format_level(c);
    t += "\n";
  }
  return t;
}

std::string design_text(const Study& s, const std::vector<StudyRun>& runs) {
  const Design& d = s.design;
  std::string t = fmt::format("Study {}: {}\nBase case: {}\nDesign: {}\n\nFactors:\n", s.name,
                              s.file.string(), s.base_case.string(), d.summary());
  std::size_t wn = 4, wk = 3;
  for (const auto& f : s.factors) {
    wn = std::max(wn, f.name.size());
    wk = std::max(wk, f.key.size());
  }
  for (const auto& f : s.factors) {
    std::string lv;
    for (double v : f.levels) lv += (lv.empty() ? "" : ", ") + format_level(v);
    t += fmt::format("  {}  {:<{}}  {:<{}}  [{}]\n", f.letter, f.name, wn, f.key, wk, lv);
  }
  if (d.p > 0) {
    t += "\nGenerators:";
    for (const auto& g : d.generators)
      t += fmt::format(" {} = {}{}", static_cast<char>('A' + g.factor), g.sign < 0 ? "-" : "",
                       term_name(g.word));
    t += "\nDefining relation: I";
    for (const auto& w : d.defining_relation)
      t += fmt::format(" = {}{}", w.sign < 0 ? "-" : "", term_name(w.word));
    t += "\n\nAlias structure:\n";
    const std::string a = alias_text(alias_structure(d));
    std::size_t pos = 0;
    while (pos < a.size()) {
      const auto nl = a.find('\n', pos);
      t += "  " + a.substr(pos, nl - pos + 1);
      pos = nl + 1;
    }
  }
  t += "\nResponses:";
  std::size_t col = 10;
  for (const auto& r : s.responses) {
    const std::string item = r.name == r.key ? r.name : fmt::format("{} ({})", r.name, r.key);
    if (col + item.size() + 1 > 100) {
      t += "\n ";
      col = 1;
    }
    t += " " + item;
    col += item.size() + 1;
  }
  t += "\n";
  if (!runs.empty() && runs.front().overrides.size() > s.factors.size()) {
    t += "Every run also gets:";
    for (std::size_t i = 0; i + s.factors.size() < runs.front().overrides.size(); ++i)
      t += " --set " + runs.front().overrides[i];
    t += "\n";
  }
  t += "\nRuns in run order:\n  RunOrder StdOrder";
  for (const auto& f : s.factors) t += fmt::format(" {:>8}", f.letter);
  for (const auto& f : s.factors)
    t += fmt::format(" {:>{}}", f.name, std::max<std::size_t>(8, f.name.size()));
  t += "\n";
  std::vector<std::size_t> order(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return runs[a].run_order < runs[b].run_order; });
  for (std::size_t i : order) {
    t += fmt::format("  {:>8} {:>8}", runs[i].run_order, runs[i].std_order);
    for (double c : d.runs[i].coded) t += fmt::format(" {:>8}", format_level(c));
    for (std::size_t j = 0; j < s.factors.size(); ++j)
      t += fmt::format(" {:>{}}", format_level(runs[i].values[j]),
                       std::max<std::size_t>(8, s.factors[j].name.size()));
    t += "\n";
  }
  return t;
}

}  // namespace pdem
