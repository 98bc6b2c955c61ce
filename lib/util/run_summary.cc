#include "util/run_summary.h"

#include <fstream>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/memory.h"

namespace inspectmap {

bool IsTimingKey(const std::string& key) {
  auto ends_with = [&](const std::string& s) {
    return key.size() >= s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0;
  };
  return key == "ms" || key == "wall_s" || key == "peak_rss_mb" || key.rfind("ms_", 0) == 0 ||
         ends_with("_ms") || key.find("_ms_") != std::string::npos;
}

nlohmann::json SplitTimings(nlohmann::json* summary) {
  nlohmann::json timing = nlohmann::json::object();
  if (!summary->is_object()) return timing;
  for (auto it = summary->begin(); it != summary->end();) {
    if (IsTimingKey(it.key())) {
      timing[it.key()] = std::move(it.value());
      it = summary->erase(it);
      continue;
    }
    if (it.value().is_object()) {
      nlohmann::json inner = SplitTimings(&it.value());
      if (!inner.empty()) timing[it.key()] = std::move(inner);
      if (it.value().empty()) {
        it = summary->erase(it);
        continue;
      }
    }
    ++it;
  }
  return timing;
}

void WriteSummaryFiles(const std::filesystem::path& dir, nlohmann::json summary) {
  nlohmann::json timing = SplitTimings(&summary);
  timing["peak_rss_mb"] = PeakRssMb();
  WriteFileAtomic(dir / "summary.json", summary.dump(2) + "\n");
  WriteFileAtomic(dir / "timing.json", timing.dump(2) + "\n");
}

namespace {

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), 0, std::string("not valid JSON: ") + e.what());
  }
}

void MergeInto(nlohmann::json* to, const nlohmann::json& from) {
  if (!to->is_object() || !from.is_object()) return;
  for (auto it = from.begin(); it != from.end(); ++it) {
    if (it.value().is_object() && to->contains(it.key()) && (*to)[it.key()].is_object())
      MergeInto(&(*to)[it.key()], it.value());
    else
      (*to)[it.key()] = it.value();
  }
}

}  // namespace

nlohmann::json ReadSummaryFiles(const std::filesystem::path& dir) {
  nlohmann::json summary = ReadJson(dir / "summary.json");
  MergeInto(&summary, ReadJson(dir / "timing.json"));
  return summary;
}

}  // namespace inspectmap
