// Localisation of a new run in a saved map (issue 19, docs/localise.md): every frame of
// the new run placed in the map's frame, the map held fixed.
//
// Per frame (ORB-SLAM's localisation mode, offline):
//  1. Homogenised ORB on the image (features/orb_extractor.h); with a depth image, the
//     depth at each keypoint (for the depth agreement check).
//  2. Tracking: with the previous frame localised, the pose is predicted (the odometry's
//     motion since then, else the previous pose) and the local map of the reference map
//     keyframe (it and its covisible keyframes) projected, matched in windows and the
//     pose refitted (loop/map_matcher.h PoseMatcher::Track).
//  3. Relocalisation, when tracking fails or the frame is not localised: the map
//     keyframes nearest in bag of words (place/vocabulary.h) and, in an odometry span,
//     the map keyframe nearest to the odometry's prediction, verified by descriptor
//     matches, PnP-RANSAC and the projection search (PoseMatcher::Verify / Track).
//  4. A frame not localised is posed by the odometry (the new run's own tracker or VIO,
//     run beforehand) from the last localised frame: status `odometry`; without odometry
//     or before any localisation it is `lost` and gets no pose.
//  5. Offline, an odometry span between two localised frames is re-attached at both
//     ends: its correction (the jump found when the map is seen again) is spread over the
//     span by time; spans before the first localisation take the first anchor.
//  6. Offline smoothing (metric odometry): one SE(3) pose graph over every posed frame,
//     the odometry's frame-to-frame motion as relative edges and each localisation as an
//     absolute prior (slam/loop_closure.h SolvePoseGraph), so a localisation that the
//     map's geometry leaves weak (few or far points) is held by its neighbours.
// For a monocular odometry (arbitrary scale) the anchor is a similarity whose scale is
// fitted on the recent localised frames (the map gives the scale).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "features/orb_extractor.h"
#include "features/stereo_matching.h"
#include "geometry/se3.h"
#include "io/dataset.h"
#include "io/trajectory.h"
#include "loop/map_matcher.h"
#include "sensors/camera.h"
#include "sensors/rectification.h"
#include "util/options.h"
#include "util/time.h"

