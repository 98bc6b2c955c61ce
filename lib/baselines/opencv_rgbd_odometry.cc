#include "baselines/opencv_rgbd_odometry.h"
#include "util/run_summary.h"
#include "util/stopwatch.h"

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd.hpp>
#include <sstream>

#include "eval/evaluate.h"
#include "io/image_io.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {

namespace {

using Clock = std::chrono::steady_clock;

bool IsWholePositive(double v) { return v >= 1.0 && v == std::floor(v) && v <= 1000.0; }

cv::Ptr<cv::rgbd::Odometry> MakeOdometry(const OpenCvRgbdOdometryOptions& o, const cv::Mat& K) {
  std::vector<int> iters;
  for (double v : o.iteration_counts) iters.push_back(static_cast<int>(v));
  std::vector<float> grads;
  for (double v : o.min_gradient_magnitudes) grads.push_back(static_cast<float>(v));
  const auto min_d = static_cast<float>(o.min_depth_m);
  const auto max_d = static_cast<float>(o.max_depth_m);
  const auto max_dd = static_cast<float>(o.max_depth_diff_m);
  const auto part = static_cast<float>(o.max_points_part);
  const int type = cv::rgbd::Odometry::RIGID_BODY_MOTION;
  if (o.method == "rgbd") {
    auto odo = cv::rgbd::RgbdOdometry::create(K, min_d, max_d, max_dd, iters, grads, part, type);
    odo->setMaxTranslation(o.max_translation_m);
    odo->setMaxRotation(o.max_rotation_deg);
    return odo;
  }
  if (o.method == "icp") {
    auto odo = cv::rgbd::ICPOdometry::create(K, min_d, max_d, max_dd, part, iters, type);
    odo->setMaxTranslation(o.max_translation_m);
    odo->setMaxRotation(o.max_rotation_deg);
    return odo;
  }
  auto odo = cv::rgbd::RgbdICPOdometry::create(K, min_d, max_d, max_dd, part, iters, grads, type);
  odo->setMaxTranslation(o.max_translation_m);
  odo->setMaxRotation(o.max_rotation_deg);
  return odo;
}

// The undistortion maps of a camera (empty when there is nothing to undistort).
struct Undistorter {
  cv::Mat map1, map2;
  bool active() const { return !map1.empty(); }
};

Undistorter MakeUndistorter(const CameraModel& cam, const cv::Mat& K) {
  Undistorter u;
  const std::vector<double>& d = cam.distortion();
  if (std::all_of(d.begin(), d.end(), [](double v) { return v == 0.0; })) return u;
  const cv::Size size(cam.width(), cam.height());
  const cv::Mat D(d, true);
  if (cam.type() == CameraModelType::kEquidistant) {
    cv::fisheye::initUndistortRectifyMap(K, D, cv::Matx33d::eye(), K, size, CV_32FC1, u.map1,
                                         u.map2);
  } else {
    cv::initUndistortRectifyMap(K, D, cv::Mat(), K, size, CV_32FC1, u.map1, u.map2);
  }
  return u;
}

SE3 SE3FromCv(const cv::Mat& Rt) {
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = Rt.at<double>(r, c);
  Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  // Re-orthonormalise (OpenCV accumulates the increments in double, but keep SO3 exact).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = svd.matrixU() * svd.matrixV().transpose();
  return SE3(SO3(R), T.topRightCorner<3, 1>());
}

cv::Mat CvFromSE3(const SE3& T) {
  cv::Mat m(4, 4, CV_64F);
  const Eigen::Matrix4d M = T.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m.at<double>(r, c) = M(r, c);
  return m;
}

bool AllFinite(const cv::Mat& m) { return cv::checkRange(m, true, nullptr, -1e6, 1e6); }

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n), v.end());
  double m = v[n];
  if (v.size() % 2 == 0) {
    m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n)));
  }
  return m;
}

// Restores OpenCV's thread count when a run ends.
class ThreadScope {
 public:
  explicit ThreadScope(int threads) : saved_(cv::getNumThreads()) { cv::setNumThreads(threads); }
  ~ThreadScope() { cv::setNumThreads(saved_); }
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int saved_;
};

std::string SecondsText(TimeNs t_ns) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%lld.%09lld", static_cast<long long>(t_ns / 1000000000),
                static_cast<long long>(t_ns % 1000000000));
  return buf;
}

}  // namespace

