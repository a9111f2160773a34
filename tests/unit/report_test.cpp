// SPDX-License-Identifier: Apache-2.0
// Browser reports: the VTK reader, the screen picture, and the run and study pages' content
// (the headless-browser check is tests/regression/report_browser_test.cpp).
#include "report/report.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/particles.hpp"
#include "io/vtk_writer.hpp"
#include "report/html.hpp"
#include "report/snapshot.hpp"
#include "report/vtp.hpp"
#include "support/cli.hpp"
#include "support/report_fixtures.hpp"

namespace {

namespace fs = std::filesystem;
using namespace pdem::report;

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / "pdem_report_unit" / name;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

// Sets an environment variable for one scope.
struct ScopedEnv {
  std::string name;
  std::optional<std::string> old;
  ScopedEnv(std::string n, const std::string& value) : name(std::move(n)) {
    if (const char* v = std::getenv(name.c_str())) old = v;
    setenv(name.c_str(), value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old)
      setenv(name.c_str(), old->c_str(), 1);
    else
      unsetenv(name.c_str());
  }
};

TEST(ReportVtp, ReadsBackWhatTheWriterWrote) {
  const fs::path dir = temp("vtp");
  fs::remove_all(dir);
  pdem::Particles p;
  p.resize(3);
  for (std::size_t i = 0; i < 3; ++i) {
    p.id[i] = static_cast<std::uint32_t>(10 - i);  // written sorted by id: reversed
    p.radius[i] = 0.001 * static_cast<double>(i + 3);
    p.pos[i] = {0.1 * static_cast<double>(i), -0.25, 1e-7 * static_cast<double>(i)};
    p.size_class[i] = static_cast<std::int32_t>(i) - 1;
  }
  pdem::CylinderWall c;
  c.center = {0.5, 0.0, 0.0};
  c.axis = {0.0, 1.0, 0.0};
  c.radius = 0.0375;
  c.half_length = 0.1;
  std::vector<pdem::CylinderWall> cyl{c};
  pdem::VtkWalls walls{{}, {}, {}, cyl, {}};
  walls.cylinder_facets = 12;
  pdem::VtkSeries vtk(dir);
  vtk.write_particles(0.0, p);
  vtk.write_particles(0.5, p);
  vtk.write_walls(0.5, walls);

  const auto frames = read_pvd(dir / "particles.pvd");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_DOUBLE_EQ(frames[1].first, 0.5);
  const VtpFile f = read_vtp(frames[1].second);
  const VtpArray* pts = f.find("Points/Points");
  ASSERT_NE(pts, nullptr);
  ASSERT_EQ(pts->components, 3);
  ASSERT_EQ(pts->tuples(), 3u);
  EXPECT_DOUBLE_EQ(pts->values[0], 0.2);  // id 8 first
  EXPECT_DOUBLE_EQ(pts->values[2], 2e-7);
  EXPECT_DOUBLE_EQ(f.find("PointData/radius")->values[2], 0.003);
  EXPECT_EQ(f.find("PointData/class")->values[0], 1.0);
  EXPECT_EQ(f.find("PointData/id")->values[0], 8.0);
  EXPECT_DOUBLE_EQ(f.find("FieldData/TimeValue")->values[0], 0.5);
  EXPECT_EQ(f.find("Verts/offsets")->values.size(), 3u);

  const VtpFile w = read_vtp(read_pvd(dir / "walls.pvd").at(0).second);
  EXPECT_EQ(w.find("Polys/offsets")->values.size(), 48u);  // 4 triangles per facet
  EXPECT_EQ(w.find("CellData/wall_kind")->values[0], 3.0);
  const SceneFrame s = scene_from_vtp(f, &w);
  EXPECT_EQ(s.x.size(), 3u);
  EXPECT_DOUBLE_EQ(s.d_mm[0], 10.0);
  ASSERT_EQ(s.walls.size(), 1u);
  EXPECT_EQ(s.walls[0].points.size(), 3u * (2 + 2 * 12));  // two cap centres and two rings

  std::ofstream(dir / "broken.vtp")
      << "<VTKFile header_type=\"UInt32\"><AppendedData encoding=\"raw\">_";
  EXPECT_THROW(read_vtp(dir / "broken.vtp"), std::runtime_error);
  EXPECT_TRUE(read_pvd(dir / "missing.pvd").empty());
}

TEST(ReportSnapshot, DrawsPelletsAndRollsCappedAtTheNearest) {
  SceneFrame s;
  for (int i = 0; i < 50; ++i) {
    s.x.push_back(0.01 * i);
    s.y.push_back(0.001 * i);
    s.z.push_back(0.0);
    s.d_mm.push_back(6.0 + 0.3 * i);
  }
  SceneFrame::Wall roll;
  roll.kind = 3;
  for (int k = 0; k < 16; ++k)
    for (double y : {0.0, 0.3})
      roll.points.insert(roll.points.end(), {0.2 + 0.0375 * std::cos(k * 0.3927), y,
                                             -0.04 + 0.0375 * std::sin(k * 0.3927)});
  s.walls.push_back(roll);
  SnapshotOptions o;
  o.max_particles = 20;
  o.plan_view = true;
  const auto snap = render_scene(s, o);
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->particles, 50u);
  EXPECT_EQ(snap->drawn, 20u);
  EXPECT_EQ(count(snap->svg, "<circle"), 40u);  // 20 per view
  EXPECT_EQ(count(snap->svg, "class=\"pdem-roll\""), 2u);
  EXPECT_NE(snap->svg.find("fines &lt; 8 mm"), std::string::npos);
  EXPECT_NE(snap->svg.find("coarse &gt; 18 mm"), std::string::npos);
  EXPECT_FALSE(render_scene(SceneFrame{}, o));
}

