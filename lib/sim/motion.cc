#include "sim/motion.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "io/trajectory.h"
#include "sim/random.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kGravity = 9.81;

Eigen::Matrix3d EulerZyx(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Gauss-Legendre nodes/weights on [-1, 1].
constexpr double kGl2x = 0.5773502691896257;
constexpr double kGl5x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                             0.9061798459386640};
constexpr double kGl5w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                             0.4786286704993665, 0.2369268850561891};

// Least-squares smoothing spline fit of scalar samples (t, y) on uniform knots.
std::vector<double> FitSpline(const std::vector<double>& t, const std::vector<double>& y, double dt,
                              int n, double smoothing) {
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  Eigen::SparseMatrix<double> A(n, n);
  std::vector<Eigen::Triplet<double>> entries;
  for (size_t j = 0; j < t.size(); ++j) {
    const double s = t[j] / dt;
    const int seg = std::clamp(static_cast<int>(std::floor(s)), 0, n - 4);
    const double u = s - seg;
    const double b[4] = {(1 - u) * (1 - u) * (1 - u) / 6, (3 * u * u * u - 6 * u * u + 4) / 6,
                         (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6, u * u * u / 6};
    for (int a = 0; a < 4; ++a) {
      rhs[seg + a] += b[a] * y[j];
      for (int c = 0; c < 4; ++c) entries.emplace_back(seg + a, seg + c, b[a] * b[c]);
    }
  }
  // Second-difference penalty (scaled per sample density) plus a tiny ridge.
  const double lambda = smoothing * std::max(1.0, static_cast<double>(t.size()) / n);
  for (int i = 0; i + 2 < n; ++i) {
    const double d[3] = {1, -2, 1};
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) entries.emplace_back(i + a, i + c, lambda * d[a] * d[c]);
  }
  for (int i = 0; i < n; ++i) entries.emplace_back(i, i, 1e-9);
  A.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success) throw RuntimeError("replay spline fit failed");
  const Eigen::VectorXd x = solver.solve(rhs);
  return std::vector<double>(x.data(), x.data() + n);
}

double Unwrap(double prev, double angle) {
  while (angle - prev > M_PI) angle -= 2 * M_PI;
  while (angle - prev < -M_PI) angle += 2 * M_PI;
  return angle;
}

// The poses of a replay file in its window (from replay_start_s, up to duration_s + 1 s
// when duration_s > 0), each with its time since the window's start [s].
struct ReplayWindow {
  std::vector<double> t;
  std::vector<TrajectoryPose> poses;
};
ReplayWindow ReadReplayWindow(const TrajectoryOptions& o, double duration_s, const TrajectoryReadOptions& ro) {
  const Trajectory traj = ReadTrajectory(o.replay_file, ro);
  const TimeNs t0 = traj.start_ns() + static_cast<TimeNs>(o.replay_start_s * 1e9);
  ReplayWindow w;
  for (const TrajectoryPose& pose : traj.poses) {
    const double ts = static_cast<double>(pose.t_ns - t0) * 1e-9;
    if (ts < 0 || (duration_s > 0 && ts > duration_s + 1.0)) continue;
    w.t.push_back(ts);
    w.poses.push_back(pose);
  }
  return w;
}

}  // namespace

UniformBSpline::UniformBSpline(std::vector<Eigen::VectorXd> control, double dt)
    : control_(std::move(control)), dt_(dt) {
  IM_CHECK(control_.size() >= 4 && dt_ > 0);
}

