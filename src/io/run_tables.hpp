// SPDX-License-Identifier: Apache-2.0
// The tables a run writes as it goes, and its run.json: what was inserted per size class, what
// the sinks collected (binned and one row per particle), the balance, the screen as built and the
// run's figures. Each is rewritten whole from the state (io/atomic_file.hpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/model.hpp"
#include "core/state.hpp"
#include "io/case_file.hpp"
#include "io/runner.hpp"

namespace pdem {

// classes.csv: per factory and size class, the target mass fraction and what was inserted.
std::string classes_csv(const Model& model, const State& state);

// streams.csv: mass and count collected per sink and size class in each time bin (long format);
// a screen's rows also as t/h per whole screen.
std::string streams_csv(const Case& c, const State& state);

// collected.csv: every particle a sink took, in the order taken; with an upper deck,
// `through_upper`: 1 for a particle that fell through its gaps.
std::string collected_csv(const Case& c, const State& state);

// run.json: the case, the balance, the screen as built, timings and warnings, with `status`
// (running, complete, interrupted).
nlohmann::json run_json(const Case& c, const State& state, const RunSummary& summary, int threads,
                        const char* status);

}  // namespace pdem
