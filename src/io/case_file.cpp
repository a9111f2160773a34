// SPDX-License-Identifier: Apache-2.0
#include "io/case_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "core/wall_contacts.hpp"
#include "io/case_scene.hpp"
#include "io/toml_reader.hpp"
#include "machines/roller_screen.hpp"
#include "physics/jkr.hpp"

namespace pdem {
namespace {

// What `run`, `kpis` and `report` write in a run's folder themselves.
constexpr const char* k_run_files[] = {"run.json",
                                       "classes.csv",
                                       "collected.csv",
                                       "performance.csv",
                                       "particles.pvd",
                                       "walls.pvd",
                                       "vtk",
                                       "kpis.json",
                                       "partition.csv",
                                       "report.html",
                                       "charts.json",
                                       "checkpoints",
                                       "failure_particles.vtp"};

std::string fnv1a_hex(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaseError(path, 0, "", "cannot open the case file", "check the path");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Put `value` at `path` (a.b[2].c, or a.b.2.c) in the document; `where` names the source of the
// override in messages.
void set_path(toml::table& root, const std::string& path, toml::node&& value,
              const std::string& where, int line) {
  std::vector<std::string> segs;
  std::string cur;
  for (char c : path) {
    if (c == '.' || c == '[' || c == ']') {
      if (!cur.empty()) segs.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) segs.push_back(cur);
  if (segs.empty()) throw CaseError(where, line, path, "an empty key path");
  toml::node* node = &root;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    const bool last = s + 1 == segs.size();
    const std::string& seg = segs[s];
    if (auto* t = node->as_table()) {
      if (last) {
        t->insert_or_assign(seg, std::move(value));
        return;
      }
      if (!t->contains(seg)) t->insert(seg, toml::table{});
      node = t->get(seg);
    } else if (auto* a = node->as_array()) {
      char* end = nullptr;
      long idx = std::strtol(seg.c_str(), &end, 10);
      if (end == seg.c_str() && *end != '\0') {
        // An entry by name: a material (material.pellet.density) or a factory or sink by its
        // name, an interaction by its pair in either order (interaction.pellet-steel.restitution).
        idx = -1;
        std::string names;
        for (std::size_t k = 0; k < a->size() && idx < 0; ++k) {
          const toml::table* e = a->get(k)->as_table();
          if (!e) continue;
          if (const auto* pr = e->get_as<toml::array>("pair"); pr && pr->size() == 2) {
            const std::string p0 = pr->get(0)->value_or(std::string()),
                              p1 = pr->get(1)->value_or(std::string());
            names += (names.empty() ? "" : ", ") + p0 + "-" + p1;
            if (seg == p0 + "-" + p1 || seg == p1 + "-" + p0) idx = static_cast<long>(k);
          } else if (const auto n = e->get_as<std::string>("name")) {
            names += (names.empty() ? "" : ", ") + n->get();
            if (seg == n->get()) idx = static_cast<long>(k);
          }
        }
        if (idx < 0)
          throw CaseError(
              where, line, path, fmt::format("no entry named '{}'", seg),
              names.empty() ? "count from 0, e.g. particle[0].radius" : "entries here: " + names);
      } else if (*end != '\0' || idx < 0 || static_cast<std::size_t>(idx) >= a->size()) {
        throw CaseError(
            where, line, path,
            fmt::format("'{}' is not an index of an array of {} entries", seg, a->size()),
            "count from 0, e.g. particle[0].radius");
      }
      if (last) {
        a->replace(a->begin() + idx, std::move(value));
        return;
      }
      node = a->get(static_cast<std::size_t>(idx));
    } else {
      throw CaseError(where, line, path, "'" + seg + "' is inside a value that is not a table");
    }
  }
}

// Apply one `--set a.b[2].c=value` override to the parsed document.
void apply_override(toml::table& root, const std::string& text) {
  const auto eq = text.find('=');
  const std::string where = "--set " + text;
  if (eq == std::string::npos || eq == 0)
    throw CaseError(where, 0, "", "an override must look like key.path=value",
                    "e.g. --set simulation.dt=1e-7");
  const std::string value = text.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, std::string_view(where));
  } catch (const toml::parse_error&) {
    // A bare word is a string; quoted here so that its node, too, says it came from --set.
    std::string quoted;
    for (const char ch : value) {
      if (ch == '"' || ch == '\\') quoted += '\\';
      if (static_cast<unsigned char>(ch) >= 0x20) quoted += ch;
    }
    parsed = toml::parse("v = \"" + quoted + "\"", std::string_view(where));
  }
  set_path(root, text.substr(0, eq), std::move(*parsed.get("v")), where, 0);
}

// Tables ([a.b] sections) merge key by key (the child wins); any other value of the child,
// an inline table ({ ... } on one line) included, replaces the base's: `return_rate = { value =
// 0.14, spread = 0.03 }` is one figure, not a patch on the base's band.
void merge_into(toml::table& base, const toml::table& child) {
  for (auto&& [k, v] : child) {
    toml::node* b = base.get(k.str());
    if (b && b->is_table() && v.is_table() && !v.as_table()->is_inline())
      merge_into(*b->as_table(), *v.as_table());
    else
      base.insert_or_assign(k.str(), v);
  }
}

toml::table parse_toml_file(const std::string& path, std::string& hashed) {
  const std::string bytes = read_file(path);
  hashed += bytes;
  try {
    return toml::parse(bytes, std::string_view(path));
  } catch (const toml::parse_error& e) {
    throw CaseError(path, static_cast<int>(e.source().begin.line), "",
                    std::string("not valid TOML: ") + std::string(e.description()));
  }
}

// A case and the chain of cases it `extends`, merged: the base first, each child on top.
toml::table load_document(const std::string& path, std::string& hashed,
                          std::vector<std::filesystem::path>& chain) {
  toml::table doc = parse_toml_file(path, hashed);
  const toml::node* ext = doc.get("extends");
  if (!ext) return doc;
  const auto line = static_cast<int>(ext->source().begin.line);
  if (!ext->is_string())
    throw CaseError(path, line, "extends", "must be the path of a base case file");
  const auto base_path = std::filesystem::path(path).parent_path() / *ext->value<std::string>();
  if (!std::filesystem::exists(base_path))
    throw CaseError(path, line, "extends", "base case not found: " + base_path.string(),
                    "paths are relative to this case file");
  chain.push_back(std::filesystem::weakly_canonical(path));
  const auto base_id = std::filesystem::weakly_canonical(base_path);
  if (std::find(chain.begin(), chain.end(), base_id) != chain.end()) {
    std::string loop;
    for (const auto& f : chain) loop += f.filename().string() + " -> ";
    throw CaseError(path, line, "extends",
                    "cases extend each other in a loop: " + loop + base_id.filename().string());
  }
  toml::table base = load_document(base_path.string(), hashed, chain);
  doc.erase("extends");
  merge_into(base, doc);
  return base;
}

// The model named by `key` among `names` (its index, as the enum's value), or a failure that
// lists them all: a model added to the names is parsed and offered without another edit here.
template <class Enum, std::size_t N>
Enum parse_model(TomlReader& r, const char* key, const char* fallback, const char* what,
                 const char* const (&names)[N]) {
  const std::string s = r.string(key, fallback);
  for (std::size_t k = 0; k < N; ++k)
    if (s == names[k]) return static_cast<Enum>(k);
  std::string all;
  for (std::size_t k = 0; k < N; ++k) all += (k == 0 ? "" : ", ") + std::string(names[k]);
  r.fail(key, fmt::format("unknown {} \"{}\"", what, s), "one of " + all);
}

NormalModel parse_normal(TomlReader& r) {
  return parse_model<NormalModel>(r, "model", "hertz_mindlin", "contact model", k_normal_names);
}

RollingModel parse_rolling(TomlReader& r) {
  return parse_model<RollingModel>(r, "rolling", "none", "rolling model", k_rolling_names);
}

// Each [[name]] entry of the root as a reader, in file order.
template <class F>
void for_each_entry(TomlReader& root, const std::string& name, const std::string& file, F&& f) {
  const toml::array* arr = root.array(name);
  if (!arr) return;
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const toml::table* t = arr->get(k)->as_table();
    if (!t) root.fail(name, "every entry must be a table", "write [[" + name + "]] blocks");
    TomlReader r(*t, fmt::format("{}[{}]", name, k), file);
    f(r, k);
    r.finish();
  }
}

