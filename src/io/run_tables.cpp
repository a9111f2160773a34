// SPDX-License-Identifier: Apache-2.0
#include "io/run_tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "core/pair_forces.hpp"
#include "core/step.hpp"
#include "core/wall_contacts.hpp"
#include "pelletdem/version.hpp"
#include "physics/precision.hpp"

namespace pdem {
namespace {

// Metres as millimetres the way the case gave them: rounded to the nanometre, so that 18 mm read
// as 0.018 m comes back as 18, not 18.000000000000004.
double to_mm(double m) {
  return std::round(m * 1e9) / 1e6;
}

// A deck's section as run.json lists it (an upper deck's has no stream: what passes it falls
// onto the lower deck).
nlohmann::json section_json(const ScreenSection& sec, bool with_stream) {
  std::vector<double> gaps_mm;
  for (double g : sec.gaps) gaps_mm.push_back(to_mm(g));
  nlohmann::json j = {{"name", sec.name},
                      {"length_m", sec.length},
                      {"built_length_m", sec.built_length},
                      {"gaps_mm", gaps_mm},
                      {"roll_diameter_mm", to_mm(sec.roll_diameter)},
                      {"speed_rpm", sec.speed_rpm},
                      {"rolls", sec.rolls}};
  if (with_stream) j["stream"] = sec.stream;
  return j;
}

}  // namespace

std::string classes_csv(const Model& m, const State& s) {
  std::string t =
      "factory,class,diameter_mm,lower_mm,upper_mm,target_mass_fraction,inserted_count,"
      "inserted_kg,inserted_mass_fraction\n";
  for (std::size_t f = 0; f < m.factories.size(); ++f) {
    const Factory& fac = m.factories[f];
    const FactoryState& fs = s.factories[f];
    for (std::size_t k = 0; k < fac.classes.size(); ++k) {
      const SizeClass& c = fac.classes[k];
      t += fmt::format("{},{},{:.6g},{:.6g},{:.6g},{:.9g},{},{:.9g},{:.9g}\n", fac.name,
                       fac.class_offset + static_cast<int>(k), 1e3 * c.diameter, 1e3 * c.lower,
                       1e3 * c.upper, c.mass_fraction, fs.class_count[k], fs.class_kg[k],
                       fs.inserted_kg > 0 ? fs.class_kg[k] / fs.inserted_kg : 0.0);
    }
  }
  return t;
}

std::string streams_csv(const Case& kase, const State& s) {
  const Model& m = kase.model;
  // A screen's table also gives each row as t/h per whole screen (the slice's rate scaled by
  // width over simulated width), so that no one rescales by hand.
  const ScreenInfo& si = kase.screen;
  const bool screen = si.present && si.simulated_width > 0.0;
  const double to_screen_tph = screen ? 3.6 * si.width / si.simulated_width : 0.0;
  std::string t = std::string("t_start,t_end,sink,class,diameter_mm,mass_kg,count") +
                  (screen ? ",screen_tph\n" : "\n");
  const double w = m.output.streams_interval;
  // At least one bin, however long the interval against the run (a run shorter than a
  // billionth of its interval would round to none). The last step ends up to a step past the
  // duration: that sliver joins the last bin instead of making a bin of its own.
  const std::size_t nbin =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil((s.time - m.dt) / w - 1e-9)));
  const std::size_t ncls = m.classes.size() + 1;  // last column: particles without a class
  for (std::size_t k = 0; k < m.sinks.size(); ++k) {
    std::vector<double> kg(nbin * ncls, 0.0);
    std::vector<std::uint64_t> cnt(nbin * ncls, 0);
    for (const auto& rec : s.sinks[k].records) {
      const std::size_t b = std::min(nbin - 1, static_cast<std::size_t>(rec.time / w));
      const std::size_t c =
          rec.size_class >= 0 ? static_cast<std::size_t>(rec.size_class) : ncls - 1;
      kg[b * ncls + c] += rec.mass;
      cnt[b * ncls + c] += 1;
    }
    for (std::size_t b = 0; b < nbin; ++b)
      for (std::size_t c = 0; c < ncls; ++c) {
        if (c + 1 == ncls && cnt[b * ncls + c] == 0) continue;
        const double dmm = c + 1 < ncls ? 1e3 * m.classes[c].diameter : 0.0;
        const double t0 = static_cast<double>(b) * w;
        const double t1 = std::min(s.time, t0 + w);
        t += fmt::format("{:.6g},{:.6g},{},{},{:.6g},{:.9g},{}", t0, t1, m.sinks[k].name,
                         c + 1 < ncls ? static_cast<long>(c) : -1L, dmm, kg[b * ncls + c],
                         cnt[b * ncls + c]);
        if (screen)
          t += fmt::format(",{:.6g}", t1 > t0 ? kg[b * ncls + c] / (t1 - t0) * to_screen_tph : 0.0);
        t += '\n';
      }
  }
  return t;
}

