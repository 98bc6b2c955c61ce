#include "sensors/calibration.h"

#include <gtest/gtest.h>

#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

const char* const kEuroc = "euroc/V1_01_easy_first95/mav0";
const char* const kKitti = "kitti/07_first160/calib.txt";

// Runs f, expecting an InputError whose what() contains every string in `parts`.
template <typename F>
void ExpectInputError(F f, const std::vector<std::string>& parts, int64_t line = -1) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what() << " lacks " << p;
    if (line >= 0) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
  }
}

TEST(EurocCalibration, ReadsRealCam0) {
  IM_REQUIRE_SHARED_DATA(kEuroc);
  const CameraCalibration c =
      ReadEurocCameraYaml(test::SharedDataDir() / kEuroc / "cam0/sensor.yaml");
  EXPECT_EQ(c.name, "cam0");
  ASSERT_NE(c.camera, nullptr);
  EXPECT_EQ(c.camera->type(), CameraModelType::kRadTan);
  EXPECT_EQ(c.camera->width(), 752);
  EXPECT_EQ(c.camera->height(), 480);
  EXPECT_DOUBLE_EQ(c.camera->fx(), 458.654);
  EXPECT_DOUBLE_EQ(c.camera->fy(), 457.296);
  EXPECT_DOUBLE_EQ(c.camera->cx(), 367.215);
  EXPECT_DOUBLE_EQ(c.camera->cy(), 248.375);
  ASSERT_EQ(c.camera->distortion().size(), 4u);
  EXPECT_DOUBLE_EQ(c.camera->distortion()[0], -0.28340811);
  EXPECT_DOUBLE_EQ(c.rate_hz, 20.0);
  const Eigen::Matrix4d T = c.body_from_camera.matrix();
  EXPECT_MATRIX_NEAR(T.row(0), Eigen::RowVector4d(0.0148655429818, -0.999880929698,
                                                  0.00414029679422, -0.0216401454975),
                     1e-9);
  EXPECT_NEAR(T(1, 3), -0.064676986768, 1e-12);
}

TEST(EurocCalibration, ReadsRealCam1AndImu) {
  IM_REQUIRE_SHARED_DATA(kEuroc);
  const CameraCalibration c1 =
      ReadEurocCameraYaml(test::SharedDataDir() / kEuroc / "cam1/sensor.yaml");
  EXPECT_EQ(c1.name, "cam1");
  EXPECT_DOUBLE_EQ(c1.camera->fx(), 457.587);
  EXPECT_NEAR(c1.body_from_camera.translation().y(), 0.0453689425024, 1e-12);
  const ImuCalibration imu = ReadEurocImuYaml(test::SharedDataDir() / kEuroc / "imu0/sensor.yaml");
  EXPECT_EQ(imu.name, "imu0");
  EXPECT_DOUBLE_EQ(imu.noise.gyro_noise_density, 1.6968e-04);
  EXPECT_DOUBLE_EQ(imu.noise.gyro_random_walk, 1.9393e-05);
  EXPECT_DOUBLE_EQ(imu.noise.accel_noise_density, 2.0e-3);
  EXPECT_DOUBLE_EQ(imu.noise.accel_random_walk, 3.0e-3);
  EXPECT_DOUBLE_EQ(imu.rate_hz, 200.0);
  EXPECT_MATRIX_NEAR(imu.body_from_imu.matrix(), Eigen::Matrix4d::Identity(), 1e-15);
}

TEST(EurocCalibration, MissingAndBadKeysNameFileAndKey) {
  test::TempDir dir;
  const auto path = dir / "cam0/sensor.yaml";
  test::WriteText(path, "%YAML:1.0\nsensor_type: camera\nrate_hz: 20\nresolution: [752, 480]\n"
                        "camera_model: pinhole\nintrinsics: [458, 457, 367, 248]\n");
  ExpectInputError([&] { ReadEurocCameraYaml(path); }, {path.string(), "T_BS"});
  test::WriteText(path, "%YAML:1.0\nT_BS: {rows: 4, cols: 4, data: [1,0,0,0, 0,1,0,0, 0,0,1,0, "
                        "0,0,0,1]}\nrate_hz: 20\nresolution: [752]\ncamera_model: pinhole\n"
                        "intrinsics: [458, 457, 367, 248]\n");
  ExpectInputError([&] { ReadEurocCameraYaml(path); }, {path.string(), "resolution"}, 4);
  ExpectInputError([&] { ReadEurocImuYaml(dir / "nope.yaml"); }, {"nope.yaml", "does not exist"});
}

TEST(KittiCalibration, ReadsRealCalib) {
  IM_REQUIRE_SHARED_DATA(kKitti);
  const auto P = ReadKittiCalib(test::SharedDataDir() / kKitti);
  ASSERT_EQ(P.size(), 4u);
  EXPECT_DOUBLE_EQ(P[0](0, 0), 707.0912);
  EXPECT_DOUBLE_EQ(P[0](1, 2), 183.1104);
  EXPECT_NEAR(-P[1](0, 3) / P[1](0, 0), 0.537, 1e-3);
}

