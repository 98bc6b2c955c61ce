// The offline loop closure and global BA (see refine.h).
#include "loop/refine.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <set>

#include "export/map_cloud.h"
#include "features/orb_extractor.h"
#include "geometry/align.h"
#include "geometry/interpolation.h"
#include "io/image_io.h"
#include "sensors/camera.h"
#include "slam/local_ba.h"
#include "slam/loop_closure.h"
#include "slam/observation.h"
#include "slam/slam_run.h"
#include "slam/working_map.h"
#include "util/error.h"

namespace inspectmap {

void RefineOptions::Check() const {
  vocabulary_training.Check();
  CheckOption(direct_index_levels_up >= 0 && direct_index_levels_up <= 8, "direct_index_levels_up", "must be in 0..8");
  const LoopDetectionOptions& d = detection;
  CheckOption(d.min_gap_s >= 0, "detection.min_gap_s", "must be >= 0");
  CheckOption(d.min_keyframe_gap >= 1, "detection.min_keyframe_gap", "must be >= 1");
  CheckOption(d.max_candidates >= 1, "detection.max_candidates", "must be >= 1");
  CheckOption(d.min_score_ratio > 0 && d.min_score_ratio <= 2, "detection.min_score_ratio", "must be in (0, 2]");
  CheckOption(d.group_ratio > 0 && d.group_ratio <= 1, "detection.group_ratio", "must be in (0, 1]");
  CheckOption(d.consistent_keyframes >= 0 && d.consistent_keyframes <= 10, "detection.consistent_keyframes",
              "must be in 0..10");
  CheckOption(d.covisible_for_score >= 1, "detection.covisible_for_score", "must be >= 1");
  CheckOption(d.covisibility_min >= 1, "detection.covisibility_min", "must be >= 1");
  const LoopVerifyOptions& v = verify;
  CheckOption(v.min_matches >= 6, "verify.min_matches", "must be >= 6 (PnP needs them)");
  CheckOption(v.max_hamming >= 1 && v.max_hamming <= 256, "verify.max_hamming", "must be in 1..256");
  CheckOption(v.ratio > 0 && v.ratio <= 1, "verify.ratio", "must be in (0, 1]");
  CheckOption(v.ransac_px > 0, "verify.ransac_px", "must be > 0");
  CheckOption(v.ransac_iterations >= 10, "verify.ransac_iterations", "must be >= 10");
  CheckOption(v.search_radius_px > 0, "verify.search_radius_px", "must be > 0");
  CheckOption(v.local_map_keyframes >= 0, "verify.local_map_keyframes", "must be >= 0");
  CheckOption(v.min_inliers >= 6, "verify.min_inliers", "must be >= 6");
  CheckOption(v.depth_tolerance > 0, "verify.depth_tolerance", "must be > 0");
  CheckOption(v.min_depth_agreement >= 0 && v.min_depth_agreement <= 1, "verify.min_depth_agreement",
              "must be in [0, 1]");
  CheckOption(v.max_tilt_deg > 0, "verify.max_tilt_deg", "must be > 0");
  CheckOption(pose_graph == "auto" || pose_graph == "se3" || pose_graph == "4dof" || pose_graph == "sim3",
              "pose_graph", "must be auto, se3, 4dof or sim3");
  CheckOption(loop_edge_weight > 0, "loop_edge_weight", "must be > 0");
  CheckOption(covisibility_edge_min >= 1, "covisibility_edge_min", "must be >= 1");
  CheckOption(pose_graph_iterations >= 1, "pose_graph_iterations", "must be >= 1");
  CheckOption(ba_iterations >= 0, "ba_iterations", "must be >= 0");
  CheckOption(ba_backend == "ceres" || ba_backend == "colmap", "ba_backend", "must be ceres or colmap");
  CheckOption(ba_threads >= 1 && ba_threads <= 64, "ba_threads", "must be in 1..64");
  CheckOption(max_error_growth > 0, "max_error_growth", "must be > 0");
}

namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

place::Descriptor RowDescriptor(const cv::Mat& m, int r) {
  place::Descriptor d;
  std::memcpy(d.data(), m.ptr(r), 32);
  return d;
}

// The slam core's defaults for the system that made the map (the BA weighs
// observations as the tracker did).
SlamOptions SlamOptionsOfSystem(const std::string& system) {
  const bool wheels = IsWheelSystem(system);
  const std::string base = wheels ? system.substr(6) : system;
  if (base == "rgbd") return DefaultSlamOptions(DepthSource::kDepthImage, wheels);
  if (base == "stereo") return DefaultSlamOptions(DepthSource::kStereo, wheels);
  return DefaultSlamOptions(DepthSource::kMono, wheels);
}

// The run's map as the core's working map, with descriptors for every keyframe.
struct Work {
  slam::WorkingMap wm;
  std::unique_ptr<CameraModel> camera;
  std::vector<int64_t> order;             // keyframe ids in time order
  std::map<int64_t, int> bow_keypoints;   // per keyframe: the first n keypoints give its BoW
  bool extracted = false;
};

Work LoadWork(const Map& map, const std::vector<std::filesystem::path>& image_roots, std::vector<std::string>* log) {
  if (map.keyframes.empty()) throw InputError("map has no keyframes: nothing to refine");
  Work w;
  const MapCamera* cam = map.FindCamera(map.keyframes.front().camera_id);
  if (!cam) throw InputError("map: keyframe " + std::to_string(map.keyframes.front().id) + " names a missing camera");
  for (const MapKeyframe& k : map.keyframes)
    if (k.camera_id != cam->id)
      throw InputError("map: keyframes of several cameras (" + std::to_string(cam->id) + ", " +
                       std::to_string(k.camera_id) + "): refine handles one camera");
  w.camera = MakeMapCameraModel(*cam);
  std::map<int64_t, const MapPoint*> points;
  for (const MapPoint& p : map.points) points[p.id] = &p;
  std::unique_ptr<OrbExtractor> orb;
  for (const MapKeyframe& mk : map.keyframes) {
    slam::Keyframe kf;
    kf.id = mk.id;
    kf.t_ns = mk.t_ns;
    kf.T_wc = mk.T_world_cam;
    kf.image_path = mk.image_path;
    kf.depth_path = mk.depth_path;
    kf.dense_reference = mk.constraint_reference;
    kf.T_ref_kf = mk.reference_from_this;
    kf.dense_information = mk.constraint_information;
    std::vector<MapKeypoint> kps = mk.keypoints;
    cv::Mat desc;
    int bow_n = static_cast<int>(kps.size());
    if (!mk.descriptors.empty()) {
      desc.create(static_cast<int>(kps.size()), 32, CV_8U);
      for (size_t i = 0; i < kps.size(); ++i) std::memcpy(desc.ptr(static_cast<int>(i)), mk.descriptors[i].data(), 32);
    } else {
      // ORB on the keyframe image; each map observation takes the descriptor of the
      // nearest ORB keypoint (within 3 px) and keeps its own measurement; the others
      // stay as keypoints of their own.
      if (!orb) orb = std::make_unique<OrbExtractor>(OrbExtractorOptions{});
      w.extracted = true;
      ExportOptions roots;  // the map's image_root and dataset, then the caller's folders
      roots.search_dirs = image_roots;
      const std::filesystem::path file = ResolveMapPath(map, roots, mk.image_path);
      cv::Mat image;
      try {
        image = LoadImage(file, ImageLoadMode::kGray);
      } catch (const InputError& e) {
        throw InputError("keyframe " + std::to_string(mk.id) + " has no descriptors and its image cannot be read: " +
                         e.message());
      }
      if (image.cols != cam->width || image.rows != cam->height)
        throw InputError(file.string(), 0,
                         fmt::format("keyframe image is {}x{}, the map camera {}x{}", image.cols, image.rows,
                                     cam->width, cam->height));
      const FeatureSet fs = orb->Extract(image);
      std::vector<MapKeypoint> merged;
      merged.reserve(fs.keypoints.size() + kps.size());
      for (const cv::KeyPoint& k : fs.keypoints) {
        MapKeypoint m;
        m.u = k.pt.x, m.v = k.pt.y, m.octave = k.octave;
        merged.push_back(m);
      }
      bow_n = static_cast<int>(merged.size());
      std::vector<char> taken(merged.size(), 0);
      std::vector<place::Descriptor> extra;
      for (const MapKeypoint& old : kps) {
        int best = -1;
        double best_d2 = 9.0;
        for (size_t i = 0; i < fs.keypoints.size(); ++i) {
          if (taken[i]) continue;
          const double du = fs.keypoints[i].pt.x - old.u, dv = fs.keypoints[i].pt.y - old.v;
          if (du * du + dv * dv < best_d2) best_d2 = du * du + dv * dv, best = static_cast<int>(i);
        }
        if (best >= 0 && old.point_id >= 0) {
          // The ORB keypoint lends its descriptor; the measurement stays the map's.
          taken[static_cast<size_t>(best)] = 1;
          merged[static_cast<size_t>(best)] = old;
        } else if (old.point_id >= 0) {
          merged.push_back(old);
          const auto it = points.find(old.point_id);
          extra.push_back(it != points.end() ? it->second->descriptor : place::Descriptor{});
        }
      }
      desc.create(static_cast<int>(merged.size()), 32, CV_8U);
      for (int r = 0; r < fs.descriptors.rows; ++r) std::memcpy(desc.ptr(r), fs.descriptors.ptr(r), 32);
      for (size_t e = 0; e < extra.size(); ++e) std::memcpy(desc.ptr(bow_n + static_cast<int>(e)), extra[e].data(), 32);
      kps = std::move(merged);
    }
    kf.descriptors = desc;
    const size_t n = kps.size();
    kf.keypoints.resize(n);
    kf.depth.resize(n);
    kf.point_ids.resize(n);
    kf.normalised.resize(n);
    kf.rgb.assign(n, {128, 128, 128});
    for (size_t i = 0; i < n; ++i) {
      const MapKeypoint& k = kps[i];
      kf.keypoints[i] = cv::KeyPoint(k.u, k.v, 31.f * static_cast<float>(std::pow(1.2, k.octave)), -1, 0, k.octave);
      kf.depth[i] = k.depth_m;
      const Eigen::Vector3d ray = w.camera->Unproject(Eigen::Vector2d(k.u, k.v));
      kf.normalised[i] = ray.z() > 1e-9 ? Eigen::Vector2d(ray.head<2>() / ray.z()) : Eigen::Vector2d(1e6, 1e6);
    }
    w.bow_keypoints[mk.id] = bow_n;
    w.order.push_back(mk.id);
    // Keep the keypoint -> point links of this keyframe until the landmarks exist.
    for (size_t i = 0; i < n; ++i) kf.point_ids[i] = kps[i].point_id;
    w.wm.keyframes.emplace(mk.id, std::move(kf));
  }
  // Landmarks and their observations from the keypoints' links (the extracted keyframes
  // moved them); a point no keypoint links to anymore is dropped.
  std::map<int64_t, std::vector<std::pair<int64_t, int>>> obs;
  for (auto& [id, kf] : w.wm.keyframes)
    for (size_t i = 0; i < kf.point_ids.size(); ++i)
      if (kf.point_ids[i] >= 0) obs[kf.point_ids[i]].emplace_back(id, static_cast<int>(i));
  for (const MapPoint& p : map.points) {
    const auto it = obs.find(p.id);
    if (it == obs.end()) continue;
    slam::Landmark lm;
    lm.id = p.id;
    lm.p_w = p.position;
    lm.descriptor = p.descriptor;
    lm.rgb = p.rgb;
    lm.error_px = p.error_px;
    for (const auto& [kf, kp] : it->second) lm.observations[kf] = kp;
    lm.first_keyframe = lm.reference_keyframe = it->second.front().first;
    w.wm.landmarks.emplace(p.id, std::move(lm));
  }
  for (auto& [id, kf] : w.wm.keyframes)
    for (int64_t& pid : kf.point_ids)
      if (pid >= 0 && !w.wm.landmarks.count(pid)) pid = -1;
  w.wm.next_keyframe_id = w.wm.keyframes.rbegin()->first + 1;
  w.wm.next_landmark_id = w.wm.landmarks.empty() ? 0 : w.wm.landmarks.rbegin()->first + 1;
  for (auto& [id, kf] : w.wm.keyframes) w.wm.UpdateCovisibility(id);
  if (w.extracted) {
    for (auto& [id, lm] : w.wm.landmarks) w.wm.UpdateDescriptor(id);
    log->push_back("keyframes without descriptors: ORB extracted from the keyframe images");
  }
  return w;
}

// Mean reprojection error of every observation [px] (behind-camera ones skipped).
double MeanReprojectionError(const Work& w) {
  double sum = 0;
  int n = 0;
  for (const auto& [id, lm] : w.wm.landmarks)
    for (const auto& [kf_id, kp] : lm.observations) {
      const slam::Keyframe& kf = w.wm.keyframes.at(kf_id);
      Eigen::Vector2d uv;
      if (!w.camera->Project(kf.T_wc.inverse() * lm.p_w, &uv)) continue;
      const cv::Point2f& pt = kf.keypoints[static_cast<size_t>(kp)].pt;
      sum += (uv - Eigen::Vector2d(pt.x, pt.y)).norm();
      ++n;
    }
  return n ? sum / n : 0.0;
}

// Covisible keyframes with >= min shared points, the most sharing first.
// (WorkingMap::BestCovisible's order, so its first n cut at min_shared.)
std::vector<int64_t> Covisible(const slam::WorkingMap& wm, int64_t id, int min_shared, int n) {
  std::vector<int64_t> out = wm.BestCovisible(id, n);
  const auto& covisible = wm.keyframes.at(id).covisible;
  const auto below = std::find_if(out.begin(), out.end(), [&](int64_t o) { return covisible.at(o) < min_shared; });
  out.erase(below, out.end());
  return out;
}

struct Match {
  int query_kp;
  int64_t point;
};

struct Verified {
  LoopRecord record;
  double scale = 1.0;  // loop depth / odometry depth of the query's own points (median)
  std::vector<Match> inliers;
  SE3 T_wc_query;  // the query camera in the candidate's map frame
};

class Verifier {
 public:
  Verifier(const Work& w, const RefineOptions& o, const std::vector<place::FeatureVector>& fvs,
           const std::map<int64_t, int>& index_of, bool gravity_aligned)
      : w_(w), o_(o), v_(o.verify), fvs_(fvs), index_of_(index_of), gravity_(gravity_aligned) {}