struct MaterialUse {
  std::uint16_t index;
  std::string file;
  int line;
  std::string key;
};

// Placed particles that start deep in each other or in a wall would be thrown at the speed their
// overlap's energy gives (a 4 mm overlap launches a pellet out of the domain; coincident centres
// give NaN): refuse overlaps beyond a twentieth of the smaller radius, several times what a
// resting bed's weight presses (a settled pellet's overlap is well under 1 % of its radius).
void check_placed_overlaps(const Model& m, const std::vector<ParticleInit>& ps,
                           const std::vector<MaterialUse>& uses) {
  constexpr double k_limit = 0.05;
  auto where = [&](std::size_t i) {
    std::string key = uses[i].key;
    const auto dot = key.rfind('.');
    if (dot != std::string::npos) key = key.substr(0, dot) + ".position";
    return std::pair{uses[i], key};
  };
  std::vector<std::size_t> order(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return ps[a].pos.x < ps[b].pos.x || (ps[a].pos.x == ps[b].pos.x && a < b);
  });
  double rmax = 0.0;
  for (const auto& p : ps) rmax = std::max(rmax, p.radius);
  for (std::size_t a = 0; a < order.size(); ++a)
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const ParticleInit &p = ps[order[a]], &q = ps[order[b]];
      if (q.pos.x - p.pos.x > p.radius + rmax) break;
      const double overlap = p.radius + q.radius - norm(q.pos - p.pos);
      if (overlap > k_limit * std::min(p.radius, q.radius)) {
        const std::size_t i = std::min(order[a], order[b]), j = std::max(order[a], order[b]);
        const auto [use, key] = where(j);
        throw CaseError(use.file, use.line, key,
                        fmt::format("particles {} and {} overlap by {:.3g} m ({:.0f} % of the "
                                    "smaller radius)",
                                    i, j, overlap, 100.0 * overlap / std::min(p.radius, q.radius)),
                        "move them apart: they would start by throwing each other away");
      }
    }
  State s;
  pose_meshes(m, s);
  const std::uint32_t nel = m.wall_elements();
  auto wall_name = [&](std::uint32_t e) {
    if (e < m.rect0()) return fmt::format("plane {}", e);
    if (e < m.box0()) return fmt::format("rectangle {}", e - m.rect0());
    if (e < m.cyl0()) return fmt::format("box {}", e - m.box0());
    if (e < m.mesh_first(0)) return fmt::format("cylinder {}", e - m.cyl0());
    return fmt::format("mesh \"{}\"", m.meshes[mesh_of(m, e)].name);
  };
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (std::uint32_t e = 0; e < nel; ++e) {
      const double overlap = ps[i].radius - element_distance(m, s, e, ps[i].pos);
      if (overlap > k_limit * ps[i].radius) {
        const auto [use, key] = where(i);
        throw CaseError(use.file, use.line, key,
                        fmt::format("particle {} starts {:.3g} m deep in the {} ({:.0f} % of its "
                                    "radius)",
                                    i, overlap, wall_name(e), 100.0 * overlap / ps[i].radius),
                        "move it clear of the wall");
      }
    }
}

