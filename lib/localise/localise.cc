// Localisation of a new run in a saved map (see localise.h).
#include "localise/localise.h"
#include "util/stopwatch.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <set>
#include <opencv2/core.hpp>

#include "geometry/align.h"
#include "geometry/interpolation.h"
#include "geometry/sim3.h"
#include "io/image_io.h"
#include "slam/loop_closure.h"
#include "slam/slam_run.h"
#include "util/error.h"
#include "util/prefetch.h"

namespace inspectmap {

void LocaliseOptions::Check() const {
  vocabulary_training.Check();
  orb.Check();
  verify.Check("verify.");
  CheckOption(direct_index_levels_up >= 0 && direct_index_levels_up <= 8, "direct_index_levels_up", "must be in 0..8");
  CheckOption(covisibility_min >= 1, "covisibility_min", "must be >= 1");
  CheckOption(max_candidates >= 1, "max_candidates", "must be >= 1");
  CheckOption(track_min_inliers >= 6, "track_min_inliers", "must be >= 6");
  CheckOption(relocalise_every >= 1, "relocalise_every", "must be >= 1");

  CheckOption(nearest_keyframe_m >= 0, "nearest_keyframe_m", "must be >= 0");
  CheckOption(nearest_keyframe_deg >= 0 && nearest_keyframe_deg <= 180, "nearest_keyframe_deg", "must be in [0, 180]");
  CheckOption(odometry_scale == "auto" || odometry_scale == "fixed", "odometry_scale", "must be auto or fixed");
  CheckOption(scale_window >= 3, "scale_window", "must be >= 3");
  CheckOption(smoothing == "graph" || smoothing == "none", "smoothing", "must be graph or none");
  CheckOption(odometry_sigma > 0 && localisation_sigma > 0, "odometry_sigma", "and localisation_sigma must be > 0");
  CheckOption(smoothing_iterations >= 1, "smoothing_iterations", "must be >= 1");
  CheckOption(outlier_sigmas > 0, "outlier_sigmas", "must be > 0");
  CheckOption(gate_m >= 0 && gate_deg > 0 && gate_drift >= 0, "gate_m", "gate_m, gate_drift must be >= 0, gate_deg > 0");
  CheckOption(gate_patience >= 0, "gate_patience", "must be >= 0");
}

std::string ToString(LocaliseStatus s) {
  switch (s) {
    case LocaliseStatus::kLocalised: return "localised";
    case LocaliseStatus::kOdometry: return "odometry";
    case LocaliseStatus::kLost: return "lost";
  }
  return "lost";
}

std::vector<LocaliseFrame> ListLocaliseFrames(const Dataset& dataset, bool with_depth, double max_gap_s,
                                              double stereo_max_gap_s) {
  if (dataset.cameras().empty()) throw InputError(dataset.root().string(), 0, "data set has no camera stream");
  const ImageStream& colour = dataset.cameras().front();
  std::vector<LocaliseFrame> out;
  if (stereo_max_gap_s >= 0 && dataset.cameras().size() >= 2) {
    const ImageStream& right = dataset.cameras()[1];
    for (const auto& [l, r] : PairStereo(colour, right, SecondsToNs(stereo_max_gap_s))) {
      const ImageRecord& c = colour.records[l];
      const ImageRecord& rr = right.records[r];
      out.push_back({static_cast<int64_t>(out.size()), c.t_ns, c.path, {}, c.present && rr.present, rr.path});
    }
  } else if (with_depth && dataset.depth()) {
    for (const RgbdPair& p : dataset.AssociateRgbd(max_gap_s)) {
      const ImageRecord& c = colour.records[p.color_index];
      const ImageRecord& d = dataset.depth()->records[p.depth_index];
      out.push_back({static_cast<int64_t>(out.size()), c.t_ns, c.path, d.path, c.present && d.present, {}});
    }
  } else {
    for (const ImageRecord& c : colour.records)
      out.push_back({static_cast<int64_t>(out.size()), c.t_ns, c.path, {}, c.present, {}});
  }
  if (out.empty())
    throw InputError(colour.index.string(), 0, with_depth ? "no colour/depth pairs to localise" : "no images to localise");
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;
// map_from_odometry as a similarity: T_map_cam = A o T_odo_cam.
struct Anchor {
  double scale = 1.0;
  SE3 T;  // rotation and translation
  SE3 Apply(const SE3& T_oc) const {
    return SE3(T.rotation() * T_oc.rotation(), T.translation() + scale * (T.rotation() * T_oc.translation()));
  }
  static Anchor Between(const SE3& T_mc, const SE3& T_oc, double scale) {
    Anchor a;
    a.scale = scale;
    const SO3 R = T_mc.rotation() * T_oc.rotation().inverse();
    a.T = SE3(R, T_mc.translation() - scale * (R * T_oc.translation()));
    return a;
  }
};

// Between two anchors along the map-frame geodesic of the correction b a^-1 (so the
// result does not depend on where the odometry's origin lies).
Anchor InterpolateAnchor(const Anchor& a, const Anchor& b, double alpha) {
  Anchor out;
  out.scale = (1 - alpha) * a.scale + alpha * b.scale;
  out.T = SE3::Exp(alpha * (b.T * a.T.inverse()).Log()) * a.T;
  return out;
}

double AngleDeg(const SO3& R) { return R.Log().norm() * 180.0 / M_PI; }

// The Umeyama scale of `dst` against `src` (odometry units -> map units), when the
// odometry moved across the points at all; nullopt otherwise.
std::optional<double> FitScale(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : src) mean += p;
  mean /= static_cast<double>(src.size());
  double spread = 0;
  for (const auto& p : src) spread = std::max(spread, (p - mean).norm());
  if (spread <= 1e-6) return std::nullopt;
  try {
    const double s = AlignUmeyama(src, dst, true).scale();
    if (std::isfinite(s) && s > 0) return s;
  } catch (const InputError&) {
  }
  return std::nullopt;
}

// Step 6 (localise.h): one SE(3) pose graph per stretch of consecutive odometry poses
// that holds a localised frame, odometry edges and localisation priors, rounds dropping
// the outlier priors (their frames become odometry, how "smoothed"); rewrites the poses
// of out->frames. T_oc: the odometry's camera poses, T_mc: the localised ones.
void SmoothWithOdometry(const std::vector<std::optional<SE3>>& T_oc, const std::vector<std::optional<SE3>>& T_mc,
                        const SE3& T_bc, bool fit_scale, const LocaliseOptions& o, LocaliseResult* out) {
  const size_t n = T_oc.size();
  const SE3 T_cb = T_bc.inverse();
  // The odometry's motion in the map's units: the scale of all localised frames.
  double metric = 1.0;
  if (fit_scale) {
    std::vector<Eigen::Vector3d> src, dst;
    for (size_t k = 0; k < n; ++k)
      if (T_mc[k] && T_oc[k]) src.push_back(T_oc[k]->translation()), dst.push_back(T_mc[k]->translation());
    metric = src.size() >= 5 ? FitScale(src, dst).value_or(0.0) : 0.0;
  }
  if (metric <= 0) return;
  const auto t_graph = Clock::now();
  std::vector<slam::PoseGraphEdge> edges;
  std::map<int64_t, SE3> poses;
  constexpr int64_t kOrigin = -1;
  poses[kOrigin] = SE3();
  const double w_odo = 1.0 / (o.odometry_sigma * o.odometry_sigma);
  const double w_loc = 1.0 / (o.localisation_sigma * o.localisation_sigma);
  std::vector<LocalisedFrame>& frames = out->frames;
  int priors = 0;
  for (size_t first = 0; first < n;) {
    size_t last = first;
    while (last + 1 < n && T_oc[last] && T_oc[last + 1] && frames[last].status != LocaliseStatus::kLost &&
           frames[last + 1].status != LocaliseStatus::kLost)
      ++last;
    bool anchored = false;
    for (size_t k = first; k <= last; ++k) anchored |= frames[k].status == LocaliseStatus::kLocalised;
    if (anchored && last > first) {
      for (size_t k = first; k <= last; ++k) {
        poses[static_cast<int64_t>(k)] = frames[k].T_map_body * T_bc;
        if (k > first) {
          const SE3 rel = T_oc[k - 1]->inverse() * *T_oc[k];
          edges.push_back({static_cast<int64_t>(k - 1), static_cast<int64_t>(k),
                           SE3(rel.rotation(), metric * rel.translation()), w_odo});
        }
        if (frames[k].status == LocaliseStatus::kLocalised) {
          edges.push_back({kOrigin, static_cast<int64_t>(k), *T_mc[k], w_loc});
          ++priors;
        }
      }
    }
    first = last + 1;
  }
  if (priors == 0) return;
  // Rounds of solving and dropping the priors the solution puts beyond outlier_sigmas (a
  // localisation on a wrong solution), the odometry holding the rest.
  const std::map<int64_t, SE3> initial = poses;
  std::vector<int64_t> dropped_frames;
  for (int round = 0; round < 4; ++round) {
    poses = initial;
    slam::SolvePoseGraph(edges, kOrigin, o.smoothing_iterations, &poses);
    if (round == 3) break;  // the last solve follows the last removal
    std::vector<slam::PoseGraphEdge> kept;
    std::vector<int64_t> removed;
    for (const slam::PoseGraphEdge& e : edges) {
      if (e.a == kOrigin) {
        const SE3 d = e.a_from_b.inverse() * poses.at(e.b);
        const double r = std::sqrt(d.translation().squaredNorm() + d.rotation().Log().squaredNorm());
        if (r > o.outlier_sigmas * o.localisation_sigma) {
          removed.push_back(e.b);
          continue;
        }
      }
      kept.push_back(e);
    }
    if (removed.empty()) break;
    if (static_cast<int>(removed.size()) >= priors) {  // nothing would anchor it: keep as it was
      poses = initial;
      break;
    }
    dropped_frames.insert(dropped_frames.end(), removed.begin(), removed.end());
    edges = std::move(kept);
    priors -= static_cast<int>(removed.size());
  }
  // A localisation dropped as an outlier is not one: its frame is posed by the odometry
  // through the graph.
  for (int64_t k : dropped_frames) {
    LocalisedFrame& f = frames[static_cast<size_t>(k)];
    f.status = LocaliseStatus::kOdometry;
    f.how = "smoothed";
    f.note = "localisation dropped by the smoothing as an outlier";
    f.map_keyframe = -1;
  }
  double moved = 0;
  int count = 0;
  for (const auto& [k, T] : poses) {
    if (k == kOrigin) continue;
    LocalisedFrame& f = frames[static_cast<size_t>(k)];
    const SE3 before = f.T_map_body;
    f.T_map_body = T * T_cb;
    moved += (f.T_map_body.translation() - before.translation()).norm();
    ++count;
  }
  out->stats.smoothing_outliers = static_cast<int>(dropped_frames.size());
  out->stats.ms_smoothing = MsSince(t_graph);
  // No times in the log: it is compared byte for byte between runs (docs/reliability.md).
  out->log.push_back(fmt::format("smoothing: {} frames, {} localisation priors ({} dropped as outliers), mean move "
                                 "{:.4f} m",
                                 count, priors, dropped_frames.size(), count ? moved / count : 0.0));
}

}  // namespace