void OpenCvRgbdOdometryOptions::Visit(OptionVisitor& v) {
  v.Field("method", &method, "rgbd (RgbdOdometry) | icp (ICPOdometry) | rgbdicp (RgbdICPOdometry)");
  v.Field("min_depth_m", &min_depth_m, "pixels nearer than this are not used [m]");
  v.Field("max_depth_m", &max_depth_m, "pixels farther than this are not used [m]");
  v.Field("max_depth_diff_m", &max_depth_diff_m,
          "correspondences with a larger depth difference are dropped [m]");
  v.Field("max_points_part", &max_points_part,
          "share of the pixels sampled per level (icp, rgbdicp) [0..1]");
  v.Field("iteration_counts", &iteration_counts,
          "iterations per pyramid level, finest first (length = number of levels)");
  v.Field("min_gradient_magnitudes", &min_gradient_magnitudes,
          "per level: smallest intensity gradient used (rgbd, rgbdicp)");
  v.Field("max_translation_m", &max_translation_m, "larger frame-to-frame translation fails [m]");
  v.Field("max_rotation_deg", &max_rotation_deg, "larger frame-to-frame rotation fails [deg]");
  v.Field("undistort", &undistort, "undistort colour and depth before odometry");
  v.Field("constant_velocity_init", &constant_velocity_init,
          "start compute() from the previous motion instead of the identity");
  v.Field("max_consecutive_lost", &max_consecutive_lost,
          "lost frames in a row after which a failing frame is re-anchored");
  v.Field("threads", &threads, "OpenCV threads (cv::setNumThreads)");
  v.Field("max_frames", &max_frames, "stop after this many RGB-D pairs (0 = all)");
}

void OpenCvRgbdOdometryOptions::Check() const {
  CheckOption(method == "rgbd" || method == "icp" || method == "rgbdicp", "method",
              "must be rgbd, icp or rgbdicp (got '" + method + "')");
  CheckOption(std::isfinite(min_depth_m) && min_depth_m >= 0.0, "min_depth_m", "must be >= 0 m");
  CheckOption(std::isfinite(max_depth_m) && max_depth_m > min_depth_m, "max_depth_m",
              "must be finite and > min_depth_m");
  CheckOption(std::isfinite(max_depth_diff_m) && max_depth_diff_m > 0.0, "max_depth_diff_m",
              "must be > 0 m");
  CheckOption(std::isfinite(max_points_part) && max_points_part > 0.0 && max_points_part <= 1.0,
              "max_points_part", "must be in (0, 1]");
  CheckOption(!iteration_counts.empty() && iteration_counts.size() <= 8, "iteration_counts",
              "needs 1 to 8 levels");
  for (double v : iteration_counts)
    CheckOption(IsWholePositive(v), "iteration_counts", "entries must be whole numbers in [1, 1000]");
  CheckOption(min_gradient_magnitudes.size() == iteration_counts.size(), "min_gradient_magnitudes",
              "needs one entry per level of iteration_counts");
  for (double v : min_gradient_magnitudes)
    CheckOption(std::isfinite(v) && v >= 0.0, "min_gradient_magnitudes", "entries must be >= 0");
  CheckOption(std::isfinite(max_translation_m) && max_translation_m > 0.0, "max_translation_m",
              "must be > 0 m");
  CheckOption(std::isfinite(max_rotation_deg) && max_rotation_deg > 0.0 && max_rotation_deg <= 180.0,
              "max_rotation_deg", "must be in (0, 180] deg");
  CheckOption(max_consecutive_lost >= 0, "max_consecutive_lost", "must be >= 0");
  CheckOption(threads >= 1 && threads <= 256, "threads", "must be in [1, 256]");
  CheckOption(max_frames >= 0, "max_frames", "must be >= 0");
}

std::string ToString(OdometryFrameStatus status) {
  switch (status) {
    case OdometryFrameStatus::kFirst: return "first";
    case OdometryFrameStatus::kTracked: return "tracked";
    case OdometryFrameStatus::kLost: return "lost";
    case OdometryFrameStatus::kReanchor: return "reanchor";
  }
  return "?";
}

