#include "util/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace inspectmap::log {

namespace {
spdlog::logger& Logger() {
  // Logs go to stderr so that stdout stays clean for summaries and tables.
  static std::shared_ptr<spdlog::logger> logger = [] {
    auto l = spdlog::stderr_color_mt("inspectmap");
    l->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return *logger;
}
}  // namespace

void SetLevel(Level level) {
  static const spdlog::level::level_enum map[] = {spdlog::level::debug, spdlog::level::info,
                                                  spdlog::level::warn, spdlog::level::err,
                                                  spdlog::level::off};
  Logger().set_level(map[static_cast<int>(level)]);
}
void Debug(const std::string& message) { Logger().debug(message); }
void Info(const std::string& message) { Logger().info(message); }
void Warn(const std::string& message) { Logger().warn(message); }
void Error(const std::string& message) { Logger().error(message); }

}  // namespace inspectmap::log
