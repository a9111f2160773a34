// SPDX-License-Identifier: Apache-2.0
// Readers for the scene parts of a case: walls, factories, sinks (used by load_case).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/model.hpp"
#include "io/toml_reader.hpp"

namespace pdem {

struct CaseContext {
  std::string file;                                  // the case file, for messages
  std::filesystem::path dir;                         // its folder: relative paths start here
  const std::map<std::string, std::uint16_t>* mats;  // material name -> index
  Model* model;
  std::vector<std::string>* warnings = nullptr;  // the case's non-fatal findings
};

// A material named by `key`, or an error listing the defined ones.
std::uint16_t material_ref(const CaseContext& c, TomlReader& r, const std::string& key);

// A data file named by `key`: relative to the case file, then its data/ and ../data/ folders.
std::filesystem::path resolve_data(const CaseContext& c, TomlReader& r, const std::string& key);

// One [[wall]] entry: plane, symmetry, rectangle, belt, box, cylinder or mesh. Returns the
// material it uses.
std::uint16_t read_wall(const CaseContext& c, TomlReader& r);

// A size distribution table: cumulative_csv, cumulative or classes_mm + mass_fractions, with
// classes, min/max_diameter_mm and diameter_scale. The caller calls d.finish().
std::vector<SizeClass> read_size_distribution(const CaseContext& c, TomlReader& d);

// One [[factory]] entry (its size classes are appended to model.classes).
void read_factory(const CaseContext& c, TomlReader& r, std::size_t index);

// One [[sink]] entry.
void read_sink(const CaseContext& c, TomlReader& r);

}  // namespace pdem
