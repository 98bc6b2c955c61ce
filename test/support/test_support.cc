#include "support/test_support.h"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace inspectmap::test {

std::filesystem::path SharedDataDir() {
  const char* env = std::getenv("INSPECTMAP_SHARED_DATA");
  if (env && *env) return env;
  return INSPECTMAP_SHARED_DATA_DEFAULT;
}

bool SharedDataRequired() {
  const char* env = std::getenv("INSPECTMAP_REQUIRE_SHARED_DATA");
  return env && std::string(env) == "1";
}

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  path_ = std::filesystem::temp_directory_path() /
          ("inspectmap_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteText(const std::filesystem::path& path, const std::string& content) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << content;
}

}  // namespace inspectmap::test