void UniformBSpline::Evaluate(double t, Eigen::VectorXd* value, Eigen::VectorXd* d1,
                              Eigen::VectorXd* d2) const {
  const int n = static_cast<int>(control_.size());
  const double s = std::clamp(t, 0.0, duration()) / dt_;
  const int seg = std::clamp(static_cast<int>(std::floor(s)), 0, n - 4);
  const double u = s - seg, u2 = u * u, u3 = u2 * u;
  const double b[4] = {(1 - u) * (1 - u) * (1 - u) / 6, (3 * u3 - 6 * u2 + 4) / 6,
                       (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, u3 / 6};
  const double db[4] = {-0.5 * (1 - u) * (1 - u), 1.5 * u2 - 2 * u, -1.5 * u2 + u + 0.5, 0.5 * u2};
  const double ddb[4] = {1 - u, 3 * u - 2, -3 * u + 1, u};
  const Eigen::VectorXd* c = &control_[seg];
  *value = b[0] * c[0] + b[1] * c[1] + b[2] * c[2] + b[3] * c[3];
  if (d1) *d1 = (db[0] * c[0] + db[1] * c[1] + db[2] * c[2] + db[3] * c[3]) / dt_;
  if (d2) *d2 = (ddb[0] * c[0] + ddb[1] * c[1] + ddb[2] * c[2] + ddb[3] * c[3]) / (dt_ * dt_);
}

void Motion::Unicycle(double t, double* v, double* w) const {
  const MotionState s = At(t);
  *v = (s.world_from_body.rotation().inverse() * s.velocity_world).x();
  *w = s.omega_body.z();
}

SplineMotion::SplineMotion(UniformBSpline position, UniformBSpline euler, SO3 rotation_offset)
    : position_(std::move(position)), euler_(std::move(euler)), offset_(rotation_offset) {}

MotionState SplineMotion::At(double t) const {
  Eigen::VectorXd p, v, a, e, de;
  position_.Evaluate(t, &p, &v, &a);
  euler_.Evaluate(t, &e, &de);
  const double yaw = e[0], pitch = e[1], roll = e[2];
  const double dy = de[0], dp = de[1], dr = de[2];
  // Body rates of R = Rz(yaw) Ry(pitch) Rx(roll): omega = R^T dR/dt.
  const Eigen::Vector3d omega_e(dr - dy * std::sin(pitch),
                                dp * std::cos(roll) + dy * std::sin(roll) * std::cos(pitch),
                                -dp * std::sin(roll) + dy * std::cos(roll) * std::cos(pitch));
  MotionState s;
  const SO3 r_e(EulerZyx(yaw, pitch, roll));
  s.world_from_body = SE3(r_e * offset_, Eigen::Vector3d(p));
  s.velocity_world = v;
  s.accel_world = a;
  s.omega_body = offset_.inverse() * omega_e;
  return s;
}

UnicycleMotion::UnicycleMotion(UniformBSpline controls, const Eigen::Vector3d& start_xyz,
                               double start_yaw, std::vector<FloorBump> bumps)
    : bumps_(std::move(bumps)), controls_(std::move(controls)), start_(start_xyz), yaw0_(start_yaw) {
  const double knot = controls_.dt();
  grid_dt_ = knot / std::ceil(knot / 0.01);
  const int n = static_cast<int>(std::ceil(duration() / grid_dt_)) + 1;
  grid_xy_.assign(n, Eigen::Vector2d::Zero());
  for (int k = 1; k < n; ++k) {
    const double t0 = (k - 1) * grid_dt_, h = 0.5 * grid_dt_;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int i = 0; i < 5; ++i) {
      const double s = t0 + h * (1 + kGl5x[i]);
      Eigen::VectorXd c;
      controls_.Evaluate(s, &c);
      const double yaw = Yaw(s);
      sum += kGl5w[i] * c[0] * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    }
    grid_xy_[k] = grid_xy_[k - 1] + h * sum;
  }
}

double UnicycleMotion::Yaw(double t) const {
  // w is a cubic on each knot interval: 2-point Gauss-Legendre per interval is exact.
  const double dt = controls_.dt();
  t = std::clamp(t, 0.0, duration());
  double yaw = yaw0_;
  auto integrate = [&](double a, double b) {
    const double m = 0.5 * (a + b), h = 0.5 * (b - a);
    Eigen::VectorXd c1, c2;
    controls_.Evaluate(m - h * kGl2x, &c1);
    controls_.Evaluate(m + h * kGl2x, &c2);
    return h * (c1[1] + c2[1]);
  };
  const int full = static_cast<int>(std::floor(t / dt));
  for (int i = 0; i < full; ++i) yaw += integrate(i * dt, (i + 1) * dt);
  if (t > full * dt) yaw += integrate(full * dt, t);
  return yaw;
}