OpenCvRgbdOdometryRun RunOpenCvRgbdOdometry(const Dataset& dataset,
                                            const OpenCvRgbdOdometryOptions& options,
                                            double rgbd_max_gap_s, const ProgressFn& progress) {
  options.Check();
  const auto wall0 = Clock::now();
  if (dataset.cameras().empty() || dataset.rig().cameras.empty() ||
      !dataset.rig().cameras[0].camera)
    throw InputError(dataset.root().string(), 0, "the data set has no calibrated camera");
  if (!dataset.depth())
    throw InputError(dataset.root().string(), 0,
                     "the data set has no depth stream (RGB-D odometry needs one)");
  const CameraModel& cam = *dataset.rig().cameras[0].camera;
  const DepthCalibration depth_cal = dataset.rig().depth.value_or(DepthCalibration{});
  const ImageStream& colour = dataset.cameras()[0];
  const ImageStream& depth = *dataset.depth();

  OpenCvRgbdOdometryRun run;
  run.color_frames = colour.records.size();
  std::vector<RgbdPair> pairs = dataset.AssociateRgbd(rgbd_max_gap_s);
  if (pairs.empty())
    throw InputError(depth.index.string(), 0,
                     "no colour image has a depth image within " + std::to_string(rgbd_max_gap_s) +
                         " s");
  run.unpaired = run.color_frames - pairs.size();
  if (run.unpaired > 0)
    run.warnings.push_back(std::to_string(run.unpaired) +
                           " colour image(s) without a depth partner: no pose");
  if (options.max_frames > 0 && pairs.size() > static_cast<size_t>(options.max_frames))
    pairs.resize(static_cast<size_t>(options.max_frames));
  run.pairs = pairs.size();

  const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
  Undistorter undistorter;
  if (options.undistort) {
    undistorter = MakeUndistorter(cam, K);
  } else if (std::any_of(cam.distortion().begin(), cam.distortion().end(),
                         [](double v) { return v != 0.0; })) {
    run.warnings.push_back("undistort is off: the camera's distortion is ignored");
  }
  ThreadScope threads(options.threads);
  const cv::Ptr<cv::rgbd::Odometry> odometry = MakeOdometry(options, K);
  const float kNaN = std::numeric_limits<float>::quiet_NaN();
  const float max_valid = static_cast<float>(std::min(depth_cal.max_depth_m, options.max_depth_m));
  const float min_valid = static_cast<float>(options.min_depth_m);

  cv::Ptr<cv::rgbd::OdometryFrame> reference;
  SE3 world_from_reference;
  SE3 last_motion;          // reference_from_current of the last tracked step
  bool last_step_tracked = false;
  int consecutive_lost = 0;
  std::vector<double> odometry_ms, load_ms;

  for (size_t k = 0; k < pairs.size(); ++k) {
    if (progress) progress(static_cast<int64_t>(k), static_cast<int64_t>(pairs.size()));
    const ImageRecord& crec = colour.records[pairs[k].color_index];
    const ImageRecord& drec = depth.records[pairs[k].depth_index];
    OdometryFrameRecord rec;
    rec.pair_index = k;
    rec.t_ns = crec.t_ns;
    rec.depth_t_ns = drec.t_ns;

    // --- load ---------------------------------------------------------------------
    const auto t_load = Clock::now();
    cv::Mat grey, metres;
    try {
      grey = LoadImage(crec.path, ImageLoadMode::kGray);
      metres = LoadDepthMetres(drec.path, depth_cal.depth_factor);
    } catch (const InputError& e) {
      rec.reason = std::string("unreadable image: ") + e.what();
    }
    if (rec.reason.empty()) {
      if (grey.cols != cam.width() || grey.rows != cam.height())
        throw InputError(crec.path.string(), 0,
                         "image is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                             ", the calibration says " + std::to_string(cam.width()) + "x" +
                             std::to_string(cam.height()));
      if (metres.size() != grey.size()) {
        rec.reason = "depth image " + drec.path.string() + " differs in size from the colour image";
      }
    }
    if (rec.reason.empty()) {
      if (undistorter.active()) {
        cv::Mat g2, d2;
        cv::remap(grey, g2, undistorter.map1, undistorter.map2, cv::INTER_LINEAR,
                  cv::BORDER_CONSTANT, cv::Scalar(0));
        cv::remap(metres, d2, undistorter.map1, undistorter.map2, cv::INTER_NEAREST,
                  cv::BORDER_CONSTANT, cv::Scalar(0));
        grey = g2;
        metres = d2;
      }
      int64_t valid = 0;
      for (int r = 0; r < metres.rows; ++r) {
        float* row = metres.ptr<float>(r);
        for (int c = 0; c < metres.cols; ++c) {
          const float z = row[c];
          if (std::isfinite(z) && z > min_valid && z <= max_valid && z > 0.0f) {
            ++valid;
          } else {
            row[c] = kNaN;
          }
        }
      }
      rec.valid_depth_pixels = valid;
      if (valid == 0) rec.reason = "no valid depth pixel";
    }
    rec.load_ms = MsSince(t_load);
    load_ms.push_back(rec.load_ms);

    // --- prepare and compute ------------------------------------------------------
    cv::Ptr<cv::rgbd::OdometryFrame> current;  // set once its cache is prepared
    bool ok = false;
    SE3 reference_from_current;
    if (rec.reason.empty()) {
      try {
        const auto t_prep = Clock::now();
        cv::Ptr<cv::rgbd::OdometryFrame> frame = cv::rgbd::OdometryFrame::create(
            grey, metres, cv::Mat(), cv::Mat(), static_cast<int>(k));
        odometry->prepareFrameCache(frame, cv::rgbd::OdometryFrame::CACHE_ALL);
        rec.prepare_ms = MsSince(t_prep);
        current = frame;
        if (!reference) {
          ok = true;  // the first frame: the origin
        } else {
          const auto t_comp = Clock::now();
          cv::Mat Rt;
          const cv::Mat init =
              options.constant_velocity_init && last_step_tracked ? CvFromSE3(last_motion) : cv::Mat();
          ok = odometry->compute(current, reference, Rt, init);
          rec.compute_ms = MsSince(t_comp);
          if (ok && (Rt.rows != 4 || Rt.cols != 4 || Rt.type() != CV_64F || !AllFinite(Rt))) {
            ok = false;
            rec.reason = "compute() returned a non-finite transform";
          } else if (ok) {
            reference_from_current = SE3FromCv(Rt);
          } else {
            rec.reason = "compute() failed (too few correspondences or motion above the limits)";
          }
        }
      } catch (const cv::Exception& e) {
        ok = false;
        rec.reason = std::string("OpenCV error: ") + e.what();
        std::replace(rec.reason.begin(), rec.reason.end(), '\n', ' ');
      }
      odometry_ms.push_back(rec.odometry_ms());
    }

    // --- chain --------------------------------------------------------------------
    if (ok && !reference) {
      rec.status = OdometryFrameStatus::kFirst;
      world_from_reference = SE3::Identity();
      reference = current;
      consecutive_lost = 0;
      last_step_tracked = false;
    } else if (ok) {
      rec.status = OdometryFrameStatus::kTracked;
      world_from_reference = world_from_reference * reference_from_current;
      last_motion = reference_from_current;
      last_step_tracked = consecutive_lost == 0;
      reference = current;
      consecutive_lost = 0;
    } else {
      ++consecutive_lost;
      last_step_tracked = false;
      rec.status = OdometryFrameStatus::kLost;
      if (reference && current && consecutive_lost > options.max_consecutive_lost) {
        rec.status = OdometryFrameStatus::kReanchor;
        rec.reason += "; re-anchored at the last good pose after " +
                      std::to_string(consecutive_lost - 1) + " lost frame(s) in a row";
        reference = current;
        consecutive_lost = 0;
        ++run.reanchors;
      }
    }
    if (rec.status == OdometryFrameStatus::kFirst || rec.status == OdometryFrameStatus::kTracked) {
      TrajectoryPose pose;
      pose.t_ns = rec.t_ns;
      pose.world_from_body = world_from_reference;
      run.trajectory.poses.push_back(pose);
      ++run.tracked;
    } else {
      ++run.lost;
    }
    run.frames.push_back(std::move(rec));
  }
  // Stamps: colour stamps are strictly increasing in a valid data set, so is the
  // trajectory.
  if (!odometry_ms.empty()) {
    double sum = 0;
    for (double v : odometry_ms) sum += v;
    run.odometry_ms_mean = sum / static_cast<double>(odometry_ms.size());
    run.odometry_ms_median = Median(odometry_ms);
    run.odometry_ms_max = *std::max_element(odometry_ms.begin(), odometry_ms.end());
  }
  if (!load_ms.empty()) {
    double sum = 0;
    for (double v : load_ms) sum += v;
    run.load_ms_mean = sum / static_cast<double>(load_ms.size());
  }
  if (run.lost > 0)
    run.warnings.push_back(std::to_string(run.lost) + " of " + std::to_string(run.pairs) +
                           " frame(s) lost (" + std::to_string(run.reanchors) +
                           " re-anchored): no pose written for them");
  run.wall_s = MsSince(wall0) / 1000.0;
  return run;
}

