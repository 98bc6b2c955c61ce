#include "sim/simulator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#ifdef INSPECTMAP_SIM_TBB
#include <tbb/task_group.h>
#endif

#include "io/dataset_readers.h"
#include "io/trajectory.h"
#include "sim/random.h"
#include "sim/world.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace fs = std::filesystem;
namespace {

constexpr double kGravity = 9.81;

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}
void WritePng(const fs::path& path, const cv::Mat& image) {
  std::vector<uint8_t> buf;
  // Huffman coding only: the sensor noise leaves no runs for the default RLE strategy to
  // find (files within 0.2 % of its size, colour and depth), and encoding is faster.
  const std::vector<int> params = {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
  if (!cv::imencode(".png", image, buf, params)) throw RuntimeError("cannot encode " + path.string());
  AtomicFileWriter w(path, true);
  w.stream().write(reinterpret_cast<const char*>(buf.data()),
                   static_cast<std::streamsize>(buf.size()));
  w.Commit();
}
cv::Mat GrayMat(const Frame& f) {
  cv::Mat m(f.height, f.width, CV_8UC1);  // (continuous)
  f.GrayImage(m.ptr<uint8_t>(0));
  return m;
}
cv::Mat BgrMat(const Frame& f) {
  const cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<uint8_t*>(f.rgb.data()));
  cv::Mat m;
  cv::cvtColor(rgb, m, cv::COLOR_RGB2BGR);
  return m;
}
// Kinect-like depth: noise ~ z^2, holes at depth edges, out of range and at random,
// quantised to 1 / depth_factor m (16-bit PNG).
cv::Mat DepthMat(const Frame& f, const DepthSimOptions& o, bool noise, uint64_t key) {
  cv::Mat m(f.height, f.width, CV_16UC1, cv::Scalar(0));
  auto z_at = [&](int x, int y) { return f.depth_m[static_cast<size_t>(y) * f.width + x]; };
  // One hash per pixel: 24 bits for the dropout, 12 for the noise (NormalQuantiles).
  const uint64_t base = Mix64(key ^ 0x6465707468ull);  // "depth"
  const NormalQuantiles& normal = Quantiles();
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      double z = z_at(x, y);
      if (z < o.min_depth_m || z > o.max_depth_m) continue;
      bool edge = false;
      for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int u = x + dx, v = y + dy;
        if (u < 0 || v < 0 || u >= f.width || v >= f.height) continue;
        if (std::abs(z_at(u, v) - z) > o.edge_threshold * z) edge = true;
      }
      if (edge) continue;
      const uint64_t pix = static_cast<uint64_t>(y) * f.width + x;
      if (noise) {
        const uint64_t h = Mix64(base + 0x9E3779B97F4A7C15ull * pix);
        if (static_cast<double>(h >> 40) * 0x1.0p-24 < o.dropout) continue;
        z += o.noise_coefficient * z * z * normal(h);
      }
      const double scaled = z * o.depth_factor;
      if (!(scaled >= 0.5 && scaled < 65535.5)) continue;  // rounds to 1..65535
      m.at<uint16_t>(y, x) = static_cast<uint16_t>(scaled + 0.5);  // lround (positive)
    }
  return m;
}
std::string Stamp(TimeNs t) { return std::to_string(t); }

// Runs a batch of image writes in the background (TBB tasks, so they fill the cores
// around the parallel rendering of the next frame), or at once without TBB. Wait()
// rethrows the first failure; the destructor waits (and drops failures: it only runs
// when something else already failed).
class BackgroundWriter {
 public:
  BackgroundWriter() = default;
  BackgroundWriter(const BackgroundWriter&) = delete;
  BackgroundWriter& operator=(const BackgroundWriter&) = delete;
  ~BackgroundWriter() {
    try {
      Wait();
    } catch (...) {
    }
  }
  void Run(std::vector<std::function<void()>> jobs) {
#ifdef INSPECTMAP_SIM_TBB
    for (auto& job : jobs) group_.run(std::move(job));
#else
    for (auto& job : jobs) job();
#endif
  }
  void Wait() {
#ifdef INSPECTMAP_SIM_TBB
    group_.wait();
#endif
  }

 private:
#ifdef INSPECTMAP_SIM_TBB
  tbb::task_group group_;
#endif
};

}  // namespace

TimeNs FramePeriodNs(double rate_hz) { return std::llround(1e6 / rate_hz) * 1000; }