LocaliseResult Localise(LoadedMap* map, const std::vector<LocaliseFrame>& frames, const LocaliseInput& input,
                        const LocaliseOptions& o, const std::function<void(int64_t, int64_t)>& progress) {
  o.Check();
  IM_CHECK(input.camera != nullptr);
  LocaliseResult out;
  LocaliseStats& st = out.stats;
  const auto t_load = Clock::now();
  if (map->bows.empty()) BuildPlaces(map, o.vocabulary, o.vocabulary_training, o.direct_index_levels_up);
  place::Database db;
  for (const place::BowVector& b : map->bows) db.Add(b);
  st.ms_load = MsSince(t_load);
  st.vocabulary = map->vocabulary_source;
  st.vocabulary_words = map->vocabulary.words();
  const PoseMatcher matcher(*map, o.verify, o.covisibility_min);
  OrbExtractor orb(o.orb);
  const CameraModel& cam = *input.camera;
  const SE3 T_bc = input.body_from_camera, T_cb = T_bc.inverse();
  // The odometry's units against the map's: fitted when either is monocular.
  const bool fit_scale = (input.odometry_monocular || input.map_monocular) && o.odometry_scale == "auto";

  // The odometry's camera poses at the frames' stamps (exact stamps: the same data set).
  std::map<TimeNs, SE3> odometry;
  if (input.odometry)
    for (const TrajectoryPose& p : input.odometry->poses) odometry[p.t_ns] = p.world_from_body * T_bc;
  auto odometry_at = [&](TimeNs t) -> std::optional<SE3> {
    const auto it = odometry.find(t);
    if (it == odometry.end()) return std::nullopt;
    return it->second;
  };

  const size_t n = frames.size();
  std::vector<std::optional<SE3>> T_oc(n), T_mc(n);
  std::vector<std::optional<Anchor>> anchors(n);  // localised frames with odometry
  std::optional<Anchor> anchor;
  std::deque<std::pair<Eigen::Vector3d, Eigen::Vector3d>> scale_pairs;  // (odometry, map) positions
  double scale = 1.0;
  bool last_localised = false;
  int64_t ref_kf = -1;
  int since_attempt = 0;
  // The odometry gate: path travelled since the anchor [m] and frames refused in a row.
  double path_since_anchor = 0;
  int gate_refusals = 0;
  const bool gate = o.gate_m > 0 && input.odometry != nullptr;
  // Each frame's images are read and described (ORB) on a second thread ahead of the
  // loop (util/prefetch.h); nothing there depends on the loop's state, so the result is
  // the same with any prefetch depth.
  struct Loaded {
    cv::Mat image, depth, right;
    FeatureSet features;
    std::vector<float> stereo_depth;  // per keypoint [m], 0 if none (stereo frames)
    double ms_read = 0, ms_features = 0;
  };
  auto load = [&](int64_t k) {
    const LocaliseFrame& fr = frames[static_cast<size_t>(k)];
    Loaded l;
    auto t0 = Clock::now();
    if (!fr.present) throw InputError(fr.image.string(), 0, "listed image is missing");
    l.image = LoadImage(fr.image, ImageLoadMode::kGray);
    if (l.image.cols != cam.width() || l.image.rows != cam.height())
      throw InputError(fr.image.string(), 0,
                       fmt::format("image is {}x{}, the camera {}x{}", l.image.cols, l.image.rows, cam.width(),
                                   cam.height()));
    if (!fr.depth.empty() && o.use_depth) l.depth = LoadDepthMetres(fr.depth, input.depth_scale);
    const bool stereo = input.stereo && !fr.right.empty();
    if (stereo) {
      l.right = LoadImage(fr.right, ImageLoadMode::kGray);
      if (l.right.size() != l.image.size())
        throw InputError(fr.right.string(), 0,
                         fmt::format("right image is {}x{}, the left {}x{}", l.right.cols, l.right.rows, l.image.cols,
                                     l.image.rows));
      l.image = input.stereo->RectifyLeft(l.image);
      l.right = input.stereo->RectifyRight(l.right);
    }
    l.ms_read = MsSince(t0);
    t0 = Clock::now();
    l.features = orb.Extract(l.image);
    if (stereo) {
      const FeatureSet right = orb.Extract(l.right);
      const StereoMatches m = MatchStereo(l.features.keypoints, l.features.descriptors, right.keypoints,
                                          right.descriptors, l.image, l.right, input.stereo_match);
      const double fb = cam.fx() * input.stereo->baseline_m;
      l.stereo_depth.assign(l.features.keypoints.size(), 0.f);
      for (size_t i = 0; i < l.stereo_depth.size(); ++i)
        if (m.disparity[i] > 0) {  // -1: no match
          const double z = fb / m.disparity[i];
          if (z <= input.stereo_max_depth_m) l.stereo_depth[i] = static_cast<float>(z);
        }
    }
    l.ms_features = MsSince(t0);
    return l;
  };
  OrderedPrefetch<Loaded> inputs(static_cast<int64_t>(n), PrefetchDepth().load(), load);
  out.frames.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const LocaliseFrame& fr = frames[k];
    LocalisedFrame& f = out.frames[k];
    f.index = fr.index;
    f.t_ns = fr.t_ns;
    T_oc[k] = odometry_at(fr.t_ns);
    if (k > 0 && T_oc[k] && T_oc[k - 1])
      path_since_anchor += scale * (T_oc[k]->translation() - T_oc[k - 1]->translation()).norm();  // map units
    Loaded loaded;
    try {
      loaded = inputs.Next();
    } catch (const InputError& e) {
      ++st.unreadable;
      f.note = std::string("unreadable: ") + e.what();
      out.log.push_back(fmt::format("frame {} ({:.3f} s) skipped: {}", fr.index, NsToSeconds(fr.t_ns), e.what()));
      last_localised = false;
      if (progress) progress(static_cast<int64_t>(k + 1), static_cast<int64_t>(n));
      continue;
    }
    const cv::Mat& image = loaded.image;
    const cv::Mat& depth = loaded.depth;
    const FeatureSet& fs = loaded.features;
    f.ms_read = loaded.ms_read;
    auto t0 = Clock::now();
    slam::Keyframe q;
    q.id = fr.index;
    q.t_ns = fr.t_ns;
    q.keypoints = fs.keypoints;
    q.descriptors = fs.descriptors;
    q.depth.assign(q.keypoints.size(), 0.f);
    if (!depth.empty() && depth.size() == image.size() && !input.map_monocular)
      for (size_t i = 0; i < q.keypoints.size(); ++i) {
        const int u = static_cast<int>(std::lround(q.keypoints[i].pt.x));
        const int v = static_cast<int>(std::lround(q.keypoints[i].pt.y));
        if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
        const float d = depth.at<float>(v, u);
        if (std::isfinite(d) && d > 0) q.depth[i] = d;
      }
    if (!loaded.stereo_depth.empty() && !input.map_monocular) q.depth = loaded.stereo_depth;
    PrepareQuery(cam, &q);
    f.features = static_cast<int>(q.keypoints.size());
    f.ms_features = loaded.ms_features + MsSince(t0);
    t0 = Clock::now();

    // Prediction: the odometry's motion from the anchor, else the previous pose.
    std::optional<SE3> predicted;
    if (anchor && T_oc[k]) predicted = anchor->Apply(*T_oc[k]);
    else if (last_localised) predicted = T_mc[k - 1];
    PoseMatch found;
    int64_t found_kf = -1;
    if (last_localised && predicted && ref_kf >= 0) {
      found = matcher.Track(q, cam, ref_kf, *predicted, o.track_min_inliers);
      if (found.accepted) f.how = "tracked", found_kf = ref_kf;
    }
    // In an odometry span (odometry-predicted, the previous frame not localised) the map
    // keyframe nearest to the prediction is tried on every frame, the bag of words on
    // every relocalise_every-th; otherwise the bag of words whenever tracking failed.
    const bool in_span = !last_localised && anchor && predicted;
    if (!found.accepted && (!in_span || since_attempt % o.relocalise_every == 0)) {
      place::FeatureVector fq;
      const place::BowVector bow = map->vocabulary.Transform(OrbDescriptorRows(q.descriptors), &fq, o.direct_index_levels_up);
      for (const auto& [entry, score] : db.Query(bow, o.max_candidates)) {
        const int64_t c_id = map->order[static_cast<size_t>(entry)];
        ++f.candidates;
        PoseMatch m = matcher.Verify(q, cam, fq, c_id);
        if (m.accepted) {
          found = std::move(m);
          f.how = "relocalised", found_kf = c_id;
          break;
        }
        if (m.matches > found.matches && !found.accepted) found.matches = m.matches, found.reason = m.reason;
      }
      since_attempt = 0;
    }
    if (!found.accepted && predicted && !last_localised) {
      int64_t nearest = -1;
      double best = o.nearest_keyframe_m;
      for (const auto& [id, kf] : map->wm.keyframes) {
        const double d = (kf.T_wc.translation() - predicted->translation()).norm();
        if (d > best) continue;
        if (AngleDeg(kf.T_wc.rotation().inverse() * predicted->rotation()) > o.nearest_keyframe_deg) continue;
        best = d, nearest = id;
      }
      if (nearest >= 0) {
        ++f.candidates;
        PoseMatch m = matcher.Track(q, cam, nearest, *predicted, o.track_min_inliers);
        if (m.accepted) found = std::move(m), f.how = "nearest", found_kf = nearest;
      }
    }
    ++since_attempt;
    // A localisation that disagrees with the odometry's prediction from the anchor beyond
    // what the odometry can have drifted is refused, unless gate_patience frames in a row
    // were (then the anchor is what was wrong).
    // (A monocular odometry only once its scale has been fitted.)
    if (found.accepted && gate && anchor && T_oc[k] && (!fit_scale || scale_pairs.size() >= 5)) {
      const SE3 d = anchor->Apply(*T_oc[k]).inverse() * found.T_wc;
      const double dt = d.translation().norm(), dr = AngleDeg(d.rotation());
      const double limit_m = o.gate_m + o.gate_drift * path_since_anchor;
      const double limit_deg = o.gate_deg + 100.0 * o.gate_drift * path_since_anchor;
      if ((dt > limit_m || dr > limit_deg) && gate_refusals < o.gate_patience) {
        found.accepted = false;
        found.reason = fmt::format("disagrees with the odometry by {:.3f} m, {:.2f} deg", dt, dr);
        ++gate_refusals;
        ++st.gated;
      } else {
        gate_refusals = 0;
      }
    }
    f.matches = found.matches;
    f.inliers = found.inliers;
    if (found.accepted) {
      T_mc[k] = found.T_wc;
      const int64_t best = matcher.BestKeyframe(found.inlier_matches);
      ref_kf = best >= 0 ? best : found_kf;
      f.map_keyframe = ref_kf;
      f.status = LocaliseStatus::kLocalised;
      f.T_map_body = found.T_wc * T_cb;
      if (T_oc[k]) {
        if (fit_scale) {
          scale_pairs.emplace_back(T_oc[k]->translation(), found.T_wc.translation());
          while (static_cast<int>(scale_pairs.size()) > o.scale_window) scale_pairs.pop_front();
          if (scale_pairs.size() >= 5) {
            std::vector<Eigen::Vector3d> src, dst;
            for (const auto& [a, b] : scale_pairs) src.push_back(a), dst.push_back(b);
            if (const auto fitted = FitScale(src, dst)) scale = *fitted;
          }
        }
        anchor = Anchor::Between(found.T_wc, *T_oc[k], scale);
        anchors[k] = anchor;
        path_since_anchor = 0;
      }
      if (!last_localised)
        out.log.push_back(fmt::format("frame {} ({:.3f} s): {} in the map at keyframe {}, {} inliers", fr.index,
                                      NsToSeconds(fr.t_ns), f.how, ref_kf, f.inliers));
      last_localised = true;
    } else {
      f.note = found.reason;
      if (last_localised)
        out.log.push_back(fmt::format("frame {} ({:.3f} s): not localised ({}){}", fr.index, NsToSeconds(fr.t_ns),
                                      found.reason.empty() ? "no candidate" : found.reason,
                                      T_oc[k] && anchor ? ": odometry carries the pose" : ""));
      last_localised = false;
    }
    f.ms_localise = MsSince(t0);
    if (progress) progress(static_cast<int64_t>(k + 1), static_cast<int64_t>(n));
  }
  st.odometry_scale = scale;

  // Frames not localised: posed by the odometry from the anchors either side.
  std::vector<int> prev(n, -1), next(n, -1);
  for (size_t k = 0, last = SIZE_MAX; k < n; ++k) {
    prev[k] = last == SIZE_MAX ? -1 : static_cast<int>(last);
    if (anchors[k]) last = k;
  }
  for (size_t k = n, last = SIZE_MAX; k-- > 0;) {
    next[k] = last == SIZE_MAX ? -1 : static_cast<int>(last);
    if (anchors[k]) last = k;
  }
  for (size_t k = 0; k < n; ++k) {
    LocalisedFrame& f = out.frames[k];
    if (f.status == LocaliseStatus::kLocalised || !T_oc[k]) continue;
    const int a = prev[k], b = next[k];
    if (a < 0 && b < 0) {
      if (f.note.empty()) f.note = "never localised";
      continue;
    }
    Anchor use;
    if (a >= 0 && b >= 0 && o.correct_spans) {
      const double span = NsToSeconds(frames[static_cast<size_t>(b)].t_ns - frames[static_cast<size_t>(a)].t_ns);
      const double alpha =
          span > 0 ? std::clamp(NsToSeconds(f.t_ns - frames[static_cast<size_t>(a)].t_ns) / span, 0.0, 1.0) : 0.0;
      use = InterpolateAnchor(*anchors[static_cast<size_t>(a)], *anchors[static_cast<size_t>(b)], alpha);
      f.how = "corrected";
    } else if (a >= 0) {
      use = *anchors[static_cast<size_t>(a)];
      f.how = "forward";
    } else {
      use = *anchors[static_cast<size_t>(b)];
      f.how = "backward";
    }
    f.status = LocaliseStatus::kOdometry;
    f.T_map_body = use.Apply(*T_oc[k]) * T_cb;
  }
  // 6. Smoothing (metric odometry, or a fitted scale).
  if (o.smoothing == "graph" && input.odometry) SmoothWithOdometry(T_oc, T_mc, T_bc, fit_scale, o, &out);
  // Spans of odometry frames, and the jump where the map is seen again.
  for (size_t first = 0; first < n; ++first) {
    if (out.frames[first].status != LocaliseStatus::kOdometry) continue;
    size_t last = first;
    while (last + 1 < n && out.frames[last + 1].status == LocaliseStatus::kOdometry) ++last;
    OdometrySpan s;
    s.first_index = out.frames[first].index, s.last_index = out.frames[last].index;
    s.first_t_ns = out.frames[first].t_ns, s.last_t_ns = out.frames[last].t_ns;
    const int a = prev[first], b = next[last];
    s.reattached = b == static_cast<int>(last) + 1 && out.frames[static_cast<size_t>(b)].status == LocaliseStatus::kLocalised;
    if (a >= 0 && b >= 0 && T_oc[static_cast<size_t>(b)]) {
      const SE3 forward = anchors[static_cast<size_t>(a)]->Apply(*T_oc[static_cast<size_t>(b)]);
      const SE3 jump = forward.inverse() * *T_mc[static_cast<size_t>(b)];
      s.correction_m = (forward.translation() - T_mc[static_cast<size_t>(b)]->translation()).norm();
      s.correction_deg = AngleDeg(jump.rotation());
    }
    out.log.push_back(fmt::format("odometry span: frames {}..{} ({:.3f}..{:.3f} s){}", s.first_index, s.last_index,
                                  NsToSeconds(s.first_t_ns), NsToSeconds(s.last_t_ns),
                                  s.reattached ? fmt::format(", re-attached with a correction of {:.3f} m, {:.2f} deg",
                                                             s.correction_m, s.correction_deg)
                                               : ", not re-attached"));
    out.spans.push_back(s);
    first = last;
  }
  double ms_r = 0, ms_f = 0, ms_l = 0;
  for (const LocalisedFrame& f : out.frames) {
    ++st.frames;
    ms_r += f.ms_read, ms_f += f.ms_features, ms_l += f.ms_localise;
    if (f.status == LocaliseStatus::kLocalised) {
      ++st.localised;
      ++(f.how == "tracked" ? st.tracked : st.relocalised);
    }
    else if (f.status == LocaliseStatus::kOdometry) ++st.odometry;
    else ++st.lost;
    if (f.status == LocaliseStatus::kLocalised && st.first_localised_s < 0)
      st.first_localised_s = NsToSeconds(f.t_ns - out.frames.front().t_ns);
  }
  st.localised_ratio = st.frames ? static_cast<double>(st.localised) / static_cast<double>(st.frames) : 0.0;
  st.ms_read_mean = st.frames ? ms_r / static_cast<double>(st.frames) : 0;
  st.ms_features_mean = st.frames ? ms_f / static_cast<double>(st.frames) : 0;
  st.ms_localise_mean = st.frames ? ms_l / static_cast<double>(st.frames) : 0;
  return out;
}

