// SPDX-License-Identifier: Apache-2.0
// The factories at work: their running state set up, and each batch inserted when it is due (the
// mass the rate owes, class by class so that every class's inserted mass follows its fraction, at
// random places in the box that overlap no particle). The stage of step() that adds particles.
#pragma once

#include "core/model.hpp"
#include "core/state.hpp"

namespace pdem {

// Each factory's state (its random numbers from its seed, nothing inserted, the first batch at
// its start), unless the state already has them (a checkpoint's).
void start_factories(const Model& model, State& state);

// Whether factory `fac` inserts a batch at `time`.
bool factory_due(const Model& model, const Factory& fac, const FactoryState& fs, double time);

// Every factory due at state.time inserts its batch.
void run_factories(const Model& model, State& state);

}  // namespace pdem
