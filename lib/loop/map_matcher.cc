// Matching images against a saved map (see map_matcher.h).
#include "loop/map_matcher.h"
#include "util/stopwatch.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <opencv2/calib3d.hpp>
#include <set>

#include "export/map_cloud.h"
#include "features/orb_extractor.h"
#include "io/image_io.h"
#include "slam/observation.h"
#include "util/error.h"

namespace inspectmap {

void LoopVerifyOptions::Check(const std::string& p) const {
  CheckOption(min_matches >= 6, (p + "min_matches").c_str(), "must be >= 6 (PnP needs them)");
  CheckOption(max_hamming >= 1 && max_hamming <= 256, (p + "max_hamming").c_str(), "must be in 1..256");
  CheckOption(ratio > 0 && ratio <= 1, (p + "ratio").c_str(), "must be in (0, 1]");
  CheckOption(ransac_px > 0, (p + "ransac_px").c_str(), "must be > 0");
  CheckOption(ransac_iterations >= 10, (p + "ransac_iterations").c_str(), "must be >= 10");
  CheckOption(search_radius_px > 0, (p + "search_radius_px").c_str(), "must be > 0");
  CheckOption(local_map_keyframes >= 0, (p + "local_map_keyframes").c_str(), "must be >= 0");
  CheckOption(min_inliers >= 6, (p + "min_inliers").c_str(), "must be >= 6");
  CheckOption(depth_tolerance > 0, (p + "depth_tolerance").c_str(), "must be > 0");
  CheckOption(min_depth_agreement >= 0 && min_depth_agreement <= 1, (p + "min_depth_agreement").c_str(), "must be in [0, 1]");
  CheckOption(max_tilt_deg > 0, (p + "max_tilt_deg").c_str(), "must be > 0");
  CheckOption(min_point_observations >= 1, (p + "min_point_observations").c_str(), "must be >= 1");
}

namespace {

using Clock = std::chrono::steady_clock;
SE3 FromCv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = R.at<double>(i, j);
  return SE3(Eigen::Quaterniond(r).normalized(), Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

double MeanFocal(const CameraModel& c) { return 0.5 * (c.fx() + c.fy()); }

}  // namespace

std::vector<place::Descriptor> LoadedMap::BowDescriptors(int64_t kf) const {
  return OrbDescriptorRows(wm.keyframes.at(kf).descriptors, bow_keypoints.at(kf));
}

void PrepareQuery(const CameraModel& camera, slam::Keyframe* q) {
  const size_t n = q->keypoints.size();
  q->normalised.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2f& pt = q->keypoints[i].pt;
    const Eigen::Vector3d ray = camera.Unproject(Eigen::Vector2d(pt.x, pt.y));
    q->normalised[i] = ray.z() > 1e-9 ? Eigen::Vector2d(ray.head<2>() / ray.z()) : Eigen::Vector2d(1e6, 1e6);
  }
  if (q->depth.size() != n) q->depth.assign(n, 0.f);
  if (q->point_ids.size() != n) q->point_ids.assign(n, -1);
}

LoadedMap LoadMapForMatching(const Map& map, const std::vector<std::filesystem::path>& image_roots,
                             std::vector<std::string>* log) {
  if (map.keyframes.empty()) throw InputError("map has no keyframes: nothing to match against");
  LoadedMap w;
  const MapCamera* cam = map.FindCamera(map.keyframes.front().camera_id);
  if (!cam) throw InputError("map: keyframe " + std::to_string(map.keyframes.front().id) + " names a missing camera");
  for (const MapKeyframe& k : map.keyframes)
    if (k.camera_id != cam->id)
      throw InputError("map: keyframes of several cameras (" + std::to_string(cam->id) + ", " +
                       std::to_string(k.camera_id) + "): one camera is supported");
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
      // ORB detections for the bag of words, then the map's own keypoints described
      // where they are (they keep their measurement and point); a linked keypoint too
      // close to the border for a descriptor takes its point's.
      const FeatureSet fs = orb->Extract(image);
      std::vector<cv::Point2f> linked_pts;
      std::vector<const MapKeypoint*> linked;
      for (const MapKeypoint& k : kps)
        if (k.point_id >= 0) linked_pts.emplace_back(k.u, k.v), linked.push_back(&k);
      const FeatureSet own = orb->Describe(image, linked_pts);
      std::vector<MapKeypoint> merged;
      merged.reserve(fs.keypoints.size() + linked.size());
      for (const cv::KeyPoint& k : fs.keypoints) {
        MapKeypoint m;
        m.u = k.pt.x, m.v = k.pt.y, m.octave = k.octave;
        merged.push_back(m);
      }
      std::vector<char> described(linked.size(), 0);
      for (const cv::KeyPoint& k : own.keypoints) {
        described[static_cast<size_t>(k.class_id)] = 1;
        merged.push_back(*linked[static_cast<size_t>(k.class_id)]);
      }
      bow_n = static_cast<int>(merged.size());
      std::vector<place::Descriptor> extra;
      for (size_t i = 0; i < linked.size(); ++i) {
        if (described[i]) continue;
        merged.push_back(*linked[i]);
        const auto it = points.find(linked[i]->point_id);
        extra.push_back(it != points.end() ? it->second->descriptor : place::Descriptor{});
      }
      desc.create(static_cast<int>(merged.size()), 32, CV_8U);
      for (int r = 0; r < fs.descriptors.rows; ++r) std::memcpy(desc.ptr(r), fs.descriptors.ptr(r), 32);
      for (int r = 0; r < own.descriptors.rows; ++r) std::memcpy(desc.ptr(fs.descriptors.rows + r), own.descriptors.ptr(r), 32);
      for (size_t e = 0; e < extra.size(); ++e) std::memcpy(desc.ptr(bow_n + static_cast<int>(e)), extra[e].data(), 32);
      kps = std::move(merged);
    }
    kf.descriptors = desc;
    const size_t n = kps.size();
    kf.keypoints.resize(n);
    kf.depth.resize(n);
    kf.point_ids.resize(n);
    kf.rgb.assign(n, {128, 128, 128});
    for (size_t i = 0; i < n; ++i) {
      const MapKeypoint& k = kps[i];
      kf.keypoints[i] = cv::KeyPoint(k.u, k.v, 31.f * static_cast<float>(std::pow(1.2, k.octave)), -1, 0, k.octave);
      kf.depth[i] = k.depth_m;
    }
    PrepareQuery(*w.camera, &kf);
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

void BuildPlaces(LoadedMap* w, const std::string& vocabulary_file, const place::VocabularyOptions& training,
                 int levels_up) {
  auto t0 = Clock::now();
  std::vector<std::vector<place::Descriptor>> descs(w->order.size());
  for (size_t i = 0; i < w->order.size(); ++i) descs[i] = w->BowDescriptors(w->order[i]);
  if (!vocabulary_file.empty()) {
    w->vocabulary = place::Vocabulary::Read(vocabulary_file);
    w->vocabulary_source = vocabulary_file;
  } else {
    w->vocabulary = place::Vocabulary::Train(descs, training);
    w->vocabulary_source = "trained from the run";
  }
  w->ms_vocabulary = MsSince(t0);
  t0 = Clock::now();
  w->bows.assign(w->order.size(), {});
  w->features.assign(w->order.size(), {});
  w->index_of.clear();
  for (size_t i = 0; i < w->order.size(); ++i) {
    w->bows[i] = w->vocabulary.Transform(descs[i], &w->features[i], levels_up);
    w->index_of[w->order[i]] = static_cast<int>(i);
  }
  w->ms_bow = MsSince(t0);
}

std::vector<int64_t> CovisibleKeyframes(const slam::WorkingMap& wm, int64_t id, int min_shared, int n) {
  // WorkingMap::BestCovisible's order (the most sharing first), cut at min_shared.
  std::vector<int64_t> out = wm.BestCovisible(id, n);
  const auto& covisible = wm.keyframes.at(id).covisible;
  const auto below = std::find_if(out.begin(), out.end(), [&](int64_t o) { return covisible.at(o) < min_shared; });
  out.erase(below, out.end());
  return out;
}

// The query's keypoints in the core's cell index, and the widest window any octave needs.
struct PoseMatcher::QueryCells {
  slam::KeypointCells cells;
  double max_radius = 0;
};

PoseMatcher::PoseMatcher(const LoadedMap& map, const LoopVerifyOptions& options, int covisibility_min)
    : map_(map), v_(options), covisibility_min_(covisibility_min) {}

std::vector<int64_t> PoseMatcher::LocalPoints(int64_t c_id) const {
  std::set<int64_t> local;
  std::vector<int64_t> kfs = CovisibleKeyframes(map_.wm, c_id, covisibility_min_, v_.local_map_keyframes);
  kfs.push_back(c_id);
  for (int64_t k : kfs)
    for (int64_t pid : map_.wm.keyframes.at(k).point_ids)
      if (pid >= 0 && static_cast<int>(map_.wm.landmarks.at(pid).observations.size()) >= v_.min_point_observations)
        local.insert(pid);
  return {local.begin(), local.end()};
}

PoseMatch PoseMatcher::Verify(const slam::Keyframe& q, const CameraModel& camera, const place::FeatureVector& fq,
                              int64_t c_id, bool gravity_aligned) const {
  PoseMatch out;
  const slam::Keyframe& c = map_.wm.keyframes.at(c_id);
  // 1. Matches within shared vocabulary nodes: query keypoint -> candidate point.
  std::map<int64_t, std::pair<int, int>> by_point;  // point -> (query kp, distance)
  const place::FeatureVector& fc = map_.FeaturesOf(c_id);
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
        if (pid < 0 ||
            static_cast<int>(map_.wm.landmarks.at(pid).observations.size()) < v_.min_point_observations)
          continue;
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
  std::vector<PointMatch> matches;
  std::set<int> used_kp;
  for (const auto& [pid, m] : by_point)
    if (used_kp.insert(m.first).second) matches.push_back({m.first, pid});
  out.matches = static_cast<int>(matches.size());
  if (static_cast<int>(matches.size()) < v_.min_matches) {
    out.reason = "few descriptor matches";
    return out;
  }

  // 2. PnP-RANSAC on normalised coordinates.
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const PointMatch& m : matches) {
    const Eigen::Vector3d& p = map_.wm.landmarks.at(m.point).p_w;
    const Eigen::Vector2d& x = q.normalised[static_cast<size_t>(m.query_kp)];
    obj.emplace_back(p.x(), p.y(), p.z());
    img.emplace_back(x.x(), x.y());
  }
  cv::Mat rvec, tvec;
  std::vector<int> inl;
  cv::setRNGSeed(static_cast<int>(q.id * 7919 + c_id));
  const bool ok = cv::solvePnPRansac(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, false,
                                     v_.ransac_iterations, v_.ransac_px / MeanFocal(camera), 0.99, inl,
                                     cv::SOLVEPNP_EPNP);
  if (!ok || static_cast<int>(inl.size()) < v_.min_matches / 2) {
    out.reason = "PnP-RANSAC failed";
    return out;
  }
  // 3. The candidate's local map projected, the pose refitted; 4. depths agree.
  out = Refine(q, camera, LocalPoints(c_id), FromCv(rvec, tvec), v_.min_inliers, out);
  if (!out.accepted) return out;
  if (gravity_aligned) {
    const Eigen::Vector3d up_loop = out.T_wc.rotation().inverse() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_odo = q.T_wc.rotation().inverse() * Eigen::Vector3d::UnitZ();
    const double tilt = std::acos(std::clamp(up_loop.dot(up_odo), -1.0, 1.0)) * 180.0 / M_PI;
    if (tilt > v_.max_tilt_deg) {
      out.accepted = false;
      out.reason = fmt::format("tilt {:.1f} deg from the odometry's", tilt);
      return out;
    }
  }
  // The query's scale relative to its own points (monocular maps drift in scale): the
  // median ratio of each inlier's depth from the matched pose to the depth of the query
  // keypoint's own point from q.T_wc.
  const SE3 T_cw = out.T_wc.inverse();
  std::vector<double> ratios;
  for (const PointMatch& m : out.inlier_matches) {
    const int64_t own = q.point_ids[static_cast<size_t>(m.query_kp)];
    if (own < 0 || !map_.wm.landmarks.count(own)) continue;
    const double z_odo = (q.T_wc.inverse() * map_.wm.landmarks.at(own).p_w).z();
    const double z_loop = (T_cw * map_.wm.landmarks.at(m.point).p_w).z();
    if (z_odo > 1e-6 && z_loop > 1e-6) ratios.push_back(z_loop / z_odo);
  }
  if (ratios.size() >= 5) {
    std::nth_element(ratios.begin(), ratios.begin() + static_cast<long>(ratios.size() / 2), ratios.end());
    out.scale = ratios[ratios.size() / 2];
  }
  return out;
}