// A material set's [[material]] and [[interaction]] blocks into a case that has none of its own
// (the file's text joins the case hash).
void merge_material_set(toml::table& doc, const std::filesystem::path& file, std::string& hashed) {
  toml::table set = parse_toml_file(file.string(), hashed);
  for (const char* key : {"material", "interaction"})
    if (set.contains(key) && !doc.contains(key)) doc.insert(key, *set.get(key));
}

// The largest step at which the explicit dashpots of a JKR bed stay stable. A particle's
// dashpots add up over its contacts, and the explicit update stays stable only while their sum
// c dt / m* stays below about 2. A Hertz contact is soft at light load (a -> 0), so in most of a
// bed the sum is small at the Rayleigh step; a JKR contact keeps the zero-load radius
// a0 = (9 pi gamma R*^2 / E*)^{1/3} even when it carries nothing, so every contact of a bed has
// S_n >= 2 E* a_s (a_s = a0 with jkr_stiffness = "contact_radius", a0 / sqrt(3) from the
// zero-load overlap with "overlap") and c >= damp_n sqrt(S_n m*). Measured on the
// angle-of-repose rig (10 kg of pellets in a tube, the calibrated JKR set, e = 0.05): with a0,
// at 25 % of the Rayleigh time the settled fill jittered at 7 mm/s (median), at 20 % at
// 0.5 mm/s, at 15 % it rested (1 um/s); with the overlap's radius it rested at 20 % and
// collapsed, jittering at 14 mm/s, at 25 %, and crept at 0.05 mm/s at 20.4 %. The limit below,
// Z c0 dt / m* = 1.4 with Z = 6 contacts for the smallest particles' contacts of each cohesive
// interaction in use (pairs: R* and m* of two of the smallest particles; walls: R* = R,
// m* = m), gives 14.5 % and 19 % there.
double jkr_dashpot_step(const Model& m, const std::vector<double>& rmin_of,
                        const std::vector<std::uint16_t>& walls) {
  constexpr double k_contacts = 6.0, k_sum = 1.4;
  const std::size_t nm = m.nmat();
  double dt = std::numeric_limits<double>::infinity();
  auto limit = [&](const PairParams& p, double r_eff, double m_eff) {
    if (!(p.gamma > 0.0) || !(p.damp_n > 0.0)) return;
    const double a0 = std::cbrt(9.0 * jkr::k_pi * p.gamma * r_eff * r_eff / p.e_star);
    // The dashpots' radius at zero load: a0, or with the overlap's stiffnesses (the default)
    // sqrt(R* delta0) = a0 / sqrt(3), delta0 = a0^2 / (3 R*).
    const double a_s = p.stiff_overlap > 0.0 ? a0 / std::sqrt(3.0) : a0;
    const double c0 = p.damp_n * std::sqrt(2.0 * p.e_star * a_s * m_eff);
    dt = std::min(dt, k_sum * m_eff / (k_contacts * c0));
  };
  auto mass = [&](std::size_t a) {
    return m.materials[a].density * 4.0 / 3.0 * jkr::k_pi * std::pow(rmin_of[a], 3);
  };
  for (std::size_t a = 0; a < nm; ++a) {
    if (rmin_of[a] <= 0.0) continue;
    for (std::size_t b = a; b < nm; ++b) {
      if (rmin_of[b] <= 0.0 || !m.pair_defined[a * nm + b]) continue;
      const double ma = mass(a), mb = mass(b);
      limit(m.pairs[a * nm + b], rmin_of[a] * rmin_of[b] / (rmin_of[a] + rmin_of[b]),
            ma * mb / (ma + mb));
    }
    for (const std::uint16_t w : walls)
      if (m.pair_defined[a * nm + w]) limit(m.pairs[a * nm + w], rmin_of[a], mass(a));
  }
  return dt;
}

