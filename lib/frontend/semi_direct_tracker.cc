#include "frontend/semi_direct_tracker.h"
#include "util/stopwatch.h"

#include <algorithm>
#include <chrono>
#include <opencv2/imgproc.hpp>

#include "util/error.h"
#include "util/stats.h"

namespace inspectmap {

namespace {
constexpr int kCropRadius = 10;  // reference crop half side, per level [px]
constexpr int kLevels = 3;       // crops kept per track (levels 0..2)
using Clock = std::chrono::steady_clock;
}  // namespace

void SemiDirectOptions::Check() const {
  alignment.Check();
  CheckOption(patch_size >= 4 && patch_size <= 12, "semi_direct.patch_size", "must be in [4, 12]");
  CheckOption(max_iterations >= 1, "semi_direct.max_iterations", "must be >= 1");
  CheckOption(convergence_px > 0, "semi_direct.convergence_px", "must be > 0");
  CheckOption(levels_with_depth >= 1 && levels_with_depth <= kLevels, "semi_direct.levels_with_depth",
              "must be in [1, 3]");
  CheckOption(levels_without_depth >= 1 && levels_without_depth <= kLevels,
              "semi_direct.levels_without_depth", "must be in [1, 3]");
  CheckOption(max_rms > 0, "semi_direct.max_rms", "must be > 0");
  CheckOption(max_shift_px > 0, "semi_direct.max_shift_px", "must be > 0");
  CheckOption(max_warp_change > 0 && max_warp_change < 1, "semi_direct.max_warp_change", "must be in (0, 1)");
  CheckOption(max_reference_age >= 1, "semi_direct.max_reference_age", "must be >= 1");
  CheckOption(replenish_below > 0 && replenish_below <= 1, "semi_direct.replenish_below", "must be in (0, 1]");
}

SemiDirectTracker::SemiDirectTracker(std::shared_ptr<const CameraModel> camera, const PointTrackerOptions& tracker,
                                     const SemiDirectOptions& options)
    : camera_(std::move(camera)), tracker_options_(tracker), options_(options) {
  tracker_options_.Check();
  options_.Check();
  levels_ = std::max(kLevels, options_.alignment.max_level + 1);
}

void SemiDirectTracker::Reset() {
  tracks_.clear();
  references_.clear();
  previous_pyramid_.clear();
  stats_ = {};
  semi_ = {};
}

int SemiDirectTracker::RemoveTracks(const std::vector<int64_t>& ids) {
  std::vector<int64_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  size_t w = 0;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    if (std::binary_search(sorted.begin(), sorted.end(), tracks_[i].id)) continue;
    tracks_[w] = tracks_[i];
    references_[w] = std::move(references_[i]);
    ++w;
  }
  const int removed = static_cast<int>(tracks_.size() - w);
  tracks_.resize(w);
  references_.resize(w);
  return removed;
}

bool SemiDirectTracker::MakeReference(const std::vector<cv::Mat>& pyramid, const cv::Point2f& pt,
                                      Reference* ref) const {
  Reference r;
  for (int l = 0; l < kLevels; ++l) {
    const double s = 1.0 / (1 << l);
    r.crops[l] = CropReference(pyramid[l], Eigen::Vector2d(pt.x * s, pt.y * s), kCropRadius);
    // Level 0 is required; coarser crops near the border may be missing.
    if (l == 0 && r.crops[0].pixels.empty()) return false;
  }
  *ref = std::move(r);
  return true;
}

void SemiDirectTracker::Replenish(const cv::Mat& gray, const std::vector<cv::Mat>& pyramid) {
  const std::vector<cv::Point2f> pts =
      DetectNewCorners(gray, tracker_options_, tracker_options_.max_tracks - static_cast<int>(tracks_.size()), tracks_);
  for (const cv::Point2f& p : pts) {
    Reference ref;
    if (!MakeReference(pyramid, p, &ref)) continue;
    PointTrack t;
    t.id = next_id_++;
    t.pt = t.previous_pt = p;
    t.length = 1;
    t.first_frame = frame_;
    tracks_.push_back(t);
    references_.push_back(std::move(ref));
    ++stats_.added;
  }
}