void CameraSimOptions::Visit(OptionVisitor& v) {
  v.Field("model", &model, "pinhole | radtan | equidistant");
  v.Field("width", &width, "[px]");
  v.Field("height", &height, "[px]");
  v.Field("intrinsics", &intrinsics, "fx fy cx cy [px]");
  v.Field("distortion", &distortion, "radtan k1 k2 p1 p2 [k3] | equidistant k1..k4");
  v.Field("rate_hz", &rate_hz, "frame rate [Hz]");
  v.Field("stereo", &stereo, "add cam1 at baseline_m along cam0 x");
  v.Field("baseline_m", &baseline_m, "stereo baseline [m]");
  v.Field("body_from_camera", &body_from_camera, "16 row-major numbers; empty = forward mount");
  v.Field("mount_xyz", &mount_xyz, "forward mount position in the body [m]");
  v.Field("mount_pitch_deg", &mount_pitch_deg, "forward mount tilted down [deg]");
  v.Field("motion_blur_samples", &motion_blur_samples,
          "renders averaged across the exposure (1 = no motion blur)");
  v.Field("exposure_time_s", &exposure_time_s,
          "exposure centred on the frame stamp, for motion blur [s]");
}
void CameraSimOptions::Check() const {
  CheckOption(width > 0 && height > 0 && width <= 8192 && height <= 8192, "camera.width",
              "and height must be in 1..8192");
  CheckOption(intrinsics.size() == 4, "camera.intrinsics", "must be fx fy cx cy");
  CheckOption(rate_hz > 0 && rate_hz <= 1000, "camera.rate_hz", "must be in (0, 1000]");
  CheckOption(baseline_m > 0, "camera.baseline_m", "must be > 0");
  CheckOption(body_from_camera.empty() || body_from_camera.size() == 16, "camera.body_from_camera",
              "must be empty or 16 numbers");
  CheckOption(mount_xyz.size() == 3, "camera.mount_xyz", "must be 3 numbers");
  CheckOption(motion_blur_samples >= 1 && motion_blur_samples <= 64, "camera.motion_blur_samples",
              "must be in 1..64");
  CheckOption(exposure_time_s >= 0 && exposure_time_s < 1.0 / rate_hz, "camera.exposure_time_s",
              "must be in [0, frame period)");
  MakeCameraModel(CameraModelTypeFromString(model), width, height, intrinsics[0], intrinsics[1],
                  intrinsics[2], intrinsics[3], distortion);
}
void DepthSimOptions::Visit(OptionVisitor& v) {
  v.Field("enabled", &enabled, "render depth registered to cam0");
  v.Field("depth_factor", &depth_factor, "PNG units per metre");
  v.Field("min_depth_m", &min_depth_m, "nearer is a hole [m]");
  v.Field("max_depth_m", &max_depth_m, "farther is a hole [m]");
  v.Field("noise_coefficient", &noise_coefficient, "std = coefficient * z^2 [1/m]");
  v.Field("edge_threshold", &edge_threshold, "hole where a neighbour differs by > threshold * z");
  v.Field("dropout", &dropout, "random missing-pixel fraction");
  v.Field("time_offset_s", &time_offset_s,
          "depth captured this long after the colour image (negative: before), stamped at capture [s]");
  v.Field("stamp_error_s", &stamp_error_s, "added to the depth stamps only (a lying stamp) [s]");
}
void DepthSimOptions::Check() const {
  CheckOption(depth_factor > 0 && max_depth_m * depth_factor <= 65535, "depth.depth_factor",
              "must be > 0 with max_depth_m * depth_factor <= 65535");
  CheckOption(min_depth_m >= 0 && max_depth_m > min_depth_m, "depth.max_depth_m",
              "must exceed min_depth_m >= 0");
  CheckOption(noise_coefficient >= 0 && edge_threshold > 0, "depth.noise_coefficient",
              "must be >= 0 (edge_threshold > 0)");
  CheckOption(dropout >= 0 && dropout < 1, "depth.dropout", "must be in [0, 1)");
  CheckOption(std::isfinite(time_offset_s) && std::abs(time_offset_s) < 0.5, "depth.time_offset_s",
              "must be finite, |offset| < 0.5 s");
  CheckOption(std::isfinite(stamp_error_s) && std::abs(stamp_error_s) < 0.5, "depth.stamp_error_s",
              "must be finite, |error| < 0.5 s");
}
void ImuSimOptions::Visit(OptionVisitor& v) {
  v.Field("enabled", &enabled, "write imu0");
  v.Field("rate_hz", &rate_hz, "[Hz]");
  v.Section("noise", &noise);
  v.Field("initial_gyro_bias", &initial_gyro_bias, "[rad/s]");
  v.Field("initial_accel_bias", &initial_accel_bias, "[m/s^2]");
  v.Field("replay_file", &replay_file,
          "real IMU stream (EuRoC imu0 csv, relative to the scenario) instead of a synthetic one; "
          "needs trajectory.profile replay");
  v.Field("replay_time_offset_s", &replay_time_offset_s, "added to the mapped real stamps [s]");
}
void ImuSimOptions::Check() const {
  CheckOption(rate_hz > 0 && rate_hz <= 100000, "imu.rate_hz", "must be in (0, 100000]");
  noise.Check();
  CheckOption(initial_gyro_bias.size() == 3 && initial_accel_bias.size() == 3,
              "imu.initial_gyro_bias", "and initial_accel_bias must be 3 numbers");
  CheckOption(std::isfinite(replay_time_offset_s), "imu.replay_time_offset_s", "must be finite");
}
void WheelSimOptions::Visit(OptionVisitor& v) {
  v.Field("enabled", &enabled, "write wheel0 (inspection layout)");
  v.Field("rate_hz", &rate_hz, "[Hz]");
  v.Field("radius_m", &radius_m, "nominal wheel radius [m]");
  v.Field("baseline_m", &baseline_m, "nominal baseline [m]");
  v.Field("radius_error_left", &radius_error_left, "true/nominal - 1");
  v.Field("radius_error_right", &radius_error_right, "true/nominal - 1");
  v.Field("baseline_error", &baseline_error, "true/nominal - 1");
  v.Field("speed_noise_density", &speed_noise_density, "[m/s/sqrt(Hz)]");
  v.Field("speed_quantum_rad_s", &speed_quantum_rad_s, "output quantisation [rad/s]");
  v.Field("ticks_per_revolution", &ticks_per_revolution, "> 0: cumulative ticks");
  v.Field("slip_rate_per_min", &slip_rate_per_min, "mean slip episodes per minute");
  v.Field("slip_duration_s", &slip_duration_s, "[s]");
  v.Field("slip_factor", &slip_factor, "slipping wheel reads (1 + factor) x true speed");
}
void WheelSimOptions::Check() const {
  CheckOption(rate_hz > 0 && radius_m > 0 && baseline_m > 0, "wheel.rate_hz",
              "radius_m and baseline_m must be > 0");
  CheckOption(std::abs(radius_error_left) < 0.5 && std::abs(radius_error_right) < 0.5 &&
                  std::abs(baseline_error) < 0.5,
              "wheel.radius_error_left", "(and right, baseline_error) must be within +-0.5");
  CheckOption(speed_noise_density > 0, "wheel.speed_noise_density", "must be > 0");
  CheckOption(speed_quantum_rad_s >= 0 && ticks_per_revolution >= 0, "wheel.speed_quantum_rad_s",
              "and ticks_per_revolution must be >= 0");
  CheckOption(slip_rate_per_min >= 0 && slip_duration_s > 0, "wheel.slip_rate_per_min",
              "must be >= 0 (duration > 0)");
}
void ScenarioOptions::Visit(OptionVisitor& v) {
  v.Field("world", &world, "world YAML (relative to the scenario)");
  v.Field("world_moves", &world_moves, "world edits: (primitive index, dx, dy, dz) quadruples [-, m]");
  v.Field("format", &format, "euroc | inspection | tum | kitti");
  v.Field("duration_s", &duration_s, "0 = the whole trajectory [s]");
  v.Field("seed", &seed, "noise realisation");
  v.Field("noise_free", &noise_free, "no noise, biases, slip or calibration errors");
  v.Field("start_time_ns", &start_time_ns, "stamp of t = 0 [ns]");
  v.Field("ground_truth_rate_hz", &ground_truth_rate_hz, "[Hz]");
  v.Section("trajectory", &trajectory);
  v.Section("camera", &camera);
  v.Section("render", &render);
  v.Section("depth", &depth);
  v.Section("imu", &imu);
  v.Section("wheel", &wheel);
}
void ScenarioOptions::Check() const {
  CheckOption(format == "euroc" || format == "inspection" || format == "tum" || format == "kitti",
              "format", "must be euroc, inspection, tum or kitti");
  CheckOption(duration_s >= 0, "duration_s", "must be >= 0");
  CheckOption(world_moves.size() % 4 == 0, "world_moves", "must hold (index, dx, dy, dz) quadruples");
  for (size_t i = 0; i < world_moves.size(); ++i)
    CheckOption(std::isfinite(world_moves[i]) && (i % 4 != 0 || (world_moves[i] >= 0 &&
                                                                  world_moves[i] == std::floor(world_moves[i]))),
                "world_moves", "indices must be whole numbers >= 0, offsets finite");
  CheckOption(start_time_ns >= 0 && ground_truth_rate_hz > 0, "start_time_ns",
              "must be >= 0 (ground_truth_rate_hz > 0)");
  trajectory.Check();
  camera.Check();
  render.Check();
  depth.Check();
  imu.Check();
  CheckOption(imu.replay_file.empty() || trajectory.profile == "replay", "imu.replay_file",
              "needs trajectory.profile replay (the real IMU belongs to the replayed motion)");
  wheel.Check();
  if (format == "kitti")
    CheckOption(camera.model == "pinhole" && camera.body_from_camera.empty(), "camera.model",
                "must be pinhole with the default mount for the (rectified) KITTI layout");
}

