// SPDX-License-Identifier: Apache-2.0
#include "support/report_fixtures.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "analysis/screen_kpis.hpp"
#include "core/particles.hpp"
#include "geometry/walls.hpp"
#include "io/case_file.hpp"
#include "io/vtk_writer.hpp"
#include "report/screen_drawing.hpp"

namespace pdem::test {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double k_pi = 3.14159265358979323846;

// A small deterministic generator: uniform in [0, 1).
struct Rng {
  std::uint64_t s;
  double operator()() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
  }
};

double logistic(double x) {
  return 1.0 / (1.0 + std::exp(x));
}

// Fractions of a class of d mm reaching undersize, onsize_14, onsize_18, oversize.
std::vector<double> split(double d) {
  const double under = 0.97 * logistic((d - 8.3) / 0.35);
  const double r1 = 1.0 - under, on14 = r1 * logistic((d - 13.2) / 0.5);
  const double r2 = r1 - on14, on18 = r2 * logistic((d - 17.0) / 0.6);
  return {under, on14, on18, r2 - on18};
}

struct Deck {
  double c = std::cos(15.0 * k_pi / 180.0), s = std::sin(15.0 * k_pi / 180.0);
  Vec3 world(double xd, double y, double zd) const {
    return {xd * c + zd * s, y, -xd * s + zd * c};
  }
};

// Writes the frames; returns the number of pellets in the particle frame.
long long write_frames(const fs::path& dir, const std::vector<double>& class_d,
                       const std::vector<double>& class_frac) {
  const Deck deck;
  const double width = 0.3, r_roll = 0.0375;
  std::vector<CylinderWall> rolls;
  std::vector<double> roll_x;
  double xd = 0.0;
  for (int k = 0; k < 19; ++k) {
    CylinderWall c;
    c.center = deck.world(xd, 0.5 * width, -r_roll);
    c.axis = {0.0, 1.0, 0.0};
    c.radius = r_roll;
    c.half_length = 0.5 * width;
    c.omega = 80.0 * 2 * k_pi / 60.0;
    rolls.push_back(c);
    roll_x.push_back(xd);
    xd += 2 * r_roll + (k < 12 ? 0.0088 : k < 15 ? 0.014 : 0.018);
  }
  const double beta = 15.0 * k_pi / 180.0;
  RectWall belt;
  belt.normal = {-std::sin(beta), 0.0, std::cos(beta)};
  belt.u = {std::cos(beta), 0.0, std::sin(beta)};
  belt.center = Vec3{-0.04, 0.5 * width, 0.3} - belt.u * 0.3;
  belt.half_u = 0.3;
  belt.half_v = 0.5 * width;
  std::vector<RectWall> rects{belt};
  VtkWalls walls{{}, rects, {}, rolls, {}};

  // Pellets: a bed thinning down the deck, fines gone past the undersize section, a few falling
  // through the gaps and a stream from the belt's head.
  Particles p;
  Rng rng{42};
  auto diameter = [&](double min_d) {
    for (;;) {
      double u = rng(), acc = 0.0;
      for (std::size_t c = 0; c < class_d.size(); ++c) {
        acc += class_frac[c];
        if (u <= acc || c + 1 == class_d.size()) {
          if (class_d[c] >= min_d) return std::pair{class_d[c], static_cast<int>(c)};
          break;
        }
      }
    }
  };
  auto add = [&](const Vec3& x, double d_mm, int cls) {
    const std::size_t i = p.size();
    p.resize(i + 1);
    p.id[i] = static_cast<std::uint32_t>(i);
    p.size_class[i] = cls;
    p.radius[i] = 0.5e-3 * d_mm;
    p.pos[i] = x;
  };
  const double length = xd;
  for (int k = 0; k < 3600; ++k) {
    const double t = std::pow(rng(), 1.4);  // more pellets near the feed
    const double along = t * length;
    const double min_d = along > roll_x[15] ? 13.0 : along > roll_x[12] ? 7.5 : 0.0;
    const auto [d, cls] = diameter(min_d);
    const double layer = std::floor(rng() * (2.6 - 2.0 * t)) * 0.011;
    add(deck.world(along, rng() * width, 0.5e-3 * d + layer + 0.002 * rng()), d, cls);
  }
  for (int k = 0; k < 140; ++k) {  // fines falling through the undersize gaps
    const int g = static_cast<int>(rng() * 11.99);
    const auto [d, cls] = diameter(0.0);
    if (d > 8.5) continue;
    const double gx = 0.5 * (roll_x[g] + roll_x[g + 1]);
    add(deck.world(gx, rng() * width, -0.05 - 0.35 * rng()), d, cls);
  }
  for (int k = 0; k < 120; ++k) {  // the stream from the belt's head
    const double s = rng() * 0.25, drop = 4.9 * s * s;
    const auto [d, cls] = diameter(0.0);
    add(Vec3{-0.04 + 0.36 * std::cos(beta) * s, rng() * width,
             0.3 + 0.36 * std::sin(beta) * s - drop},
        d, cls);
  }
  VtkSeries vtk(dir);
  // Two earlier frames with the same pellets a little further up the deck (for the animation).
  for (const double t : {28.0, 29.0}) {
    Particles q = p;
    for (auto& x : q.pos) x = x - deck.world(0.01 * (30.0 - t), 0.0, 0.0);
    vtk.write_particles(t, q);
  }
  vtk.write_particles(30.0, p);
  vtk.write_walls(30.0, walls);
  return static_cast<long long>(p.size());
}

}  // namespace