TEST(ReportHtml, NumbersAndJsonViews) {
  EXPECT_EQ(num(130.0), "130");
  EXPECT_EQ(num(0.123456), "0.1235");
  EXPECT_EQ(num(-2.5e-6, 2), "-2.5e-06");
  EXPECT_EQ(num(nlohmann::json()), "–");
  EXPECT_EQ(pct(nlohmann::json(0.8123)), "81.2 %");
  EXPECT_EQ(duration(3725), "1 h 02 min");
  EXPECT_EQ(esc("<a href='x'>&"), "&lt;a href=&#39;x&#39;&gt;&amp;");
  const auto side = json_html(nlohmann::json::parse(R"({"full": {"runs": 16, "R2": 0.99},
                                                        "half": {"runs": 8, "note": "IV"}})"));
  EXPECT_NE(side.find("<th class=\"n\">full</th><th class=\"n\">half</th>"), std::string::npos)
      << side;
  EXPECT_NE(side.find("<b>note</b>"), std::string::npos) << side;
  const auto rows =
      json_html(nlohmann::json::parse(R"([{"a": 1, "b": "x"}, {"a": 2, "c": null}])"));
  EXPECT_NE(rows.find("<th class=\"n\">a</th><th>b</th><th class=\"n\">c</th>"), std::string::npos)
      << rows;
}

