// Camera projection models: pinhole, radial-tangential (OpenCV / Kalibr "radtan")
// and equidistant fisheye (Kannala-Brandt k1..k4, as Kalibr "equidistant" and
// cv::fisheye).
//
// Conventions: the camera frame has x right, y down, z forward (optical axis);
// pixel coordinates uv are in pixels with (0, 0) the centre of the top-left pixel
// (OpenCV convention). Focal lengths fx, fy and the principal point cx, cy are in
// pixels; distortion coefficients are unitless and act on normalised coordinates
// (x/z, y/z).
//
// Eigen only: OpenCV is kept out of this header (see rectification.h).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace inspectmap {

enum class CameraModelType {
  kPinhole,      // no distortion
  kRadTan,       // distortion k1 k2 p1 p2 [k3]
  kEquidistant,  // distortion k1 k2 k3 k4 (Kannala-Brandt)
};

// "pinhole", "radtan", "equidistant".
std::string ToString(CameraModelType type);
// Parses the names above (plus the aliases "plumb_bob", "opencv" -> radtan and
// "fisheye", "kannala_brandt" -> equidistant). Throws InputError on anything else.
CameraModelType CameraModelTypeFromString(const std::string& name);

// Abstract camera model. Immutable after construction; create via MakeCameraModel().
class CameraModel {
 public:
  virtual ~CameraModel() = default;
  virtual CameraModelType type() const = 0;

  // Image size [pixels].
  int width() const { return width_; }
  int height() const { return height_; }
  // Intrinsics [pixels].
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  // Distortion coefficients (unitless). radtan: k1 k2 p1 p2 [k3]; equidistant:
  // k1 k2 k3 k4; pinhole: empty.
  const std::vector<double>& distortion() const { return distortion_; }
  // The 3x3 intrinsic matrix K = [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d K() const;

  // Projects a point in the camera frame [m] to pixels. Returns false (uv and J
  // left unspecified) if the point is outside the model's valid range:
  //  - pinhole / radtan: behind the camera (z <= 1e-9 m), or (radtan) beyond the
  //    radius where the radial distortion stops being monotonic;
  //  - equidistant: angle from the optical axis beyond where theta_d stops
  //    increasing or beyond 1.1 x the angle seen in the farthest image corner
  //    (so wide fisheyes project points at > 90 deg, but never straight behind).
  // Does NOT check the image bounds (use InImage).
  // J (optional) = d(uv)/d(p_in_cam), 2x3 [px/m].
  virtual bool Project(const Eigen::Vector3d& p_in_cam, Eigen::Vector2d* uv,
                       Eigen::Matrix<double, 2, 3>* J = nullptr) const = 0;

  // Bearing through pixel uv (the inverse of Project up to scale): a ray with
  // z = 1, except for equidistant pixels at >= 90 deg from the optical axis, where
  // the unit bearing is returned. Undistortion is iterative (to ~1e-10 in
  // normalised coordinates).
  virtual Eigen::Vector3d Unproject(const Eigen::Vector2d& uv) const = 0;

  // True if uv lies inside [border, width - 1 - border] x [border, height - 1 -
  // border] (pixel centres, in pixels).
  bool InImage(const Eigen::Vector2d& uv, double border = 0) const;

  // One line, e.g.
  // "radtan 752x480 fx=458.654 fy=457.296 cx=367.215 cy=248.375 d=[-0.28340811, ...]".
  std::string Summary() const;

 protected:
  CameraModel(int width, int height, double fx, double fy, double cx, double cy,
              std::vector<double> distortion)
      : width_(width), height_(height), fx_(fx), fy_(fy), cx_(cx), cy_(cy),
        distortion_(std::move(distortion)) {}

 private:
  int width_;
  int height_;
  double fx_, fy_, cx_, cy_;
  std::vector<double> distortion_;
};

// Creates a camera model. Validates the parameters and throws InputError if the
// size is not positive, a focal length is not positive, any value is not finite,
// or the number of distortion coefficients is wrong (pinhole: 0, or 4/5 zeros;
// radtan: 4 or 5; equidistant: 4).
std::unique_ptr<CameraModel> MakeCameraModel(CameraModelType type, int width, int height,
                                             double fx, double fy, double cx, double cy,
                                             std::vector<double> distortion = {});

}  // namespace inspectmap