Trajectory LocalisedTrajectory(const LocaliseResult& result) {
  Trajectory t;
  for (const LocalisedFrame& f : result.frames) {
    if (f.status == LocaliseStatus::kLost) continue;
    TrajectoryPose p;
    p.t_ns = f.t_ns;
    p.world_from_body = f.T_map_body;
    t.poses.push_back(p);
  }
  return t;
}

Map ExtensionMap(const LocaliseResult& result, const Map& odometry_map, const Trajectory& odometry, bool monocular) {
  Map out;
  if (monocular) return out;
  std::map<TimeNs, const LocalisedFrame*> frames;
  for (const LocalisedFrame& f : result.frames) frames[f.t_ns] = &f;
  std::map<TimeNs, SE3> odo;
  for (const TrajectoryPose& p : odometry.poses) odo[p.t_ns] = p.world_from_body;
  std::map<int64_t, SE3> correction;  // included keyframe -> map_from_odometry
  for (const MapKeyframe& k : odometry_map.keyframes) {
    const auto f = frames.find(k.t_ns);
    const auto o = odo.find(k.t_ns);
    if (f == frames.end() || o == odo.end() || f->second->status != LocaliseStatus::kOdometry) continue;
    const SE3 C = f->second->T_map_body * o->second.inverse();
    correction[k.id] = C;
    MapKeyframe moved = k;
    moved.T_world_cam = C * k.T_world_cam;
    moved.constraint_reference = -1;  // its reference may be outside the extension
    out.keyframes.push_back(std::move(moved));
  }
  if (out.keyframes.empty()) return out;
  out.cameras = odometry_map.cameras;
  out.metadata = odometry_map.metadata;
  out.metadata["producer"] = "inspectmap localise (keyframes of the areas the map lacks)";
  std::set<int64_t> kept;
  for (const MapPoint& p : odometry_map.points) {
    MapPoint q = p;
    q.observations.clear();
    const SE3* C = nullptr;
    for (const MapObservation& ob : p.observations) {
      const auto it = correction.find(ob.keyframe_id);
      if (it == correction.end()) continue;
      if (!C) C = &it->second;
      q.observations.push_back(ob);
    }
    if (!C) continue;
    q.position = *C * p.position;
    kept.insert(q.id);
    out.points.push_back(std::move(q));
  }
  for (MapKeyframe& k : out.keyframes)
    for (MapKeypoint& kp : k.keypoints)
      if (kp.point_id >= 0 && !kept.count(kp.point_id)) kp.point_id = -1;
  out.Validate();
  return out;
}

std::vector<std::string> CompareCameras(const MapCamera& m, const CameraModel& c, bool map_rectified) {
  std::vector<std::string> out;
  const std::string map_text = fmt::format("{} {}x{} f {:.2f}/{:.2f} c {:.2f}/{:.2f}", m.model, m.width, m.height,
                                           m.fx, m.fy, m.cx, m.cy);
  const std::string run_text = fmt::format("{} {}x{} f {:.2f}/{:.2f} c {:.2f}/{:.2f}", ToString(c.type()), c.width(),
                                           c.height(), c.fx(), c.fy(), c.cx(), c.cy());
  auto differs = [](double a, double b) { return std::abs(a - b) > 0.01 * std::max(std::abs(a), std::abs(b)); };
  const bool other = m.width != c.width() || m.height != c.height() ||
                     (!map_rectified && (differs(m.fx, c.fx()) || differs(m.fy, c.fy()) || differs(m.cx, c.cx()) ||
                                         differs(m.cy, c.cy())));
  if (other)
    out.push_back("the map was made with another camera (" + map_text + ") than the new run's (" + run_text +
                  "): its points are matched with the new run's own model; descriptors may match less well");
  return out;
}

}  // namespace inspectmap
