// A saved map made ready for matching images against it, shared by loop closure
// (loop/refine.h, issue 18) and localisation in saved maps (localise/localise.h, issue 19):
//  - the map as the keyframe core's working map (slam/working_map.h) with an ORB
//    descriptor for every keyframe keypoint (the map's own, or ORB extracted from the
//    keyframe image for maps without them, e.g. the VIO's FAST tracks);
//  - the bag of words and direct index of every keyframe (place/vocabulary.h);
//  - PoseMatcher: the geometric step that places a query image in the map, either from a
//    place-recognition candidate (descriptor matches within shared vocabulary nodes,
//    PnP-RANSAC, then the candidate's local map projected and the pose refitted) or from
//    a predicted pose (the local map projected directly: tracking).
//
// A query is an image's keypoints in a slam::Keyframe (keypoints, descriptors, the
// normalised coordinates of its own camera, measured depths if any, point_ids if it is
// a keyframe of the map itself) with the camera that took it, which need not be the
// map's: a later run of another rig matches the map's 3-D points with its own model.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "map/map.h"
#include "place/vocabulary.h"
#include "sensors/camera.h"
#include "slam/working_map.h"
#include "util/options.h"

namespace inspectmap {

// Geometric verification of a query against a map keyframe (loop closure and
// relocalisation), and the projection search of tracking.
struct LoopVerifyOptions {
  int min_matches = 20;           // descriptor matches to try PnP [-]
  int max_hamming = 50;           // descriptor distance of a match, at most [bits]
  double ratio = 0.8;             // best / second-best distance, at most [-]
  double ransac_px = 4.0;         // PnP-RANSAC inlier threshold [px]
  int ransac_iterations = 300;    // [-]
  double search_radius_px = 8.0;  // window of the projection search (x 1.2^octave) [px]
  int local_map_keyframes = 10;   // the candidate's covisible keyframes projected [-]
  int min_inliers = 40;           // inliers of the refined pose to accept [-]
  double depth_tolerance = 0.1;   // measured vs predicted depth, relative [-]
  double min_depth_agreement = 0.6;  // share of inliers with depth that must agree [-]
  double max_tilt_deg = 5.0;      // gravity-aligned maps: tilt vs the odometry [deg]
  // Map points seen by fewer keyframes are not matched (poorly triangulated) [-].
  int min_point_observations = 1;
  void Visit(OptionVisitor& v) {
    v.Field("min_matches", &min_matches, "descriptor matches to try PnP");
    v.Field("max_hamming", &max_hamming, "descriptor distance of a match, at most [bits]");
    v.Field("ratio", &ratio, "best / second-best descriptor distance, at most");
    v.Field("ransac_px", &ransac_px, "PnP-RANSAC inlier threshold [px]");
    v.Field("ransac_iterations", &ransac_iterations, "PnP-RANSAC iterations");
    v.Field("search_radius_px", &search_radius_px, "projection search window at octave 0 [px]");
    v.Field("local_map_keyframes", &local_map_keyframes, "covisible keyframes of the candidate projected");
    v.Field("min_inliers", &min_inliers, "inliers of the refined pose to accept a loop");
    v.Field("depth_tolerance", &depth_tolerance, "measured vs predicted depth of an inlier, relative");
    v.Field("min_depth_agreement", &min_depth_agreement, "share of inliers with a depth that must agree");
    v.Field("max_tilt_deg", &max_tilt_deg, "gravity-aligned maps: largest tilt change of the loop pose [deg]");
    v.Field("min_point_observations", &min_point_observations, "map points seen by fewer keyframes are not matched");
  }
  // Throws InputError naming the first bad option (prefixed with `prefix`).
  void Check(const std::string& prefix = "verify.") const;
};

// The map as the core's working map, with descriptors and bags of words.
struct LoadedMap {
  slam::WorkingMap wm;
  std::unique_ptr<CameraModel> camera;    // the map's (first) camera
  std::vector<int64_t> order;             // keyframe ids in time order
  std::map<int64_t, int> bow_keypoints;   // per keyframe: the first n keypoints give its BoW
  bool extracted = false;                 // some keyframes' ORB extracted from their images
  // Filled by BuildPlaces.
  place::Vocabulary vocabulary;
  std::string vocabulary_source;          // the file, or "trained from the run"
  std::vector<place::BowVector> bows;     // per keyframe, in `order`
  std::vector<place::FeatureVector> features;  // direct index, in `order`
  std::map<int64_t, int> index_of;        // keyframe id -> position in `order`
  double ms_vocabulary = 0, ms_bow = 0;