ScenarioOptions LoadScenario(const fs::path& path) {
  ScenarioOptions o;
  ReadOptionsFile(path, "", &o);
  const fs::path dir = fs::absolute(path).parent_path();
  if (fs::path(o.world).is_relative()) o.world = (dir / o.world).lexically_normal().string();
  if (!o.trajectory.replay_file.empty() && fs::path(o.trajectory.replay_file).is_relative())
    o.trajectory.replay_file = (dir / o.trajectory.replay_file).lexically_normal().string();
  if (!o.imu.replay_file.empty() && fs::path(o.imu.replay_file).is_relative())
    o.imu.replay_file = (dir / o.imu.replay_file).lexically_normal().string();
  return o;
}

SensorRig MakeSimRig(const ScenarioOptions& o) {
  SensorRig rig;
  const CameraSimOptions& c = o.camera;
  SE3 body_from_cam0;
  if (c.body_from_camera.empty()) {
    Eigen::Matrix3d r;
    r.col(0) = -Eigen::Vector3d::UnitY();  // camera x = body -y (right)
    r.col(1) = -Eigen::Vector3d::UnitZ();  // camera y = body -z (down)
    r.col(2) = Eigen::Vector3d::UnitX();   // camera z = body x (forward)
    // Tilt down: rotate about the body y axis (positive pitch lowers the optical axis).
    r = Eigen::AngleAxisd(c.mount_pitch_deg * M_PI / 180, Eigen::Vector3d::UnitY())
            .toRotationMatrix() *
        r;
    body_from_cam0 = SE3(SO3(r), Eigen::Vector3d(c.mount_xyz[0], c.mount_xyz[1], c.mount_xyz[2]));
  } else {
    body_from_cam0 = SE3(
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(c.body_from_camera.data())
            .eval());
  }
  const int n = c.stereo ? 2 : 1;
  for (int i = 0; i < n; ++i) {
    CameraCalibration cal;
    cal.name = "cam" + std::to_string(i);
    cal.camera =
        MakeCameraModel(CameraModelTypeFromString(c.model), c.width, c.height, c.intrinsics[0],
                        c.intrinsics[1], c.intrinsics[2], c.intrinsics[3], c.distortion);
    cal.body_from_camera = body_from_cam0 * SE3(SO3(), Eigen::Vector3d(i * c.baseline_m, 0, 0));
    cal.rate_hz = c.rate_hz;
    rig.cameras.push_back(cal);
  }
  if (o.imu.enabled) {
    ImuCalibration imu;
    imu.name = "imu0";
    imu.noise = o.imu.noise;
    imu.rate_hz = o.imu.rate_hz;
    rig.imu = imu;
  }
  if (o.wheel.enabled) {
    WheelCalibration w;
    w.radius_left_m = w.radius_right_m = o.wheel.radius_m;
    w.baseline_m = o.wheel.baseline_m;
    w.ticks_per_revolution = o.wheel.ticks_per_revolution;
    w.speed_noise_density = o.wheel.speed_noise_density;
    w.rate_hz = o.wheel.rate_hz;
    rig.wheel = w;
  }
  if (o.depth.enabled) rig.depth = DepthCalibration{o.depth.depth_factor, o.depth.max_depth_m};
  return rig;
}