// The case's document: the material set merged in, the [set] entries and the --set overrides
// applied. `screen`: whether it has a [screen] (before the overrides); `hash`: of every byte that
// went into it.
toml::table read_document(const std::string& path, const std::vector<std::string>& overrides,
                          bool& screen, std::string& hash) {
  std::string hashed;
  std::vector<std::filesystem::path> chain;
  toml::table doc = load_document(path, hashed, chain);

  // A screen case may take its materials and interactions from a material set file.
  screen = doc.contains("screen");
  if (screen && !doc.contains("material")) {
    const toml::table* st = doc["screen"].as_table();
    if (!st) throw CaseError(path, 0, "screen", "must be a table");
    TomlReader sr(*st, "screen", path);
    const std::map<std::string, std::uint16_t> none;
    Model scratch;
    const CaseContext c0{path, std::filesystem::path(path).parent_path(), &none, &scratch};
    if (!st->contains("materials")) doc["screen"].as_table()->insert("materials", "materials.toml");
    merge_material_set(doc, resolve_data(c0, sr, "materials"), hashed);
  }
  // Any other case may name a material set too (`materials`, top level): its materials and
  // interactions fill in what the case does not define. An override of `materials` itself
  // (--set materials=FILE: the same case with another set) is applied first, so that the other
  // overrides can reach into the set's entries (--set interaction[0].rolling_damping=0.3).
  bool materials_overridden = false;
  if (!screen)
    for (const auto& o : overrides)
      if (o.rfind("materials=", 0) == 0) {
        apply_override(doc, o);
        materials_overridden = true;
      }
  if (!screen && doc.contains("materials")) {
    TomlReader mr(doc, "", path);
    const std::map<std::string, std::uint16_t> none;
    Model scratch;
    const CaseContext c0{path, std::filesystem::path(path).parent_path(), &none, &scratch};
    merge_material_set(doc, resolve_data(c0, mr, "materials"), hashed);
    doc.erase("materials");
  }
  // [set] "key.path" = value entries (handy in cases that extend a base), then --set overrides.
  if (const toml::node* sn = doc.get("set")) {
    const toml::table* st = sn->as_table();
    if (!st)
      throw CaseError(path, static_cast<int>(sn->source().begin.line), "set", "must be a table");
    const toml::table entries = *st;
    doc.erase("set");
    for (auto&& [k, v] : entries) {
      toml::table holder;
      holder.insert("v", v);
      set_path(doc, std::string(k.str()), std::move(*holder.get("v")), source_file(v, path),
               static_cast<int>(k.source().begin.line));
    }
  }
  for (const auto& o : overrides) {
    if (!(materials_overridden && o.rfind("materials=", 0) == 0)) apply_override(doc, o);
    hashed += "\n--set " + o;
  }
  hash = fnv1a_hex(hashed);
  return doc;
}

// What [simulation] gives the compile step (compile_model()).
struct SimulationKeys {
  bool allow_large_dt = false;
  double dt_explicit = 0.0;  // 0: "auto"
  double skin_given = 0.0, skin_steps = 30.0, skin_cap_given = 0.0;
  bool skin_check_local = true;
  int dt_line = 0, duration_line = 0;  // for messages
};

// [simulation] into `m`: duration, gravity, seed, the guards.
SimulationKeys read_simulation(TomlReader& root, const std::string& path, bool screen, Model& m) {
  SimulationKeys k;
  // [simulation]
  const toml::table* sim_t = root.table("simulation");
  if (!sim_t) root.missing_table("simulation", "add [simulation] with duration and dt");
  TomlReader sim(*sim_t, "simulation", path);
  m.duration = sim.positive("duration");
  m.gravity = sim.vec3("gravity", Vec3{0.0, 0.0, -9.81});
  m.seed = sim.integer("seed", 0);
  k.allow_large_dt = sim.boolean("allow_large_dt", false);
  const toml::node* dt_node = sim.node("dt");
  if (dt_node && !(dt_node->is_string() && *dt_node->value<std::string>() == "auto")) {
    k.dt_explicit = sim.positive("dt");
  }
  k.skin_given = sim.positive("skin", 0.0, true);
  k.skin_steps = sim.positive("skin_steps", 30.0, true);
  k.skin_cap_given = sim.positive("skin_cap", 0.0, true);
  const std::string skin_check = sim.string("skin_check", "local");
  if (skin_check != "local" && skin_check != "global")
    sim.fail("skin_check", "unknown skin check \"" + skin_check + "\"",
             "use \"local\" (the default) or \"global\"");
  m.guard_step_fraction = sim.positive("guard_step_fraction", 0.5, true);
  m.guard_overlap_fraction = sim.positive("guard_overlap_fraction", 0.75, true);
  if (m.guard_overlap_fraction >= 1.0)
    sim.fail("guard_overlap_fraction", "must be below 1 (an overlap of the whole smaller radius)",
             "0.75 is the default; 0 turns the guard off");
  // A screen's rolls are a nip for green pellets: there a pellet pressed past the limit is
  // crushed (removed and counted) instead of stopping the run; elsewhere the run stops.
  const std::string overlap_action = sim.string("guard_overlap_action", screen ? "crush" : "stop");
  if (overlap_action == "crush")
    m.guard_overlap_action = Model::OverlapAction::crush;
  else if (overlap_action == "stop")
    m.guard_overlap_action = Model::OverlapAction::stop;
  else
    sim.fail("guard_overlap_action", "unknown action \"" + overlap_action + "\"",
             "use \"crush\" (remove the smaller pellet as crushed, the default on a screen) or "
             "\"stop\" (stop the run, the default elsewhere)");
  m.guard_crush_limit = sim.positive("guard_crush_limit", 0.001, true);
  if (m.guard_crush_limit > 1.0)
    sim.fail("guard_crush_limit", "is a share of the particles inserted, at most 1",
             "0.001 (one in a thousand) is the default");
  k.skin_check_local = skin_check == "local";
  k.dt_line = sim.line_of("dt");
  k.duration_line = sim.line_of("duration");
  sim.finish();
  return k;
}

