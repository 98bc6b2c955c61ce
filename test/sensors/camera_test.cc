#include "sensors/camera.h"

#include <gtest/gtest.h>

#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

struct ModelCase {
  const char* label;
  CameraModelType type;
  int width, height;
  double fx, fy, cx, cy;
  std::vector<double> d;
};

std::vector<ModelCase> Cases() {
  return {
      {"pinhole_tum_fr3", CameraModelType::kPinhole, 640, 480, 535.4, 539.2, 320.1, 247.6, {}},
      {"radtan_euroc_cam0", CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375,
       {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05}},
      {"radtan5_tum_fr1", CameraModelType::kRadTan, 640, 480, 517.3, 516.5, 318.6, 255.3,
       {0.2624, -0.9531, -0.0054, 0.0026, 1.1633}},
      // TUM-VI style fisheye (Kannala-Brandt).
      {"equidistant_tumvi", CameraModelType::kEquidistant, 512, 512, 190.978, 190.973, 254.932,
       256.897, {0.0034823894, 0.000715034, -0.0020532361, 0.000202935}},
  };
}

class CameraModelTest : public ::testing::TestWithParam<ModelCase> {
 protected:
  std::unique_ptr<CameraModel> Make() const {
    const ModelCase& c = GetParam();
    return MakeCameraModel(c.type, c.width, c.height, c.fx, c.fy, c.cx, c.cy, c.d);
  }
};

TEST_P(CameraModelTest, UnprojectProjectRoundTripOverImage) {
  const auto cam = Make();
  EXPECT_EQ(cam->type(), GetParam().type);
  for (double v = 0; v <= cam->height() - 1; v += (cam->height() - 1) / 12.0) {
    for (double u = 0; u <= cam->width() - 1; u += (cam->width() - 1) / 16.0) {
      const Eigen::Vector2d uv(u, v);
      const Eigen::Vector3d ray = cam->Unproject(uv);
      if (ray.z() > 0) {
        EXPECT_NEAR(ray.z(), 1.0, 1e-12);
      }
      for (double depth : {0.3, 2.0, 25.0}) {
        Eigen::Vector2d back;
        ASSERT_TRUE(cam->Project(depth * ray, &back)) << "uv=" << uv.transpose();
        EXPECT_NEAR((back - uv).norm(), 0.0, 1e-6) << "uv=" << uv.transpose();
      }
    }
  }
}

TEST_P(CameraModelTest, ProjectUnprojectRoundTripOfPoints) {
  const auto cam = Make();
  for (double x = -0.6; x <= 0.6; x += 0.1) {
    for (double y = -0.4; y <= 0.4; y += 0.1) {
      const Eigen::Vector3d p(x, y, 1.0);
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam->Project(3.0 * p, &uv));
      EXPECT_NEAR((cam->Unproject(uv) - p).norm(), 0.0, 1e-9);
    }
  }
}

TEST_P(CameraModelTest, ProjectJacobianMatchesNumerical) {
  const auto cam = Make();
  const std::vector<Eigen::Vector3d> points = {
      {0.0, 0.0, 2.0}, {0.3, -0.2, 1.5}, {-0.5, 0.35, 1.0}, {1.2, 0.8, 4.0}, {-0.05, 0.4, 0.7}};
  for (const auto& p : points) {
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J;
    ASSERT_TRUE(cam->Project(p, &uv, &J));
    const std::function<Eigen::Vector2d(const Eigen::Vector3d&)> f = [&](const Eigen::Vector3d& q) {
      Eigen::Vector2d out;
      EXPECT_TRUE(cam->Project(q, &out));
      return out;
    };
    const Eigen::Matrix<double, 2, 3> Jn = test::NumericalJacobian<2, 3>(f, p);
    EXPECT_MATRIX_NEAR(J, Jn, 1e-5 * (1.0 + Jn.cwiseAbs().maxCoeff()));
  }
}

TEST_P(CameraModelTest, RejectsPointsBehindTheCamera) {
  const auto cam = Make();
  Eigen::Vector2d uv;
  EXPECT_FALSE(cam->Project({0.1, 0.1, -1.0}, &uv));
  EXPECT_FALSE(cam->Project({0.0, 0.0, -2.0}, &uv));
  EXPECT_FALSE(cam->Project({0.0, 0.0, 0.0}, &uv));
  if (GetParam().type != CameraModelType::kEquidistant) {
    EXPECT_FALSE(cam->Project({1.0, 0.0, 0.0}, &uv));
  }
}

