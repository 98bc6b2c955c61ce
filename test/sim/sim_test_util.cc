#include "sim_test_util.h"

#include <fstream>
#include <iterator>

namespace inspectmap::sim::test {

std::filesystem::path ConfigsDir() { return INSPECTMAP_CONFIGS_DIR; }

std::string WorldPath(const std::string& name) {
  return (ConfigsDir() / "sim" / "worlds" / (name + ".yaml")).string();
}

ScenarioOptions SmallScenario(const std::string& format, double duration_s) {
  ScenarioOptions o;
  o.world = WorldPath("vicon_room");
  o.format = format;
  o.duration_s = duration_s;
  o.camera.width = 64;
  o.camera.height = 48;
  o.camera.intrinsics = {40, 40, 31.5, 23.5};
  o.camera.rate_hz = 5;
  o.render.supersampling = 1;
  o.trajectory.waypoints = {-2, -2, 1.2, 45, 0, -2.5, 1.5, 60, 2, -1.5, 1.8, 120, 2.2, 1, 1.5, 180};
  return o;
}

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace inspectmap::sim::test
