// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the case parser. Any input must load or be refused with an exception (a
// CaseError naming file, line and key, or a std::runtime_error); a crash, a hang, a leak or
// undefined behaviour is a finding.
#include <exception>

#include "fuzz_input.hpp"
#include "io/case_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = pdem::fuzz::write_input(data, size, "fuzz_case.toml");
  try {
    const pdem::Case c = pdem::load_case(path);
    (void)pdem::memory_estimate(c);
  } catch (const std::exception&) {
  }
  return 0;
}