TEST(ReportRun, RunPageHasEverySectionAndItsData) {
  const fs::path dir = pdem::test::make_report_run(temp("run"));
  const auto r = pdem::write_report(dir);
  EXPECT_EQ(r.kind, "run");
  // Against the plant, flows, partition, passing along the deck, the bed, stream sizes.
  EXPECT_EQ(r.charts, 6u);
  const std::string h = pdem::test::read_text(dir / "report.html");
  for (const char* id : {"case", "plant", "flows", "partition", "deck", "sizes", "indices",
                         "balance", "runtime", "picture"})
    EXPECT_NE(h.find(std::string("<h2 id=\"") + id + "\">"), std::string::npos) << id;
  // Passing along the deck: the fixture's 12 g of 12 mm pellets under gap 13 (the first 14 mm
  // gap, 1.0056-1.0946 m along the deck) over the 25 s window, scaled to the whole screen (x 6):
  // 0.012 / 25 * 3.6 * 6 t/h.
  EXPECT_NE(h.find("\"gap\":13,\"stream\":\"onsize_14\",\"tph\":0.01036"), std::string::npos);
  // The streams' sizes: the undersize holds 6.0, 6.5, 7.0 and 7.5 mm in equal masses, so d50 is
  // 6.5 mm and d90 7.3 mm (linear between the sizes).
  EXPECT_NE(h.find("<tr><td>undersize</td><td class=\"n\">0.048</td><td class=\"n\">6</td>"
                   "<td class=\"n\">6.5</td><td class=\"n\">7.3</td><td class=\"n\">0 %</td>"),
            std::string::npos);
  EXPECT_NE(h.find("<td>onsize_14</td><td class=\"n\">0.012</td><td class=\"n\">12</td>"),
            std::string::npos);
  EXPECT_NE(h.find("speed along the deck (m/s)"), std::string::npos);  // the bed chart
  EXPECT_NE(h.find("Fines removal efficiency FRE"), std::string::npos);
  // Against the plant: the fixture's return rate (its kpis.json: 19.7 %) lies above the declared
  // 8.6-14.4 %, its on-size's 8-16 mm share (93.9 %) within >= 80 %.
  EXPECT_NE(h.find("<td>Return rate (under + over) / feed</td><td class=\"n\">19.7</td>"),
            std::string::npos);
  EXPECT_NE(
      h.find("<td class=\"n\">11.5</td><td class=\"n\">8.6–14.4</td><td>%</td><td><b>above</b>"),
      std::string::npos);
  EXPECT_NE(h.find("<td class=\"n\">≥ 80</td><td>%</td><td>within</td>"), std::string::npos);
  EXPECT_NE(h.find("the plant's band"), std::string::npos);  // the chart's subtitle
  EXPECT_NE(h.find("per sector (× 11)"), std::string::npos);
  EXPECT_NE(h.find("gap 8.8 mm (undersize)"), std::string::npos);  // in the partition spec
  EXPECT_NE(h.find("undersize cut d50 "), std::string::npos);
  EXPECT_NE(h.find("class=\"pdem-snapshot\""), std::string::npos);
  EXPECT_NE(h.find("12 × 8.8"), std::string::npos);                       // the sections table
  EXPECT_NE(h.find("class=\"pdem-screen-drawing\""), std::string::npos);  // screen.svg
  // The animation: the fixture's three frames (28, 29, 30 s), its player after the body.
  EXPECT_NE(h.find("class=\"pdem-anim\""), std::string::npos);
  EXPECT_NE(h.find("{\"data\":"), std::string::npos);
  for (const char* t : {"\"t\":28.0", "\"t\":29.0", "\"t\":30.0"})
    EXPECT_NE(h.find(t), std::string::npos) << t;
  EXPECT_NE(h.find("last 3 ParaView frames, t = 28–30 s"), std::string::npos);
  EXPECT_NE(h.find("Every pellet is accounted for."), std::string::npos);
  EXPECT_NE(h.find("hertz_mindlin_jkr, rolling resistance constant_torque"), std::string::npos);
  EXPECT_NE(h.find("<td>pellet – pellet</td>"), std::string::npos);  // the interactions table
  EXPECT_EQ(count(h, "class=\"pdem-roll\""), 38u);                   // 19 rolls in two views
  if (r.charts_drawn) {
    EXPECT_NE(h.find("vegaEmbed(el"), std::string::npos);
    EXPECT_EQ(h.find("sourceMappingURL"), std::string::npos);
  }
}

TEST(ReportRun, WithoutTheLibrariesTheTablesStayAndTheCause) {
  const fs::path dir = pdem::test::make_report_run(temp("run_tables"));
  const ScopedEnv env("PDEM_JS_DIR", (dir / "no_such_folder").string());
  const auto r = pdem::write_report(dir);
  EXPECT_FALSE(r.charts_drawn);
  const std::string h = pdem::test::read_text(dir / "report.html");
  EXPECT_NE(h.find("data-charts=\"unavailable\""), std::string::npos);
  EXPECT_NE(h.find("scripts/setup"), std::string::npos);
  // No chart library and no chart boot; the animation's own player stays (it needs none).
  EXPECT_EQ(h.find("vegaEmbed"), std::string::npos);
  EXPECT_EQ(h.find("id=\"pdem-specs\""), std::string::npos);
  EXPECT_NE(h.find("class=\"pdem-anim\""), std::string::npos);
  EXPECT_NE(h.find("Fines removal efficiency FRE"), std::string::npos);
}