  Verified Verify(int64_t q_id, int64_t c_id) const {
    Verified out;
    out.record.query_kf = q_id;
    out.record.match_kf = c_id;
    const slam::Keyframe& q = w_.wm.keyframes.at(q_id);
    const slam::Keyframe& c = w_.wm.keyframes.at(c_id);
    // 1. Matches within shared vocabulary nodes: query keypoint -> candidate point.
    std::map<int64_t, std::pair<int, int>> by_point;  // point -> (query kp, distance)
    const place::FeatureVector& fq = fvs_[static_cast<size_t>(index_of_.at(q_id))];
    const place::FeatureVector& fc = fvs_[static_cast<size_t>(index_of_.at(c_id))];
    auto iq = fq.begin();
    auto ic = fc.begin();
    while (iq != fq.end() && ic != fc.end()) {
      if (iq->first < ic->first) {
        ++iq;
        continue;
      }
      if (ic->first < iq->first) {
        ++ic;
        continue;
      }
      for (int a : iq->second) {
        int best = 257, second = 257;
        int64_t best_point = -1;
        for (int b : ic->second) {
          const int64_t pid = c.point_ids[static_cast<size_t>(b)];
          if (pid < 0) continue;
          const int d = slam::Hamming(q.descriptors.ptr(a), c.descriptors.ptr(b));
          if (d < best) second = best, best = d, best_point = pid;
          else if (d < second) second = d;
        }
        if (best_point < 0 || best > v_.max_hamming || best > v_.ratio * second) continue;
        auto it = by_point.find(best_point);
        if (it == by_point.end() || best < it->second.second) by_point[best_point] = {a, best};
      }
      ++iq, ++ic;
    }
    std::vector<Match> matches;
    std::set<int> used_kp;
    for (const auto& [pid, m] : by_point)
      if (used_kp.insert(m.first).second) matches.push_back({m.first, pid});
    out.record.matches = static_cast<int>(matches.size());
    if (static_cast<int>(matches.size()) < v_.min_matches) return Reject(out, "few descriptor matches");

    // 2. PnP-RANSAC on normalised coordinates.
    const double f = 0.5 * (w_.camera->fx() + w_.camera->fy());
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const Match& m : matches) {
      const Eigen::Vector3d& p = w_.wm.landmarks.at(m.point).p_w;
      const Eigen::Vector2d& x = q.normalised[static_cast<size_t>(m.query_kp)];
      obj.emplace_back(p.x(), p.y(), p.z());
      img.emplace_back(x.x(), x.y());
    }
    cv::Mat rvec, tvec;
    std::vector<int> inl;
    cv::setRNGSeed(static_cast<int>(q_id * 7919 + c_id));
    const bool ok = cv::solvePnPRansac(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, false,
                                       v_.ransac_iterations, v_.ransac_px / f, 0.99, inl, cv::SOLVEPNP_EPNP);
    if (!ok || static_cast<int>(inl.size()) < v_.min_matches / 2) return Reject(out, "PnP-RANSAC failed");
    SE3 T_cw = FromCv(rvec, tvec);

