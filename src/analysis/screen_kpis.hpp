// SPDX-License-Identifier: Apache-2.0
// Screening indices, partition curves and the steady window of a roller-screen run, computed
// from its saved outputs (run.json, streams.csv, classes.csv), never from the simulation itself.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pdem {

// Read the run folder, write kpis.json and partition.csv into it, return kpis.json's content.
// A run that never reached steady state still gets indices (over its last half), with
// "window": {"steady": false, ...} and a message in `warning`.
nlohmann::json screen_kpis(const std::filesystem::path& run_dir, std::string* warning = nullptr);

// The plant's figures (run.json's screen.plant: source and figures {key, value, low, high, note})
// beside the simulated ones of `kpis` (kpis.json's content): per figure the simulated value and
// its 95 % half-width, "verdict" ("within" the plant's band, "above", "below", or "undefined"
// when the run has no value) and "interval_reaches_plant" (the 95 % interval meets the band). A
// figure with a value and no band is a band of that one value; one bound alone is open on the
// other side.
nlohmann::json plant_comparison(const nlohmann::json& plant, const nlohmann::json& kpis);

// d at which an increasing partition curve crosses `level`, by linear interpolation in log d
// between the first pair of points that brackets it; NaN when it never does.
double cut_size(const std::vector<double>& d, const std::vector<double>& curve, double level);

// The size distribution of a stream from its mass per class (kg, by class index; d, lower and
// upper: the classes' diameters and bounds, mm): per class its mass fraction and the passing at
// its upper bound (%); d10, d50 and d90 (mm) on the cumulative passing curve (each class's mass
// spread over its bounds linearly in log d, as a sieve analysis with the bounds as sieves reads
// it); and the mass shares between 8 and 16 mm and between 9.5 and 12.5 mm on that curve. Nulls
// for an empty stream.
nlohmann::json stream_size_distribution(const std::vector<double>& d,
                                        const std::vector<double>& lower,
                                        const std::vector<double>& upper,
                                        const std::vector<double>& kg);

}  // namespace pdem
