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

}  // namespace pdem