    // 3. The candidate's local map projected into the query, matched in a window; the
    //    pose refitted on the matches twice, keeping those within the chi-square bound.
    std::set<int64_t> local_points;
    std::vector<int64_t> local_kfs = Covisible(w_.wm, c_id, o_.detection.covisibility_min, v_.local_map_keyframes);
    local_kfs.push_back(c_id);
    for (int64_t k : local_kfs)
      for (int64_t pid : w_.wm.keyframes.at(k).point_ids)
        if (pid >= 0) local_points.insert(pid);
    std::vector<Match> found;
    const QueryCells index = IndexQuery(q);
    for (int round = 0; round < 2; ++round) {
      found = ProjectionSearch(q, index, local_points, T_cw);
      if (static_cast<int>(found.size()) < v_.min_inliers) return Reject(out, "few points found by projection", found);
      T_cw = RefitPose(q, found, T_cw);
      found = Inliers(q, found, T_cw);
    }
    out.record.inliers = static_cast<int>(found.size());
    if (static_cast<int>(found.size()) < v_.min_inliers) return Reject(out, "few inliers", found);
    // 4. Measured depths of the query agree with the loop pose.
    int with_depth = 0, agree = 0;
    for (const Match& m : found) {
      const double d = q.depth[static_cast<size_t>(m.query_kp)];
      if (d <= 0) continue;
      ++with_depth;
      const double z = (T_cw * w_.wm.landmarks.at(m.point).p_w).z();
      agree += std::abs(d - z) <= v_.depth_tolerance * z;
    }
    if (with_depth >= 10 && agree < v_.min_depth_agreement * with_depth)
      return Reject(out, fmt::format("depths disagree ({} of {})", agree, with_depth), found);
    const SE3 T_wc = T_cw.inverse();
    if (gravity_) {
      const Eigen::Vector3d up_loop = T_wc.rotation().inverse() * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d up_odo = q.T_wc.rotation().inverse() * Eigen::Vector3d::UnitZ();
      const double tilt = std::acos(std::clamp(up_loop.dot(up_odo), -1.0, 1.0)) * 180.0 / M_PI;
      if (tilt > v_.max_tilt_deg) return Reject(out, fmt::format("tilt {:.1f} deg from the odometry's", tilt), found);
    }
    // The loop's scale relative to the query's odometry (monocular maps drift in scale):
    // the median ratio of each inlier's depth from the loop pose to the depth of the
    // query keypoint's own point from its odometry pose.
    std::vector<double> ratios;
    for (const Match& m : found) {
      const int64_t own = q.point_ids[static_cast<size_t>(m.query_kp)];
      if (own < 0 || !w_.wm.landmarks.count(own)) continue;
      const double z_odo = (q.T_wc.inverse() * w_.wm.landmarks.at(own).p_w).z();
      const double z_loop = (T_cw * w_.wm.landmarks.at(m.point).p_w).z();
      if (z_odo > 1e-6 && z_loop > 1e-6) ratios.push_back(z_loop / z_odo);
    }
    if (ratios.size() >= 5) {
      std::nth_element(ratios.begin(), ratios.begin() + static_cast<long>(ratios.size() / 2), ratios.end());
      out.scale = ratios[ratios.size() / 2];
    }
    out.record.scale = out.scale;
    out.record.accepted = true;
    out.record.match_from_query = c.T_wc.inverse() * T_wc;
    out.T_wc_query = T_wc;
    out.inliers = std::move(found);
    return out;
  }