void UnicycleMotion::Unicycle(double t, double* v, double* w) const {
  Eigen::VectorXd c;
  controls_.Evaluate(t, &c);
  *v = c[0];
  *w = c[1];
  if (bumps_.empty()) return;
  double z;
  Eigen::Vector2d g;
  Eigen::Matrix2d H;
  Floor(Position(t), &z, &g, &H);
  const double yaw = Yaw(t);
  const double slope = g.dot(Eigen::Vector2d(std::cos(yaw), std::sin(yaw)));
  *v *= std::sqrt(1 + slope * slope);
}

void UnicycleMotion::Floor(const Eigen::Vector2d& xy, double* z, Eigen::Vector2d* g, Eigen::Matrix2d* H) const {
  *z = 0;
  g->setZero();
  H->setZero();
  for (const FloorBump& b : bumps_) {
    const double u = b.normal.dot(xy - b.centre) / b.width_m;
    if (std::abs(u) >= 0.5) continue;
    const double c = std::cos(M_PI * u), s = std::sin(M_PI * u);
    const double f = c * c * c * c, f1 = -4 * M_PI * c * c * c * s,
                 f2 = 4 * M_PI * M_PI * c * c * (3 * s * s - c * c);
    *z += b.height_m * f;
    *g += b.height_m * f1 / b.width_m * b.normal;
    *H += b.height_m * f2 / (b.width_m * b.width_m) * b.normal * b.normal.transpose();
  }
}

Eigen::Vector2d UnicycleMotion::Position(double t) const {
  t = std::clamp(t, 0.0, duration());
  const int k =
      std::min(static_cast<int>(std::floor(t / grid_dt_)), static_cast<int>(grid_xy_.size()) - 1);
  const double t0 = k * grid_dt_, h = 0.5 * (t - t0);
  Eigen::Vector2d xy = grid_xy_[k];
  if (h > 0) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int i = 0; i < 5; ++i) {
      const double s = t0 + h * (1 + kGl5x[i]);
      Eigen::VectorXd c;
      controls_.Evaluate(s, &c);
      const double yaw = Yaw(s);
      sum += kGl5w[i] * c[0] * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    }
    xy += h * sum;
  }
  return xy;
}

MotionState UnicycleMotion::At(double t) const {
  t = std::clamp(t, 0.0, duration());
  const Eigen::Vector2d xy = Position(t);
  Eigen::VectorXd c, dc;
  controls_.Evaluate(t, &c, &dc);
  const double yaw = Yaw(t), v = c[0], w = c[1];
  const Eigen::Vector3d heading(std::cos(yaw), std::sin(yaw), 0),
      left(-std::sin(yaw), std::cos(yaw), 0);
  MotionState s;
  if (bumps_.empty()) {
    s.world_from_body = SE3(SO3(EulerZyx(yaw, 0, 0)), start_ + Eigen::Vector3d(xy.x(), xy.y(), 0));
    s.velocity_world = v * heading;
    s.accel_world = dc[0] * heading + v * w * left;
    s.omega_body = Eigen::Vector3d(0, 0, w);
    return s;
  }
  // On the floor's surface: z = floor(x, y); the body's z axis along the surface normal
  // (-s_f, -s_l, 1) / D in (forward, left, up), s_f and s_l the forward and lateral
  // slopes: R = Rz(yaw) Ry(pitch) Rx(roll) with tan(pitch) = -s_f, sin(roll) = s_l / D.
  double z;
  Eigen::Vector2d g;
  Eigen::Matrix2d H;
  Floor(xy, &z, &g, &H);
  const Eigen::Vector2d h2 = heading.head<2>(), l2 = left.head<2>();
  const double sf = g.dot(h2), sl = g.dot(l2);
  // d/dt of the slopes: the gradient changes along the path (H v) and the heading turns.
  const double sf_dot = v * h2.dot(H * h2) + w * sl, sl_dot = v * h2.dot(H * l2) - w * sf;
  const double D = std::sqrt(1 + sf * sf + sl * sl), D_dot = (sf * sf_dot + sl * sl_dot) / D;
  const double pitch = -std::atan(sf), roll = std::asin(sl / D);
  const double pitch_dot = -sf_dot / (1 + sf * sf);
  const double q = sl / D, q_dot = (sl_dot * D - sl * D_dot) / (D * D);
  const double roll_dot = q_dot / std::sqrt(1 - q * q);
  s.world_from_body = SE3(SO3(EulerZyx(yaw, pitch, roll)), start_ + Eigen::Vector3d(xy.x(), xy.y(), z));
  s.velocity_world = v * heading + Eigen::Vector3d(0, 0, v * sf);
  s.accel_world = dc[0] * heading + v * w * left + Eigen::Vector3d(0, 0, dc[0] * sf + v * sf_dot);
  // ZYX Euler rates to the body's angular rate.
  const double sp = std::sin(pitch), cp = std::cos(pitch), sr = std::sin(roll), cr = std::cos(roll);
  s.omega_body = Eigen::Vector3d(roll_dot - w * sp, pitch_dot * cr + w * sr * cp, -pitch_dot * sr + w * cr * cp);
  return s;
}

