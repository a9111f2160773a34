// SPDX-License-Identifier: Apache-2.0
// What a run folder holds: whether the run finished, and the values of response keys.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace pdem {

// The parsed run.json and kpis.json of a folder (null where absent or unreadable).
struct RunFolder {
  std::filesystem::path dir;
  nlohmann::json run, kpis;
  bool complete() const;  // run.json says "complete", and kpis.json is there for a screen run
};
RunFolder read_run_folder(const std::filesystem::path& dir);

// The value of a response key (see StudyResponse): a number; true/false as 1/0; nullopt for a
// null value (an index that is undefined for this run). Throws std::runtime_error naming the folder
// and the keys that exist when the key is not there.
std::optional<double> response_value(const RunFolder& f, const std::string& key);

// The screen indices of kpis.json's "screen" block in the order the source study lists them
// (Barbabela e Silva 2017), then any other numeric key of the block (per-chute flows), as response
// keys.
std::vector<std::string> screen_index_keys(const RunFolder& f);

// Numeric scalars of run.json worth comparing for a case without a screen, as "run:..." keys.
std::vector<std::string> run_json_keys(const RunFolder& f);

// Reads a whole file; throws std::runtime_error when it cannot.
std::string read_text(const std::filesystem::path& p);
// Writes through a temporary and a rename; throws std::runtime_error when it cannot.
void write_text(const std::filesystem::path& p, const std::string& text);

}  // namespace pdem