PoseMatch PoseMatcher::Track(const slam::Keyframe& q, const CameraModel& camera, int64_t c_id, const SE3& T_wc_guess,
                             int min_inliers) const {
  cv::setRNGSeed(static_cast<int>(q.id * 7919 + c_id));
  return Refine(q, camera, LocalPoints(c_id), T_wc_guess.inverse(), min_inliers, PoseMatch{});
}

PoseMatch PoseMatcher::Refine(const slam::Keyframe& q, const CameraModel& camera, const std::vector<int64_t>& points,
                              SE3 T_cw, int min_inliers, PoseMatch out) const {
  // The local map projected into the query, matched in a window; the pose refitted on
  // the matches twice, keeping those within the chi-square bound.
  QueryCells index;
  index.cells.Build(q.keypoints, camera.width(), camera.height());
  for (const cv::KeyPoint& kp : q.keypoints)
    index.max_radius = std::max(index.max_radius, v_.search_radius_px * std::pow(1.2, kp.octave));
  std::vector<PointMatch> found;
  for (int round = 0; round < 2; ++round) {
    found = ProjectionSearch(q, camera, index, points, T_cw);
    if (round == 0 && out.matches == 0) out.matches = static_cast<int>(found.size());
    if (static_cast<int>(found.size()) < min_inliers) {
      out.reason = "few points found by projection";
      out.inliers = static_cast<int>(found.size());
      return out;
    }
    T_cw = RefitPose(q, camera, found, T_cw);
    found = Inliers(q, camera, found, T_cw);
  }
  out.inliers = static_cast<int>(found.size());
  if (static_cast<int>(found.size()) < min_inliers) {
    out.reason = "few inliers";
    return out;
  }
  // Measured depths of the query agree with the pose.
  int with_depth = 0, agree = 0;
  for (const PointMatch& m : found) {
    const double d = q.depth[static_cast<size_t>(m.query_kp)];
    if (d <= 0) continue;
    ++with_depth;
    const double z = (T_cw * map_.wm.landmarks.at(m.point).p_w).z();
    agree += std::abs(d - z) <= v_.depth_tolerance * z;
  }
  if (with_depth >= 10 && agree < v_.min_depth_agreement * with_depth) {
    out.reason = fmt::format("depths disagree ({} of {})", agree, with_depth);
    return out;
  }
  out.accepted = true;
  out.reason.clear();
  out.T_wc = T_cw.inverse();
  out.inlier_matches = std::move(found);
  return out;
}