 private:
  static Verified Reject(Verified v, const std::string& why, const std::vector<Match>& found = {}) {
    v.record.accepted = false;
    v.record.reason = why;
    if (!found.empty()) v.record.inliers = static_cast<int>(found.size());
    return v;
  }
  static SE3 FromCv(const cv::Mat& rvec, const cv::Mat& tvec) {
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = R.at<double>(i, j);
    return SE3(Eigen::Quaterniond(r).normalized(),
               Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
  }

  // The query's keypoints in the core's cell index, and the widest window any octave needs.
  struct QueryCells {
    slam::KeypointCells cells;
    double max_radius = 0;
  };
  QueryCells IndexQuery(const slam::Keyframe& q) const {
    QueryCells c;
    c.cells.Build(q.keypoints, w_.camera->width(), w_.camera->height());
    for (const cv::KeyPoint& kp : q.keypoints)
      c.max_radius = std::max(c.max_radius, v_.search_radius_px * std::pow(1.2, kp.octave));
    return c;
  }

  std::vector<Match> ProjectionSearch(const slam::Keyframe& q, const QueryCells& index,
                                      const std::set<int64_t>& points, const SE3& T_cw) const {
    std::map<int, std::pair<int64_t, int>> best;  // query kp -> (point, distance)
    for (int64_t pid : points) {
      const slam::Landmark& lm = w_.wm.landmarks.at(pid);
      const Eigen::Vector3d pc = T_cw * lm.p_w;
      Eigen::Vector2d uv;
      if (pc.z() <= 0.05 || !w_.camera->Project(pc, &uv) || !w_.camera->InImage(uv)) continue;
      index.cells.Query(uv.x(), uv.y(), index.max_radius, [&](int i) {
        const cv::KeyPoint& kp = q.keypoints[static_cast<size_t>(i)];
        const double r = v_.search_radius_px * std::pow(1.2, kp.octave);
        const double du = kp.pt.x - uv.x(), dv = kp.pt.y - uv.y();
        if (du * du + dv * dv > r * r) return;
        const int d = slam::Hamming(lm.descriptor.data(), q.descriptors.ptr(i));
        if (d > v_.max_hamming) return;
        auto it = best.find(i);
        if (it == best.end() || d < it->second.second) best[i] = {pid, d};
      });
    }
    std::map<int64_t, std::pair<int, int>> by_point;
    for (const auto& [kp, pd] : best) {
      auto it = by_point.find(pd.first);
      if (it == by_point.end() || pd.second < it->second.second) by_point[pd.first] = {kp, pd.second};
    }
    std::vector<Match> out;
    for (const auto& [pid, kd] : by_point) out.push_back({kd.first, pid});
    std::sort(out.begin(), out.end(), [](const Match& a, const Match& b) { return a.query_kp < b.query_kp; });
    return out;
  }

  SE3 RefitPose(const slam::Keyframe& q, const std::vector<Match>& m, const SE3& T_cw) const {
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const Match& x : m) {
      const Eigen::Vector3d& p = w_.wm.landmarks.at(x.point).p_w;
      const Eigen::Vector2d& n = q.normalised[static_cast<size_t>(x.query_kp)];
      obj.emplace_back(p.x(), p.y(), p.z());
      img.emplace_back(n.x(), n.y());
    }
    const Eigen::AngleAxisd aa(T_cw.rotation().matrix());
    const Eigen::Vector3d rv = aa.axis() * aa.angle();
    cv::Mat rvec = (cv::Mat_<double>(3, 1) << rv.x(), rv.y(), rv.z());
    const Eigen::Vector3d t = T_cw.translation();
    cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
    // Robust to the first round's outliers: RANSAC around the guess, then a refit.
    std::vector<int> inl;
    const double f = 0.5 * (w_.camera->fx() + w_.camera->fy());
    if (!cv::solvePnPRansac(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, true,
                            v_.ransac_iterations, v_.ransac_px / f, 0.99, inl, cv::SOLVEPNP_ITERATIVE))
      return T_cw;
    return FromCv(rvec, tvec);
  }