const std::vector<PointTrack>& SemiDirectTracker::Track(const cv::Mat& gray, const SemiDirectPrior& prior) {
  if (gray.type() != CV_8UC1) throw InputError("SemiDirectTracker: the image must be 8-bit grey");
  stats_ = {};
  semi_ = {};
  auto t0 = Clock::now();
  std::vector<cv::Mat> pyramid;
  cv::buildPyramid(gray, pyramid, levels_ - 1);
  semi_.ms_pyramid = MsSince(t0);
  const bool first = previous_pyramid_.empty() || previous_pyramid_[0].size() != gray.size();
  ++frame_;
  if (first) {
    tracks_.clear();
    references_.clear();
    t0 = Clock::now();
    Replenish(gray, pyramid);
    semi_.ms_detection = MsSince(t0);
    previous_pyramid_ = std::move(pyramid);
    return tracks_;
  }
  t0 = Clock::now();

  // 1. Sparse image alignment on the tracks with a depth.
  SE3 T = prior.cur_from_prev ? *prior.cur_from_prev
                              : SE3(prior.prev_from_cur_rotation ? prior.prev_from_cur_rotation->inverse() : SO3(),
                                    Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> depths;
  std::vector<double> depth_of(tracks_.size(), 0.0);
  for (size_t i = 0; i < tracks_.size(); ++i) {
    auto it = prior.depth.find(tracks_[i].id);
    if (it == prior.depth.end() || !(it->second > 0) || !std::isfinite(it->second)) continue;
    const Eigen::Vector2d px(tracks_[i].pt.x, tracks_[i].pt.y);
    const Eigen::Vector3d ray = camera_->Unproject(px);
    if (!(ray.z() > 0)) continue;
    depth_of[i] = it->second;
    points.push_back(ray / ray.z() * it->second);
    pixels.push_back(px);
    depths.push_back(it->second);
  }
  if (!points.empty()) {
    const SparseAlignmentResult a =
        AlignSparse(previous_pyramid_, pyramid, *camera_, points, pixels, T, options_.alignment);
    semi_.aligned = a.ok;
    semi_.alignment_points = a.points;
    semi_.alignment_iterations = a.iterations;
    semi_.rms_before = a.rms_initial;
    semi_.rms_after = a.rms_final;
    semi_.gain = a.gain;
    semi_.offset = a.offset;
    if (a.ok) T = a.cur_from_ref;
  }
  const double median_depth = depths.empty() ? 0.0 : Percentile(depths, 0.5);
  semi_.ms_alignment = MsSince(t0);
  t0 = Clock::now();

  // 2./3. Prediction, warp update and feature alignment per track.
  const double border = 0.5 * options_.patch_size + 2;
  size_t w = 0;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    PointTrack t = tracks_[i];
    Reference ref = std::move(references_[i]);
    const Eigen::Vector2d x(t.pt.x, t.pt.y);
    const double d = depth_of[i] > 0 ? depth_of[i] : median_depth;
    // Where the pixel goes (at depth d, else at infinity) and the local affine map of that
    // motion, d(x_cur)/d(x_prev) = J_proj(q) R d [M; 0] with M the inverse of the
    // projection's Jacobian on the z = 1 plane (a fronto-parallel patch).
    const Eigen::Vector3d ray = camera_->Unproject(x);
    Eigen::Vector2d uv_ray, predicted;
    Eigen::Matrix<double, 2, 3> J_ray, J_q;
    const Eigen::Vector3d ray1 = ray / ray.z();
    const Eigen::Vector3d q = d > 0 ? Eigen::Vector3d(T * (ray1 * d)) : Eigen::Vector3d(T.rotation() * ray1);
    if (!(ray.z() > 0) || !camera_->Project(ray1, &uv_ray, &J_ray) || !camera_->Project(q, &predicted, &J_q) ||
        !camera_->InImage(predicted, border)) {
      ++stats_.lost_border;
      continue;
    }
    Eigen::Matrix<double, 3, 2> dp_dx = Eigen::Matrix<double, 3, 2>::Zero();
    dp_dx.topRows<2>() = J_ray.leftCols<2>().inverse();
    const Eigen::Matrix2d step = J_q * T.rotation().matrix() * dp_dx * (d > 0 ? d : 1.0);
    ref.A = step * ref.A;
    const bool has_depth = depth_of[i] > 0;
    semi_.with_depth += has_depth ? 1 : 0;
    const int levels = has_depth ? options_.levels_with_depth : options_.levels_without_depth;
    Eigen::Vector2d pos = predicted;
    PatchAlignmentResult r;
    for (int l = levels - 1; l >= 0; --l) {
      if (ref.crops[l].pixels.empty()) continue;
      const double s = 1 << l;
      // Coarse levels only need to bring the point into the finer level's reach.
      r = AlignPatch(pyramid[l], ref.crops[l], ref.A, pos / s, options_.patch_size, options_.max_iterations,
                     l == 0 ? options_.convergence_px : 0.1);
      if (r.converged) pos = r.position * s;
    }
    if (!r.converged) {
      ++stats_.lost_klt;
      continue;
    }
    if (r.rms > options_.max_rms || (has_depth && (pos - predicted).norm() > options_.max_shift_px)) {
      ++stats_.lost_fb;
      continue;
    }
    if (!camera_->InImage(pos, border)) {
      ++stats_.lost_border;
      continue;
    }
    t.previous_pt = t.pt;
    t.pt = cv::Point2f(static_cast<float>(pos.x()), static_cast<float>(pos.y()));
    ++t.length;
    // 4. Renew the reference patch when the warp has grown or it is old.
    ++ref.age;
    if ((ref.A - Eigen::Matrix2d::Identity()).norm() > options_.max_warp_change ||
        ref.age >= options_.max_reference_age) {
      Reference fresh;
      if (MakeReference(pyramid, t.pt, &fresh)) ref = std::move(fresh), ++semi_.renewed;
    }
    tracks_[w] = t;
    references_[w] = std::move(ref);
    ++w;
  }
  tracks_.resize(w);
  references_.resize(w);
  stats_.tracked = static_cast<int>(w);
  semi_.ms_features = MsSince(t0);
  t0 = Clock::now();
  if (static_cast<double>(tracks_.size()) < options_.replenish_below * tracker_options_.max_tracks)
    Replenish(gray, pyramid);
  semi_.ms_detection = MsSince(t0);
  previous_pyramid_ = std::move(pyramid);
  return tracks_;
}

}  // namespace inspectmap