fs::path make_report_run(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const double width = 1.8, sim = 0.3, feed_tph = 130.0, duration = 30.0, bin = 0.5;
  const double feed_kg_s = feed_tph / 3.6 * sim / width;
  const double density = 3500.0;
  // The drawing a run writes at its start, here of the shipped base screen.
  const Case base = load_case((fs::path(PDEM_SOURCE_DIR) / "cases" / "base_case.toml").string());
  std::ofstream(dir / "screen.svg") << report::screen_drawing_svg(base.model, base.screen) << "\n";
  // 36 classes from 5.9 to 22 mm, log-normal feed about 11.5 mm.
  std::vector<double> d, frac;
  double sum = 0.0;
  for (int c = 0; c < 36; ++c) {
    d.push_back(5.9 * std::pow(22.0 / 5.9, (c + 0.5) / 36.0));
    const double z = std::log(d.back() / 11.5) / 0.28;
    frac.push_back(std::exp(-0.5 * z * z));
    sum += frac.back();
  }
  for (double& f : frac) f /= sum;
  auto pellet_kg = [&](double dmm) { return density * k_pi / 6.0 * std::pow(1e-3 * dmm, 3); };

  std::ofstream cl(dir / "classes.csv");
  cl << "factory,class,diameter_mm,lower_mm,upper_mm,target_mass_fraction,inserted_count,"
        "inserted_kg,inserted_mass_fraction\n";
  for (std::size_t c = 0; c < d.size(); ++c) {
    const double kg = frac[c] * feed_kg_s * duration;
    cl << fmt::format("feed,{},{:.6g},{:.6g},{:.6g},{:.9g},{},{:.9g},{:.9g}\n", c, d[c],
                      5.9 * std::pow(22.0 / 5.9, static_cast<double>(c) / 36.0),
                      5.9 * std::pow(22.0 / 5.9, static_cast<double>(c + 1) / 36.0), frac[c],
                      std::llround(kg / pellet_kg(d[c])), kg, frac[c]);
  }
  cl.close();

  const char* sinks[] = {"spill", "undersize", "onsize_14", "onsize_18", "oversize"};
  json collected = json::object(), collected_kg = json::object();
  for (const char* s : sinks) collected[s] = 0, collected_kg[s] = 0.0;
  std::ofstream st(dir / "streams.csv");
  st << "t_start,t_end,sink,class,diameter_mm,mass_kg,count\n";
  Rng rng{11};
  for (int b = 0; b < static_cast<int>(duration / bin); ++b) {
    const double t0 = b * bin;
    const double ramp = std::clamp((t0 - 3.0) / 2.0, 0.0, 1.0);
    const double wobble = 1.0 + 0.06 * (rng() - 0.5);
    for (int s = 0; s < 5; ++s)
      for (std::size_t c = 0; c < d.size(); ++c) {
        const double kg =
            s == 0 ? 0.0 : feed_kg_s * bin * frac[c] * split(d[c])[s - 1] * ramp * wobble;
        const auto n = std::llround(kg / pellet_kg(d[c]));
        st << fmt::format("{},{},{},{},{:.6g},{:.9g},{}\n", t0, t0 + bin, sinks[s], c, d[c], kg, n);
        collected[sinks[s]] = collected[sinks[s]].get<long long>() + n;
        collected_kg[sinks[s]] = collected_kg[sinks[s]].get<double>() + kg;
      }
  }
  st.close();
  const long long in_domain = write_frames(dir, d, frac);

  long long n_out = 0;
  double kg_out = 0.0;
  for (const char* s : sinks)
    n_out += collected[s].get<long long>(), kg_out += collected_kg[s].get<double>();
  json sections = json::array();
  const std::pair<const char*, std::pair<int, double>> secs[] = {
      {"undersize", {12, 8.8}}, {"onsize_14", {3, 14.0}}, {"onsize_18", {3, 18.0}}};
  for (const auto& [name, sec] : secs)
    sections.push_back(
        {{"name", name},
         {"stream", name},
         {"length_m", sec.first * (75.0 + sec.second) / 1e3},
         {"built_length_m", sec.first * (75.0 + sec.second) / 1e3},
         {"gaps_mm", std::vector<double>(static_cast<std::size_t>(sec.first), sec.second)},
         {"roll_diameter_mm", 75.0},
         {"rolls", sec.first},
         {"speed_rpm", 80.0}});
  json streams = json::array();
  for (const char* s : sinks) {
    const std::string name = s;
    streams.push_back({{"sink", name}, {"kind", name.starts_with("onsize") ? "onsize" : name}});
  }
  const json run = {{"version", "0.1.0"},
                    {"case", "cases/synthetic_slice300.toml"},
                    {"case_hash", "0123456789abcdef"},
                    {"status", "complete"},
                    {"steps", 279180},
                    {"dt", 1.0746e-4},
                    {"rayleigh_time", 4.2984e-4},
                    {"dt_fraction_of_rayleigh", 0.25},
                    {"duration", duration},
                    {"simulated_time", duration},
                    {"particle_steps", 9.1e8},
                    {"wall_seconds", 2745.0},
                    {"particle_steps_per_second", 9.1e8 / 2745.0},
                    {"threads", 16},
                    {"neighbour_rebuilds", 5120},
                    {"skin", 6.0e-4},
                    {"contact",
                     {{"model", "hertz_mindlin_jkr"},
                      {"rolling", "constant_torque"},
                      {"materials",
                       {{{"name", "pellet"},
                         {"density", 3150.0},
                         {"poisson", 0.25},
                         {"youngs_modulus", 4.5e6},
                         {"shear_modulus", 1.8e6}}}},
                      {"interactions",
                       {{{"pair", {"pellet", "pellet"}},
                         {"restitution", 0.05},
                         {"static_friction", 0.3},
                         {"rolling_friction", 0.1},
                         {"surface_energy", 1.5},
                         {"e_star", 2.4e6}}}}}},
                    {"particles", in_domain},
                    {"balance",
                     {{"inserted", in_domain + n_out},
                      {"in_domain", in_domain},
                      {"lost", 0},
                      {"collected", collected},
                      {"inserted_kg", kg_out + 60.0},
                      {"in_domain_kg", 60.0},
                      {"lost_kg", 0.0},
                      {"collected_kg", collected_kg},
                      {"exact", true}}},
                    {"factories", json::array({{{"name", "feed"},
                                                {"target_kg", feed_kg_s * duration},
                                                {"inserted_kg", feed_kg_s * duration},
                                                {"inserted", in_domain + n_out},
                                                {"shortfall_kg", 0.0}}})},
                    {"streams_interval", bin},
                    {"screen",
                     {{"domain", "slice"},
                      {"width_m", width},
                      {"simulated_width_m", sim},
                      {"sector_factor", 11.0},
                      {"feed_tph", feed_tph},
                      {"inclination_deg", 15.0},
                      {"fines_below_mm", 8.0},
                      {"coarse_above_mm", 18.0},
                      {"rolls", 19},
                      {"deck_length_m", 1.5516},
                      {"streams", streams},
                      {"sections", sections},
                      {"plant",
                       {{"source", "the fixture's plant"},
                        {"figures", json::array({{{"key", "return_rate"},
                                                  {"value", 0.1152},
                                                  {"low", 0.086},
                                                  {"high", 0.144},
                                                  {"note", "daily mean"}},
                                                 {{"key", "onsize_share_8_16mm"},
                                                  {"value", nullptr},
                                                  {"low", 0.8},
                                                  {"high", nullptr},
                                                  {"note", ""}}})}}}}},
                    {"timings",
                     {{"gather", 120.0},
                      {"integrate", 310.0},
                      {"pair_forces", 1650.0},
                      {"rebuild", 240.0},
                      {"wall_forces", 425.0}}},
                    {"warnings", json::array()}};
  std::ofstream(dir / "run.json") << run.dump(2) << "\n";
  // collected.csv at 20 s (inside the steady window): under each of the 12 undersize gaps
  // 1 g pellets of 6.0, 6.5, 7.0 and 7.5 mm; 2 g pellets of 12 mm under the first 14 mm gap
  // (gap 13); 20 mm ones past the deck's end (oversize). Each falls straight down from its gap.
  {
    const double c15 = std::cos(15.0 * 3.14159265358979323846 / 180.0);
    auto gap_mid = [](int g) {  // x' of gap g (1-based): roll centres 75 mm + the gap apart
      double x = 0.0, prev = 0.0;
      for (int k = 1; k <= g; ++k) {
        const double gap = k <= 12 ? 8.8 : k <= 15 ? 14.0 : 18.0;
        prev = x;
        x += 0.075 + gap * 1e-3;
      }
      return 0.5 * (prev + x);
    };
    std::string col = "t,id,sink,class,diameter_mm,mass_kg,x,y,z\n";
    int id = 100000;
    for (int g = 1; g <= 12; ++g)
      for (double dmm : {6.0, 6.5, 7.0, 7.5})
        col += fmt::format("20,{},undersize,0,{},0.001,{},0,-0.3\n", id++, dmm, gap_mid(g) * c15);
    for (int k = 0; k < 6; ++k)
      col += fmt::format("20,{},onsize_14,5,12,0.002,{},0,-0.3\n", id++, gap_mid(13) * c15);
    for (int k = 0; k < 3; ++k)
      col += fmt::format("20,{},oversize,9,20,0.004,{},0,-0.3\n", id++, 1.7 * c15);
    std::ofstream(dir / "collected.csv") << col;
  }
  std::string warning;
  screen_kpis(dir, &warning);
  return dir;
}