void TrajectoryOptions::Visit(OptionVisitor& v) {
  v.Field("profile", &profile, "mav | handheld | ground_robot | replay | ground_replay");
  v.Field("waypoints", &waypoints, "mav/handheld control points: x y z [m] yaw [deg], repeated");
  v.Field("speed_m_s", &speed_m_s, "mav/handheld mean speed between control points [m/s]");
  v.Field("tilt_from_acceleration", &tilt_from_acceleration,
          "mav: roll/pitch follow the acceleration");
  v.Field("wobble_deg", &wobble_deg, "handheld: random angle per wobble knot [deg]");
  v.Field("wobble_dt_s", &wobble_dt_s, "handheld: wobble knot spacing [s]");
  v.Field("loops", &loops, "mav/handheld: repetitions of the waypoint list");
  v.Field("drive", &drive, "ground_robot: v [m/s], w [deg/s], duration [s], repeated");
  v.Field("start", &start, "ground_robot start: x y z [m], yaw [deg]");
  v.Field("drive_knot_s", &drive_knot_s, "ground_robot: knot spacing of the v/w splines [s]");
  v.Field("replay_file", &replay_file, "replay: trajectory file (relative to the scenario)");
  v.Field("replay_start_s", &replay_start_s, "replay: offset into the file [s]");
  v.Field("replay_knot_s", &replay_knot_s, "replay: smoothing spline knot spacing [s]");
  v.Field("replay_smoothing", &replay_smoothing, "replay: second-difference penalty weight");
  v.Field("replay_offset", &replay_offset, "replay: added to the positions [m]");
  v.Field("replay_forward_axis", &replay_forward_axis,
          "ground_replay: the replayed frame's axis the robot drives along (x or z)");
  v.Field("bumps", &bumps,
          "ground_robot/ground_replay floor bumps: x y [m] direction [deg] width [m] height [m], repeated");
}

