// SPDX-License-Identifier: Apache-2.0
// A labelled drawing of a roller screen as the builder made it: the rolls, the feed belt, the
// chutes under every gap, the sections with their gaps and lengths, the deck's inclination, and
// the feed's `drop` and `head_offset` in an inset of the feed end, as one SVG element. Drawn from
// the Model itself, so it shows what runs, not what a document says.
#pragma once

#include <string>

#include "core/model.hpp"

namespace pdem::report {

// Empty when the model holds no roller screen.
std::string screen_drawing_svg(const Model& m, double width_px = 1100.0);

}  // namespace pdem::report