// [domain] into `m` (a screen case gets the screen builder's); returns the line of `periodic`.
int read_domain(const toml::table& doc, TomlReader& root, const std::string& path, bool screen,
                Model& m) {
  // [domain] (a screen builds its own)
  if (screen && doc.contains("domain"))
    root.fail("domain", "a case with [screen] gets its domain from the screen builder",
              "remove [domain]");
  static const toml::table default_domain =
      toml::table{{"min", toml::array{-1.0, -1.0, -1.0}}, {"max", toml::array{1.0, 1.0, 1.0}}};
  const toml::table* dom_t = screen ? &default_domain : root.table("domain");
  if (!dom_t) root.missing_table("domain", "add [domain] with min = [...] and max = [...]");
  TomlReader dom(*dom_t, "domain", path);
  m.domain_min = dom.vec3("min");
  m.domain_max = dom.vec3("max");
  if (const toml::node* pn = dom.node("periodic")) {
    const toml::array* pa = pn->as_array();
    if (!pa || pa->size() != 3)
      dom.fail("periodic", "must be three booleans", "periodic = [false, true, false]");
    for (std::size_t a = 0; a < 3; ++a) {
      if (!pa->get(a)->is_boolean()) dom.fail("periodic", "must be three booleans");
      m.periodic[a] = *pa->get(a)->value<bool>();
    }
  }
  for (int a = 0; a < 3; ++a)
    if (!(m.domain_max[a] > m.domain_min[a]))
      dom.fail("max", "every component of max must exceed the one of min");
  const int periodic_line = dom.line_of("periodic");
  dom.finish();
  return periodic_line;
}

// [[material]] into `m` (and its pair table sized); returns the index of each name.
std::map<std::string, std::uint16_t> read_materials(TomlReader& root, const std::string& path,
                                                    Model& m) {
  // [[material]]
  std::map<std::string, std::uint16_t> mat_index;
  for_each_entry(root, "material", path, [&](TomlReader& r, std::size_t) {
    Material mat;
    mat.name = r.name("name");
    if (mat_index.count(mat.name)) r.fail("name", "material \"" + mat.name + "\" is defined twice");
    mat.density = r.positive("density");
    mat.poisson = r.number("poisson");
    if (!(mat.poisson > -1.0 && mat.poisson < 0.5)) r.fail("poisson", "must lie in (-1, 0.5)");
    const bool has_e = r.has("youngs_modulus"), has_g = r.has("shear_modulus");
    if (has_e == has_g)
      r.fail("", "give exactly one of youngs_modulus and shear_modulus",
             "E = 2 G (1 + poisson); EDEM cases usually give shear_modulus");
    if (has_e) {
      mat.youngs_modulus = r.positive("youngs_modulus");
      mat.shear_modulus = mat.youngs_modulus / (2.0 * (1.0 + mat.poisson));
    } else {
      mat.shear_modulus = r.positive("shear_modulus");
      mat.youngs_modulus = 2.0 * mat.shear_modulus * (1.0 + mat.poisson);
    }
    mat.yield_strength = r.positive("yield_strength", 0.0, true);
    mat.contact_radius_factor = r.number("contact_radius_factor", 1.0);
    if (!(mat.contact_radius_factor >= 1.0) || !std::isfinite(mat.contact_radius_factor))
      r.fail("contact_radius_factor", "must be >= 1 (the contact radius over the radius)");
    mat_index[mat.name] = static_cast<std::uint16_t>(m.materials.size());
    m.materials.push_back(mat);
  });
  if (m.materials.empty())
    root.fail("", "no [[material]] defined", "add at least one [[material]]");
  const std::size_t nm = m.materials.size();
  m.pairs.assign(nm * nm, PairParams{});
  m.pair_defined.assign(nm * nm, 0);
  return mat_index;
}

// [contact]'s choices for every pair.
struct ContactKeys {
  std::string jkr_roll, jkr_fric, jkr_stiff;
};

// [contact]: the models into `m`, the JKR loads' choices returned.
ContactKeys read_contact(TomlReader& root, const std::string& path, Model& m) {
  ContactKeys k;
  // [contact]
  const toml::table* con_t = root.table("contact");
  static const toml::table empty;
  TomlReader con(con_t ? *con_t : empty, "contact", path);
  m.normal = parse_normal(con);
  m.rolling = parse_rolling(con);
  k.jkr_roll = con.string("jkr_rolling_load", "hertz");
  if (k.jkr_roll != "repulsive" && k.jkr_roll != "net" && k.jkr_roll != "hertz")
    con.fail("jkr_rolling_load", "must be \"repulsive\", \"net\" or \"hertz\"",
             "repulsive: the JKR repulsive part, as sliding friction; net: elastic + adhesive; "
             "hertz: the Hertz force of the overlap");
  k.jkr_fric = con.string("jkr_friction_load", "repulsive");
  if (k.jkr_fric != "repulsive" && k.jkr_fric != "pulloff")
    con.fail("jkr_friction_load", "must be \"repulsive\" or \"pulloff\"",
             "repulsive: the JKR repulsive part (EDEM); pulloff: |F + 2 F_pulloff| (Thornton)");
  k.jkr_stiff = con.string("jkr_stiffness", "overlap");
  if (k.jkr_stiff != "contact_radius" && k.jkr_stiff != "overlap")
    con.fail("jkr_stiffness", "must be \"contact_radius\" or \"overlap\"",
             "contact_radius: S = 2E*a with the JKR radius a; overlap: a = sqrt(R* delta)");
  con.finish();
  return k;
}

