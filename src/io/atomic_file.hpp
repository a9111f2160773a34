// SPDX-License-Identifier: Apache-2.0
// Writing a whole file so that a reader never sees half of it.
#pragma once

#include <filesystem>
#include <string>

namespace pdem {

// Writes `text` to a temporary beside `path` (named per process, so MPI ranks or parallel runs
// writing the same file do not share one) and renames it over `path`. Throws when it cannot.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace pdem
