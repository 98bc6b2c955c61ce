// Helpers shared by the simulator tests: small, fast scenarios.
#pragma once

#include <filesystem>
#include <string>

#include "sim/simulator.h"

namespace inspectmap::sim::test {

// configs/ of the source tree.
std::filesystem::path ConfigsDir();
// A shipped world file, e.g. WorldPath("vicon_room").
std::string WorldPath(const std::string& name);
// A fast scenario: 64x48 camera at 5 Hz, no supersampling, `format`, in vicon_room.
ScenarioOptions SmallScenario(const std::string& format, double duration_s);
// All bytes of a file.
std::string ReadBytes(const std::filesystem::path& path);

}  // namespace inspectmap::sim::test