void TrajectoryOptions::Check() const {
  const bool replayed = profile == "replay" || profile == "ground_replay";
  CheckOption(profile == "mav" || profile == "handheld" || profile == "ground_robot" || replayed,
              "trajectory.profile", "must be mav, handheld, ground_robot, replay or ground_replay");
  CheckOption(waypoints.size() % 4 == 0 && (profile == "ground_robot" || replayed || waypoints.size() >= 8),
              "trajectory.waypoints", "must hold x y z yaw_deg for at least 2 points");
  CheckOption(speed_m_s > 0, "trajectory.speed_m_s", "must be > 0");
  CheckOption(wobble_deg >= 0 && wobble_dt_s > 0, "trajectory.wobble_deg",
              "and wobble_dt_s must be >= 0 / > 0");
  CheckOption(loops >= 1, "trajectory.loops", "must be >= 1");
  CheckOption(drive.size() % 3 == 0 && (profile != "ground_robot" || !drive.empty()),
              "trajectory.drive", "must hold v w_deg_s duration_s triples");
  for (size_t i = 2; i < drive.size(); i += 3)
    CheckOption(drive[i] > 0, "trajectory.drive", "durations must be > 0");
  CheckOption(start.size() == 4, "trajectory.start", "must be x y z yaw_deg");
  CheckOption(drive_knot_s > 0, "trajectory.drive_knot_s", "must be > 0");
  CheckOption(bumps.size() % 5 == 0, "trajectory.bumps", "must hold x y direction_deg width height quintuples");
  for (size_t i = 0; i + 4 < bumps.size(); i += 5) {
    CheckOption(std::isfinite(bumps[i]) && std::isfinite(bumps[i + 1]) && std::isfinite(bumps[i + 2]),
                "trajectory.bumps", "positions and directions must be finite");
    CheckOption(bumps[i + 3] > 0 && std::isfinite(bumps[i + 3]), "trajectory.bumps", "widths must be > 0");
    // Steeper than ~45 deg is not a floor a wheel drives over (steepest slope 4.08 h / width).
    CheckOption(std::isfinite(bumps[i + 4]) && std::abs(bumps[i + 4]) <= 0.25 * bumps[i + 3], "trajectory.bumps",
                "heights must be within 0.25 x the width");
  }
  CheckOption(bumps.empty() || profile == "ground_robot" || profile == "ground_replay", "trajectory.bumps",
              "only the ground_robot and ground_replay profiles drive on a floor");
  CheckOption(!replayed || !replay_file.empty(), "trajectory.replay_file",
              "is required for replay and ground_replay");
  CheckOption(replay_forward_axis == "x" || replay_forward_axis == "z", "trajectory.replay_forward_axis",
              "must be x or z");
  CheckOption(replay_knot_s > 0 && replay_smoothing >= 0, "trajectory.replay_knot_s",
              "must be > 0 (smoothing >= 0)");
  CheckOption(replay_offset.size() == 3, "trajectory.replay_offset", "must be 3 numbers");
}

namespace {

std::vector<FloorBump> Bumps(const TrajectoryOptions& o) {
  std::vector<FloorBump> out;
  for (size_t i = 0; i + 4 < o.bumps.size(); i += 5) {
    FloorBump b;
    b.centre = Eigen::Vector2d(o.bumps[i], o.bumps[i + 1]);
    b.normal = Eigen::Vector2d(std::cos(o.bumps[i + 2] * kDeg), std::sin(o.bumps[i + 2] * kDeg));
    b.width_m = o.bumps[i + 3];
    b.height_m = o.bumps[i + 4];
    out.push_back(b);
  }
  return out;
}

}  // namespace