fs::path make_report_study(const fs::path& dir, const std::string& exe) {
  fs::remove_all(dir);
  fs::create_directories(dir / "runs" / "run_1");
  std::ofstream(dir / "runs" / "run_1" / "run.json")
      << R"({"version": "0.1.0", "case": "cases/study/run_1.toml", "status": "complete",
             "steps": 1000, "dt": 1e-4, "duration": 0.1, "simulated_time": 0.1,
             "wall_seconds": 2.5, "particle_steps_per_second": 4.0e5, "threads": 2,
             "balance": {"inserted": 10, "in_domain": 10, "lost": 0, "collected": {},
                         "inserted_kg": 0.03, "in_domain_kg": 0.03, "lost_kg": 0.0,
                         "collected_kg": {}, "exact": true}})";
  Rng rng{2024};
  // As `doe run` writes it: factor comments, std_order, run_order, factors, responses.
  std::string csv =
      "# factor A = gap_mm: screen.sections.undersize.gap_mm [8.5, 9]\n"
      "# factor B = speed_rpm: screen.speed_rpm [70, 90]\n"
      "std_order,run_order,gap_mm,speed_rpm,feed_tph,inclination_deg,onsize_tph,fre\n";
  for (int k = 0; k < 16; ++k) {
    const int i = (5 * k + 3) % 16;  // run order k + 1 holds standard order i + 1
    double z[4];
    for (int j = 0; j < 4; ++j) z[j] = (i >> j) & 1 ? 1.0 : -1.0;
    const double onsize = 62.0 + 4.0 * z[0] - 3.0 * z[1] + 8.0 * z[2] - 1.5 * z[3] +
                          2.5 * z[0] * z[2] + 1.2 * (rng() - 0.5);
    const double fre = 0.86 + 0.05 * z[0] - 0.02 * z[1] - 0.04 * z[2] + 0.012 * z[0] * z[1] +
                       0.004 * (rng() - 0.5);
    csv += fmt::format("{},{},{},{},{},{},{:.4f},{:.5f}\n", i + 1, k + 1, z[0] < 0 ? 8.5 : 9.0,
                       z[1] < 0 ? 70 : 90, z[2] < 0 ? 110 : 150, z[3] < 0 ? 12 : 18, onsize, fre);
  }
  std::ofstream(dir / "results.csv") << csv;
  const std::string factors =
      " --factor gap_mm --factor speed_rpm --factor feed_tph --factor inclination_deg";
  for (const auto& [response, extra] :
       {std::pair{"onsize_tph", " --max-order 2"}, std::pair{"fre", ""}}) {
    const fs::path out = dir / "analysis" / response;
    const std::string cmd = fmt::format(
        "\"{}\" doe analyze \"{}\" --response {}{}{} --quiet --out \"{}\" > \"{}\" 2>&1", exe,
        (dir / "results.csv").string(), response, factors, extra, out.string(),
        (dir / ("analyze_" + std::string(response) + ".log")).string());
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("doe analyze failed: " + cmd);
  }
  fs::create_directories(dir / "optimize");
  std::ofstream(dir / "optimize" / "optimum.json") << R"json({
  "method": "models",
  "objective": {"response": "onsize_tph", "maximize": true},
  "limits": ["fre >= 0.85"],
  "feasible": true,
  "settings": [{"factor": "gap_mm", "coded": 1.0, "value": 9.0},
               {"factor": "speed_rpm", "coded": -1.0, "value": 70},
               {"factor": "feed_tph", "coded": 0.62, "value": 142.4},
               {"factor": "inclination_deg", "coded": -1.0, "value": 12}],
  "predictions": [{"response": "onsize_tph", "predicted": 79.1, "se": 0.31, "ci95": [78.3, 79.9]},
                  {"response": "fre", "predicted": 0.8502, "se": 0.0004, "ci95": [0.849, 0.851]}]
})json";
  // As `doe compare` writes it, for three screens (the first is the reference).
  std::ofstream(dir / "compare.json") << R"json({
  "columns": [{"label": "base", "dir": "out/compare/base_case"},
              {"label": "gap_9_0", "dir": "out/compare/gap_9_0"},
              {"label": "wet_feed", "dir": "out/compare/wet_feed"}],
  "rows": [
    {"index": "onsize_tph", "values": [103.9, 99.2, 95.0],
     "differences": [{"label": "gap_9_0", "delta": -4.7, "relative_percent": -4.52, "beyond_ci95": true},
                     {"label": "wet_feed", "delta": -8.9, "relative_percent": -8.57, "beyond_ci95": true}]},
    {"index": "fines_removal_efficiency", "values": [0.898, 0.931, 0.85],
     "differences": [{"label": "gap_9_0", "delta": 0.033, "relative_percent": 3.67, "beyond_ci95": true},
                     {"label": "wet_feed", "delta": -0.048, "relative_percent": -5.35, "beyond_ci95": false}]},
    {"index": "total_loss_tph", "values": [11.0, 14.2, null],
     "differences": [{"label": "gap_9_0", "delta": 3.2, "relative_percent": 29.1, "beyond_ci95": true},
                     {"label": "wet_feed", "delta": null, "relative_percent": null, "beyond_ci95": false}]}
  ]
})json";
  return dir;
}

}  // namespace pdem::test

