// SPDX-License-Identifier: Apache-2.0
// The two kinds of report page, and the charts they draw (internal to src/report).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/csv_table.hpp"
#include "report/html.hpp"

namespace pdem::report {

// A run folder (run.json, and for a screen kpis.json, streams.csv, partition.csv, ...).
void build_run_page(Page& page, const std::filesystem::path& dir, const nlohmann::json& run);

// A study folder (results.csv, analysis/<response>/{analysis,charts}.json, optimize.json,
// compare.json), or a `doe analyze` output folder (analysis.json, charts.json).
void build_study_page(Page& page, const std::filesystem::path& dir);
// True when `dir` holds any file the study page reads.
bool is_study_dir(const std::filesystem::path& dir);

// A `pelletdem calibrate --out` folder (calibration.json, the rigs' run folders).
void build_calibration_page(Page& page, const std::filesystem::path& dir);
bool is_calibration_dir(const std::filesystem::path& dir);

// --- Shared by the run charts (run_charts.cpp) --------------------------------------------------

// Simulated kg/s -> t/h per whole screen (run.json's screen block).
double tph_per_kg_s(const nlohmann::json& screen);
// The classes of a pallet car's hearth layer (run.json screen.car.hearth_classes): no stream
// of the screen, left out of its charts.
std::vector<long> hearth_classes(const nlohmann::json& run);
// Sinks in run.json order with their kinds (sink, kind); empty without a screen block.
std::vector<std::pair<std::string, std::string>> streams_of(const nlohmann::json& run);

// --- Along the deck (deck_charts.cpp), over the steady window of kpis.json ----------------------

// Mass passing each gap per stream (`collected`: the run's collected.csv; undersize and on-size
// chutes), in t/h per screen, against the place along the deck. Null when nothing passed.
nlohmann::json passing_chart(const CsvTable& collected, const nlohmann::json& run,
                             const nlohmann::json& kpis);
// The bed's depth (its pellets' volume over each roll pitch, at a solids fraction of 0.6) and
// its mean speed along the deck, from up to 20 ParaView frames of the window. Null without them.
nlohmann::json bed_chart(const std::filesystem::path& dir, const nlohmann::json& run,
                         const nlohmann::json& kpis);
// The size distribution of every stream collected in the window (collected.csv).
struct StreamSizes {
  struct Row {
    std::string sink;
    double kg = 0.0, d10 = 0.0, d50 = 0.0, d90 = 0.0;
    double share_8_16 = 0.0, share_9_5_12_5 = 0.0;  // mass fractions
    std::vector<std::pair<double, double>> curve;   // (diameter mm, cumulative fraction)
  };
  std::vector<Row> rows;
};
StreamSizes stream_sizes(const CsvTable& collected, const nlohmann::json& run,
                         const nlohmann::json& kpis);
nlohmann::json stream_sizes_chart(const StreamSizes& sizes);

// The section on the bed a double-deck feeder lays on the pallet car (car_bed_section.cpp), from
// bed.json and bed_section.csv.
void car_bed_section(Page& page, const std::filesystem::path& dir, const nlohmann::json& run,
                     const nlohmann::json& kpis);

// --- Run charts (run_charts.cpp) ---------------------------------------------------------------

// Colour of a stream in every chart: by kind, on-size chutes in shades of green.
std::string stream_colour(const std::string& kind, int onsize_rank);

// Mass flow of every stream against time (t/h per screen), the steady window shaded, the feed
// rate as a line. Null when streams.csv is missing or empty.
nlohmann::json flow_chart(const std::filesystem::path& dir, const nlohmann::json& run,
                          const nlohmann::json& kpis);

// Partition curves from partition.csv, pellet size on a log axis, d25/d50/d75 and every gap
// marked. Null when partition.csv is missing or has no curve.
nlohmann::json partition_chart(const std::filesystem::path& dir, const nlohmann::json& run,
                               const nlohmann::json& kpis);

// The case's plant figures (kpis.json's plant_comparison) one strip each: the plant's band (open
// bounds run to the strip's end), its value, and the run's value with its 95 % interval.
// Fractions in %. Null without figures the run has a value for.
nlohmann::json plant_chart(const nlohmann::json& kpis);

// --- Study charts (study_charts.cpp): from one charts.json of `doe analyze` --------------------

nlohmann::json pareto_chart(const nlohmann::json& charts, const nlohmann::json& analysis);
nlohmann::json normal_chart(const nlohmann::json& charts, const std::string& which);
nlohmann::json main_effects_chart(const nlohmann::json& charts, const std::string& response);
nlohmann::json interaction_chart(const nlohmann::json& charts, const std::string& response);
nlohmann::json cube_chart(const nlohmann::json& charts, const std::string& response);
// Grouped bars of the relative difference (%) of each index to the first design; `bars` holds
// {index, design, relative, beyond_ci95}.
nlohmann::json compare_chart(const nlohmann::json& bars, const std::string& first);

}  // namespace pdem::report
