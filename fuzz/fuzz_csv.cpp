// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the CSV reader (results tables, stream tables) and the feed's
// cumulative-passing curve read from CSV. Every cell is read as text and as a number.
#include <exception>

#include "fuzz_input.hpp"
#include "io/csv_table.hpp"
#include "scene/size_distribution.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = pdem::fuzz::write_input(data, size, "fuzz.csv");
  try {
    const pdem::CsvTable t(path);
    for (std::size_t r = 0; r < t.rows(); ++r)
      for (std::size_t c = 0; c < t.header().size(); ++c) {
        (void)t.text(r, c);
        try {
          (void)t.number(r, c);
        } catch (const std::exception&) {
        }
      }
  } catch (const std::exception&) {
  }
  try {
    (void)pdem::read_passing_curve_csv(path);
  } catch (const std::exception&) {
  }
  return 0;
}