std::string collected_csv(const Case& c, const State& s) {
  const Model& m = c.model;
  const bool upper = c.screen.upper_deck.present;
  std::string t = upper ? "t,id,sink,class,diameter_mm,mass_kg,x,y,z,through_upper\n"
                        : "t,id,sink,class,diameter_mm,mass_kg,x,y,z\n";
  for (std::size_t k = 0; k < m.sinks.size(); ++k)
    for (const auto& r : s.sinks[k].records) {
      t += fmt::format("{:.9g},{},{},{},{:.6g},{:.9g},{:.9g},{:.9g},{:.9g}", r.time, r.id,
                       m.sinks[k].name, r.size_class, 1e3 * r.diameter, r.mass, r.pos.x, r.pos.y,
                       r.pos.z);
      t += upper ? fmt::format(",{}\n", (r.flags & k_through_upper) ? 1 : 0) : "\n";
    }
  return t;
}

nlohmann::json run_json(const Case& c, const State& s, const RunSummary& r, int threads,
                        const char* status) {
  const Model& m = c.model;
  double in_domain_kg = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    if (!(s.p.flags[i] & k_removed)) in_domain_kg += s.p.mass[i];
  nlohmann::json collected = nlohmann::json::object(), collected_kg = nlohmann::json::object();
  std::uint64_t ncollected = 0;
  for (std::size_t k = 0; k < m.sinks.size(); ++k) {
    collected[m.sinks[k].name] = s.sinks[k].count;
    collected_kg[m.sinks[k].name] = s.sinks[k].kg;
    ncollected += s.sinks[k].count;
  }
  const std::uint64_t in_domain = particles_in_domain(s);
  nlohmann::json j;
  j["version"] = k_version;
  j["case"] = m.source;
  j["case_hash"] = c.hash;
  j["status"] = status;
  j["steps"] = r.steps;
  j["dt"] = m.dt;
  j["rayleigh_time"] = c.rayleigh_time;
  j["dt_fraction_of_rayleigh"] = c.rayleigh_time > 0 ? m.dt / c.rayleigh_time : 0.0;
  j["dt_rule"] = c.dt_rule;
  j["duration"] = m.duration;
  j["simulated_time"] = s.time;
  j["particle_steps"] = r.particle_steps;
  j["wall_seconds"] = r.wall_seconds;
  j["particle_steps_per_second"] = r.wall_seconds > 0 ? r.particle_steps / r.wall_seconds : 0.0;
  j["threads"] = threads;
  j["pair_kernel"] = pair_kernel_name(PairKernel::block);  // which vector width ran the pairs
  // The contact law's coefficients: "mixed" (rounded to float, physics/precision.hpp) or "double"
  // (a build with -DPDEM_LAW_DOUBLE=ON).
  j["law_precision"] = std::is_same_v<LawCoef, CoefDouble> ? "double" : "mixed";
  // Whether the large arrays got huge pages (core/big_vector.hpp): "madvise" or "always" yes.
  j["transparent_huge_pages"] = huge_page_mode();
  j["neighbour_rebuilds"] = s.rebuilds;
  j["skin"] = m.skin;
  j["skin_steps"] = m.skin_steps;
  j["skin_check"] = m.skin_check_local ? "local" : "global";
  j["lists_kept"] = s.lists_kept;
  // Steps whose first pass also did the analytic walls (State::walls_fused; the others: rebuilds
  // forced by insertions or by the particles' shares missing).
  j["walls_in_first_pass"] = s.walls_in_first_pass;
  j["pairs_in_first_pass"] = s.pairs_in_first_pass;
  // The fused pair passes: each thread's busy seconds, and the share of the slowest thread's
  // time the others spent waiting for it (0: even; the shares follow the measured time).
  {
    const ShareTiming& st = s.share_timing;
    j["thread_busy_seconds"] = st.busy_total;
    double sum = 0.0;
    for (const double b : st.busy_total) sum += b;
    const auto nt = static_cast<double>(st.busy_total.size());
    j["thread_wait_fraction"] =
        st.slowest_total > 0.0 && nt > 1.0 ? 1.0 - sum / (nt * st.slowest_total) : 0.0;
  }
  j["engine_bytes"] = engine_bytes(s);
  {  // the physics as the case gave it, for the report and for whoever reruns it
    nlohmann::json mats = nlohmann::json::array(), inter = nlohmann::json::array();
    for (const Material& mat : m.materials)
      mats.push_back({{"name", mat.name},
                      {"density", mat.density},
                      {"poisson", mat.poisson},
                      {"youngs_modulus", mat.youngs_modulus},
                      {"shear_modulus", mat.shear_modulus}});
    for (std::size_t a = 0; a < m.nmat(); ++a)
      for (std::size_t b = a; b < m.nmat(); ++b) {
        if (!m.pair_defined[a * m.nmat() + b]) continue;
        const PairParams& pp = m.pair(a, b);
        inter.push_back({{"pair", {m.materials[a].name, m.materials[b].name}},
                         {"restitution", pp.restitution},
                         {"static_friction", pp.mu_s},
                         {"rolling_friction", pp.mu_r},
                         {"surface_energy", pp.gamma},
                         {"cohesion_energy_density", pp.cohesion},
                         {"e_star", pp.e_star},
                         {"g_star", pp.g_star}});
      }
    j["contact"] = {{"model", k_normal_names[static_cast<int>(m.normal)]},
                    {"rolling", k_rolling_names[static_cast<int>(m.rolling)]},
                    {"materials", mats},
                    {"interactions", inter}};
  }
  j["particles"] = in_domain;
  j["balance"] = {
      {"inserted", s.balance.inserted},
      {"in_domain", in_domain},
      {"lost", s.balance.lost},
      {"collected", collected},
      {"inserted_kg", s.balance.inserted_kg},
      {"in_domain_kg", in_domain_kg},
      {"lost_kg", s.balance.lost_kg},
      {"collected_kg", collected_kg},
      {"crushed", s.balance.crushed},
      {"crushed_kg", s.balance.crushed_kg},
      {"exact", s.balance.inserted == in_domain + s.balance.lost + ncollected + s.balance.crushed}};
  nlohmann::json crushed = nlohmann::json::array();
  for (const CrushRecord& cr : s.crushed)
    crushed.push_back({{"time", cr.time},
                       {"id", cr.id},
                       {"diameter_mm", 1e3 * cr.diameter},
                       {"mass_kg", cr.mass},
                       {"position", {cr.pos.x, cr.pos.y, cr.pos.z}},
                       {"speed", norm(cr.vel)},
                       {"overlap_fraction", cr.overlap_fraction},
                       {"partner_id", cr.partner_id},
                       {"partner_diameter_mm", 1e3 * cr.partner_diameter}});
  j["crushed"] = std::move(crushed);
  j["guard_overlap_action"] =
      m.guard_overlap_action == Model::OverlapAction::crush ? "crush" : "stop";
  nlohmann::json fac = nlohmann::json::array();
  for (std::size_t f = 0; f < m.factories.size(); ++f)
    fac.push_back({{"name", m.factories[f].name},
                   {"target_kg",
                    m.factories[f].mass_rate * std::max(0.0, std::min(s.time, m.factories[f].stop) -
                                                                 s.factories[f].owed_from)},
                   {"inserted_kg", s.factories[f].inserted_kg},
                   {"inserted", s.factories[f].inserted},
                   {"shortfall_kg", s.factories[f].shortfall_kg}});
  j["factories"] = fac;
  j["streams_interval"] = m.output.streams_interval;
  if (c.screen.present) {
    const ScreenInfo& si = c.screen;
    nlohmann::json streams = nlohmann::json::array(), sections = nlohmann::json::array();
    for (const auto& st : si.streams) streams.push_back({{"sink", st.sink}, {"kind", st.kind}});
    for (const auto& sec : si.sections) sections.push_back(section_json(sec, true));
    j["screen"] = {{"domain", si.domain},
                   {"width_m", si.width},
                   {"simulated_width_m", si.simulated_width},
                   {"sector_factor", si.sector_factor},
                   {"feed_tph", si.feed_tph},
                   {"inclination_deg", si.inclination_deg},
                   {"fines_below_mm", to_mm(si.fines_below)},
                   {"coarse_above_mm", to_mm(si.coarse_above)},
                   {"rolls", si.rolls},
                   {"deck_length_m", si.deck_length},
                   {"streams", streams},
                   {"sections", sections}};
    if (si.upper_deck.present) {
      const UpperDeckInfo& u = si.upper_deck;
      nlohmann::json us = nlohmann::json::array();
      for (const auto& sec : u.sections) us.push_back(section_json(sec, false));
      j["screen"]["upper_deck"] = {{"kind", u.kind},       {"inclination_deg", u.inclination_deg},
                                   {"height_m", u.height}, {"start_m", u.start},
                                   {"rolls", u.rolls},     {"deck_length_m", u.deck_length},
                                   {"sections", us}};
    }
    if (si.car.present) {
      const CarInfo& k = si.car;
      nlohmann::json hearth = nlohmann::json::array();  // the hearth factory's classes
      for (const auto& f : m.factories)
        if (f.name == "hearth")
          for (std::size_t q = 0; q < f.classes.size(); ++q)
            hearth.push_back(f.class_offset + static_cast<int>(q));
      j["screen"]["car"] = {{"speed_m_s", k.speed},
                            {"bed_height_m", k.bed_height},
                            {"floor_z_m", k.floor_z},
                            {"x_start_m", k.x_start},
                            {"x_end_m", k.x_end},
                            {"discharge_x_m", k.discharge_x},
                            {"hearth_height_m", k.hearth_height},
                            {"hold_length_m", k.hold_length},
                            {"hearth_classes", hearth},
                            {"windows", k.windows},
                            {"window_length_m", k.window_length},
                            {"window_x0_m", k.window_x0},
                            {"y_min_m", m.domain_min.y},
                            {"y_max_m", m.domain_max.y},
                            {"periodic_y", m.periodic[1]},
                            {"slab_m", k.slab},
                            {"measure_from_s", k.measure_from},
                            {"measure_interval_s", k.measure_interval},
                            {"gas_velocity_m_s", k.gas_velocity},
                            {"gas_viscosity_pa_s", k.gas_viscosity},
                            {"gas_density_kg_m3", k.gas_density},
                            {"sphericity", k.sphericity},
                            {"tortuosity_exponent", k.tortuosity_exponent},
                            {"particles_csv", m.output.particles_csv}};
    }
    if (!si.plant.empty()) {
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
      nlohmann::json figs = nlohmann::json::array();
      for (const auto& f : si.plant)
        figs.push_back({{"key", f.key},
                        {"value", num(f.value)},
                        {"low", num(f.low)},
                        {"high", num(f.high)},
                        {"note", f.note}});
      j["screen"]["plant"] = {{"source", si.plant_source}, {"figures", figs}};
    }
  }
  nlohmann::json t = nlohmann::json::object();
  for (int ph = 0; ph < k_phase_count; ++ph) t[k_phase_names[ph]] = s.phase_seconds[ph];
  j["timings"] = t;
  j["warnings"] = c.warnings;
  return j;
}

}  // namespace pdem