// [[interaction]]: each pair's parameters, mixed into the pair table (both orders).
void read_interactions(TomlReader& root, const std::string& path,
                       const std::map<std::string, std::uint16_t>& mat_index, const ContactKeys& k,
                       Model& m) {
  const std::size_t nm = m.materials.size();
  // [[interaction]]
  for_each_entry(root, "interaction", path, [&](TomlReader& r, std::size_t) {
    const toml::node* pn = r.node("pair");
    const toml::array* pa = pn ? pn->as_array() : nullptr;
    if (!pa || pa->size() != 2 || !pa->get(0)->is_string() || !pa->get(1)->is_string())
      r.fail(pn ? "pair" : "", "pair must name two materials", "pair = [\"pellet\", \"steel\"]");
    std::uint16_t ab[2];
    for (std::size_t s = 0; s < 2; ++s) {
      const std::string name = *pa->get(s)->value<std::string>();
      auto it = mat_index.find(name);
      if (it == mat_index.end()) r.fail("pair", "unknown material \"" + name + "\"");
      ab[s] = it->second;
    }
    if (m.pair_defined[ab[0] * nm + ab[1]]) r.fail("pair", "this material pair is defined twice");
    PairParams p;
    p.restitution = r.positive("restitution");
    if (p.restitution > 1.0) r.fail("restitution", "must lie in (0, 1]");
    p.mu_s = r.positive("static_friction", 0.0, true);
    p.mu_r = r.positive("rolling_friction", 0.0, true);
    p.gamma = r.positive("surface_energy", 0.0, true);
    p.cohesion = r.positive("cohesion_energy_density", 0.0, true);
    p.rolling_damping = r.positive("rolling_damping", 0.0, true);
    p.tangential_damping = r.positive("tangential_damping_factor", 1.0, true);
    p.roll_mode = k.jkr_roll == "net" ? 1.0 : k.jkr_roll == "hertz" ? 2.0 : 0.0;
    p.fric_po = k.jkr_fric == "pulloff" ? 6.0 * jkr::k_pi * p.gamma : 0.0;
    p.stiff_overlap = k.jkr_stiff == "overlap" ? 1.0 : 0.0;
    mix_pair(m.materials[ab[0]], m.materials[ab[1]], p);
    m.pairs[ab[0] * nm + ab[1]] = p;
    m.pairs[ab[1] * nm + ab[0]] = p;
    m.pair_defined[ab[0] * nm + ab[1]] = m.pair_defined[ab[1] * nm + ab[0]] = 1;
  });
  set_pair_reach(m);
}

// [output] into the model (a pallet car's snapshots by default).
void read_output(TomlReader& root, const std::string& path, Case& c) {
  Model& m = c.model;
  // [output]
  const toml::table* out_t = root.table("output");
  static const toml::table empty;
  TomlReader out(out_t ? *out_t : empty, "output", path);
  m.output.particles_csv = out.file_name("particles_csv", "");
  m.output.particles_interval = out.positive("particles_interval", 0.0, true);
  if (!m.output.particles_csv.empty() && m.output.particles_interval <= 0.0)
    out.fail("particles_interval", "particles_csv needs particles_interval > 0 (s)");
  // A pallet car's bed is measured from the particle snapshots: written by default, one each
  // time the car has carried a new bed into the measuring windows.
  if (c.screen.car.present && m.output.particles_csv.empty()) {
    m.output.particles_csv = "particles.csv";
    if (m.output.particles_interval <= 0.0)
      m.output.particles_interval = c.screen.car.measure_interval;
  }
  m.output.streams_csv = out.file_name("streams_csv", "streams.csv");
  m.output.streams_interval = out.positive("streams_interval", 0.5);
  m.output.vtk_interval = out.positive("vtk_interval", 0.0, true);
  m.output.mesh_forces_csv = out.file_name("mesh_forces_csv", "");
  m.output.mesh_forces_interval = out.positive("mesh_forces_interval", 0.0, true);
  if (!m.output.mesh_forces_csv.empty()) {
    if (m.output.mesh_forces_interval <= 0.0)
      out.fail("mesh_forces_interval", "mesh_forces_csv needs mesh_forces_interval > 0 (s)");
    if (m.meshes.empty())
      out.fail("mesh_forces_csv", "the case has no mesh wall whose force it could record");
    m.record_mesh_forces = true;
  }
  m.output.checkpoint_interval = out.positive("checkpoint_interval", 5.0, true);
  if (const std::uint64_t keep = out.integer("keep_checkpoints", 2); keep <= 1000)
    m.output.keep_checkpoints = static_cast<int>(keep);
  else
    out.fail("keep_checkpoints", "must be 0 (no checkpoints) to 1000");
  {  // Two outputs in one file would lose one of them without a word.
    const std::pair<const char*, const std::string*> named[] = {
        {"particles_csv", &m.output.particles_csv},
        {"streams_csv", &m.output.streams_csv},
        {"mesh_forces_csv", &m.output.mesh_forces_csv}};
    for (std::size_t a = 0; a < std::size(named); ++a) {
      const std::string& v = *named[a].second;
      if (v.empty()) continue;
      for (const char* own : k_run_files)
        if (v == own || v.rfind(std::string(own) + "/", 0) == 0)
          out.fail(named[a].first, fmt::format("\"{}\" is a file the run writes itself", v),
                   "choose another name");
      for (std::size_t b = 0; b < a; ++b)
        if (v == *named[b].second)
          out.fail(named[a].first, fmt::format("\"{}\" is also output.{}", v, named[b].first),
                   "give each output its own file");
    }
  }
  out.finish();
}

