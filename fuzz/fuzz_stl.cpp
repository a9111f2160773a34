// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the STL reader (ASCII and binary), with its welding and edge topology.
#include <exception>

#include "fuzz_input.hpp"
#include "geometry/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = pdem::fuzz::write_input(data, size, "fuzz.stl");
  try {
    pdem::MeshWall m = pdem::read_stl(path, 1e-3, pdem::Vec3{0.0, 0.0, 0.0}, 30.0);
    pdem::update_motion_bounds(m);
  } catch (const std::exception&) {
  }
  return 0;
}