SimulationReport Simulate(const ScenarioOptions& o, const fs::path& out, const ProgressFn& progress) {
  o.Check();
  World world = LoadWorld(o.world);
  if (!o.world_moves.empty()) {
    for (size_t i = 0; i + 3 < o.world_moves.size(); i += 4) {
      const auto index = static_cast<size_t>(o.world_moves[i]);
      if (index >= world.primitives().size())
        throw InputError(o.world, 0,
                         "world_moves: primitive " + std::to_string(index) + " does not exist (the world has " +
                             std::to_string(world.primitives().size()) + ")");
      world.Move(index, Eigen::Vector3d(o.world_moves[i + 1], o.world_moves[i + 2], o.world_moves[i + 3]));
    }
    world.Build();
  }
  const std::unique_ptr<Motion> motion =
      MakeMotion(o.trajectory, o.duration_s, static_cast<uint64_t>(o.seed));
  const double duration =
      o.duration_s > 0 ? std::min(o.duration_s, motion->duration()) : motion->duration();
  const bool noise = !o.noise_free;
  const uint64_t seed = static_cast<uint64_t>(o.seed);
  const SensorRig rig = MakeSimRig(o);
  const TimeNs t0 = o.start_time_ns;
  const auto seconds = [&](TimeNs t) { return static_cast<double>(t - t0) * 1e-9; };
  const TimeNs end = t0 + static_cast<TimeNs>(std::floor(duration * 1e9));
  const bool euroc = o.format == "euroc" || o.format == "inspection";
  const bool want_depth = o.depth.enabled && (o.format == "inspection" || o.format == "tum");
  SimulationReport report;
  report.duration_s = duration;
  fs::create_directories(out);
  const fs::path mav0 = out / "mav0";

  // ---- IMU and ground truth (body = IMU frame) ----
  const TimeNs imu_dt = std::llround(1e9 / o.imu.rate_hz);
  std::vector<TimeNs> imu_t;
  std::vector<Eigen::Vector3d> gyro_bias, accel_bias;
  {
    Rng rng(HashKeys(seed, 1));
    Eigen::Vector3d bg(o.imu.initial_gyro_bias.data()), ba(o.imu.initial_accel_bias.data());
    if (!noise) bg.setZero(), ba.setZero();
    const double dt = static_cast<double>(imu_dt) * 1e-9;
    const ImuNoise& n = o.imu.noise;
    std::ostringstream csv;
    csv << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
           "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
    csv << std::setprecision(17);
    if (!o.imu.replay_file.empty()) {
      // The real stream over the replayed motion (see ImuSimOptions::replay_file).
      const Trajectory replay = ReadTrajectory(o.trajectory.replay_file);
      const TimeNs shift = t0 - replay.start_ns() -
                           static_cast<TimeNs>(std::llround(o.trajectory.replay_start_s * 1e9)) +
                           static_cast<TimeNs>(std::llround(o.imu.replay_time_offset_s * 1e9));
      for (const ImuSample& m : internal::ReadAslImu(o.imu.replay_file)) {
        const TimeNs t = m.t_ns + shift;
        if (t < t0 || t > end) continue;
        imu_t.push_back(t);
        csv << t << "," << m.gyro_rad_s.x() << "," << m.gyro_rad_s.y() << "," << m.gyro_rad_s.z()
            << "," << m.accel_m_s2.x() << "," << m.accel_m_s2.y() << "," << m.accel_m_s2.z() << "\n";
      }
      // It must cover the whole span (up to 50 ms at either end: 10 samples at 200 Hz).
      const TimeNs slack = 50'000'000;
      if (imu_t.size() < 2 || imu_t.front() > t0 + slack || imu_t.back() < end - slack)
        throw InputError(o.imu.replay_file, 0,
                         "the real IMU stream does not cover the simulated time span");
    }
    for (TimeNs t = t0; o.imu.replay_file.empty() && t <= end; t += imu_dt) {
      const MotionState s = motion->At(seconds(t));
      Eigen::Vector3d w = s.omega_body + bg;
      Eigen::Vector3d a = s.world_from_body.rotation().inverse() *
                              (s.accel_world + Eigen::Vector3d(0, 0, kGravity)) +
                          ba;
      imu_t.push_back(t);
      gyro_bias.push_back(bg);
      accel_bias.push_back(ba);
      if (noise) {
        for (int i = 0; i < 3; ++i) w[i] += n.gyro_noise_density / std::sqrt(dt) * rng.Normal();
        for (int i = 0; i < 3; ++i) a[i] += n.accel_noise_density / std::sqrt(dt) * rng.Normal();
        for (int i = 0; i < 3; ++i) bg[i] += n.gyro_random_walk * std::sqrt(dt) * rng.Normal();
        for (int i = 0; i < 3; ++i) ba[i] += n.accel_random_walk * std::sqrt(dt) * rng.Normal();
      }
      csv << t << "," << w.x() << "," << w.y() << "," << w.z() << "," << a.x() << "," << a.y()
          << "," << a.z() << "\n";
    }
    if (euroc && o.imu.enabled) {
      report.imu_samples = static_cast<int64_t>(imu_t.size());
      WriteFileAtomic(mav0 / "imu0" / "data.csv", csv.str());
      ImuCalibration imu_cal;
      imu_cal.noise = n;
      imu_cal.rate_hz = o.imu.rate_hz;
      WriteFileAtomic(mav0 / "imu0" / "sensor.yaml",
                      EurocImuYaml(imu_cal, "simulated by inspectmap (body = IMU frame)"));
      report.files.push_back((mav0 / "imu0" / "data.csv").string());
    }
  }
  const TimeNs gt_dt = std::llround(1e9 / o.ground_truth_rate_hz);
  Trajectory gt;
  for (TimeNs t = t0; t <= end; t += gt_dt) {
    const MotionState s = motion->At(seconds(t));
    TrajectoryPose p;
    p.t_ns = t;
    p.world_from_body = s.world_from_body;
    p.velocity_in_world = s.velocity_world;
    if (!gyro_bias.empty()) {  // synthetic IMU: its true biases
      const size_t k = std::min(gyro_bias.size() - 1, static_cast<size_t>((t - t0) / imu_dt));
      p.gyro_bias = gyro_bias[k];
      p.accel_bias = accel_bias[k];
    }
    gt.poses.push_back(p);
  }
  report.ground_truth_poses = static_cast<int64_t>(gt.size());

  // ---- Wheels ----
  if (o.format == "inspection" && o.wheel.enabled) {
    const WheelSimOptions& w = o.wheel;
    Rng rng(HashKeys(seed, 2));
    const double rl = w.radius_m * (1 + (noise ? w.radius_error_left : 0));
    const double rr = w.radius_m * (1 + (noise ? w.radius_error_right : 0));
    const double b = w.baseline_m * (1 + (noise ? w.baseline_error : 0));
    const TimeNs dt_ns = std::llround(1e9 / w.rate_hz);
    const double dt = static_cast<double>(dt_ns) * 1e-9;
    const double sigma = w.speed_noise_density * std::sqrt(w.rate_hz);
    double slip_until = -1, ticks_l = 0, ticks_r = 0;
    int slip_side = 0;
    std::ostringstream csv;
    csv << (w.ticks_per_revolution > 0 ? "#timestamp [ns],left [ticks],right [ticks]\n"
                                       : "#timestamp [ns],left [rad s^-1],right [rad s^-1]\n")
        << std::setprecision(17);
    for (TimeNs t = t0; t <= end; t += dt_ns) {
      const double ts = seconds(t);
      double v, om;
      motion->Unicycle(ts, &v, &om);
      double left = (v - om * b / 2) / rl, right = (v + om * b / 2) / rr;
      if (noise) {
        if (ts > slip_until && rng.Uniform() < w.slip_rate_per_min / 60.0 * dt) {
          slip_until = ts + w.slip_duration_s;
          slip_side = rng.Uniform() < 0.5 ? 0 : 1;
        }
        if (ts <= slip_until) (slip_side ? right : left) *= 1 + w.slip_factor;
        left += sigma / w.radius_m * rng.Normal();
        right += sigma / w.radius_m * rng.Normal();
      }
      if (w.ticks_per_revolution > 0) {
        ticks_l += left * dt * w.ticks_per_revolution / (2 * M_PI);
        ticks_r += right * dt * w.ticks_per_revolution / (2 * M_PI);
        csv << t << "," << std::floor(ticks_l) << "," << std::floor(ticks_r) << "\n";
      } else {
        if (w.speed_quantum_rad_s > 0) {
          left = std::round(left / w.speed_quantum_rad_s) * w.speed_quantum_rad_s;
          right = std::round(right / w.speed_quantum_rad_s) * w.speed_quantum_rad_s;
        }
        csv << t << "," << left << "," << right << "\n";
      }
      ++report.wheel_samples;
    }
    WriteFileAtomic(mav0 / "wheel0" / "data.csv", csv.str());
    WheelCalibration wheel_cal;
    wheel_cal.rate_hz = w.rate_hz;
    wheel_cal.radius_left_m = wheel_cal.radius_right_m = w.radius_m;
    wheel_cal.baseline_m = w.baseline_m;
    wheel_cal.ticks_per_revolution = w.ticks_per_revolution;
    wheel_cal.speed_noise_density = w.speed_noise_density;
    WriteFileAtomic(mav0 / "wheel0" / "sensor.yaml", WheelSensorYaml(wheel_cal, ""));
    report.files.push_back((mav0 / "wheel0" / "data.csv").string());
  }

  // ---- Cameras (and depth from cam0) ----
  const TimeNs period = FramePeriodNs(o.camera.rate_hz);
  const CameraRays rays = MakeCameraRays(*rig.cameras[0].camera, o.render);
  std::vector<TimeNs> frame_t;
  for (TimeNs t = t0; t <= end; t += period) frame_t.push_back(t);
  report.frames = static_cast<int64_t>(frame_t.size());
  const int ncam = static_cast<int>(rig.cameras.size());
  std::vector<std::ostringstream> index(ncam);
  std::ostringstream depth_index, times_txt;
  double render_s = 0;
  int64_t rendered = 0;                       // images
  std::vector<std::function<void()>> writes;  // PNG encoding and writing of one frame
  BackgroundWriter image_writer;
  Trajectory cam_gt;  // TUM / KITTI ground truth: world_from_cam0
  for (size_t k = 0; k < frame_t.size(); ++k) {
    const TimeNs t = frame_t[k];
    const SE3 world_from_body = motion->At(seconds(t)).world_from_body;
    const double gain = o.render.GainAt(seconds(t));
    // Motion blur: sub-frame body poses at the centres of N equal slices of the
    // exposure (centred on the stamp, clamped to the trajectory).
    std::vector<SE3> body_samples;
    const int blur_n = o.camera.exposure_time_s > 0 ? o.camera.motion_blur_samples : 1;
    for (int i = 0; i < blur_n && blur_n > 1; ++i) {
      const double ts = seconds(t) + o.camera.exposure_time_s * ((i + 0.5) / blur_n - 0.5);
      body_samples.push_back(motion->At(std::clamp(ts, 0.0, motion->duration())).world_from_body);
    }
    for (int c = 0; c < ncam; ++c) {
      // TUM holds one colour stream (registered with the depth of cam0): a second
      // camera of a stereo rig is not rendered (it used to overwrite cam0's image).
      if (o.format == "tum" && c > 0) continue;
      const SE3 world_from_cam = world_from_body * rig.cameras[c].body_from_camera;
      std::vector<SE3> cam_samples{world_from_cam};
      if (blur_n > 1) {
        cam_samples.clear();
        for (const SE3& b : body_samples) cam_samples.push_back(b * rig.cameras[c].body_from_camera);
      }
      const bool depth_here = want_depth && c == 0;
      // A depth camera capturing at another time than the colour one renders its own view
      // (from the pose at its capture time; its colour is not used).
      const TimeNs depth_offset = depth_here ? static_cast<TimeNs>(std::llround(o.depth.time_offset_s * 1e9)) : 0;
      const TimeNs depth_stamp_error =
          depth_here ? static_cast<TimeNs>(std::llround(o.depth.stamp_error_s * 1e9)) : 0;
      const bool separate_depth = depth_here && depth_offset != 0;
      auto frame = std::make_shared<Frame>();
      std::shared_ptr<Frame> depth_frame = frame;
      const auto start = std::chrono::steady_clock::now();
      RenderFrame(world, rays, cam_samples, gain, o.render, noise,
                  HashKeys(seed, 3, static_cast<uint64_t>(c), k), depth_here && !separate_depth, frame.get());
      if (separate_depth) {
        depth_frame = std::make_shared<Frame>();
        const double td = std::clamp(seconds(t + depth_offset), 0.0, motion->duration());
        RenderFrame(world, rays, motion->At(td).world_from_body * rig.cameras[c].body_from_camera, gain,
                    o.render, false, HashKeys(seed, 5, k), true, depth_frame.get());
      }
      render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++rendered;
      const std::string name = Stamp(t) + ".png";
      fs::path image_path, depth_path;
      if (euroc) {
        image_path = mav0 / rig.cameras[c].name / "data" / name;
        index[c] << t << "," << name << "\n";
      } else if (o.format == "tum") {
        image_path = out / "rgb" / (FormatSeconds(t, 6) + ".png");
        index[c] << FormatSeconds(t, 6) << " rgb/" << FormatSeconds(t, 6) << ".png\n";
      } else {
        std::ostringstream n;
        n << std::setw(6) << std::setfill('0') << k << ".png";
        image_path = out / ("image_" + std::to_string(c)) / n.str();
      }
      if (depth_here) {
        const TimeNs td = t + depth_offset + depth_stamp_error;
        if (euroc) {
          const std::string depth_name = Stamp(td) + ".png";
          depth_path = mav0 / "depth0" / "data" / depth_name;
          depth_index << td << "," << depth_name << "\n";
        } else {
          depth_path = out / "depth" / (FormatSeconds(td, 6) + ".png");
          depth_index << FormatSeconds(td, 6) << " depth/" << FormatSeconds(td, 6) << ".png\n";
        }
      }
      const bool colour = o.format == "tum";
      const uint64_t depth_key = HashKeys(seed, 4, k);
      writes.push_back([frame, depth_frame, image_path, depth_path, colour, depth_key, &o, noise] {
        WritePng(image_path, colour ? BgrMat(*frame) : GrayMat(*frame));
        if (!depth_path.empty()) WritePng(depth_path, DepthMat(*depth_frame, o.depth, noise, depth_key));
      });
      if (c == 0) {
        TrajectoryPose p;
        p.t_ns = t;
        p.world_from_body = world_from_cam;
        cam_gt.poses.push_back(p);
      }
    }
    times_txt << FormatSeconds(t - t0, 9) << "\n";
    // This frame's images are encoded and written while the next one renders.
    image_writer.Wait();
    image_writer.Run(std::move(writes));
    writes.clear();
    if (progress) progress(static_cast<int64_t>(k + 1), static_cast<int64_t>(frame_t.size()));
  }
  image_writer.Wait();
  report.render_ms_per_frame = rendered == 0 ? 0 : 1e3 * render_s / static_cast<double>(rendered);

  // ---- Indices, calibration, ground truth ----
  if (euroc) {
    for (int c = 0; c < ncam; ++c) {
      const CameraCalibration& cal = rig.cameras[c];
      const fs::path dir = mav0 / cal.name;
      WriteFileAtomic(dir / "data.csv", "#timestamp [ns],filename\n" + index[c].str());
      WriteFileAtomic(dir / "sensor.yaml", EurocCameraYaml(cal, "simulated by inspectmap"));
      report.files.push_back((dir / "data.csv").string());
    }
    if (want_depth) {
      WriteFileAtomic(mav0 / "depth0" / "data.csv",
                      "#timestamp [ns],filename\n" + depth_index.str());
      DepthCalibration depth_cal;
      depth_cal.depth_factor = o.depth.depth_factor;
      depth_cal.max_depth_m = o.depth.max_depth_m;
      WriteFileAtomic(mav0 / "depth0" / "sensor.yaml", DepthSensorYaml(depth_cal, ""));
      report.files.push_back((mav0 / "depth0" / "data.csv").string());
    }
    WriteTrajectory(mav0 / "state_groundtruth_estimate0" / "data.csv", gt,
                    TrajectoryFormat::kEuroc);
    report.files.push_back((mav0 / "state_groundtruth_estimate0" / "data.csv").string());
  } else if (o.format == "tum") {
    WriteFileAtomic(
        out / "rgb.txt",
        "# color images\n# simulated by inspectmap\n# timestamp filename\n" + index[0].str());
    report.files.push_back((out / "rgb.txt").string());
    if (want_depth) {
      WriteFileAtomic(
          out / "depth.txt",
          "# depth maps\n# simulated by inspectmap\n# timestamp filename\n" + depth_index.str());
      report.files.push_back((out / "depth.txt").string());
    }
    // TUM: the body is the colour camera; calibration.yaml is our rig YAML.
    SensorRig tum;
    CameraCalibration cam = rig.cameras[0];
    cam.name = "rgb";
    cam.body_from_camera = SE3();
    tum.cameras.push_back(cam);
    tum.depth = DepthCalibration{o.depth.depth_factor, o.depth.max_depth_m};
    WriteFileAtomic(out / "calibration.yaml",
                    "# simulated rig; the TUM reader takes it from this folder (or pass it with --calibration)\n" +
                        RigToYaml(tum));
    Trajectory rgb_gt;  // world_from_rgb at the ground-truth rate
    for (const TrajectoryPose& p : gt.poses) {
      TrajectoryPose q;
      q.t_ns = p.t_ns;
      q.world_from_body = p.world_from_body * rig.cameras[0].body_from_camera;
      rgb_gt.poses.push_back(q);
    }
    WriteTrajectory(out / "groundtruth.txt", rgb_gt, TrajectoryFormat::kTum);
    report.files.push_back((out / "groundtruth.txt").string());
  } else {  // kitti
    WriteFileAtomic(out / "times.txt", times_txt.str());
    const CameraModel& m = *rig.cameras[0].camera;
    std::string calib;
    for (int c = 0; c < ncam; ++c) {
      const double tx = -m.fx() * c * o.camera.baseline_m;
      calib += "P" + std::to_string(c) + ": " + Num(m.fx()) + " 0 " + Num(m.cx()) + " " + Num(tx) +
               " 0 " + Num(m.fy()) + " " + Num(m.cy()) + " 0 0 0 1 0\n";
    }
    WriteFileAtomic(out / "calib.txt", calib);
    Trajectory rel;  // KITTI poses: cam0 relative to the first cam0 pose
    const SE3 first_inv = cam_gt.poses.front().world_from_body.inverse();
    for (TrajectoryPose p : cam_gt.poses) {
      p.world_from_body = first_inv * p.world_from_body;
      rel.poses.push_back(p);
    }
    WriteTrajectory(out / "poses.txt", rel, TrajectoryFormat::kKitti);
    report.files.push_back((out / "times.txt").string());
    report.files.push_back((out / "poses.txt").string());
  }
  // The effective scenario, reproducible from DIR alone.
  ScenarioOptions effective = o;
  {
    std::ifstream in(o.world);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    WriteFileAtomic(out / "world.yaml", text);
    effective.world = "world.yaml";
    // Mesh and image files below the world's folder go along at the same relative path
    // (absolute paths stay valid; paths with '..' are not copied).
    for (const auto& [written, resolved] : world.asset_files) {
      const std::filesystem::path rel(written);
      if (rel.is_absolute() ||
          std::find(rel.begin(), rel.end(), std::filesystem::path("..")) != rel.end())
        continue;
      std::ifstream mesh_in(resolved, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(mesh_in)),
                              std::istreambuf_iterator<char>());
      std::filesystem::create_directories((out / rel).parent_path());
      WriteFileAtomic(out / rel, bytes);
    }
  }
  WriteFileAtomic(out / "config.yaml", "# effective scenario written by inspectmap simulate\n" +
                                           OptionsToYaml(effective));
  return report;
}

}  // namespace inspectmap::sim
