// The working map of the RGB-D system: keyframes, landmarks, their observations and
// the covisibility graph (keyframes sharing landmarks, weighted by the count).
// Internal to lib/rgbd; converted to the exchange Map (map/map.h) at the end of a run.
// Containers are id-ordered std::maps so every iteration order, and so every result,
// is deterministic.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstring>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "util/time.h"

namespace inspectmap::rgbd {

// 256-bit ORB descriptor distance.
inline int Hamming(const uint8_t* a, const uint8_t* b) {
  int d = 0;
  for (int i = 0; i < 32; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  return d;
}

struct Keyframe {
  int64_t id = 0;
  int64_t frame_index = 0;
  TimeNs t_ns = 0;
  SE3 T_wc;
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;              // CV_8U, 32 bytes a row
  std::vector<float> depth;         // per keypoint [m], 0 if none
  std::vector<int64_t> point_ids;   // per keypoint, -1 if none
  std::map<int64_t, int> covisible; // keyframe id -> shared landmarks
  std::string image_path, depth_path;
  // Dense depth alignment to an earlier keyframe (rgbd/dense_depth.h), kept as a
  // relative-pose constraint for the local BA; dense_reference < 0: none.
  int64_t dense_reference = -1;
  SE3 T_ref_kf;                                 // dense_reference_from_this
  Eigen::Matrix<double, 6, 6> dense_information = Eigen::Matrix<double, 6, 6>::Zero();
};

struct Landmark {
  int64_t id = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  std::array<uint8_t, 32> descriptor{};
  std::array<uint8_t, 3> rgb{};
  std::map<int64_t, int> observations;  // keyframe id -> keypoint index
  int64_t first_keyframe = 0;
  int64_t reference_keyframe = 0;  // keyframe that created it
  float reference_distance = 1.f;  // distance to the creating camera [m]
  int reference_octave = 0;
  int visible = 1;  // frames in whose view it was predicted
  int found = 1;    // frames where it was matched as an inlier
  double error_px = 0;
};

struct WorkingMap {
  std::map<int64_t, Keyframe> keyframes;
  std::map<int64_t, Landmark> landmarks;
  int64_t next_keyframe_id = 0;
  int64_t next_landmark_id = 0;

  // Adds keyframe `kf_id`'s observation of landmark `lm_id` at keypoint `kp`.
  void AddObservation(int64_t lm_id, int64_t kf_id, int kp);
  // Removes one observation (and the landmark if none is left).
  void RemoveObservation(int64_t lm_id, int64_t kf_id);
  void RemoveLandmark(int64_t lm_id);
  // Recomputes the covisibility weights of `kf_id` (and mirrors them).
  void UpdateCovisibility(int64_t kf_id);
  // The `n` keyframes sharing most landmarks with `kf_id` (ties: the newer first).
  std::vector<int64_t> BestCovisible(int64_t kf_id, int n) const;
  // Picks the descriptor with the least median distance to the others (ORB-SLAM).
  void UpdateDescriptor(int64_t lm_id);
};

}  // namespace inspectmap::rgbd
