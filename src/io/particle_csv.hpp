// SPDX-License-Identifier: Apache-2.0
// The particle table (CSV, one row per particle per output time, ids ascending).
#pragma once

#include <cstdio>
#include <string>

#include "core/state.hpp"

namespace pdem {

class ParticleCsv {
 public:
  explicit ParticleCsv(const std::string& path);
  ~ParticleCsv();
  ParticleCsv(const ParticleCsv&) = delete;
  ParticleCsv& operator=(const ParticleCsv&) = delete;
  // Append the particles at the state's time and flush, so a killed run keeps what it wrote.
  void write(const State& s);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

}  // namespace pdem