TEST(KittiCalibration, UnlabelledAndTrAndErrors) {
  test::TempDir dir;
  std::string row;
  for (int i = 0; i < 12; ++i) row += std::to_string(i + 1) + " ";
  test::WriteText(dir / "a.txt", row + "\n" + row + "\n" + row + "\n");
  const auto P = ReadKittiCalib(dir / "a.txt");
  ASSERT_EQ(P.size(), 3u);
  EXPECT_EQ(P[2](2, 3), 12.0);
  test::WriteText(dir / "b.txt", "P0: " + row + "\nP1: " + row + "\nTr: " + row + "\n");
  EXPECT_EQ(ReadKittiCalib(dir / "b.txt").size(), 2u);
  test::WriteText(dir / "c.txt", "P0: 1 2 3\n");
  ExpectInputError([&] { ReadKittiCalib(dir / "c.txt"); }, {"c.txt", "12 numbers"}, 1);
  test::WriteText(dir / "d.txt", "P0: " + row + "\nP1: 1 2 3 4 5 6 7 8 9 10 11 nan\n");
  ExpectInputError([&] { ReadKittiCalib(dir / "d.txt"); }, {"d.txt"}, 2);
  test::WriteText(dir / "e.txt", "Tr: " + row + "\n");
  ExpectInputError([&] { ReadKittiCalib(dir / "e.txt"); }, {"e.txt", "P0"});
}