  const place::FeatureVector& FeaturesOf(int64_t kf) const { return features[static_cast<size_t>(index_of.at(kf))]; }
  const place::BowVector& BowOf(int64_t kf) const { return bows[static_cast<size_t>(index_of.at(kf))]; }
  // The descriptors that make keyframe `kf`'s bag of words.
  std::vector<place::Descriptor> BowDescriptors(int64_t kf) const;
};

// Loads `map` (one camera). Keyframes without descriptors get ORB from their images,
// which resolve as the exports' paths do (export/map_cloud.h ResolveMapPath: the map's
// image_root and dataset, then `image_roots`): detections for the bag of words, and each
// map observation described at its own keypoint (OrbExtractor::Describe). Throws
// InputError for a map without keyframes or with several cameras, or images that
// cannot be read when needed. Events go to `log`.
LoadedMap LoadMapForMatching(const Map& map, const std::vector<std::filesystem::path>& image_roots,
                             std::vector<std::string>* log);

// The vocabulary (read from `vocabulary_file`, else trained on the map's keyframes with
// `training`) and every keyframe's bag of words with its direct index `levels_up` above
// the words. Throws InputError for a bad vocabulary file.
void BuildPlaces(LoadedMap* map, const std::string& vocabulary_file, const place::VocabularyOptions& training,
                 int levels_up);

// Covisible keyframes with >= min_shared points, the most sharing first, at most n.
std::vector<int64_t> CovisibleKeyframes(const slam::WorkingMap& wm, int64_t id, int min_shared, int n);

// A query keypoint matched to a map point.
struct PointMatch {
  int query_kp = 0;
  int64_t point = -1;
};

struct PoseMatch {
  bool accepted = false;
  std::string reason;       // why not, when not accepted
  int matches = 0;          // descriptor matches (Verify) or projection matches (Track)
  int inliers = 0;
  SE3 T_wc;                 // the query camera in the map's world
  // The query's scale against the map: median ratio of each inlier's depth from T_wc to
  // the depth of the query keypoint's own point from q.T_wc (map keyframes only; 1 else).
  double scale = 1.0;
  std::vector<PointMatch> inlier_matches;
};

class PoseMatcher {
 public:
  // `map` must outlive the matcher. Local maps take covisible keyframes sharing at least
  // `covisibility_min` points.
  PoseMatcher(const LoadedMap& map, const LoopVerifyOptions& options, int covisibility_min);

  // Places query `q` (taken with `camera`; `fq` its direct index in the map's vocabulary)
  // from candidate keyframe `c_id`. With `gravity_aligned`, the pose's tilt must agree with
  // q.T_wc's within max_tilt_deg. The RANSAC seed comes from q.id and c_id.
  PoseMatch Verify(const slam::Keyframe& q, const CameraModel& camera, const place::FeatureVector& fq, int64_t c_id,
                   bool gravity_aligned = false) const;
  // Tracks query `q` from a predicted pose: the local map of keyframe `c_id` (it and its
  // covisible keyframes) projected with T_wc_guess, matched in windows, the pose refitted
  // twice; accepted with >= min_inliers.
  PoseMatch Track(const slam::Keyframe& q, const CameraModel& camera, int64_t c_id, const SE3& T_wc_guess,
                  int min_inliers) const;
  // The map keyframe observing most of `matches`' points (-1 if none).
  int64_t BestKeyframe(const std::vector<PointMatch>& matches) const;

 private:
  struct QueryCells;
  std::vector<int64_t> LocalPoints(int64_t c_id) const;
  PoseMatch Refine(const slam::Keyframe& q, const CameraModel& camera, const std::vector<int64_t>& points, SE3 T_cw,
                   int min_inliers, PoseMatch out) const;
  std::vector<PointMatch> ProjectionSearch(const slam::Keyframe& q, const CameraModel& camera, const QueryCells& index,
                                           const std::vector<int64_t>& points, const SE3& T_cw) const;
  SE3 RefitPose(const slam::Keyframe& q, const CameraModel& camera, const std::vector<PointMatch>& m,
                const SE3& T_cw) const;
  std::vector<PointMatch> Inliers(const slam::Keyframe& q, const CameraModel& camera, const std::vector<PointMatch>& m,
                                  const SE3& T_cw) const;

  const LoadedMap& map_;
  LoopVerifyOptions v_;
  int covisibility_min_;
};

// Mean reprojection error of every observation of `w` [px] (behind-camera ones skipped).
double MeanReprojectionError(const LoadedMap& w);

// `w` back in the exchange format: `original`'s keyframes (those `w` was loaded from)
// with w's poses, keypoints (replaced where ORB was extracted), descriptors and links,
// and w's points with their mean reprojection errors; cameras, metadata, paths and
// constraints from `original`. Keypoints whose point is gone are unlinked.
Map ToExchangeMap(const LoadedMap& w, const Map& original);

// Fills a query's normalised coordinates (undistorted x/z, y/z) from its keypoints with
// `camera`'s model, and empty depths / point links where absent.
void PrepareQuery(const CameraModel& camera, slam::Keyframe* q);

}  // namespace inspectmap
