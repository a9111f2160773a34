// SPDX-License-Identifier: Apache-2.0
// What the fuzz targets share: each input written to a file in a folder of this process's own,
// where the case files of the source tree and its data are linked in (so that an input that
// `extends` a repository case, names its material set or a feed curve reaches those paths too).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace pdem::fuzz {

inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path d = fs::temp_directory_path() / ("pdem_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    const fs::path src(PDEM_SOURCE_DIR);
    std::error_code ec;
    fs::create_directory_symlink(src / "data", d / "data", ec);
    fs::create_directory_symlink(src / "cases" / "meshes", d / "meshes", ec);
    for (const auto& e : fs::directory_iterator(src / "cases"))
      if (e.path().extension() == ".toml")
        fs::create_symlink(e.path(), d / e.path().filename(), ec);
    return d;
  }();
  return dir;
}

// The input as the file `name` of the work folder; its path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const char* name) {
  const std::filesystem::path p = work_dir() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

}  // namespace pdem::fuzz
