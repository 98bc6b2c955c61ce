#include "sensors/rectification.h"

#include <gtest/gtest.h>

#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

const char* const kEuroc = "euroc/V1_01_easy_first95/mav0";

TEST(Rectification, EurocStereoPair) {
  IM_REQUIRE_SHARED_DATA(kEuroc);
  const auto left = ReadEurocCameraYaml(test::SharedDataDir() / kEuroc / "cam0/sensor.yaml");
  const auto right = ReadEurocCameraYaml(test::SharedDataDir() / kEuroc / "cam1/sensor.yaml");
  const StereoRectification rect = RectifyStereo(left, right);
  EXPECT_NEAR(rect.baseline_m, 0.110, 0.002);
  ASSERT_NE(rect.rectified, nullptr);
  EXPECT_EQ(rect.rectified->type(), CameraModelType::kPinhole);
  EXPECT_EQ(rect.rectified->width(), 752);
  EXPECT_EQ(rect.rectified->height(), 480);
  EXPECT_GT(rect.rectified->fx(), 300);
  for (const cv::Mat* m : {&rect.left_map_x, &rect.left_map_y, &rect.right_map_x,
                           &rect.right_map_y}) {
    EXPECT_EQ(m->cols, 752);
    EXPECT_EQ(m->rows, 480);
    EXPECT_EQ(m->type(), CV_32FC1);
  }
  // A point in front of the rig lands on the same row in both rectified images,
  // with disparity f * b / Z.
  const Eigen::Vector3d p_left(0.3, -0.2, 4.0);
  const SE3 right_from_left = right.body_from_camera.inverse() * left.body_from_camera;
  const Eigen::Vector3d pl = rect.rect_left_from_left * p_left;
  const Eigen::Vector3d pr = rect.rect_right_from_right * (right_from_left * p_left);
  Eigen::Vector2d ul, ur;
  ASSERT_TRUE(rect.rectified->Project(pl, &ul));
  ASSERT_TRUE(rect.rectified->Project(pr, &ur));
  EXPECT_NEAR(ul.y(), ur.y(), 1e-6);
  EXPECT_NEAR(ul.x() - ur.x(), rect.rectified->fx() * rect.baseline_m / pl.z(), 1e-6);
  // The left map sends a rectified pixel to where the original camera sees that ray.
  Eigen::Vector2d orig;
  ASSERT_TRUE(left.camera->Project(p_left, &orig));
  const int u = static_cast<int>(std::lround(ul.x())), v = static_cast<int>(std::lround(ul.y()));
  const Eigen::Vector3d ray_rect = rect.rectified->Unproject(Eigen::Vector2d(u, v));
  Eigen::Vector2d expect;
  ASSERT_TRUE(left.camera->Project(rect.rect_left_from_left.transpose() * ray_rect, &expect));
  EXPECT_NEAR(rect.left_map_x.at<float>(v, u), expect.x(), 0.05);
  EXPECT_NEAR(rect.left_map_y.at<float>(v, u), expect.y(), 0.05);
}

TEST(Rectification, UndistortionMaps) {
  const auto radtan = MakeCameraModel(CameraModelType::kRadTan, 752, 480, 458.654, 457.296,
                                      367.215, 248.375, {-0.28, 0.07, 0.0002, 0.00002});
  const auto fisheye = MakeCameraModel(CameraModelType::kEquidistant, 512, 512, 190.978, 190.973,
                                       254.932, 256.897, {0.0035, 0.0007, -0.002, 0.0002});
  for (const CameraModel* cam : {radtan.get(), fisheye.get()}) {
    const UndistortionMaps maps = MakeUndistortionMaps(*cam);
    ASSERT_EQ(maps.map_x.cols, cam->width());
    ASSERT_EQ(maps.map_x.rows, cam->height());
    ASSERT_EQ(maps.map_y.size(), maps.map_x.size());
    // Each target pixel maps to the distorted image of its pinhole ray.
    for (const auto& uv : {Eigen::Vector2d(100, 80), Eigen::Vector2d(300, 250),
                           Eigen::Vector2d(cam->width() - 50, cam->height() - 40)}) {
      Eigen::Vector2d src;
      ASSERT_TRUE(cam->Project(maps.target->Unproject(uv), &src));
      EXPECT_NEAR(maps.map_x.at<float>(int(uv.y()), int(uv.x())), src.x(), 0.05) << cam->Summary();
      EXPECT_NEAR(maps.map_y.at<float>(int(uv.y()), int(uv.x())), src.y(), 0.05) << cam->Summary();
    }
  }
  EXPECT_THROW(MakeUndistortionMaps(*radtan, *fisheye), InputError);
}

TEST(Rectification, RejectsMixedModels) {
  CameraCalibration a, b;
  a.name = "a";
  b.name = "b";
  a.camera = MakeCameraModel(CameraModelType::kPinhole, 640, 480, 500, 500, 320, 240);
  b.camera = MakeCameraModel(CameraModelType::kEquidistant, 640, 480, 500, 500, 320, 240,
                             {0, 0, 0, 0});
  b.body_from_camera = SE3(SO3(), Eigen::Vector3d(0.1, 0, 0));
  EXPECT_THROW(RectifyStereo(a, b), InputError);
  b.camera = MakeCameraModel(CameraModelType::kPinhole, 640, 480, 500, 500, 320, 240);
  const auto r = RectifyStereo(a, b);
  EXPECT_NEAR(r.baseline_m, 0.1, 1e-12);
  b.body_from_camera = SE3();
  EXPECT_THROW(RectifyStereo(a, b), InputError);
}

}  // namespace
}  // namespace inspectmap