  std::vector<Match> Inliers(const slam::Keyframe& q, const std::vector<Match>& m, const SE3& T_cw) const {
    std::vector<Match> out;
    for (const Match& x : m) {
      const Eigen::Vector3d pc = T_cw * w_.wm.landmarks.at(x.point).p_w;
      Eigen::Vector2d uv;
      if (pc.z() <= 0 || !w_.camera->Project(pc, &uv)) continue;
      const cv::KeyPoint& kp = q.keypoints[static_cast<size_t>(x.query_kp)];
      const double sigma = std::pow(1.2, kp.octave);
      if ((uv - Eigen::Vector2d(kp.pt.x, kp.pt.y)).squaredNorm() <= slam::kChi2Mono * sigma * sigma) out.push_back(x);
    }
    return out;
  }

  const Work& w_;
  const RefineOptions& o_;
  const LoopVerifyOptions& v_;
  const std::vector<place::FeatureVector>& fvs_;
  const std::map<int64_t, int>& index_of_;
  bool gravity_;
};

// Ground-truth pose of a keyframe (nullopt outside the reference).
std::optional<SE3> TruePose(const RefineGroundTruth* gt, TimeNs t) {
  if (!gt) return std::nullopt;
  return gt->trajectory.PoseAt(t);
}

void Annotate(const RefineGroundTruth* gt, TimeNs tq, TimeNs tc, double* dist, double* angle, int* revisit) {
  const auto a = TruePose(gt, tq), b = TruePose(gt, tc);
  if (!a || !b) return;
  *dist = (a->translation() - b->translation()).norm();
  *angle = (a->rotation().inverse() * b->rotation()).Log().norm() * 180.0 / M_PI;
  *revisit = *dist <= gt->revisit_m && *angle <= gt->revisit_deg;
}

}  // namespace

