// SPDX-License-Identifier: Apache-2.0
// The roller screen's sensors: what a run looks at on a double deck and a pallet car every 32
// steps, besides the guards (which pellets have passed the upper deck's gaps; the bed held at
// the car's exit).
#pragma once

#include <cstddef>

#include "core/model.hpp"
#include "core/state.hpp"
#include "machines/screen_info.hpp"

namespace pdem {

// Flags k_through_upper on every particle whose centre lies between two rolls of the screen's
// upper deck, below the line of their axes (where a gap is narrowest: it has passed it) by up to
// a quarter of a roll's diameter (well above the lower deck's bed): a pellet falling through takes
// some 20 ms (hundreds of steps) to cross that band, so a look every 32 steps sees every one. The
// flag goes with the particle into its sink's record (collected.csv `through_upper`), from which
// the indices of each deck follow. Returns how many it flagged.
std::size_t mark_upper_deck_passage(const ScreenInfo& screen, State& state);

// Makes kinematic, moving with the pallet car, every pellet on the car over its last
// `hold_length` before the exit, up to 1.5 nominal bed heights above the floor (where the exit's
// sink reaches; ScreenInfo::car): the bed there stands for the bed continuing
// down the grate, which holds the bed at the car's speed. Finishes the step first when there is
// one to hold (and asks for a rebuild: the body records change). Returns how many it held.
std::size_t hold_car_exit(const ScreenInfo& screen, const Model& model, State& state);

// Both of the above, where the screen has an upper deck or a car (nothing otherwise).
void screen_sensors(const ScreenInfo& screen, const Model& model, State& state);

}  // namespace pdem
