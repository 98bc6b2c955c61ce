// libFuzzer target: bags (bag/bag_reader.h: ROS 1, ROS 2 sqlite3, MCAP, chosen by the
// bytes) and the decoders of every message in them (bag/ros_messages.h).
#include "bag/bag_reader.h"
#include "bag/ros_messages.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace inspectmap;
  const auto path = fuzz::InputFile("in.bag", data, size);
  fuzz::ExpectCleanParse("bag", [&] {
    auto bag = BagReader::Open(path);
    bag->Read({}, [&](const BagMessage& m) {
      const BagTopic& t = bag->topics()[m.topic];
      try {
        if (IsPoseType(t.type)) DecodePoses(t.type, t.encoding, m.data);
        if (t.type == "sensor_msgs/Image") DecodeImage(t.encoding, m.data);
        if (t.type == "sensor_msgs/CompressedImage") DecodeCompressedImage(t.encoding, m.data);
        if (t.type == "sensor_msgs/Imu") DecodeImu(t.encoding, m.data);
        if (t.type == "sensor_msgs/CameraInfo") DecodeCameraInfo(t.encoding, m.data);
        if (t.type == "sensor_msgs/JointState") DecodeJointState(t.encoding, m.data);
      } catch (const InputError&) {
        // a damaged message: the next one
      }
      return true;
    });
  });
  return 0;
}