namespace pdem::test {

std::filesystem::path make_report_calibration(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto write = [&](const fs::path& f, const std::string& text) {
    fs::create_directories(f.parent_path());
    std::ofstream(f) << text;
  };
  const double pi = 3.14159265358979323846;
  nlohmann::json rows = nlohmann::json::array();
  for (const char* model : {"hertz_mindlin", "hertz_mindlin_jkr"}) {
    const double angle = std::string(model) == "hertz_mindlin" ? 21.0 : 33.0;
    const std::string folder = std::string("angle_of_repose_") + model;
    rows.push_back({{"test", "angle_of_repose"},
                    {"quantity", "angle"},
                    {"model", model},
                    {"simulated", angle},
                    {"spread", 3.0},
                    {"target", 27.0},
                    {"difference", angle - 27.0},
                    {"unit", "deg"},
                    {"wall_s", 30.0},
                    {"note", "pile"},
                    {"run_folder", folder}});
    std::string prof = "sector,r_m,h_m,flank\n";
    for (int s = 0; s < 8; ++s)
      for (int k = 0; k < 20; ++k) {
        const double r = 0.0075 + 0.015 * k,
                     h = std::max(0.0, 0.12 - r * std::tan(angle * pi / 180.0));
        prof += std::to_string(s) + "," + std::to_string(r) + "," + std::to_string(h) + "," +
                (h > 0.036 && h < 0.096 ? "1" : "0") + "\n";
      }
    write(dir / folder / "pile_profile.csv", prof);
  }
  rows.push_back({{"test", "tumbling_40rpm"},
                  {"quantity", "shoulder_angle"},
                  {"model", "hertz_mindlin"},
                  {"simulated", 330.0},
                  {"spread", 5.0},
                  {"target", 330.0},
                  {"difference", 0.0},
                  {"unit", "deg"},
                  {"toe_angle", 150.0},
                  {"drum_radius_m", 0.1525},
                  {"rpm", 40.0},
                  {"regime", "rolling"},
                  {"run_folder", "tumbling_mill_40rpm_hertz_mindlin"}});
  // A bed in the lower part of the drum: rows at 5 s (and an earlier table the page skips).
  std::string parts = "t,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz,radius\n";
  int id = 0;
  for (double t : {4.75, 5.0})
    for (int a = 0; a < 40; ++a)
      for (int ring = 0; ring < 4; ++ring) {
        const double th = pi * (0.75 + 0.5 * a / 39.0), rr = 0.145 - 0.012 * ring;
        parts += std::to_string(t) + "," + std::to_string(id++ % 160) + ",0," +
                 std::to_string(rr * std::cos(th)) + "," + std::to_string(rr * std::sin(th)) +
                 ",0,0,0,0,0,0,0,0,-0.02,0,0,0,0.0055\n";
      }
  write(dir / "tumbling_mill_40rpm_hertz_mindlin" / "particles.csv", parts);
  rows.push_back({{"test", "compression"},
                  {"quantity", "young_modulus"},
                  {"model", "hertz_mindlin"},
                  {"simulated", 4.8e6},
                  {"spread", 5e4},
                  {"target", 4.5e6},
                  {"difference", 3e5},
                  {"unit", "Pa"},
                  {"run_folder", "compression_hertz_mindlin"}});
  std::string fd = "alpha_m,force_N,hertz_fit_N\n-2e-05,0,0\n";
  for (int k = 1; k <= 30; ++k) {
    const double a = 2e-5 * k, f = 4.8e6 * std::sqrt(0.011) * std::pow(a, 1.5) / 3.0;
    fd += std::to_string(a) + "," + std::to_string(0.98 * f) + "," + std::to_string(f) + "\n";
  }
  write(dir / "compression_hertz_mindlin" / "force_deformation.csv", fd);
  rows.push_back({{"test", "handling_bench"},
                  {"quantity", "pile_height"},
                  {"model", "hertz_mindlin_jkr"},
                  {"simulated", 119.0},
                  {"spread", 12.0},
                  {"target", nullptr},
                  {"difference", nullptr},
                  {"unit", "mm"},
                  {"run_folder", "handling_bench_hertz_mindlin_jkr"}});
  std::string bench = "band,x_m,h_m,flank\n";
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < 15; ++k) {
      const double x = 0.31 + 0.02 * k, h = std::max(0.0, 0.12 - std::abs(x - 0.42) * 0.8);
      bench += std::to_string(b) + "," + std::to_string(x) + "," + std::to_string(h) + ",0\n";
    }
  write(dir / "handling_bench_hertz_mindlin_jkr" / "bench_profile.csv", bench);
  write(dir / "calibration.json", nlohmann::json{{"rigs", rows}}.dump(2));
  return dir;
}

}  // namespace pdem::test