RefineResult RefineMap(const Map& map, const RefineOptions& options,
                       const std::vector<std::filesystem::path>& image_roots, const RefineGroundTruth* gt) {
  options.Check();
  RefineResult out;
  RefineStats& st = out.stats;
  Work w = LoadWork(map, image_roots, &out.log);
  st.keyframes = static_cast<int>(w.order.size());
  st.points_before = static_cast<int>(w.wm.landmarks.size());
  st.descriptors = w.extracted ? "extracted" : "map";
  const auto sys_it = map.metadata.find("system");
  const std::string system = sys_it == map.metadata.end() ? "" : sys_it->second;
  const bool gravity_aligned = system == "vio";
  const bool monocular = system == "mono";  // wheel-mono is metric (the wheels give the scale)
  const SlamOptions slam_options = SlamOptionsOfSystem(system);

  // 1. Vocabulary and bags of words.
  auto t0 = Clock::now();
  std::vector<std::vector<place::Descriptor>> descs(w.order.size());
  for (size_t i = 0; i < w.order.size(); ++i) {
    const slam::Keyframe& kf = w.wm.keyframes.at(w.order[i]);
    const int n = w.bow_keypoints.at(kf.id);
    for (int r = 0; r < n; ++r) descs[i].push_back(RowDescriptor(kf.descriptors, r));
  }
  place::Vocabulary vocabulary;
  if (!options.vocabulary.empty()) {
    vocabulary = place::Vocabulary::Read(options.vocabulary);
    st.vocabulary = options.vocabulary;
  } else {
    vocabulary = place::Vocabulary::Train(descs, options.vocabulary_training);
    st.vocabulary = "trained from the run";
  }
  st.vocabulary_words = vocabulary.words();
  st.ms_vocabulary = MsSince(t0);
  t0 = Clock::now();
  std::vector<place::BowVector> bows(w.order.size());
  std::vector<place::FeatureVector> fvs(w.order.size());
  std::map<int64_t, int> index_of;
  for (size_t i = 0; i < w.order.size(); ++i) {
    bows[i] = vocabulary.Transform(descs[i], &fvs[i], options.direct_index_levels_up);
    index_of[w.order[i]] = static_cast<int>(i);
  }
  st.ms_bow = MsSince(t0);

  // With a ground truth, a monocular map's scale against it (Umeyama on the keyframe
  // positions), so loop translations are judged in metres.
  double gt_scale = 1.0;
  if (gt && monocular) {
    std::vector<Eigen::Vector3d> src, dst;
    for (int64_t id : w.order) {
      const auto p = TruePose(gt, w.wm.keyframes.at(id).t_ns);
      if (!p) continue;
      src.push_back(w.wm.keyframes.at(id).T_wc.translation());
      dst.push_back(p->translation());
    }
    try {
      gt_scale = AlignUmeyama(src, dst, true).scale();
    } catch (const InputError&) {
      gt_scale = 1.0;
    }
  }
  // 2-3. Detection and verification, every keyframe against all earlier ones.
  t0 = Clock::now();
  const LoopDetectionOptions& d = options.detection;
  place::Database db;
  Verifier verifier(w, options, fvs, index_of, gravity_aligned);
  std::vector<Verified> accepted;
  // Pass 1: each query's candidate groups (kept: accumulated score >= group_ratio x the
  // best); pass 2: groups confirmed by overlapping groups of the neighbouring queries
  // in time (offline both sides count: the run's last keyframes close loops too).
  struct Group {
    double acc = 0, score = 0;
    int64_t best_id = -1;
    std::set<int64_t> members;
  };
  std::vector<std::vector<Group>> groups(w.order.size());
  std::vector<double> min_scores(w.order.size(), 0.0);
  double query_ms = 0;
  for (size_t i = 0; i < w.order.size(); ++i) {
    const int64_t q_id = w.order[i];
    const slam::Keyframe& q = w.wm.keyframes.at(q_id);
    // The query's lowest score among its covisible keyframes (else its predecessor).
    double min_score = 1.0;
    std::vector<int64_t> neighbours = Covisible(w.wm, q_id, d.covisibility_min, d.covisible_for_score);
    if (neighbours.empty() && i > 0) neighbours.push_back(w.order[i - 1]);
    for (int64_t k : neighbours)
      min_score = std::min(min_score, place::Vocabulary::Score(bows[i], bows[static_cast<size_t>(index_of.at(k))]));
    min_scores[i] = min_score;
    // Entries old enough: both gaps hold for every entry before `limit`.
    int limit = 0;
    while (limit < static_cast<int>(i) && static_cast<int>(i) - limit >= d.min_keyframe_gap &&
           NsToSeconds(q.t_ns - w.wm.keyframes.at(w.order[static_cast<size_t>(limit)]).t_ns) >= d.min_gap_s)
      ++limit;
    if (limit > 0 && !neighbours.empty()) {
      const auto tq = Clock::now();
      const auto results = db.Query(bows[i], 0, limit);
      query_ms += MsSince(tq);
      std::map<int64_t, double> cand;  // candidate keyframe -> score
      int scored = 0;
      for (const auto& [entry, score] : results) {
        const int64_t c_id = w.order[static_cast<size_t>(entry)];
        const auto cv = q.covisible.find(c_id);
        if (cv != q.covisible.end() && cv->second >= d.covisibility_min) continue;
        if (scored < 5) {
          BowScore bs{q_id, c_id, score, min_score > 0 ? score / min_score : 0, -1};
          double dist = -1, ang = -1;
          Annotate(gt, q.t_ns, w.wm.keyframes.at(c_id).t_ns, &dist, &ang, &bs.gt_revisit);
          out.scores.push_back(bs);
          ++scored;
        }
        if (score >= d.min_score_ratio * min_score) cand[c_id] = score;
      }
      st.candidates += static_cast<int>(cand.size());
      // Groups: each candidate with its covisible keyframes; the best candidate of each.
      double best_acc = 0;
      std::vector<Group> all;
      for (const auto& [c_id, score] : cand) {
        Group g;
        g.acc = g.score = score;
        g.best_id = c_id;
        g.members = {c_id};
        for (int64_t k : Covisible(w.wm, c_id, d.covisibility_min, 10)) {
          g.members.insert(k);
          const auto it = cand.find(k);
          if (it == cand.end()) continue;
          g.acc += it->second;
          if (it->second > g.score) g.score = it->second, g.best_id = k;
        }
        best_acc = std::max(best_acc, g.acc);
        all.push_back(std::move(g));
      }
      std::stable_sort(all.begin(), all.end(), [](const Group& a, const Group& b) { return a.acc > b.acc; });
      std::set<int64_t> seen;
      for (Group& g : all)
        if (g.acc >= d.group_ratio * best_acc && seen.insert(g.best_id).second) groups[i].push_back(std::move(g));
    }
    db.Add(bows[i]);
  }
  auto overlaps = [](const std::set<int64_t>& a, const std::set<int64_t>& b) {
    for (int64_t x : a)
      if (b.count(x)) return true;
    return false;
  };
  const int window = std::max(1, d.consistent_keyframes);
  for (size_t i = 0; options.loops && i < w.order.size(); ++i) {
    const int64_t q_id = w.order[i];
    const slam::Keyframe& q = w.wm.keyframes.at(q_id);
    int tried = 0;
    for (const Group& g : groups[i]) {
      if (tried >= d.max_candidates) break;
      int consistency = 0;
      for (size_t j = i >= static_cast<size_t>(window) ? i - window : 0; j <= std::min(w.order.size() - 1, i + window);
           ++j) {
        if (j == i) continue;
        for (const Group& h : groups[j])
          if (overlaps(g.members, h.members)) {
            ++consistency;
            break;
          }
      }
      if (consistency < d.consistent_keyframes) continue;
      ++tried;
      Verified v = verifier.Verify(q_id, g.best_id);
      v.record.score = g.score;
      v.record.normalised_score = min_scores[i] > 0 ? g.score / min_scores[i] : 0;
      Annotate(gt, q.t_ns, w.wm.keyframes.at(g.best_id).t_ns, &v.record.gt_distance_m, &v.record.gt_angle_deg,
               &v.record.gt_revisit);
      if (gt && v.record.accepted) {
        const auto a = TruePose(gt, w.wm.keyframes.at(g.best_id).t_ns), b = TruePose(gt, q.t_ns);
        if (a && b) {
          const SE3 truth = (*a * gt->body_from_cam).inverse() * (*b * gt->body_from_cam);
          // A monocular map's loop translation in metres: times the map-to-truth scale.
          const SE3 measured(v.record.match_from_query.rotation(), v.record.match_from_query.translation() * gt_scale);
          const SE3 err = truth.inverse() * measured;
          v.record.gt_error_m = err.translation().norm();
          v.record.gt_error_deg = err.rotation().Log().norm() * 180.0 / M_PI;
        }
      }
      ++st.verified;
      out.loops.push_back(v.record);
      if (v.record.accepted) {
        accepted.push_back(std::move(v));
        break;  // one loop per query keyframe
      }
    }
  }
  st.accepted = static_cast<int>(accepted.size());
  st.ms_query_mean = w.order.empty() ? 0 : query_ms / static_cast<double>(w.order.size());
  st.ms_detect = MsSince(t0);
  if (gt) {
    // Keyframes with a true revisit among the keyframes old enough to be candidates.
    st.gt_revisit_keyframes = 0, st.gt_covisible_revisit_keyframes = 0, st.gt_found_keyframes = 0, st.gt_true_accepted = 0, st.gt_correct_accepted = 0;
    std::set<int64_t> found;
    for (const Verified& v : accepted) {
      if (v.record.gt_revisit == 1) ++st.gt_true_accepted, found.insert(v.record.query_kf);
      st.gt_correct_accepted += v.record.gt_error_m >= 0 && v.record.gt_error_m <= gt->correct_m &&
                                v.record.gt_error_deg <= gt->correct_deg;
    }
    for (size_t i = 0; i < w.order.size(); ++i) {
      const slam::Keyframe& q = w.wm.keyframes.at(w.order[i]);
      // A revisit of a keyframe the tracker already shares points with is closed by the
      // tracking itself: counted apart, it needs no loop.
      bool revisit = false, covisible_revisit = false;
      for (size_t j = 0; j + static_cast<size_t>(d.min_keyframe_gap) <= i && !revisit; ++j) {
        const slam::Keyframe& c = w.wm.keyframes.at(w.order[j]);
        if (NsToSeconds(q.t_ns - c.t_ns) < d.min_gap_s) break;
        double dist = -1, ang = -1;
        int r = 0;
        Annotate(gt, q.t_ns, c.t_ns, &dist, &ang, &r);
        if (r != 1) continue;
        const auto cv = q.covisible.find(c.id);
        if (cv != q.covisible.end() && cv->second >= d.covisibility_min)
          covisible_revisit = true;
        else
          revisit = true;
      }
      if (revisit) ++st.gt_revisit_keyframes, st.gt_found_keyframes += found.count(q.id);
      else if (covisible_revisit) ++st.gt_covisible_revisit_keyframes;
    }
  }
  out.log.push_back(fmt::format("loops: {} candidates, {} verified, {} accepted", st.candidates, st.verified,
                                st.accepted));

  // 5. Pose graph with every loop (edges measured on the odometry map, before fusion).
  t0 = Clock::now();
  if (!accepted.empty()) {
    std::vector<slam::PoseGraphEdge> edges = slam::EssentialGraphEdges(w.wm, options.covisibility_edge_min);
    for (const Verified& v : accepted)
      edges.push_back({v.record.match_kf, v.record.query_kf, v.record.match_from_query, options.loop_edge_weight});
    std::map<int64_t, SE3> poses;
    for (const auto& [id, kf] : w.wm.keyframes) poses[id] = kf.T_wc;
    std::string graph = options.pose_graph;
    if (graph == "auto") graph = gravity_aligned ? "4dof" : monocular ? "sim3" : "se3";
    if (graph == "sim3") {
      std::vector<slam::Sim3Edge> sim_edges;
      for (const slam::PoseGraphEdge& e : edges) sim_edges.push_back({e.a, e.b, Sim3(e.a_from_b), e.weight});
      // The loop edges with their scale: S_c^-1 S_q, S_q = (scale, loop pose).
      sim_edges.resize(sim_edges.size() - accepted.size());
      for (const Verified& v : accepted) {
        const Sim3 S_q(v.scale, v.T_wc_query.rotation(), v.T_wc_query.translation());
        const Sim3 S_c(w.wm.keyframes.at(v.record.match_kf).T_wc);
        sim_edges.push_back({v.record.match_kf, v.record.query_kf, S_c.inverse() * S_q, options.loop_edge_weight});
      }
      std::map<int64_t, Sim3> sims;
      for (const auto& [id, kf] : w.wm.keyframes) sims[id] = Sim3(kf.T_wc);
      slam::SolvePoseGraphSim3(sim_edges, w.order.front(), options.pose_graph_iterations, &sims);
      slam::ApplyKeyframeSimilarities(sims, &w.wm);
    } else {
      if (graph == "4dof")
        slam::SolvePoseGraph4Dof(edges, w.order.front(), options.pose_graph_iterations, &poses);
      else
        slam::SolvePoseGraph(edges, w.order.front(), options.pose_graph_iterations, &poses);
      slam::ApplyKeyframePoses(poses, &w.wm);
    }
    st.pose_graph = graph;
    // 4. Fusion: each inlier's query keypoint observes the older point.
    std::map<int64_t, int64_t> replaced;
    auto resolve = [&](int64_t p) {
      while (replaced.count(p)) p = replaced[p];
      return p;
    };
    for (const Verified& v : accepted) {
      slam::Keyframe& q = w.wm.keyframes.at(v.record.query_kf);
      for (const Match& m : v.inliers) {
        const int64_t keep = resolve(m.point);
        if (!w.wm.landmarks.count(keep)) continue;
        const int64_t own = q.point_ids[static_cast<size_t>(m.query_kp)];
        if (own == keep) continue;
        if (own >= 0 && w.wm.landmarks.count(own)) {
          if (w.wm.landmarks.at(own).observations.count(w.wm.landmarks.at(keep).first_keyframe)) continue;
          w.wm.ReplaceLandmark(own, keep);
          replaced[own] = keep;
        } else if (!w.wm.landmarks.at(keep).observations.count(q.id)) {
          w.wm.AddObservation(keep, q.id, m.query_kp);
        } else {
          continue;
        }
        ++st.fused;
      }
    }
    for (const auto& [id, kf] : w.wm.keyframes) w.wm.UpdateCovisibility(id);
  }
  st.ms_pose_graph = MsSince(t0);

  // 6. Global BA.
  t0 = Clock::now();
  st.error_before_px = MeanReprojectionError(w);
  const bool run_ba = !accepted.empty() || options.ba_without_loops || !options.loops;
  if (!run_ba) out.log.push_back("no loop accepted: the map is kept as tracked (refine.ba_without_loops to re-solve it)");
  st.ba_wanted = run_ba && options.ba_iterations > 0 && w.wm.keyframes.size() >= 2;
  if (st.ba_wanted && options.ba_backend == "ceres") {
    st.ba_backend = "ceres";
    const slam::ObservationModel model(*w.camera, slam_options, 0.0);
    const slam::LocalBaStats ba =
        slam::GlobalBundleAdjust(model, slam_options, options.ba_iterations, &w.wm, nullptr, options.ba_threads);
    st.ba_observations = ba.observations;
    st.ba_removed = ba.removed_observations;
    st.error_after_px = MeanReprojectionError(w);
    if (!std::isfinite(st.error_after_px) ||
        st.error_after_px > options.max_error_growth * std::max(st.error_before_px, 0.5))
      throw RuntimeError(fmt::format("global BA diverged: mean reprojection error {:.3f} -> {:.3f} px "
                                     "(limit x{:.2f}); the map is left as it was",
                                     st.error_before_px, st.error_after_px, options.max_error_growth));
  } else {
    st.error_after_px = st.error_before_px;  // no BA: the map's error is unchanged
  }
  st.ms_ba = MsSince(t0);

  // The refined map: the input's keyframes (keypoints replaced where ORB was extracted)
  // with the new poses and links, and the points that remain.
  out.map = map;
  out.map.points.clear();
  for (MapKeyframe& mk : out.map.keyframes) {
    const slam::Keyframe& kf = w.wm.keyframes.at(mk.id);
    mk.T_world_cam = kf.T_wc;
    std::vector<MapKeypoint> kps(kf.keypoints.size());
    for (size_t i = 0; i < kps.size(); ++i) {
      kps[i].u = kf.keypoints[i].pt.x;
      kps[i].v = kf.keypoints[i].pt.y;
      kps[i].depth_m = kf.depth[i];
      kps[i].octave = kf.keypoints[i].octave;
      kps[i].point_id = kf.point_ids[i];
    }
    mk.keypoints = std::move(kps);
    mk.descriptors.resize(static_cast<size_t>(kf.descriptors.rows));
    for (int r = 0; r < kf.descriptors.rows; ++r) std::memcpy(mk.descriptors[static_cast<size_t>(r)].data(), kf.descriptors.ptr(r), 32);
  }
  for (const auto& [id, lm] : w.wm.landmarks) {
    MapPoint p;
    p.id = id;
    p.position = lm.p_w;
    p.rgb = lm.rgb;
    p.descriptor = lm.descriptor;
    double sum = 0;
    int n = 0;
    for (const auto& [kf_id, kp] : lm.observations) {
      p.observations.push_back({kf_id, kp});
      const slam::Keyframe& kf = w.wm.keyframes.at(kf_id);
      Eigen::Vector2d uv;
      if (w.camera->Project(kf.T_wc.inverse() * lm.p_w, &uv)) {
        const cv::Point2f& pt = kf.keypoints[static_cast<size_t>(kp)].pt;
        sum += (uv - Eigen::Vector2d(pt.x, pt.y)).norm();
        ++n;
      }
    }
    p.error_px = n ? sum / n : 0;
    out.map.points.push_back(std::move(p));
  }
  // Keypoints whose point left: unlinked (Validate needs the links to agree).
  std::set<int64_t> kept;
  for (const MapPoint& p : out.map.points) kept.insert(p.id);
  for (MapKeyframe& mk : out.map.keyframes)
    for (MapKeypoint& k : mk.keypoints)
      if (k.point_id >= 0 && !kept.count(k.point_id)) k.point_id = -1;
  out.map.Validate();
  st.points_after = static_cast<int>(out.map.points.size());
  if (st.ba_backend == "ceres")
    out.log.push_back(fmt::format("global BA: mean reprojection error {:.3f} -> {:.3f} px, {} observations removed",
                                  st.error_before_px, st.error_after_px, st.ba_removed));
  return out;
}

