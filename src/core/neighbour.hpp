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
// rebuild, left its shares h (pairs, relative to the flow, which carried it by `carried` since) or
// hw (walls).
inline bool past_skin(const Model& model, bool periodic, const Vec3& x, const Vec3& x0,
                      const Vec3& carried, double h, double hw) {
  Vec3 d = x - x0;
  if (periodic) d = model.min_image(d);
  return norm2(d - carried) > h * h || norm2(d) > hw * hw;
}

// Skin used for a case: the case's value, widened to hold attached JKR pairs (gap up to |delta_c|).
double effective_skin(const Model& model, double max_radius);

}  // namespace pdem
