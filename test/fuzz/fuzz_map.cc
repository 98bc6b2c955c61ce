// libFuzzer target: map.bin (map/map.h ReadMap), the saved keyframe map that export,
// refine, localise and merge read.
#include "fuzz_support.h"
#include "map/map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  const auto path = fuzz::InputFile("map.bin", data, size);
  fuzz::ExpectCleanParse("map.bin", [&] { ReadMap(path); });
  return 0;
}