TEST_P(CameraModelTest, AccessorsAndSummary) {
  const ModelCase& c = GetParam();
  const auto cam = Make();
  EXPECT_EQ(cam->width(), c.width);
  EXPECT_EQ(cam->height(), c.height);
  EXPECT_EQ(cam->fx(), c.fx);
  EXPECT_EQ(cam->cy(), c.cy);
  EXPECT_EQ(cam->distortion(), c.d);
  EXPECT_TRUE(cam->InImage({0, 0}));
  EXPECT_TRUE(cam->InImage({c.width - 1.0, c.height - 1.0}));
  EXPECT_FALSE(cam->InImage({c.width - 1.0, c.height - 1.0}, 1.0));
  EXPECT_FALSE(cam->InImage({-0.1, 10}));
  EXPECT_EQ(cam->Summary().rfind(ToString(c.type) + " " + std::to_string(c.width) + "x", 0), 0u)
      << cam->Summary();
}

INSTANTIATE_TEST_SUITE_P(Models, CameraModelTest, ::testing::ValuesIn(Cases()),
                         [](const auto& info) { return std::string(info.param.label); });

TEST(CameraModel, SummaryFormat) {
  const auto cam = MakeCameraModel(CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215,
                                   248.375, {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
  EXPECT_EQ(cam->Summary(),
            "radtan 752x480 fx=458.654 fy=457.296 cx=367.215 cy=248.375 "
            "d=[-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]");
}

TEST(CameraModel, EquidistantBeyondNinetyDegrees) {
  // A wide fisheye: pixels beyond 90 deg give unit bearings with z < 0.
  // 600x600 at f = 200 px sees up to 2.12 rad (121 deg) in the corners.
  const auto cam = MakeCameraModel(CameraModelType::kEquidistant, 600, 600, 200, 200, 300, 300,
                                   {0, 0, 0, 0});
  const Eigen::Vector3d p(std::sin(2.0), 0.0, std::cos(2.0));  // 2 rad ~ 115 deg off axis.
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(cam->Project(p, &uv, &J));
  EXPECT_NEAR(uv.x(), 300 + 200 * 2.0, 1e-9);
  EXPECT_FALSE(cam->Project({std::sin(2.5), 0.0, std::cos(2.5)}, &uv));  // 143 deg
  const Eigen::Vector3d b = cam->Unproject(uv);
  EXPECT_NEAR(b.norm(), 1.0, 1e-12);
  EXPECT_NEAR((b - p).norm(), 0.0, 1e-9);
  const std::function<Eigen::Vector2d(const Eigen::Vector3d&)> f = [&](const Eigen::Vector3d& q) {
    Eigen::Vector2d out;
    cam->Project(q, &out);
    return out;
  };
  EXPECT_MATRIX_NEAR(J, (test::NumericalJacobian<2, 3>(f, p)), 1e-5);
}

TEST(CameraModel, TypeNames) {
  for (auto t : {CameraModelType::kPinhole, CameraModelType::kRadTan, CameraModelType::kEquidistant})
    EXPECT_EQ(CameraModelTypeFromString(ToString(t)), t);
  EXPECT_EQ(CameraModelTypeFromString("radial-tangential"), CameraModelType::kRadTan);
  EXPECT_EQ(CameraModelTypeFromString("fisheye"), CameraModelType::kEquidistant);
  EXPECT_THROW(CameraModelTypeFromString("omni"), InputError);
}

TEST(CameraModel, BadParametersAreInputErrors) {
  using T = CameraModelType;
  EXPECT_THROW(MakeCameraModel(T::kPinhole, 0, 480, 500, 500, 320, 240), InputError);
  EXPECT_THROW(MakeCameraModel(T::kPinhole, 640, -1, 500, 500, 320, 240), InputError);
  EXPECT_THROW(MakeCameraModel(T::kPinhole, 640, 480, 0, 500, 320, 240), InputError);
  EXPECT_THROW(MakeCameraModel(T::kPinhole, 640, 480, 500, -5, 320, 240), InputError);
  EXPECT_THROW(MakeCameraModel(T::kPinhole, 640, 480, NAN, 500, 320, 240), InputError);
  EXPECT_THROW(MakeCameraModel(T::kPinhole, 640, 480, 500, 500, INFINITY, 240), InputError);
  EXPECT_THROW(MakeCameraModel(T::kPinhole, 640, 480, 500, 500, 320, 240, {0.1, 0, 0, 0}),
               InputError);
  EXPECT_THROW(MakeCameraModel(T::kRadTan, 640, 480, 500, 500, 320, 240, {0.1, 0.2, 0.3}),
               InputError);
  EXPECT_THROW(MakeCameraModel(T::kRadTan, 640, 480, 500, 500, 320, 240, {}), InputError);
  EXPECT_THROW(MakeCameraModel(T::kRadTan, 640, 480, 500, 500, 320, 240, {0, 0, NAN, 0}),
               InputError);
  EXPECT_THROW(MakeCameraModel(T::kEquidistant, 640, 480, 500, 500, 320, 240, {0, 0, 0, 0, 0}),
               InputError);
  // Zero distortion on a pinhole is accepted (TUM fr3 lists five zeros).
  EXPECT_NO_THROW(MakeCameraModel(T::kPinhole, 640, 480, 500, 500, 320, 240, {0, 0, 0, 0, 0}));
}

}  // namespace
}  // namespace inspectmap
