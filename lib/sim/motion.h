// Smooth body motions for the simulator: C2 uniform cubic B-splines with analytic
// first and second derivatives, so the simulated IMU reads exact derivatives.
//
// Profiles (TrajectoryOptions::profile):
//  - "mav": position spline through the waypoint control points at speed_m_s; yaw from
//    the waypoints; roll/pitch from the spline's acceleration (a quadrotor tilts into
//    its acceleration), as splines themselves so everything stays C2.
//  - "handheld": like mav, plus seeded random roll/pitch/yaw wobble control points
//    (wobble_deg) for the 20-50 deg/s of a hand-held RGB-D camera.
//  - "ground_robot": planar differential drive. The forward speed v(t) and the yaw rate
//    w(t) are cubic B-splines through the `drive` commands (turns in place when v = 0);
//    yaw is their exact integral, the position their Gauss-Legendre integral (~1e-13 m).
//  - "replay": a real trajectory file (ReadTrajectory) fitted with a smoothing spline
//    (least squares with a second-difference penalty) on position and on the Euler
//    angles of the rotation relative to the first pose.
//  - "ground_replay": a real ground robot's forward speed and yaw rate (from its
//    trajectory file's planar path and heading) driven through the differential drive
//    of ground_robot, at height start[2]: the wheels and the motion agree exactly.
//
// Body frame: x forward, y left, z up (FLU); world z up.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "util/options.h"

namespace inspectmap::sim {

// Uniform cubic B-spline of dimension D over t in [0, (n - 3) * dt], n control points.
class UniformBSpline {
 public:
  UniformBSpline() = default;
  UniformBSpline(std::vector<Eigen::VectorXd> control, double dt);
  // Value and first two derivatives at t [s] (clamped to the valid span).
  void Evaluate(double t, Eigen::VectorXd* value, Eigen::VectorXd* d1 = nullptr,
                Eigen::VectorXd* d2 = nullptr) const;
  double duration() const { return (static_cast<double>(control_.size()) - 3.0) * dt_; }
  double dt() const { return dt_; }
  const std::vector<Eigen::VectorXd>& control() const { return control_; }

 private:
  std::vector<Eigen::VectorXd> control_;
  double dt_ = 1.0;
};

// The exact kinematic state of the body at one time.
struct MotionState {
  SE3 world_from_body;
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::Vector3d accel_world = Eigen::Vector3d::Zero();     // [m/s^2], without gravity
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();      // angular rate in body [rad/s]
};

class Motion {
 public:
  virtual ~Motion() = default;
  // State at t [s] since the start (0 <= t <= duration()).
  virtual MotionState At(double t) const = 0;
  virtual double duration() const = 0;
  // Forward speed and yaw rate of a planar differential-drive body, if this is one
  // (else derived from the state: v = body-x velocity, w = body-z rate).
  virtual void Unicycle(double t, double* v, double* w) const;
};

// Position spline + ZYX Euler-angle spline (yaw, pitch, roll) [rad]; the rotation is
// Rz(yaw) Ry(pitch) Rx(roll) * offset.
class SplineMotion : public Motion {
 public:
  SplineMotion(UniformBSpline position, UniformBSpline euler, SO3 rotation_offset = SO3());
  MotionState At(double t) const override;
  double duration() const override { return position_.duration(); }

 private:
  UniformBSpline position_, euler_;
  SO3 offset_;
};

// A floor bump: a raised strip across the floor, height h cos^4(pi u) over
// u = n . (p - c) / width in [-1/2, 1/2] (C2: the IMU stays exact), n the unit normal of
// the strip's centre line in the floor plane.
struct FloorBump {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // a point of the centre line [m]
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  double width_m = 0.1;
  double height_m = 0.01;
};

// Planar differential drive: spline of (v [m/s], w [rad/s]), start pose, height. With
// floor bumps the body rides on the floor's surface (height, pitch and roll from its
// gradient at the body origin) while (v, w) still drive the horizontal motion; the
// wheels' forward speed is then the speed along the surface, v sqrt(1 + slope^2), for
// both wheels (the slope at the body origin).
class UnicycleMotion : public Motion {
 public:
  UnicycleMotion(UniformBSpline controls, const Eigen::Vector3d& start_xyz, double start_yaw,
                 std::vector<FloorBump> bumps = {});
  MotionState At(double t) const override;
  double duration() const override { return controls_.duration(); }
  void Unicycle(double t, double* v, double* w) const override;

 private:
  // The floor's height above the plane [m], gradient and Hessian at (x, y).
  void Floor(const Eigen::Vector2d& xy, double* z, Eigen::Vector2d* g, Eigen::Matrix2d* H) const;
  Eigen::Vector2d Position(double t) const;  // horizontal position [m]
  double Yaw(double t) const;
  std::vector<FloorBump> bumps_;
  UniformBSpline controls_;
  Eigen::Vector3d start_;
  double yaw0_;
  double grid_dt_ = 0.01;
  std::vector<Eigen::Vector2d> grid_xy_;  // position at k * grid_dt_
};

struct TrajectoryOptions {
  std::string profile = "mav";  // mav | handheld | ground_robot | replay | ground_replay
  // mav / handheld: control points x, y, z [m], yaw [deg], repeated.
  std::vector<double> waypoints = {0,   0,  1, 0, 2, 0,   1, 0, 2, 2,
                                   1.5, 90, 0, 2, 1, 180, 0, 0, 1, 270};
  double speed_m_s = 1.0;              // mean speed between control points [m/s]
  bool tilt_from_acceleration = true;  // mav: roll/pitch follow the acceleration
  double wobble_deg = 8.0;             // handheld: random angle per control point [deg]
  double wobble_dt_s = 0.4;            // handheld: wobble knot spacing [s]
  int loops = 1;                       // mav/handheld: repeat the waypoint list this many times
  // ground_robot: triples v [m/s], w [deg/s], duration [s], repeated; start pose.
  std::vector<double> drive = {0, 0, 1, 0.6, 0, 8, 0, 45, 4, 0.6, 0, 8, 0, 45, 4, 0, 0, 1};
  std::vector<double> start = {0, 0, 0.3, 0};  // x, y, z [m], yaw [deg]
  double drive_knot_s = 0.5;                   // ground_robot: knot spacing of the v/w splines [s]
  // replay: file (TUM/EuRoC/KITTI, body poses), window, spline fit.
  std::string replay_file;
  double replay_start_s = 0;                      // offset into the file [s]
  double replay_knot_s = 0.05;                    // knot spacing of the smoothing spline [s]
  double replay_smoothing = 1e-3;                 // weight of the second-difference penalty
  std::vector<double> replay_offset = {0, 0, 0};  // added to the replayed positions [m]
  // ground_replay: the replayed frame's axis along which the robot drives ("x": a body
  // frame, FLU; "z": a camera's optical axis, as TUM's ground truth).
  std::string replay_forward_axis = "x";
  // ground_robot / ground_replay: floor bumps, quintuples x, y [m] (a point of the
  // strip's centre line), direction [deg] (of its normal: the way across it), width [m],
  // height [m], repeated; empty = a flat floor.
  std::vector<double> bumps;

  void Visit(OptionVisitor& v);
  void Check() const;
};

// Builds the motion of a profile (duration_s > 0 truncates or, for mav/handheld,
// bounds it). `seed` drives the handheld wobble. Throws InputError on bad options or
// an unreadable replay file.
std::unique_ptr<Motion> MakeMotion(const TrajectoryOptions& options, double duration_s,
                                   uint64_t seed);

}  // namespace inspectmap::sim