namespace inspectmap {

struct LocaliseOptions {
  std::string vocabulary;  // vocab.bin; empty: trained from the map's keyframes
  place::VocabularyOptions vocabulary_training;
  int direct_index_levels_up = 2;  // descriptor matching shares a node this far above the words [-]
  OrbExtractorOptions orb;         // features of the new frames
  // Relocalisation: PnP-RANSAC and projection search (min_inliers: inliers to accept).
  LoopVerifyOptions verify;
  int covisibility_min = 15;       // shared points for map keyframes to be covisible [-]
  int max_candidates = 3;          // bag-of-words candidates verified per relocalisation [-]
  int track_min_inliers = 30;      // inliers for a frame tracked against the map [-]
  // In an odometry span, bag-of-words relocalisation is tried on every n-th frame (1:
  // all); the nearest map keyframe is tried on every frame [-].
  int relocalise_every = 3;
  // In an odometry span, the map keyframe nearest to the predicted pose is also tried
  // when within these [m, deg].
  double nearest_keyframe_m = 2.0, nearest_keyframe_deg = 45.0;
  // Spread each re-attachment's correction over the odometry span before it (offline).
  bool correct_spans = true;
  // Odometry scale against the map: "auto" (fitted for monocular odometry), "fixed" (1).
  std::string odometry_scale = "auto";
  int scale_window = 30;           // localised frames the scale is fitted on [-]
  bool use_depth = true;           // RGB-D runs: measured depths check the poses
  // Stereo runs in a stereo map: both images rectified and row-matched, the depths checking
  // the poses as an RGB-D run's. Off: on the vicon replay it localised fewer frames (51.6
  // against 56.4 %) at the same error (0.0202 against 0.0197 m) for twice the ORB time.
  bool stereo_depth = false;
  // Odometry gate (metric odometry): a localisation further from the odometry's
  // prediction than gate_m + gate_drift x the path since the last localisation [m], or
  // gate_deg + 100 gate_drift x that path [deg], is refused; after gate_patience refusals
  // in a row the next one is taken (the anchor was wrong). gate_m = 0: no gate.
  double gate_m = 0.05, gate_deg = 1.5, gate_drift = 0.02;
  int gate_patience = 15;
  // Offline smoothing of metric odometry runs: "graph" (step 6) or "none".
  std::string smoothing = "graph";
  // Standard deviations of the graph's edges, rotation [rad] and translation [m] alike:
  // the odometry between consecutive frames, and one localisation in the map.
  double odometry_sigma = 0.003, localisation_sigma = 0.03;
  int smoothing_iterations = 20;   // [-]
  // Localisation priors the smoothed trajectory puts further than this many
  // localisation_sigma away are dropped as outliers (up to 3 rounds) [-].
  double outlier_sigmas = 3.0;
  void Visit(OptionVisitor& v) {
    v.Field("vocabulary", &vocabulary, "vocabulary file (inspectmap vocab train); empty: trained from the map");
    v.Section("vocabulary_training", &vocabulary_training);
    v.Field("direct_index_levels_up", &direct_index_levels_up, "matching shares a vocabulary node this far above the words");
    v.Section("orb", &orb);
    v.Section("verify", &verify);
    v.Field("covisibility_min", &covisibility_min, "shared points for map keyframes to be covisible");
    v.Field("max_candidates", &max_candidates, "bag-of-words candidates verified per relocalisation");
    v.Field("track_min_inliers", &track_min_inliers, "inliers for a frame tracked against the map");
    v.Field("relocalise_every", &relocalise_every,
            "in an odometry span, try bag-of-words relocalisation every n-th frame (the nearest keyframe: every frame)");
    v.Field("nearest_keyframe_m", &nearest_keyframe_m, "odometry span: also try the map keyframe this near the prediction [m]");
    v.Field("nearest_keyframe_deg", &nearest_keyframe_deg, "... and within this viewing angle [deg]");
    v.Field("correct_spans", &correct_spans, "spread each re-attachment's correction over its odometry span");
    v.Field("odometry_scale", &odometry_scale, "auto (fitted for monocular odometry) or fixed (1)");
    v.Field("scale_window", &scale_window, "localised frames the odometry scale is fitted on");
    v.Field("use_depth", &use_depth, "RGB-D runs: measured depths check the poses");
    v.Field("stereo_depth", &stereo_depth,
            "stereo runs in a stereo map: rectify and row-match both images, their depths checking the poses");
    v.Field("gate_m", &gate_m, "odometry gate: largest jump from the odometry's prediction [m] (0: no gate)");
    v.Field("gate_deg", &gate_deg, "odometry gate: largest rotation from the prediction [deg]");
    v.Field("gate_drift", &gate_drift, "odometry gate: allowance per metre travelled since the last localisation [m/m]");
    v.Field("gate_patience", &gate_patience, "odometry gate: refusals in a row before the next localisation is taken");
    v.Field("smoothing", &smoothing, "graph (odometry edges + localisation priors, metric odometry) or none");
    v.Field("odometry_sigma", &odometry_sigma, "graph: odometry edge between consecutive frames [rad, m]");
    v.Field("localisation_sigma", &localisation_sigma, "graph: one localisation's prior [rad, m]");
    v.Field("smoothing_iterations", &smoothing_iterations, "graph: solver iterations");
    v.Field("outlier_sigmas", &outlier_sigmas, "graph: priors beyond this many localisation_sigma are dropped");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

enum class LocaliseStatus { kLocalised, kOdometry, kLost };
std::string ToString(LocaliseStatus s);  // localised | odometry | lost

// One frame of the new run to localise.
struct LocaliseFrame {
  int64_t index = 0;
  TimeNs t_ns = 0;
  std::filesystem::path image;
  std::filesystem::path depth;  // empty: none
  bool present = true;
  std::filesystem::path right;  // stereo: the right image (empty: none)
};

// The frames of `dataset` to localise: RGB-D pairs (with_depth, within max_gap_s), stereo
// pairs of cameras 0 and 1 (stereo_max_gap_s >= 0: within it), or camera 0's images.
// Throws InputError if there are none.
std::vector<LocaliseFrame> ListLocaliseFrames(const Dataset& dataset, bool with_depth, double max_gap_s,
                                              double stereo_max_gap_s = -1);

struct LocalisedFrame {
  int64_t index = 0;
  TimeNs t_ns = 0;
  LocaliseStatus status = LocaliseStatus::kLost;
  std::string how;        // localised: "tracked" | "relocalised" | "nearest"; odometry: "forward" | "backward" | "corrected" | "smoothed"
  SE3 T_map_body;         // valid unless lost
  int features = 0, matches = 0, inliers = 0;
  int candidates = 0;     // relocalisation candidates verified
  int64_t map_keyframe = -1;  // reference map keyframe (localised frames)
  double ms_read = 0;      // image (and depth) reading and decoding
  double ms_features = 0, ms_localise = 0;
  std::string note;
};

// An odometry span: consecutive frames posed by the odometry between localised ones.
struct OdometrySpan {
  int64_t first_index = 0, last_index = 0;
  TimeNs first_t_ns = 0, last_t_ns = 0;
  bool reattached = false;         // a localised frame follows
  double correction_m = 0, correction_deg = 0;  // jump at the re-attachment
};

struct LocaliseStats {
  int64_t frames = 0, localised = 0, odometry = 0, lost = 0;
  int64_t tracked = 0, relocalised = 0, unreadable = 0;
  double localised_ratio = 0;
  double first_localised_s = -1;   // since the first frame [s]; -1: never
  double ms_read_mean = 0, ms_features_mean = 0, ms_localise_mean = 0;
  double ms_load = 0;              // map loading, vocabulary and bags of words
  double ms_smoothing = 0;         // the final smoothing over odometry and localisations
  double odometry_scale = 1.0;     // last fitted scale (monocular odometry)
  int smoothing_outliers = 0;      // localisation priors the smoothing dropped
  int64_t gated = 0;               // localisations the odometry gate refused
  std::string vocabulary;
  int vocabulary_words = 0;
};

struct LocaliseResult {
  std::vector<LocalisedFrame> frames;
  std::vector<OdometrySpan> spans;
  LocaliseStats stats;
  std::vector<std::string> log;
};

// What the new run gives besides its frames.
struct LocaliseInput {
  const CameraModel* camera = nullptr;  // the new run's camera 0 (its images' model)
  SE3 body_from_camera;                 // of that camera
  // Stereo new runs (frames with a right image): both images rectified, ORB on each and
  // row matching (features/stereo_matching.h) give the left keypoints measured depths up
  // to stereo_max_depth_m [m]; `camera` is then the rectified camera and
  // body_from_camera the rectified left camera's.
  const StereoRectification* stereo = nullptr;
  StereoMatchOptions stereo_match;
  double stereo_max_depth_m = 0;
  double depth_scale = 5000;            // depth PNG units per metre
  // The new run's odometry (world_from_body in its own frame; nullptr: none) and
  // whether its scale is arbitrary (monocular).
  const Trajectory* odometry = nullptr;
  bool odometry_monocular = false;
  // The map is monocular (arbitrary units): measured depths are not compared with it and
  // a metric odometry's scale is fitted to it.
  bool map_monocular = false;
};

// Localises `frames` in `map` (LoadMapForMatching + BuildPlaces done by the caller, or
// by this function when map->bows is empty). Frames whose image cannot be read are lost
// (counted as unreadable). Throws InputError for bad options.
LocaliseResult Localise(LoadedMap* map, const std::vector<LocaliseFrame>& frames, const LocaliseInput& input,
                        const LocaliseOptions& options,
                        const std::function<void(int64_t done, int64_t total)>& progress = {});

// Map frame poses of the localised and odometry frames (world_from_body), e.g. for
// WriteTrajectory.
Trajectory LocalisedTrajectory(const LocaliseResult& result);

// The new keyframes of the areas the map lacks, kept apart from the map: the keyframes of
// the new run's own (metric) odometry map that fall in odometry spans, moved into the map's
// frame with their frame's final pose (T_map_body(t) T_odo_body(t)^-1), with the points
// they observe (each moved with its first such keyframe). Empty when no keyframe falls in
// a span, or for a monocular odometry (its scale is not the map's).
Map ExtensionMap(const LocaliseResult& result, const Map& odometry_map, const Trajectory& odometry, bool monocular);

// Warnings for a map made with another camera than the new run's (model, size or
// intrinsics differing by more than 1 %), naming both; empty when they agree. A map of
// rectified images (`map_rectified`: the stereo systems) is compared by image size only
// (its pinhole camera is the rectified one of the same rig).
std::vector<std::string> CompareCameras(const MapCamera& map_camera, const CameraModel& run_camera,
                                        bool map_rectified = false);

}  // namespace inspectmap