std::unique_ptr<Motion> MakeMotion(const TrajectoryOptions& o, double duration_s, uint64_t seed) {
  o.Check();
  if (o.profile == "ground_robot") {
    std::vector<Eigen::VectorXd> ctrl;
    for (size_t i = 0; i + 2 < o.drive.size(); i += 3) {
      const int n = std::max(1, static_cast<int>(std::lround(o.drive[i + 2] / o.drive_knot_s)));
      for (int k = 0; k < n; ++k)
        ctrl.push_back(Eigen::Vector2d(o.drive[i], o.drive[i + 1] * kDeg));
    }
    while (ctrl.size() < 4) ctrl.push_back(ctrl.back());
    return std::make_unique<UnicycleMotion>(UniformBSpline(ctrl, o.drive_knot_s),
                                            Eigen::Vector3d(o.start[0], o.start[1], o.start[2]),
                                            o.start[3] * kDeg, Bumps(o));
  }
  if (o.profile == "ground_replay") {
    // A real robot's forward speed and yaw rate, driven through a differential drive:
    // the replayed poses' planar path (x, y) and heading (the forward axis projected on
    // the floor) are fitted with smoothing splines, v = the path velocity along the
    // heading, w = the heading's rate; the unicycle integral of (v, w) from the first
    // pose is the motion (so the wheels see exactly it; the path follows the real one
    // up to the integral's drift and the lateral motion a differential drive cannot do).
    // Repeated stamps (TUM's fr2 Pioneer ground truths have a few) are kept, sorted: the
    // least-squares fit averages them.
    TrajectoryReadOptions ro;
    ro.require_monotonic = false;
    const ReplayWindow window = ReadReplayWindow(o, duration_s, ro);
    const std::vector<double>& t = window.t;
    std::vector<double> xs, ys, psi;
    double prev = 0;
    for (const TrajectoryPose& pose : window.poses) {
      const Eigen::Vector3d f =
          pose.world_from_body.rotation().matrix().col(o.replay_forward_axis == "z" ? 2 : 0);
      if (std::hypot(f.x(), f.y()) < 0.1)
        throw InputError(o.replay_file, 0, "ground_replay: the forward axis points at the floor or ceiling");
      const double heading = std::atan2(f.y(), f.x());
      prev = psi.empty() ? heading : Unwrap(prev, heading);
      xs.push_back(pose.world_from_body.translation().x() + o.replay_offset[0]);
      ys.push_back(pose.world_from_body.translation().y() + o.replay_offset[1]);
      psi.push_back(prev);
    }
    if (t.size() < 10) throw InputError(o.replay_file, 0, "replay window holds fewer than 10 poses");
    const int n = static_cast<int>(std::ceil(t.back() / o.replay_knot_s)) + 3;
    const UniformBSpline path(
        [&] {
          const std::vector<double> cx = FitSpline(t, xs, o.replay_knot_s, n, o.replay_smoothing);
          const std::vector<double> cy = FitSpline(t, ys, o.replay_knot_s, n, o.replay_smoothing);
          const std::vector<double> cp = FitSpline(t, psi, o.replay_knot_s, n, o.replay_smoothing);
          std::vector<Eigen::VectorXd> c(static_cast<size_t>(n));
          for (size_t i = 0; i < c.size(); ++i) c[i] = Eigen::Vector3d(cx[i], cy[i], cp[i]);
          return c;
        }(),
        o.replay_knot_s);
    const double span = duration_s > 0 ? std::min(duration_s, path.duration()) : path.duration();
    std::vector<Eigen::VectorXd> ctrl;
    for (double ts = 0; ts <= span + 1e-9; ts += o.drive_knot_s) {
      Eigen::VectorXd value, d1;
      path.Evaluate(ts, &value, &d1);
      const double v = d1[0] * std::cos(value[2]) + d1[1] * std::sin(value[2]);
      ctrl.push_back(Eigen::Vector2d(v, d1[2]));
    }
    while (ctrl.size() < 4) ctrl.push_back(ctrl.back());
    Eigen::VectorXd first;
    path.Evaluate(0, &first);
    return std::make_unique<UnicycleMotion>(UniformBSpline(ctrl, o.drive_knot_s),
                                            Eigen::Vector3d(first[0], first[1], o.start[2]), first[2], Bumps(o));
  }
  if (o.profile == "replay") {
    // Repeated stamps (TUM's fr2/desk ground truth has some) are kept, sorted, as in
    // ground_replay: the least-squares spline fit averages them.
    TrajectoryReadOptions ro;
    ro.require_monotonic = false;
    const ReplayWindow window = ReadReplayWindow(o, duration_s, ro);
    const std::vector<double>& t = window.t;
    std::vector<Eigen::Vector3d> p;
    std::vector<Eigen::Matrix3d> r;
    for (const TrajectoryPose& pose : window.poses) {
      p.push_back(pose.world_from_body.translation());
      r.push_back(pose.world_from_body.rotation().matrix());
    }
    if (t.size() < 10)
      throw InputError(o.replay_file, 0, "replay window holds fewer than 10 poses");
    const double span = t.back();
    const int n = static_cast<int>(std::ceil(span / o.replay_knot_s)) + 3;
    const Eigen::Matrix3d r0 = r.front();
    std::vector<std::vector<double>> ys(6, std::vector<double>(t.size()));
    double prev_yaw = 0, prev_roll = 0;
    for (size_t j = 0; j < t.size(); ++j) {
      const Eigen::Matrix3d m = r[j] * r0.transpose();
      prev_yaw = Unwrap(prev_yaw, std::atan2(m(1, 0), m(0, 0)));
      prev_roll = Unwrap(prev_roll, std::atan2(m(2, 1), m(2, 2)));
      const double pitch = std::asin(std::clamp(-m(2, 0), -1.0, 1.0));
      for (int a = 0; a < 3; ++a) ys[a][j] = p[j][a] + o.replay_offset[a];
      ys[3][j] = prev_yaw;
      ys[4][j] = pitch;
      ys[5][j] = prev_roll;
    }
    std::vector<std::vector<double>> c(6);
    for (int a = 0; a < 6; ++a) c[a] = FitSpline(t, ys[a], o.replay_knot_s, n, o.replay_smoothing);
    std::vector<Eigen::VectorXd> pc(n), ec(n);
    for (int i = 0; i < n; ++i) {
      pc[i] = Eigen::Vector3d(c[0][i], c[1][i], c[2][i]);
      ec[i] = Eigen::Vector3d(c[3][i], c[4][i], c[5][i]);
    }
    return std::make_unique<SplineMotion>(UniformBSpline(pc, o.replay_knot_s),
                                          UniformBSpline(ec, o.replay_knot_s), SO3(r0));
  }
  // mav / handheld: control points = waypoints (held 3x at both ends: still start/end).
  std::vector<Eigen::Vector4d> wp;
  for (int l = 0; l < o.loops; ++l)
    for (size_t i = 0; i + 3 < o.waypoints.size(); i += 4) {
      if (l > 0 && i == 0) continue;  // loops join at the first waypoint
      Eigen::Vector4d w(o.waypoints[i], o.waypoints[i + 1], o.waypoints[i + 2],
                        o.waypoints[i + 3] * kDeg);
      wp.push_back(w);
    }
  if (o.loops > 1) wp.push_back(wp.front());
  for (size_t i = 1; i < wp.size(); ++i) wp[i][3] = Unwrap(wp[i - 1][3], wp[i][3]);
  double length = 0;
  for (size_t i = 1; i < wp.size(); ++i) length += (wp[i].head<3>() - wp[i - 1].head<3>()).norm();
  const double dt = std::max(0.2, length / std::max<size_t>(1, wp.size() - 1) / o.speed_m_s);
  std::vector<Eigen::Vector4d> cp;
  for (int k = 0; k < 2; ++k) cp.push_back(wp.front());
  cp.insert(cp.end(), wp.begin(), wp.end());
  for (int k = 0; k < 2; ++k) cp.push_back(wp.back());
  std::vector<Eigen::VectorXd> pc, yc;
  for (const auto& c : cp) {
    pc.push_back(c.head<3>());
    yc.push_back(Eigen::VectorXd::Constant(1, c[3]));
  }
  UniformBSpline position(pc, dt), yaw_spline(yc, dt);
  const double duration = position.duration();
  // Euler control points on their own knots: yaw from the waypoints, tilt and wobble.
  const double edt = o.profile == "handheld" ? std::min(o.wobble_dt_s, dt) : dt;
  const int ne = static_cast<int>(std::ceil(duration / edt)) + 3;
  Rng rng(HashKeys(seed, 0x4d4f54494f4e));  // "MOTION"
  std::vector<Eigen::VectorXd> ec;
  for (int i = 0; i < ne; ++i) {
    // Control point i sits (in the B-spline sense) near t = (i - 1) * edt.
    const double ti = std::clamp((i - 1) * edt, 0.0, duration);
    Eigen::VectorXd y, pv, pa;
    yaw_spline.Evaluate(ti, &y);
    position.Evaluate(ti, &pv, nullptr, &pa);
    Eigen::Vector3d e(y[0], 0, 0);
    if (o.tilt_from_acceleration && o.profile == "mav") {
      const double fwd = std::cos(y[0]) * pa[0] + std::sin(y[0]) * pa[1];
      const double lft = -std::sin(y[0]) * pa[0] + std::cos(y[0]) * pa[1];
      e[1] = std::atan2(fwd, kGravity);
      e[2] = std::atan2(-lft, kGravity);
    }
    if (o.profile == "handheld" && i > 1 && i < ne - 2)
      for (int a = 0; a < 3; ++a) e[a] += o.wobble_deg * kDeg * (2 * rng.Uniform() - 1);
    ec.push_back(e);
  }
  return std::make_unique<SplineMotion>(position, UniformBSpline(ec, edt));
}

}  // namespace inspectmap::sim
