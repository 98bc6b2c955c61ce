// Logging front for inspectmap (spdlog underneath, kept out of this header so that
// widely included code does not pull in spdlog/fmt).
#pragma once

#include <string>

namespace inspectmap::log {

enum class Level { kDebug, kInfo, kWarn, kError, kOff };

void SetLevel(Level level);
void Debug(const std::string& message);
void Info(const std::string& message);
void Warn(const std::string& message);
void Error(const std::string& message);

}  // namespace inspectmap::log
