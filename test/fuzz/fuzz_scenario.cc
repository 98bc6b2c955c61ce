// libFuzzer target: simulator scenario and world YAML (sim/simulator.h LoadScenario,
// sim/world.h ParseWorld). The first byte picks which; the rest is the file.
#include "fuzz_support.h"
#include "sim/simulator.h"
#include "sim/world.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  using namespace inspectmap::sim;
  if (size < 1) return 0;
  if (data[0] & 1) {
    const std::string yaml(reinterpret_cast<const char*>(data + 1), size - 1);
    fuzz::ExpectCleanParse("world", [&] { ParseWorld(yaml, "world.yaml"); });
  } else {
    const auto path = fuzz::InputFile("scenario/scenario.yaml", data + 1, size - 1);
    fuzz::ExpectCleanParse("scenario", [&] { LoadScenario(path); });
  }
  return 0;
}
