// summary.json and timing.json of a result folder. The same input gives the same
// summary.json byte for byte (docs/reliability.md); what varies from run to run (wall
// and per-stage times, peak memory) is kept apart in timing.json, with the same nesting.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

namespace inspectmap {

// True for the keys that hold timings or memory: "ms", "wall_s", "peak_rss_mb" and
// any key starting "ms_", ending "_ms" or holding "_ms_".
bool IsTimingKey(const std::string& key);

// Moves every timing entry of `summary` (at any depth of objects) into the returned
// object, which mirrors the nesting; objects left empty are removed.
nlohmann::json SplitTimings(nlohmann::json* summary);

// Writes DIR/summary.json (without timings) and DIR/timing.json (the timings plus
// "peak_rss_mb" of this process), each atomically.
void WriteSummaryFiles(const std::filesystem::path& dir, nlohmann::json summary);

// DIR/summary.json with DIR/timing.json merged back in (so readers see one object);
// older folders without timing.json read as before. Throws InputError naming the file
// when either is not valid JSON; a missing summary.json gives an empty object.
nlohmann::json ReadSummaryFiles(const std::filesystem::path& dir);

}  // namespace inspectmap