Trajectory CorrectTrajectory(const Trajectory& trajectory, const Map& before, const Map& after) {
  // Per keyframe (time order): the world correction new_from_old.
  std::vector<std::pair<TimeNs, SE3>> corrections;
  std::map<int64_t, const MapKeyframe*> new_kf;
  for (const MapKeyframe& k : after.keyframes) new_kf[k.id] = &k;
  for (const MapKeyframe& k : before.keyframes) {
    const auto it = new_kf.find(k.id);
    if (it == new_kf.end()) continue;
    corrections.emplace_back(k.t_ns, it->second->T_world_cam * k.T_world_cam.inverse());
  }
  std::sort(corrections.begin(), corrections.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Trajectory out = trajectory;
  if (corrections.empty()) return out;
  for (TrajectoryPose& p : out.poses) {
    const auto hi = std::lower_bound(corrections.begin(), corrections.end(), p.t_ns,
                                     [](const auto& c, TimeNs t) { return c.first < t; });
    SE3 C;
    if (hi == corrections.begin()) {
      C = hi->second;
    } else if (hi == corrections.end()) {
      C = std::prev(hi)->second;
    } else {
      const auto lo = std::prev(hi);
      C = InterpolatePose(lo->first, lo->second, hi->first, hi->second, p.t_ns);
    }
    p.world_from_body = C * p.world_from_body;
    if (p.velocity_in_world) p.velocity_in_world = C.rotation() * *p.velocity_in_world;
  }
  return out;
}

}  // namespace inspectmap