TEST(ReportStudy, StudyPageHasDesignAnalysesOptimumAndComparison) {
  const fs::path dir = pdem::test::make_report_study(temp("study"), PDEM_EXE);
  const auto r = pdem::write_report(dir);
  EXPECT_EQ(r.kind, "study");
  EXPECT_EQ(r.charts, 13u);  // per response: Pareto, normal, half-normal, main, interactions,
  // cube; the comparison
  const std::string h = pdem::test::read_text(dir / "report.html");
  for (const char* id : {"design", "response-0", "response-1", "across", "optimum", "compare"})
    EXPECT_NE(h.find(std::string("<h2 id=\"") + id + "\">"), std::string::npos) << id;
  EXPECT_NE(h.find("Response: fre"), std::string::npos);  // analyses in folder order
  EXPECT_NE(h.find("Lenth's method (no error df)"), std::string::npos);
  EXPECT_NE(h.find("<a href=\"runs/run_1/report.html\">1</a>"), std::string::npos);
  EXPECT_NE(h.find("<th class=\"n\">gap_9_0</th><th class=\"n\">wet_feed</th>"), std::string::npos);
  EXPECT_NE(h.find("-4.7 (-4.52 %) *"), std::string::npos);
  EXPECT_NE(h.find("fre &gt;= 0.85"), std::string::npos);  // the optimum's limits
  EXPECT_NE(h.find("onsize_tph = "), std::string::npos);   // the equation
  // A bare `doe analyze` output folder is a study too.
  const auto one = pdem::write_report(dir / "analysis" / "fre");
  EXPECT_EQ(one.kind, "study");
  EXPECT_EQ(one.charts, 6u);
}

TEST(ReportCalibration, RigsTableAndAChartPerRig) {
  const fs::path dir = pdem::test::make_report_calibration(temp("calibration"));
  const auto r = pdem::write_report(dir);
  EXPECT_EQ(r.kind, "calibration");
  EXPECT_EQ(r.charts, 4u);  // pile profile, the drum, force-deformation, bench profile
  const std::string h = pdem::test::read_text(dir / "report.html");
  for (const char* id : {"rigs", "pile", "mill", "compression", "bench"})
    EXPECT_NE(h.find(std::string("<h2 id=\"") + id + "\">"), std::string::npos) << id;
  EXPECT_NE(h.find("<a href=\"angle_of_repose_hertz_mindlin/report.html\">"), std::string::npos);
  // The fitted flank: the mean angle through the fitted bins, labelled with it.
  EXPECT_NE(h.find("hertz_mindlin_jkr 33.0°"), std::string::npos);
  // Shoulder and toe marked on the drum; only the last table's 160 pellets drawn.
  EXPECT_NE(h.find("shoulder 330°"), std::string::npos);
  EXPECT_NE(h.find("toe 150°"), std::string::npos);
  EXPECT_NE(h.find("at 5.00 s"), std::string::npos);
  EXPECT_NE(h.find("Hertz fit"), std::string::npos);
  EXPECT_NE(h.find("hertz_mindlin_jkr band 2"), std::string::npos);
}

TEST(ReportStudy, AMinimalRunAndAnEmptyFolder) {
  const fs::path dir = pdem::test::make_report_study(temp("study_min"), PDEM_EXE);
  const auto r = pdem::write_report(dir / "runs" / "run_1");
  EXPECT_EQ(r.kind, "run");
  EXPECT_EQ(r.charts, 0u);
  const std::string h = pdem::test::read_text(r.file);
  EXPECT_NE(h.find("No picture: no particle frames"), std::string::npos);
  fs::create_directories(dir / "empty");
  EXPECT_THROW(pdem::write_report(dir / "empty"), std::runtime_error);
}

}  // namespace

TEST(ReportRun, CrushedPelletsCloseTheBalance) {
  const fs::path dir = pdem::test::make_report_run(temp("crushed"));
  nlohmann::json run = nlohmann::json::parse(pdem::test::read_text(dir / "run.json"));
  auto& b = run["balance"];
  b["inserted"] = b["inserted"].get<long long>() + 2;
  b["inserted_kg"] = b["inserted_kg"].get<double>() + 0.001;
  b["crushed"] = 2;
  b["crushed_kg"] = 0.001;
  std::ofstream(dir / "run.json") << run.dump(2);
  pdem::write_report(dir);
  const std::string h = pdem::test::read_text(dir / "report.html");
  EXPECT_NE(h.find("<td>crushed in a nip (removed)</td><td class=\"n\">2</td>"), std::string::npos);
  // The two crushed pellets close the count: the remainder row reads 0, not 2.
  EXPECT_NE(h.find("inserted − (in domain + lost + collected + crushed)</b></td><td "
                   "class=\"n\"><b>0</b>"),
            std::string::npos);
}

