// SPDX-License-Identifier: Apache-2.0
// Guards against a run that has gone wrong (a time step too large for a stiff contact, a particle
// placed inside another, a wall moving into a bed): a position, velocity or spin that is not
// finite, a particle that moves more than a set share of its radius in one step, or two particles
// overlapping by more than a set share of the smaller radius. What a healthy DEM run never shows:
// a time step of a quarter of the Rayleigh time moves the fastest pellet of a screen (a few m/s)
// a few per cent of its radius, and Hertzian overlaps stay at a few per cent.
#pragma once

#include <optional>
#include <string>

#include "core/model.hpp"
#include "core/state.hpp"

namespace pdem {

// The first finding (lowest particle index, then lowest pair), described with the particle's id,
// where it is, how fast, the contact and the time; nullopt when the state is sound. Reads the
// state as the step left it (a deferred half-kick does not matter at these thresholds).
std::optional<std::string> check_guards(const Model& model, const State& state);

// Removes as crushed the smaller particle (by radius, then the later inserted) of every pair in
// contact that overlaps more than Model::guard_overlap_fraction of the smaller radius: a green
// pellet pressed that far carries a Hertz force of twice its crushing load or more, so it would
// have broken (docs/physics.md, "Pellets crushed in a nip"). Counts them in State::balance,
// records each in State::crushed and returns how many it removed. Call after finish_step(); the
// pairs are visited in list order, so the outcome is the same for every thread count.
std::size_t crush_pinched(const Model& model, State& state);

// Whether some pair is in contact deeper than the overlap limit (what crush_pinched() removes).
bool any_pinched(const Model& model, const State& state);

// One line on a crushed particle, for the console.
std::string describe(const CrushRecord& c);

}  // namespace pdem
