// libFuzzer target: the ASL/EuRoC CSV streams (io/dataset_readers.h): imu0, wheel0 and
// camera image indices. The first byte picks the reader; the rest is data.csv.
#include "fuzz_support.h"
#include "io/dataset_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  using namespace inspectmap::internal;
  if (size < 1) return 0;
  const int sel = data[0] % 3;
  const auto csv = fuzz::InputFile("asl/data.csv", data + 1, size - 1);
  switch (sel) {
    case 0: fuzz::ExpectCleanParse("imu csv", [&] { ReadAslImu(csv); }); break;
    case 1: fuzz::ExpectCleanParse("wheel csv", [&] { ReadAslWheel(csv); }); break;
    default:
      fuzz::ExpectCleanParse("image index", [&] { ReadAslImageIndex(csv, fuzz::Scratch() / "asl" / "data", "cam0"); });
  }
  return 0;
}
