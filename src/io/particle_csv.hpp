// SPDX-License-Identifier: Apache-2.0
// The particle table (CSV, one row per particle per output time, ids ascending).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "core/state.hpp"

namespace pdem {

class ParticleCsv {
 public:
  explicit ParticleCsv(const std::string& path);
  // Go on with the table of a resumed run: the file cut back to its first `bytes` (what the run
  // had written at its checkpoint), then appended to.
  ParticleCsv(const std::string& path, std::uint64_t bytes);
  ~ParticleCsv();
  ParticleCsv(const ParticleCsv&) = delete;
  ParticleCsv& operator=(const ParticleCsv&) = delete;
  // Append the particles at the state's time and flush, so a killed run keeps what it wrote.
  void write(const State& s);
  // Bytes in the file so far.
  std::uint64_t bytes() const { return bytes_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::uint64_t bytes_ = 0;
};

}  // namespace pdem
