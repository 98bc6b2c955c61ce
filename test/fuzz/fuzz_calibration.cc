// libFuzzer target: calibration files (sensors/calibration.h): EuRoC camera / IMU
// sensor.yaml, wheel and depth sensor.yaml, rig YAML and KITTI calib.txt. The first
// byte picks the reader; the rest is the file.
#include "fuzz_support.h"
#include "sensors/calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  if (size < 1) return 0;
  const int sel = data[0] % 6;
  const auto yaml = fuzz::InputFile(sel == 5 ? "calib.txt" : "sensor.yaml", data + 1, size - 1);
  switch (sel) {
    case 0: fuzz::ExpectCleanParse("camera yaml", [&] { ReadEurocCameraYaml(yaml); }); break;
    case 1: fuzz::ExpectCleanParse("imu yaml", [&] { ReadEurocImuYaml(yaml); }); break;
    case 2: fuzz::ExpectCleanParse("wheel yaml", [&] { ReadWheelSensorYaml(yaml); }); break;
    case 3: fuzz::ExpectCleanParse("depth yaml", [&] { ReadDepthSensorYaml(yaml); }); break;
    case 4: fuzz::ExpectCleanParse("rig yaml", [&] { ReadRigYaml(yaml); }); break;
    default: fuzz::ExpectCleanParse("kitti calib", [&] { ReadKittiCalib(yaml); });
  }
  return 0;
}