std::string OdometryTimingCsv(const OpenCvRgbdOdometryRun& run) {
  std::ostringstream out;
  out << "pair,t_s,depth_t_s,status,valid_depth_pixels,load_ms,prepare_ms,compute_ms,odometry_ms,"
         "reason\n";
  char buf[160];
  for (const OdometryFrameRecord& r : run.frames) {
    std::snprintf(buf, sizeof(buf), "%zu,%s,%s,%s,%lld,%.3f,%.3f,%.3f,%.3f,", r.pair_index,
                  SecondsText(r.t_ns).c_str(), SecondsText(r.depth_t_ns).c_str(),
                  ToString(r.status).c_str(), static_cast<long long>(r.valid_depth_pixels),
                  r.load_ms, r.prepare_ms, r.compute_ms, r.odometry_ms());
    std::string reason = r.reason;
    std::replace(reason.begin(), reason.end(), '"', '\'');
    out << buf << (reason.empty() ? "" : "\"" + reason + "\"") << "\n";
  }
  return out.str();
}

std::string OdometrySummaryJson(const OpenCvRgbdOdometryRun& run,
                                const OpenCvRgbdOdometryOptions& options,
                                const Trajectory* ground_truth) {
  nlohmann::ordered_json j;
  j["system"] = "opencv-rgbd";
  j["method"] = options.method;
  j["opencv_version"] = CV_VERSION;
  j["frames"] = {{"colour", run.color_frames}, {"unpaired", run.unpaired},
                 {"pairs", run.pairs},         {"tracked", run.tracked},
                 {"lost", run.lost},           {"reanchors", run.reanchors}};
  nlohmann::ordered_json lost = nlohmann::ordered_json::array();
  for (const OdometryFrameRecord& r : run.frames) {
    if (r.status == OdometryFrameStatus::kLost || r.status == OdometryFrameStatus::kReanchor)
      lost.push_back({{"pair", r.pair_index},
                      {"t_s", SecondsText(r.t_ns)},
                      {"status", ToString(r.status)},
                      {"reason", r.reason}});
  }
  j["lost_frames"] = lost;
  j["timing_ms"] = {{"odometry_mean", run.odometry_ms_mean},
                    {"odometry_median", run.odometry_ms_median},
                    {"odometry_max", run.odometry_ms_max},
                    {"load_mean", run.load_ms_mean},
                    {"threads", options.threads}};
  j["wall_s"] = run.wall_s;
  if (ground_truth && !ground_truth->empty()) {
    try {
      EvalOptions eo;  // se3 alignment, TUM association (0.02 s), RPE over 1 frame
      const EvalResult e = Evaluate(*ground_truth, run.trajectory, eo);
      nlohmann::ordered_json ev;
      ev["align"] = ToString(e.align);
      ev["matched"] = e.matched;
      ev["ate_rmse_m"] = e.ate_trans_m.rmse;
      ev["ate_mean_m"] = e.ate_trans_m.mean;
      ev["ate_max_m"] = e.ate_trans_m.max;
      ev["ate_rot_rmse_deg"] = e.ate_rot_deg.rmse;
      if (!e.rpe.empty()) {
        ev["rpe_delta_frames"] = e.rpe[0].delta;
        ev["rpe_trans_rmse_m"] = e.rpe[0].trans_m.rmse;
        ev["rpe_rot_rmse_deg"] = e.rpe[0].rot_deg.rmse;
      }
      j["evaluation"] = ev;
    } catch (const InputError& e) {
      j["evaluation"] = {{"error", e.what()}};
    }
  }
  j["warnings"] = run.warnings;
  return j.dump(2) + "\n";
}

void WriteOpenCvRgbdOdometryRun(const std::filesystem::path& dir,
                                const OpenCvRgbdOdometryRun& run,
                                const OpenCvRgbdRunConfig& config,
                                const Trajectory* ground_truth) {
  WriteTrajectory(dir / "trajectory.txt", run.trajectory, TrajectoryFormat::kTum);
  WriteFileAtomic(dir / "timing.csv", OdometryTimingCsv(run));
  WriteFileAtomic(dir / "config.yaml",
                  "# Effective options of `inspectmap baseline opencv-rgbd` (docs/baselines.md);\n"
                  "# pass back with --config to reproduce the run.\n" +
                      OptionsToYaml(config));
  WriteSummaryFiles(dir, nlohmann::json::parse(OdometrySummaryJson(run, config.opencv_rgbd, ground_truth)));
}

}  // namespace inspectmap
