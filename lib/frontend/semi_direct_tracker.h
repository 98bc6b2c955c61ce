// Semi-direct point tracking (seed SDPL-VIO sec. 3.2.3, after SVO; written for
// inspectmap): the alternative to KLT in the VIO's front end.
//
// Per frame:
//  1. sparse image alignment (frontend/direct_alignment.h) of the previous frame to this
//     one on the tracks whose depth the estimator knows, starting from the motion the IMU
//     predicts (or the gyro's rotation alone), coarse to fine with an affine brightness
//     model; it gives the camera motion between the frames;
//  2. every track's position predicted with that motion (its depth, else the median depth
//     of the known points, else at infinity) and the local affine warp from its reference
//     patch to this frame updated by the same motion (fronto-parallel patch);
//  3. feature alignment: each track refined in 2-D against its reference patch warped by
//     that affine map (one pyramid level for tracks with depth, coarse to fine over three
//     for the others), rejected when it does not converge, its residual is too high or
//     it moved too far from a depth-based prediction;
//  4. a track's reference patch is renewed from the current frame when its warp has
//     changed too much or it is too old; new FAST corners only when the live tracks fall
//     below a fraction of the budget.
// There is no drift of a track between reference renewals: each frame is matched to the
// same reference patch, not to the previous frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "features/point_tracker.h"
#include "frontend/direct_alignment.h"
#include "geometry/se3.h"
#include "sensors/camera.h"
#include "util/options.h"

namespace inspectmap {

struct SemiDirectOptions {
  SparseAlignmentOptions alignment;
  int patch_size = 12;             // feature alignment patch side [px]
  int max_iterations = 10;         // feature alignment iterations per level [-]
  double convergence_px = 0.03;    // feature alignment stops below this update [px]
  int levels_with_depth = 1;       // pyramid levels of feature alignment, tracks with depth [-]
  int levels_without_depth = 3;    //   and without (coarse to fine from level n-1) [-]
  double max_rms = 25.0;           // largest residual after alignment [grey levels]
  double max_shift_px = 4.0;       // tracks with depth: largest distance from the prediction [px]
  double max_warp_change = 0.25;   // renew the reference patch beyond this |A - I|_F [-]
  int max_reference_age = 40;      // renew the reference patch after this many frames [-]
  double replenish_below = 0.8;    // detect new corners below this fraction of max_tracks [-]

  void Visit(OptionVisitor& v) {
    v.Section("alignment", &alignment);
    v.Field("patch_size", &patch_size, "feature alignment patch side [px]");
    v.Field("max_iterations", &max_iterations, "feature alignment iterations per level");
    v.Field("convergence_px", &convergence_px, "feature alignment stops below this update [px]");
    v.Field("levels_with_depth", &levels_with_depth,
            "pyramid levels of the feature alignment for tracks with a depth");
    v.Field("levels_without_depth", &levels_without_depth,
            "pyramid levels of the feature alignment for tracks without a depth");
    v.Field("max_rms", &max_rms, "largest intensity residual after feature alignment [grey levels]");
    v.Field("max_shift_px", &max_shift_px,
            "tracks with a depth: largest distance from the predicted position [px]");
    v.Field("max_warp_change", &max_warp_change, "renew a reference patch beyond this |A - I|");
    v.Field("max_reference_age", &max_reference_age, "renew a reference patch after this many frames");
    v.Field("replenish_below", &replenish_below,
            "detect new corners when the tracks fall below this fraction of max_tracks");
  }
  void Check() const;
};

// What the caller knows about the motion from the previous frame to this one.
struct SemiDirectPrior {
  std::optional<SE3> cur_from_prev;  // camera motion (e.g. IMU propagation), else
  std::optional<SO3> prev_from_cur_rotation;  // only the gyro's rotation R_prev_cur
  std::unordered_map<int64_t, double> depth;  // track id -> depth z in the previous camera [m]
};

// What the semi-direct steps did in the last frame.
struct SemiDirectStats {
  bool aligned = false;     // the sparse image alignment was used
  int alignment_points = 0;
  int alignment_iterations = 0;
  double rms_before = 0, rms_after = 0;  // photometric RMS before / after [grey levels]
  double gain = 1, offset = 0;
  int with_depth = 0;       // tracks predicted with their depth
  int renewed = 0;          // reference patches renewed
  // Wall time per step [ms].
  double ms_pyramid = 0, ms_alignment = 0, ms_features = 0, ms_detection = 0;
};

class SemiDirectTracker {
 public:
  // `tracker` supplies max_tracks, detection and subpixel of the KLT tracker's options.
  // Throws InputError on bad options.
  SemiDirectTracker(std::shared_ptr<const CameraModel> camera, const PointTrackerOptions& tracker,
                    const SemiDirectOptions& options);

  // Tracks into `gray` (8-bit); the first frame (or one of another size) only detects.
  const std::vector<PointTrack>& Track(const cv::Mat& gray, const SemiDirectPrior& prior);

  const std::vector<PointTrack>& tracks() const { return tracks_; }
  const PointTrackerStats& last_stats() const { return stats_; }
  const SemiDirectStats& last_semi_direct() const { return semi_; }
  int RemoveTracks(const std::vector<int64_t>& ids);
  void Reset();

 private:
  struct Reference {
    std::array<ReferenceCrop, 3> crops;  // levels 0, 1, 2
    Eigen::Matrix2d A = Eigen::Matrix2d::Identity();  // d(x_cur)/d(x_ref)
    int age = 0;
  };
  bool MakeReference(const std::vector<cv::Mat>& pyramid, const cv::Point2f& pt, Reference* ref) const;
  void Replenish(const cv::Mat& gray, const std::vector<cv::Mat>& pyramid);

  std::shared_ptr<const CameraModel> camera_;
  PointTrackerOptions tracker_options_;
  SemiDirectOptions options_;
  int levels_ = 3;
  std::vector<PointTrack> tracks_;
  std::vector<Reference> references_;  // parallel to tracks_
  std::vector<cv::Mat> previous_pyramid_;
  PointTrackerStats stats_;
  SemiDirectStats semi_;
  int64_t frame_ = 0;
  int64_t next_id_ = 0;
};

}  // namespace inspectmap