// Every material pair the case can bring into contact must be defined (and the hysteretic
// spring needs each material's yield strength).
void check_pairs(const Model& m, const std::string& path,
                 const std::vector<MaterialUse>& particle_mats,
                 const std::vector<MaterialUse>& wall_mats) {
  const std::size_t nm = m.materials.size();
  auto need_pair = [&](const MaterialUse& a, std::uint16_t b) {
    if (m.pair_defined[a.index * nm + b]) return;
    throw CaseError(a.file, a.line, a.key,
                    fmt::format("no [[interaction]] for the pair \"{}\" - \"{}\"",
                                m.materials[a.index].name, m.materials[b].name),
                    fmt::format("add [[interaction]] pair = [\"{}\", \"{}\"] with restitution, "
                                "static_friction, rolling_friction",
                                m.materials[a.index].name, m.materials[b].name));
  };
  std::vector<std::uint8_t> seen(nm, 0);
  for (const auto& u : particle_mats) {
    if (seen[u.index]) continue;
    seen[u.index] = 1;
    for (std::uint16_t b = 0; b < nm; ++b)
      if (b <= u.index && seen[b]) need_pair(u, b);
  }
  for (const auto& w : wall_mats)
    for (std::uint16_t a = 0; a < nm; ++a)
      if (seen[a]) need_pair({a, w.file, w.line, w.key}, w.index);
  if (m.normal == NormalModel::hysteretic_spring)
    for (std::uint16_t a = 0; a < nm; ++a)
      if ((seen[a] || std::any_of(wall_mats.begin(), wall_mats.end(),
                                  [&](const MaterialUse& w) { return w.index == a; })) &&
          m.materials[a].yield_strength <= 0.0)
        throw CaseError(
            path, 0, "material." + m.materials[a].name + ".yield_strength",
            "the hysteretic spring needs a yield_strength > 0 for every material in use");
}

// The compile step: what the parsed case implies, derived once. The time step (the Rayleigh time
// of the smallest particle, EDEM Theory Reference Guide, or the JKR dashpots' limit), the skins
// and their caps, the sinks' index; the checks that need them.
void compile_model(Case& c, const std::string& path, const SimulationKeys& k, int periodic_line,
                   const std::vector<MaterialUse>& wall_mats) {
  Model& m = c.model;
  const std::size_t nm = m.materials.size();
  double tr = 0.0, rmin = 0.0, rmax = 0.0;
  std::vector<double> rmin_of(nm, 0.0);  // smallest particle of each material
  auto consider = [&](std::uint16_t mat, double radius) {
    const double t = rayleigh_time(m.materials[mat], radius);
    if (tr == 0.0 || t < tr) tr = t;
    if (rmin == 0.0 || radius < rmin) rmin = radius;
    if (rmin_of[mat] == 0.0 || radius < rmin_of[mat]) rmin_of[mat] = radius;
    rmax = std::max(rmax, radius);
  };
  for (const auto& pi : c.particles) consider(pi.material, pi.radius);
  for (const auto& f : m.factories)
    for (const auto& cl : f.classes) consider(f.material, 0.5 * cl.diameter);
  c.rayleigh_time = tr;
  std::vector<std::uint16_t> walls_in_use;
  for (const auto& w : wall_mats) walls_in_use.push_back(w.index);
  const double dt_jkr = m.normal == NormalModel::jkr ? jkr_dashpot_step(m, rmin_of, walls_in_use)
                                                     : std::numeric_limits<double>::infinity();
  if (k.dt_explicit > 0.0) {
    m.dt = k.dt_explicit;
    if (tr > 0.0 && m.dt > tr && !k.allow_large_dt)
      throw CaseError(
          path, k.dt_line, "simulation.dt",
          fmt::format("dt = {:.3g} s exceeds the Rayleigh time {:.3g} s of the smallest "
                      "particle; the run would be unstable",
                      m.dt, tr),
          fmt::format("use dt = \"auto\" ({:.3g} s) or set k.allow_large_dt = true", 0.25 * tr));
    if (tr > 0.0 && m.dt > 0.4 * tr)
      c.warnings.push_back(fmt::format(
          "{}:{}: simulation.dt = {:.3g} s is {:.0f} % of the Rayleigh time (above 40 %)", path,
          k.dt_line, m.dt, 100.0 * m.dt / tr));
    if (m.dt > dt_jkr)
      c.warnings.push_back(fmt::format(
          "{}:{}: simulation.dt = {:.3g} s is above the JKR dashpots' limit {:.3g} s: a bed of "
          "these pellets jitters instead of coming to rest (docs/physics.md, \"Time step\")",
          path, k.dt_line, m.dt, dt_jkr));
    c.dt_rule = "given";
  } else {
    if (tr <= 0.0)
      throw CaseError(path, k.dt_line, "simulation.dt",
                      "dt = \"auto\" needs at least one particle to size the step",
                      "give dt in seconds");
    m.dt = 0.25 * tr;
    c.dt_rule = "rayleigh";
    if (dt_jkr < m.dt) {
      m.dt = dt_jkr;
      c.dt_rule = "jkr_dashpots";
    }
  }
  // A run counts its steps in 64 bits and reports at most ~10^6 of them a second: a count past
  // 10^12 (weeks of computing) is a unit typed wrong, not a run.
  if (const double steps = m.duration / m.dt; !(steps <= 1e12)) {
    const bool dt_given = k.dt_explicit > 0.0;
    throw CaseError(path, dt_given ? k.dt_line : k.duration_line,
                    dt_given ? "simulation.dt" : "simulation.duration",
                    fmt::format("duration {:.4g} s at dt = {:.4g} s is {:.3g} steps, more than "
                                "the 10^12 a run can take",
                                m.duration, m.dt, steps),
                    "check the units: both are in seconds");
  }
  m.skin = k.skin_given > 0.0 ? k.skin_given : 0.2 * (rmin > 0.0 ? rmin : 1e-3);
  m.skin = std::max(m.skin, 1.2 * max_attached_gap(m, rmax));
  m.skin_steps = k.skin_steps;
  m.skin_check_local = k.skin_check_local;
  // A fast particle's share of the skin: by default a quarter of the largest radius (it widens the
  // cells, and so every particle's candidates, by twice that), at least the least share.
  m.skin_cap = std::max(0.5 * m.skin, k.skin_cap_given > 0.0 ? k.skin_cap_given : 0.25 * rmax);
  m.sink_index = index_sinks(m.sinks);
  for (int a = 0; a < 3; ++a)
    if (m.periodic[a] && m.period(a) < 2.0 * (2.0 * rmax + m.skin)) {
      throw CaseError(
          path, periodic_line, "domain.periodic",
          fmt::format("the periodic length {:.4g} m along axis {} is shorter than twice "
                      "the contact range 2 (2 r_max + skin) = {:.4g} m",
                      m.period(a), a, 2.0 * (2.0 * rmax + m.skin)),
          "widen the domain along that axis");
    } else if (m.periodic[a]) {  // fast particles' shares must not reach their own image
      m.skin_cap = std::min(m.skin_cap, std::max(0.5 * m.skin, 0.25 * m.period(a) - rmax));
    }
}

}  // namespace

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

