// SPDX-License-Identifier: Apache-2.0
// Reading back the ParaView output of a run (io/vtk_writer.hpp): the .pvd collections and the
// .vtp frames (VTK XML PolyData, raw appended data, UInt64 block headers, little endian).
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace pdem::report {

// One data array, its values widened to double.
struct VtpArray {
  int components = 1;
  std::vector<double> values;  // tuples one after the other
  std::size_t tuples() const { return components > 0 ? values.size() / components : 0; }
};

// Every array of a file, keyed "<element>/<Name>": e.g. "Points/Points", "PointData/radius",
// "CellData/wall_kind", "Polys/connectivity", "Polys/offsets", "FieldData/TimeValue".
struct VtpFile {
  std::map<std::string, VtpArray> arrays;
  const VtpArray* find(const std::string& key) const;
};

// Throws std::runtime_error naming the file when it cannot be read or is not such a file.
VtpFile read_vtp(const std::filesystem::path& file);

// The (time, file) entries of a .pvd collection, in file order, files resolved against the
// collection's folder. Empty when the collection is missing.
std::vector<std::pair<double, std::filesystem::path>> read_pvd(const std::filesystem::path& pvd);

}  // namespace pdem::report