SensorRig ExampleRig() {
  SensorRig rig;
  CameraCalibration c0;
  c0.name = "cam0";
  c0.camera = MakeCameraModel(CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215,
                              248.375, {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
  c0.body_from_camera = SE3(SO3::Exp({0.1, -0.2, 1.5}), Eigen::Vector3d(-0.02, -0.06, 0.01));
  c0.rate_hz = 20;
  CameraCalibration c1;
  c1.name = "fish eye \"left\"";
  c1.camera = MakeCameraModel(CameraModelType::kEquidistant, 512, 512, 190.978, 190.973, 254.932,
                              256.897, {0.0034823894, 0.000715034, -0.0020532361, 0.000202935});
  rig.cameras = {c0, c1};
  ImuCalibration imu;
  imu.name = "imu0";
  imu.noise.gyro_noise_density = 1.1e-4;
  imu.rate_hz = 400;
  imu.body_from_imu = SE3(SO3::Exp({0.01, 0.02, 0.03}), Eigen::Vector3d(0.1, 0.2, 0.3));
  rig.imu = imu;
  WheelCalibration wheel;
  wheel.ticks_per_revolution = 4096;
  wheel.baseline_m = 0.456;
  rig.wheel = wheel;
  rig.depth = DepthCalibration{5000.0, 8.0};
  return rig;
}

void ExpectSameSE3(const SE3& a, const SE3& b) {
  EXPECT_MATRIX_NEAR(a.matrix(), b.matrix(), 1e-14);
}

TEST(RigYaml, RoundTrip) {
  const SensorRig rig = ExampleRig();
  test::TempDir dir;
  test::WriteText(dir / "rig.yaml", RigToYaml(rig));
  const SensorRig back = ReadRigYaml(dir / "rig.yaml");
  ASSERT_EQ(back.cameras.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const auto& a = *rig.cameras[i].camera;
    const auto& b = *back.cameras[i].camera;
    EXPECT_EQ(back.cameras[i].name, rig.cameras[i].name);
    EXPECT_EQ(b.type(), a.type());
    EXPECT_EQ(b.width(), a.width());
    EXPECT_EQ(b.height(), a.height());
    EXPECT_EQ(b.fx(), a.fx());
    EXPECT_EQ(b.cy(), a.cy());
    EXPECT_EQ(b.distortion(), a.distortion());
    EXPECT_EQ(back.cameras[i].rate_hz, rig.cameras[i].rate_hz);
    ExpectSameSE3(back.cameras[i].body_from_camera, rig.cameras[i].body_from_camera);
  }
  ASSERT_TRUE(back.imu);
  EXPECT_EQ(back.imu->noise.gyro_noise_density, 1.1e-4);
  EXPECT_EQ(back.imu->noise.accel_random_walk, rig.imu->noise.accel_random_walk);
  EXPECT_EQ(back.imu->rate_hz, 400);
  ExpectSameSE3(back.imu->body_from_imu, rig.imu->body_from_imu);
  ASSERT_TRUE(back.wheel);
  EXPECT_EQ(back.wheel->ticks_per_revolution, 4096);
  EXPECT_EQ(back.wheel->baseline_m, 0.456);
  ASSERT_TRUE(back.depth);
  EXPECT_EQ(back.depth->max_depth_m, 8.0);
  EXPECT_EQ(RigToYaml(back), RigToYaml(rig));
  EXPECT_NE(rig.Summary().find("camera cam0: radtan 752x480"), std::string::npos) << rig.Summary();
}

TEST(RigYaml, MatrixTransformAndDefaults) {
  test::TempDir dir;
  test::WriteText(dir / "rig.yaml",
                  "cameras:\n"
                  "  - model: pinhole\n"
                  "    width: 640\n"
                  "    height: 480\n"
                  "    intrinsics: [535.4, 539.2, 320.1, 247.6]\n"
                  "    body_from_camera: [0, -1, 0, 0.5,  1, 0, 0, 0,  0, 0, 1, -1,  0, 0, 0, 1]\n");
  const SensorRig rig = ReadRigYaml(dir / "rig.yaml");
  ASSERT_EQ(rig.cameras.size(), 1u);
  EXPECT_EQ(rig.cameras[0].name, "cam0");
  EXPECT_FALSE(rig.imu || rig.wheel || rig.depth);
  EXPECT_NEAR((rig.cameras[0].body_from_camera * Eigen::Vector3d(1, 0, 0) -
               Eigen::Vector3d(0.5, 1, -1)).norm(), 0, 1e-12);
}

TEST(RigYaml, UnknownKeyNamesKeyFileAndLine) {
  test::TempDir dir;
  const auto path = dir / "rig.yaml";
  test::WriteText(path, "depth:\n  depth_factor: 5000\n  max_depth: 3\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {path.string(), "depth.max_depth", ":3:"}, 3);
  test::WriteText(path, "cameras:\n  - model: pinhole\n    width: 640\n    height: 480\n"
                        "    intrinsics: [1, 1, 1, 1]\n    focal: 3\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"cameras[0].focal"}, 6);
  test::WriteText(path, "imus:\n  rate_hz: 100\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"unknown key 'imus'"}, 1);
}

TEST(RigYaml, MissingAndBadValues) {
  test::TempDir dir;
  const auto path = dir / "rig.yaml";
  test::WriteText(path, "cameras:\n  - model: pinhole\n    width: 640\n    intrinsics: [1, 1, 1, 1]\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"missing key 'cameras[0].height'"}, 2);
  test::WriteText(path, "imu:\n  gyro_noise_density: .nan\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"imu.gyro_noise_density", "finite"}, 2);
  test::WriteText(path, "wheel:\n  baseline_m: nan\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"wheel.baseline_m"}, 2);
  test::WriteText(path, "wheel:\n  baseline_m: -1\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"baseline_m", "> 0"}, 2);
  test::WriteText(path, "cameras:\n  - model: radtan\n    width: 640\n    height: 480\n"
                        "    intrinsics: [500, 500, 320, 240]\n    distortion: [0.1]\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"cameras[0]", "distortion"}, 2);
  test::WriteText(path, "cameras:\n  - model: orthographic\n    width: 640\n    height: 480\n"
                        "    intrinsics: [500, 500, 320, 240]\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"orthographic"}, 2);
  test::WriteText(path, "cameras:\n  - model: pinhole\n    width: 640.5\n    height: 480\n"
                        "    intrinsics: [500, 500, 320, 240]\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"cameras[0].width", "integer"}, 3);
  test::WriteText(path, "imu:\n  body_from_imu: {quaternion_wxyz: [2, 0, 0, 0], translation: [0, 0, 0]}\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"unit quaternion"}, 2);
  test::WriteText(path, "imu:\n  body_from_imu: [1, 2, 3]\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"imu.body_from_imu", "16"}, 2);
  test::WriteText(path, "cameras: [\n");
  ExpectInputError([&] { ReadRigYaml(path); }, {"invalid YAML"});
}

TEST(RigYaml, PresetsParse) {
  const std::filesystem::path configs = std::filesystem::path(INSPECTMAP_SOURCE_DIR) / "configs";
  const SensorRig fr1 = ReadRigYaml(configs / "tum/fr1.yaml");
  ASSERT_EQ(fr1.cameras.size(), 1u);
  EXPECT_EQ(fr1.cameras[0].camera->type(), CameraModelType::kRadTan);
  EXPECT_EQ(fr1.cameras[0].camera->fx(), 517.3);
  EXPECT_EQ(fr1.cameras[0].camera->distortion().size(), 5u);
  ASSERT_TRUE(fr1.depth);
  EXPECT_EQ(fr1.depth->depth_factor, 5000.0);
  const SensorRig fr2 = ReadRigYaml(configs / "tum/fr2.yaml");
  EXPECT_EQ(fr2.cameras.at(0).camera->cx(), 325.1);
  const SensorRig fr3 = ReadRigYaml(configs / "tum/fr3.yaml");
  EXPECT_EQ(fr3.cameras.at(0).camera->type(), CameraModelType::kPinhole);
  EXPECT_EQ(fr3.cameras.at(0).camera->fy(), 539.2);
  const SensorRig example = ReadRigYaml(configs / "rigs/example_rig.yaml");
  EXPECT_EQ(example.cameras.size(), 2u);
  EXPECT_TRUE(example.imu && example.wheel && example.depth);
}

}  // namespace
}  // namespace inspectmap
