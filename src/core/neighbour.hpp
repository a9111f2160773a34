// SPDX-License-Identifier: Apache-2.0
// Neighbour search: cell grid, sort by cell, half pair list with a Verlet skin, history carry-over.
#pragma once

#include "core/model.hpp"
#include "core/state.hpp"

namespace pdem {

// Remove particles that left the domain, sort the rest by cell, rebuild the pair and wall lists
// and carry every contact's memory over by particle ids.
void rebuild_neighbours(const Model& model, State& state);

// The neighbour lists must be rebuilt when they are out of date whatever the particles did
// (moving walls travelled half the least skin, or particles were inserted since the rebuild) ...
bool lists_outdated(const Model& model, const State& state);

// ... or when one particle (step() tests each in its drift pass), now at x and at x0 at the
// rebuild, left its share h of the pairs (|x - x0 - U t| > h, relative to the flow, which
// carried it by U t since) or hw of the walls (|x - x0| > hw) ...
// ... unless the lists still hold (Model::skin_check_local): every particle in
// state.scratch_past (those past their pair shares this step, relative to the flow that carried
// them by `carried`; the farthest of all particles moved dmax from its carried rebuild position)
// touches only particles it is listed with, and no particle outside the cells around its rebuild
// position can reach it. Then no unlisted pair is in contact, as the classic test guarantees.
bool lists_hold(const Model& model, const State& state, const Vec3& carried, double dmax);

// Skin used for a case: the case's value, widened to hold attached JKR pairs (gap up to |delta_c|).
double effective_skin(const Model& model, double max_radius);

}  // namespace pdem