std::vector<PointMatch> PoseMatcher::ProjectionSearch(const slam::Keyframe& q, const CameraModel& camera,
                                                      const QueryCells& index, const std::vector<int64_t>& points,
                                                      const SE3& T_cw) const {
  std::map<int, std::pair<int64_t, int>> best;  // query kp -> (point, distance)
  for (int64_t pid : points) {
    const slam::Landmark& lm = map_.wm.landmarks.at(pid);
    const Eigen::Vector3d pc = T_cw * lm.p_w;
    Eigen::Vector2d uv;
    if (pc.z() <= 0.05 || !camera.Project(pc, &uv) || !camera.InImage(uv)) continue;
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
  std::vector<PointMatch> out;
  for (const auto& [pid, kd] : by_point) out.push_back({kd.first, pid});
  std::sort(out.begin(), out.end(), [](const PointMatch& a, const PointMatch& b) { return a.query_kp < b.query_kp; });
  return out;
}

SE3 PoseMatcher::RefitPose(const slam::Keyframe& q, const CameraModel& camera, const std::vector<PointMatch>& m,
                           const SE3& T_cw) const {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const PointMatch& x : m) {
    const Eigen::Vector3d& p = map_.wm.landmarks.at(x.point).p_w;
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
  if (!cv::solvePnPRansac(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec, true, v_.ransac_iterations,
                          v_.ransac_px / MeanFocal(camera), 0.99, inl, cv::SOLVEPNP_ITERATIVE))
    return T_cw;
  return FromCv(rvec, tvec);
}

std::vector<PointMatch> PoseMatcher::Inliers(const slam::Keyframe& q, const CameraModel& camera,
                                             const std::vector<PointMatch>& m, const SE3& T_cw) const {
  std::vector<PointMatch> out;
  for (const PointMatch& x : m) {
    const Eigen::Vector3d pc = T_cw * map_.wm.landmarks.at(x.point).p_w;
    Eigen::Vector2d uv;
    if (pc.z() <= 0 || !camera.Project(pc, &uv)) continue;
    const cv::KeyPoint& kp = q.keypoints[static_cast<size_t>(x.query_kp)];
    const double sigma = std::pow(1.2, kp.octave);
    if ((uv - Eigen::Vector2d(kp.pt.x, kp.pt.y)).squaredNorm() <= slam::kChi2Mono * sigma * sigma) out.push_back(x);
  }
  return out;
}

int64_t PoseMatcher::BestKeyframe(const std::vector<PointMatch>& matches) const {
  std::map<int64_t, int> votes;
  for (const PointMatch& m : matches) {
    const auto it = map_.wm.landmarks.find(m.point);
    if (it == map_.wm.landmarks.end()) continue;
    for (const auto& [kf, kp] : it->second.observations) ++votes[kf];
  }
  int64_t best = -1;
  int best_n = 0;
  for (const auto& [kf, n] : votes)
    if (n > best_n) best_n = n, best = kf;
  return best;
}


double MeanReprojectionError(const LoadedMap& w) {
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

Map ToExchangeMap(const LoadedMap& w, const Map& original) {
  Map out = original;
  out.points.clear();
  for (MapKeyframe& mk : out.keyframes) {
    const slam::Keyframe& kf = w.wm.keyframes.at(mk.id);
    mk.T_world_cam = kf.T_wc;
    slam::ExportKeypoints(kf, &mk);
  }
  for (const auto& [id, lm] : w.wm.landmarks) {
    MapPoint p = slam::ExportLandmark(id, lm);
    double sum = 0;
    int n = 0;
    for (const auto& [kf_id, kp] : lm.observations) {
      const slam::Keyframe& kf = w.wm.keyframes.at(kf_id);
      Eigen::Vector2d uv;
      if (w.camera->Project(kf.T_wc.inverse() * lm.p_w, &uv)) {
        const cv::Point2f& pt = kf.keypoints[static_cast<size_t>(kp)].pt;
        sum += (uv - Eigen::Vector2d(pt.x, pt.y)).norm();
        ++n;
      }
    }
    p.error_px = n ? sum / n : 0;
    out.points.push_back(std::move(p));
  }
  // Keypoints whose point left: unlinked (Validate needs the links to agree).
  std::set<int64_t> kept;
  for (const MapPoint& p : out.points) kept.insert(p.id);
  for (MapKeyframe& mk : out.keyframes)
    for (MapKeypoint& k : mk.keypoints)
      if (k.point_id >= 0 && !kept.count(k.point_id)) k.point_id = -1;
  return out;
}

}  // namespace inspectmap
