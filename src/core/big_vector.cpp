// SPDX-License-Identifier: Apache-2.0
#include "core/big_vector.hpp"

#include <fstream>

namespace pdem {

std::string huge_page_mode() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(f, line)) return "unavailable";
  const auto a = line.find('['), b = line.find(']');
  if (a == std::string::npos || b == std::string::npos || b < a) return "unavailable";
  return line.substr(a + 1, b - a - 1);
}

}  // namespace pdem
