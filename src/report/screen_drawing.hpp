// SPDX-License-Identifier: Apache-2.0
// A labelled drawing of a roller screen as the builder made it: the rolls, the feed belt, the
// chutes under every gap, the sections with their gaps and lengths, the deck's inclination, and
// the feed's `drop` and `head_offset` in an inset of the feed end, as one SVG element. Drawn from
// the Model and what the builder made of it, so it shows what runs, not what a document says.
#pragma once

#include <string>

#include "core/model.hpp"
#include "machines/screen_info.hpp"

namespace pdem::report {

// Empty when there is no roller screen (screen.present false).
std::string screen_drawing_svg(const Model& m, const ScreenInfo& screen, double width_px = 1100.0);

}  // namespace pdem::report
