#include "frontend/feature_frontend.h"

#include <algorithm>
#include <chrono>
#include <opencv2/calib3d.hpp>
#include <unordered_map>

#include "util/error.h"
#include "util/stats.h"

namespace inspectmap {
void FeatureFrontendOptions::Check() const {
  CheckOption(tracking == "klt" || tracking == "semi_direct", "frontend.tracking",
              "must be klt or semi_direct, not '" + tracking + "'");
  tracker.Check();
  semi_direct.Check();
  CheckOption(ransac_threshold_px > 0, "frontend.ransac_threshold_px", "must be > 0");
  CheckOption(ransac_confidence > 0 && ransac_confidence < 1, "frontend.ransac_confidence",
              "must be in (0, 1)");
}

FeatureFrontend::FeatureFrontend(std::shared_ptr<const CameraModel> camera,
                                 const FeatureFrontendOptions& options)
    : camera_(std::move(camera)), options_(options), tracker_((options.Check(), options.tracker)) {
  if (options_.tracking == "semi_direct")
    semi_direct_ = std::make_unique<SemiDirectTracker>(camera_, options_.tracker, options_.semi_direct);
}

Eigen::Vector2d FeatureFrontend::Normalised(const cv::Point2f& p) const {
  const Eigen::Vector3d b = camera_->Unproject(Eigen::Vector2d(p.x, p.y));
  return b.head<2>() / b.z();
}

FrameFeatures FeatureFrontend::Process(const cv::Mat& gray, TimeNs t_ns,
                                       const std::optional<SO3>& camera_rotation,
                                       const SemiDirectPrior* motion) {
  const auto start = std::chrono::steady_clock::now();
  FrameFeatures out;
  out.t_ns = t_ns;
  const Eigen::Matrix3d K = camera_->K();
  // Points move as x_cur ~ K R_cur_prev K^-1 x_prev under a pure rotation.
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  if (camera_rotation) H = K * camera_rotation->matrix().transpose() * K.inverse();
  const std::vector<PointTrack>* tracks_ptr = nullptr;
  if (semi_direct_) {
    SemiDirectPrior prior = motion ? *motion : SemiDirectPrior{};
    if (!prior.prev_from_cur_rotation && options_.gyro_prediction) prior.prev_from_cur_rotation = camera_rotation;
    tracks_ptr = &semi_direct_->Track(gray, prior);
    out.stats = semi_direct_->last_stats();
    out.semi_direct = semi_direct_->last_semi_direct();
  } else {
    tracks_ptr = options_.gyro_prediction && camera_rotation
                     ? &tracker_.Track(gray, cv::Matx33d(H(0, 0), H(0, 1), H(0, 2), H(1, 0), H(1, 1),
                                                         H(1, 2), H(2, 0), H(2, 1), H(2, 2)))
                     : &tracker_.Track(gray);
    out.stats = tracker_.last_stats();
  }
  const std::vector<PointTrack>& tracks = *tracks_ptr;

  // Normalised coordinates; the old ones for RANSAC and flow.
  std::vector<Eigen::Vector2d> now(tracks.size()), before(tracks.size());
  std::vector<size_t> old_tracks;
  for (size_t i = 0; i < tracks.size(); ++i) {
    now[i] = Normalised(tracks[i].pt);
    if (tracks[i].length > 1) {
      before[i] = Normalised(tracks[i].previous_pt);
      old_tracks.push_back(i);
    }
  }
  std::vector<bool> outlier(tracks.size(), false);
  if (options_.ransac && old_tracks.size() >= 8) {
    const double f = 0.5 * (camera_->fx() + camera_->fy());
    std::vector<cv::Point2f> a, b;
    for (size_t i : old_tracks) {
      a.emplace_back(static_cast<float>(f * before[i].x()), static_cast<float>(f * before[i].y()));
      b.emplace_back(static_cast<float>(f * now[i].x()), static_cast<float>(f * now[i].y()));
    }
    std::vector<uchar> inlier;
    cv::setRNGSeed(1);  // deterministic RANSAC
    const cv::Mat F = cv::findFundamentalMat(a, b, cv::FM_RANSAC, options_.ransac_threshold_px,
                                             options_.ransac_confidence, inlier);
    if (!F.empty() && inlier.size() == old_tracks.size()) {
      std::vector<int64_t> drop;
      for (size_t k = 0; k < old_tracks.size(); ++k)
        if (!inlier[k]) outlier[old_tracks[k]] = true, drop.push_back(tracks[old_tracks[k]].id);
      out.ransac_outliers = static_cast<int>(drop.size());
    }
  }
  std::vector<double> flow, unrotated;
  const Eigen::Matrix3d R_cur_prev =
      camera_rotation ? Eigen::Matrix3d(camera_rotation->matrix().transpose()) : Eigen::Matrix3d::Identity();
  std::vector<int64_t> drop;
  for (size_t i = 0; i < tracks.size(); ++i) {
    if (outlier[i]) {
      drop.push_back(tracks[i].id);
      continue;
    }
    FeatureObservation o;
    o.id = tracks[i].id;
    o.normalised = now[i];
    o.pixel = Eigen::Vector2d(tracks[i].pt.x, tracks[i].pt.y);
    o.length = tracks[i].length;
    out.features.push_back(o);
    if (tracks[i].length > 1) {
      flow.push_back(std::hypot(tracks[i].pt.x - tracks[i].previous_pt.x,
                                tracks[i].pt.y - tracks[i].previous_pt.y));
      const Eigen::Vector3d r = R_cur_prev * before[i].homogeneous();
      unrotated.push_back(camera_->fx() * (r.head<2>() / r.z() - now[i]).norm());
    }
  }
  if (semi_direct_)
    semi_direct_->RemoveTracks(drop);
  else
    tracker_.RemoveTracks(drop);
  out.median_flow_px = Percentile(flow, 0.5);
  out.median_unrotated_flow_px = Percentile(unrotated, 0.5);
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace inspectmap
