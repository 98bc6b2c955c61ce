// libFuzzer target: trajectory files (io/trajectory.h ReadTrajectory). The first byte
// picks the format (auto by name .txt / .csv, TUM, EuRoC csv, KITTI, timed KITTI) and whether
// stamps must increase; the rest is the file.
#include "fuzz_support.h"
#include "io/trajectory.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  if (size < 1) return 0;
  const uint8_t sel = data[0];
  static const TrajectoryFormat formats[] = {TrajectoryFormat::kAuto,  TrajectoryFormat::kAuto,
                                             TrajectoryFormat::kTum,   TrajectoryFormat::kEuroc,
                                             TrajectoryFormat::kKitti, TrajectoryFormat::kKittiTimed};
  const int f = sel % 6;
  const auto path = fuzz::InputFile(f == 1 || f == 3 ? "trajectory.csv" : "trajectory.txt", data + 1, size - 1);
  TrajectoryReadOptions o;
  o.format = formats[f];
  o.require_monotonic = (sel & 0x80) == 0;
  fuzz::ExpectCleanParse("trajectory", [&] { ReadTrajectory(path, o); });
  return 0;
}
