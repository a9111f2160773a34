// SPDX-License-Identifier: Apache-2.0
// The roller screen builder: from a [screen] table in the plant's own terms (inclination, width,
// sections of rolls with their gaps, the feed belt) to walls, factory, sinks and domain.
#pragma once

#include "core/model.hpp"
#include "io/case_scene.hpp"
#include "io/toml_reader.hpp"
#include "machines/screen_info.hpp"

namespace pdem {

// Build the screen into `m` (materials, interactions and contact model already read), and what
// it made into `info`.
// Throws CaseError for impossible screens: negative gaps, overlapping rolls, a section shorter
// than one pitch, a feed that misses the screen.
void build_roller_screen(const CaseContext& ctx, TomlReader& screen, Model& m, ScreenInfo& info);

}  // namespace pdem