// A run with a pallet car: the section on its bed, with the figures of kpis.json "bed", the
// voidage of every layer charted and the mean size only of the layers inside the bed (the top
// layer, above its surface, holds a pellet or two and an interval of tens of mm), the layer table
// and the section drawn from bed_section.csv; the car's flow labelled in the indices.
TEST(ReportRun, ThePalletCarsBedLayerByLayer) {
  const fs::path dir = pdem::test::make_report_run(temp("car"));
  nlohmann::json run = nlohmann::json::parse(pdem::test::read_text(dir / "run.json"));
  run["screen"]["car"] = {{"window_x0_m", 1.0}, {"window_length_m", 0.15}, {"windows", 2},
                          {"x_start_m", 0.8},   {"x_end_m", 1.5},          {"floor_z_m", -0.5}};
  std::ofstream(dir / "run.json") << run.dump(2);
  nlohmann::json kpis = nlohmann::json::parse(pdem::test::read_text(dir / "kpis.json"));
  kpis["bed"] = {{"bed_height_m", 0.04}, {"bed_height_m_ci95", 0.002},
                 {"voidage", 0.4165},    {"voidage_ci95", 0.0017},
                 {"windows", 4},         {"snapshots", 2}};
  kpis["screen"]["car_tph"] = 101.5;
  std::ofstream(dir / "kpis.json") << kpis.dump(2);
  nlohmann::json layers = nlohmann::json::array();
  const double voidage[] = {0.35, 0.42, 0.97};
  const double size[] = {10.25, 11.75, 13.5}, size_ci[] = {0.1, 0.2, 38.7};
  for (int k = 0; k < 3; ++k)
    layers.push_back({{"z_low_m", 0.02 * k},
                      {"z_high_m", 0.02 * (k + 1)},
                      {"voidage", voidage[k]},
                      {"d_mean_mm", size[k]},
                      {"d_mean_mm_ci95", size_ci[k]},
                      {"windows", 4}});
  std::ofstream(dir / "bed.json") << nlohmann::json{
      {"surface_voidage", 0.6},
      {"floor_z_m", -0.5},
      {"layers", layers}}.dump();
  std::ofstream(dir / "bed_section.csv") << "x_m,z_m,cut_radius_m,diameter_mm\n"
                                            "1.1,-0.494,0.005,12.5\n1.12,-0.49,0.004,9.0\n";
  pdem::write_report(dir);
  const std::string h = pdem::test::read_text(dir / "report.html");
  EXPECT_NE(h.find("<h2 id=\"car-bed\">The bed on the pallet car</h2>"), std::string::npos);
  EXPECT_NE(h.find("0.4165 ± 0.0017"), std::string::npos);
  // The chart's rows (keys in order: height_mm, hi, lo, value, what).
  for (const char* e :
       {"\"value\":0.35,\"what\":\"voidage\"", "\"value\":0.42,\"what\":\"voidage\"",
        "\"value\":0.97,\"what\":\"voidage\"", "\"value\":10.25,\"what\":\"mean pellet size (mm)\"",
        "\"value\":11.75,\"what\":\"mean pellet size (mm)\""})
    EXPECT_NE(h.find(e), std::string::npos) << e;
  // Above the surface: not charted.
  EXPECT_EQ(h.find("\"value\":13.5,\"what\":\"mean pellet size (mm)\""), std::string::npos);
  EXPECT_NE(h.find("13.5 ± 39"), std::string::npos);  // but in the layer table
  // The 12.5 mm pellet to scale: the car's 0.7 m in 1000 px, its top 10 px from the top.
  EXPECT_NE(h.find("<circle cx=\"428.6\" cy=\"21.4\" r=\"7.14\""), std::string::npos);
  EXPECT_NE(h.find("from blue (9 mm) to red (12.5 mm)"), std::string::npos);
  EXPECT_NE(h.find("<td>Onto the pallet car (the feeder's product)</td>"), std::string::npos);
}

// A frame of the series gone from the folder (copied without vtk/, or cleaned up by hand): the
// page is still written, the bed along the deck from the frames that are left (before, the
// whole report failed on the missing file).
TEST(ReportRun, AMissingFrameLeavesTheBedChartToTheOthers) {
  const fs::path dir = pdem::test::make_report_run(temp("frame_gone"));
  ASSERT_TRUE(fs::remove(dir / "vtk" / "particles_1.vtp"));
  const auto r = pdem::write_report(dir);
  EXPECT_EQ(r.kind, "run");
  const std::string h = pdem::test::read_text(dir / "report.html");
  EXPECT_NE(h.find("speed along the deck (m/s)"), std::string::npos);  // the bed chart
}
