// The working map of the keyframe SLAM core: keyframes, landmarks, their observations and
// the covisibility graph (keyframes sharing landmarks, weighted by the count).
// Internal to lib/slam; converted to the exchange Map (map/map.h) at the end of a run.
// Containers are ordered by id (std::map, and util/id_map.h for the keyframes and
// landmarks) so every iteration order, and so every result, is deterministic.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "inertial/wheel_preintegration.h"
#include "map/map.h"
#include "util/bit_count.h"
#include "util/flat_map.h"
#include "util/id_map.h"
#include "util/time.h"

namespace inspectmap::slam {

// 256-bit ORB descriptor distance.
inline int Hamming(const uint8_t* a, const uint8_t* b) { return Hamming256(a, b); }

// Keypoint indices bucketed in 16 px cells for window queries (f(i) for each index
// in the cells the window touches; the caller checks the radius).
class KeypointCells {
 public:
  void Build(const std::vector<cv::KeyPoint>& kps, int width, int height) {
    cols_ = std::max(1, (width + kCell - 1) / kCell);
    rows_ = std::max(1, (height + kCell - 1) / kCell);
    cells_.assign(static_cast<size_t>(cols_ * rows_), {});
    for (size_t i = 0; i < kps.size(); ++i) {
      const int c = std::clamp(static_cast<int>(kps[i].pt.x) / kCell, 0, cols_ - 1);
      const int r = std::clamp(static_cast<int>(kps[i].pt.y) / kCell, 0, rows_ - 1);
      cells_[static_cast<size_t>(r * cols_ + c)].push_back(static_cast<int>(i));
    }
  }
  bool empty() const { return cells_.empty(); }
  template <typename F>
  void Query(double u, double v, double radius, F&& f) const {
    const int c0 = std::max(0, static_cast<int>(std::floor((u - radius) / kCell)));
    const int c1 = std::min(cols_ - 1, static_cast<int>(std::floor((u + radius) / kCell)));
    const int r0 = std::max(0, static_cast<int>(std::floor((v - radius) / kCell)));
    const int r1 = std::min(rows_ - 1, static_cast<int>(std::floor((v + radius) / kCell)));
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        for (int i : cells_[static_cast<size_t>(r * cols_ + c)]) f(i);
  }

 private:
  static constexpr int kCell = 16;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<int>> cells_;
};

struct Keyframe {
  int64_t id = 0;
  int64_t frame_index = 0;
  TimeNs t_ns = 0;
  SE3 T_wc;
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;              // CV_8U, 32 bytes a row
  std::vector<float> depth;         // per keypoint [m], 0 if none
  std::vector<float> u_right;       // per keypoint: stereo right-image u [px], -1 if none
  std::vector<int64_t> point_ids;   // per keypoint, -1 if none
  std::vector<Eigen::Vector2d> normalised;       // per keypoint: undistorted x/z, y/z
  std::vector<std::array<uint8_t, 3>> rgb;       // per keypoint colour
  KeypointCells grid_index;                      // built at the first fusion into it
  std::map<int64_t, int> covisible; // keyframe id -> shared landmarks
  std::string image_path, depth_path;
  // Dense depth alignment to an earlier keyframe (rgbd/dense_depth.h), kept as a
  // relative-pose constraint for the local BA; dense_reference < 0: none.
  int64_t dense_reference = -1;
  SE3 T_ref_kf;                                 // dense_reference_from_this
  Eigen::Matrix<double, 6, 6> dense_information = Eigen::Matrix<double, 6, 6>::Zero();
  // Visual-wheel systems: the wheel odometry from the previous keyframe in time
  // (wheel_previous < 0 or no `wheel`: none, e.g. a span without wheel samples), and
  // whether a BA found it slipping (its covariance is inflated from then on).
  int64_t wheel_previous = -1;
  std::optional<PreintegratedWheel> wheel;
  bool wheel_slip = false;
};

struct Landmark {
  int64_t id = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  std::array<uint8_t, 32> descriptor{};
  std::array<uint8_t, 3> rgb{};
  FlatMap<int64_t, int> observations;  // keyframe id -> keypoint index
  int64_t first_keyframe = 0;
  int64_t reference_keyframe = 0;  // keyframe that created it
  float reference_distance = 1.f;  // distance to the creating camera [m]
  int reference_octave = 0;
  int visible = 1;  // frames in whose view it was predicted
  int found = 1;    // frames where it was matched as an inlier
  double error_px = 0;
};

struct WorkingMap {
  IdMap<Keyframe> keyframes;  // (ids from next_keyframe_id)
  IdMap<Landmark> landmarks;  // (ids from next_landmark_id: dense, look-ups by index)
  int64_t next_keyframe_id = 0;
  int64_t next_landmark_id = 0;

  // Adds keyframe `kf_id`'s observation of landmark `lm_id` at keypoint `kp`.
  void AddObservation(int64_t lm_id, int64_t kf_id, int kp);
  // Removes one observation (and the landmark if none is left).
  void RemoveObservation(int64_t lm_id, int64_t kf_id);
  void RemoveLandmark(int64_t lm_id);
  // Merges landmark `old_id` into `keep_id`: its observations move over (where the
  // keyframe does not already observe `keep_id`), then `old_id` is removed.
  void ReplaceLandmark(int64_t old_id, int64_t keep_id);
  // Recomputes the covisibility weights of `kf_id` (and mirrors them).
  void UpdateCovisibility(int64_t kf_id);
  // The `n` keyframes sharing most landmarks with `kf_id` (ties: the newer first).
  std::vector<int64_t> BestCovisible(int64_t kf_id, int n) const;
  // Picks the descriptor with the least median distance to the others (ORB-SLAM).
  void UpdateDescriptor(int64_t lm_id);
};

// The exchange format's view of a keyframe: its keypoints (pixel, depth, octave, point
// link) and, when there is one per keypoint, their descriptors into `mk`.
void ExportKeypoints(const Keyframe& kf, MapKeyframe* mk);
// Landmark `id` as an exchange map point (its stored mean reprojection error).
MapPoint ExportLandmark(int64_t id, const Landmark& lm);

}  // namespace inspectmap::slam