MemoryEstimate memory_estimate(const Case& c) {
  const Model& m = c.model;
  double n = static_cast<double>(c.particles.size());
  double vmin = 1e300;  // smallest particle volume, for the packing bound
  for (const ParticleInit& p : c.particles)
    vmin = std::min(vmin, 4.0 / 3.0 * std::numbers::pi * p.radius * p.radius * p.radius);
  for (const Factory& f : m.factories) {
    double per_volume = 0.0;
    for (const SizeClass& k : f.classes) {
      const double v = std::numbers::pi / 6.0 * k.diameter * k.diameter * k.diameter;
      per_volume += k.mass_fraction / v;
      vmin = std::min(vmin, v);
    }
    const double t = std::max(0.0, std::min(f.stop, m.duration) - f.start);
    n += f.mass_rate * t / m.materials[f.material].density * per_volume;
  }
  const Vec3 box = m.domain_max - m.domain_min;
  if (vmin < 1e300) n = std::min(n, 0.64 * box.x * box.y * box.z / vmin);
  return {n, n * k_bytes_per_particle, n * k_checkpoint_bytes_per_particle};
}

Case load_case(const std::string& path, const std::vector<std::string>& overrides) {
  Case c;
  Model& m = c.model;
  m.source = path;
  m.name = std::filesystem::path(path).stem().string();
  bool screen = false;
  toml::table doc = read_document(path, overrides, screen, c.hash);
  TomlReader root(doc, "", path);

  // The case as parsed: each table into the model, then the scene.
  const SimulationKeys sim = read_simulation(root, path, screen, m);
  const int periodic_line = read_domain(doc, root, path, screen, m);
  const std::map<std::string, std::uint16_t> mat_index = read_materials(root, path, m);
  const ContactKeys contact = read_contact(root, path, m);
  read_interactions(root, path, mat_index, contact, m);

  // [screen]: walls, feed, sinks and domain from the plant's own terms.
  const CaseContext ctx{path, std::filesystem::path(path).parent_path(), &mat_index, &m,
                        &c.warnings};
  if (screen) {
    TomlReader sr(*root.table("screen"), "screen", path);
    sr.string("materials", "");
    build_roller_screen(ctx, sr, m, c.screen);
    sr.finish();
  }

  // [[particle]]
  std::vector<MaterialUse> particle_mats;
  for_each_entry(root, "particle", path, [&](TomlReader& r, std::size_t) {
    ParticleInit pi;
    pi.material = material_ref(ctx, r, "material");
    pi.radius = r.positive("radius");
    pi.pos = r.vec3("position");
    pi.vel = r.vec3("velocity", Vec3{});
    pi.omega = r.vec3("angular_velocity", Vec3{});
    pi.fixed = r.boolean("fixed_velocity", false);
    for (int a = 0; a < 3; ++a)
      if (pi.pos[a] < m.domain_min[a] || pi.pos[a] > m.domain_max[a])
        r.fail("position", "the particle lies outside the domain",
               "move it inside [domain] min/max or enlarge the domain");
    particle_mats.push_back({pi.material, path, r.line(), r.key_path("material")});
    c.particles.push_back(pi);
  });

  // [[wall]], [[factory]], [[sink]]
  std::vector<MaterialUse> wall_mats;
  for_each_entry(root, "wall", path, [&](TomlReader& r, std::size_t) {
    const std::uint16_t mat = read_wall(ctx, r);
    wall_mats.push_back({mat, path, r.line(), r.key_path("material")});
  });
  for_each_entry(root, "factory", path, [&](TomlReader& r, std::size_t k) {
    read_factory(ctx, r, k);
    particle_mats.push_back({m.factories.back().material, path, r.line(), r.key_path("material")});
  });
  for_each_entry(root, "sink", path, [&](TomlReader& r, std::size_t) { read_sink(ctx, r); });

  read_output(root, path, c);
  root.finish();

  check_pairs(m, path, particle_mats, wall_mats);
  compile_model(c, path, sim, periodic_line, wall_mats);
  check_placed_overlaps(m, c.particles, particle_mats);
  return c;
}

}  // namespace pdem
