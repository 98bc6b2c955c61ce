// Merging the maps of several runs (see merge.h).
#include "loop/merge.h"
#include "util/stopwatch.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <Eigen/SVD>

#include "geometry/align.h"
#include "loop/refine.h"
#include "slam/local_ba.h"
#include "slam/observation.h"
#include "slam/slam_run.h"
#include "util/error.h"

namespace inspectmap {

void MergeOptions::Check() const {
  vocabulary_training.Check();
  verify.Check("verify.");
  CheckOption(direct_index_levels_up >= 0 && direct_index_levels_up <= 8, "direct_index_levels_up", "must be in 0..8");
  CheckOption(covisibility_min >= 1, "covisibility_min", "must be >= 1");
  CheckOption(max_candidates >= 1, "max_candidates", "must be >= 1");
  CheckOption(alignment == "auto" || alignment == "se3" || alignment == "sim3" || alignment == "none", "alignment",
              "must be auto, se3, sim3 or none");
  CheckOption(min_agreeing_keyframes >= 3, "min_agreeing_keyframes", "must be >= 3");
  CheckOption(agree_m > 0, "agree_m", "must be > 0");
  CheckOption(ransac_iterations >= 1, "ransac_iterations", "must be >= 1");
  CheckOption(ba_iterations >= 0, "ba_iterations", "must be >= 0");
  CheckOption(ba_threads >= 1 && ba_threads <= 64, "ba_threads", "must be in 1..64");
  CheckOption(max_error_growth > 0, "max_error_growth", "must be > 0");
  CheckOption(std::isfinite(odometry_sigma_m), "odometry_sigma_m", "must be finite");
  CheckOption(odometry_sigma_ratio >= 0, "odometry_sigma_ratio", "must be >= 0");
  CheckOption(odometry_sigma_deg > 0, "odometry_sigma_deg", "must be > 0");
}

namespace {

using Clock = std::chrono::steady_clock;
SE3 Apply(const Sim3& S, const SE3& T) { return SE3(S.rotation() * T.rotation(), S * T.translation()); }

std::string CameraText(const MapCamera& c) {
  return fmt::format("{} {}x{} f {:.2f}/{:.2f} c {:.2f}/{:.2f}", c.model, c.width, c.height, c.fx, c.fy, c.cx, c.cy);
}

bool SameCamera(const MapCamera& a, const MapCamera& b) {
  auto near = [](double x, double y) { return std::abs(x - y) <= 0.01 * std::max(std::abs(x), std::abs(y)); };
  return a.model == b.model && a.width == b.width && a.height == b.height && near(a.fx, b.fx) && near(a.fy, b.fy) &&
         near(a.cx, b.cx) && near(a.cy, b.cy);
}

std::string SystemOf(const Map& m) {
  const auto it = m.metadata.find("system");
  return it == m.metadata.end() ? "" : it->second;
}

}  // namespace

Trajectory MoveTrajectory(const Trajectory& trajectory, const Sim3& S) {
  Trajectory out = trajectory;
  for (TrajectoryPose& p : out.poses) {
    p.world_from_body = Apply(S, p.world_from_body);
    if (p.velocity_in_world) p.velocity_in_world = S.scale() * (S.rotation() * *p.velocity_in_world);
  }
  return out;
}

Trajectory MergedRoute(const Trajectory& trajectory, const MergeRunReport& run, const Map& merged) {
  return CorrectTrajectory(MoveTrajectory(trajectory, run.map_from_run), run.moved, merged);
}

namespace {

// Keyframe ids, stamps and poses (what CorrectTrajectory reads).
Map PosesOnly(const std::vector<MapKeyframe>& keyframes, size_t first) {
  Map m;
  for (size_t i = first; i < keyframes.size(); ++i) {
    MapKeyframe k;
    k.id = keyframes[i].id;
    k.t_ns = keyframes[i].t_ns;
    k.T_world_cam = keyframes[i].T_world_cam;
    m.keyframes.push_back(k);
  }
  return m;
}

// The odometry priors of the global BA (MergeOptions::odometry_sigma_m): each keyframe of
// a run (in order) without a constraint gets one to its predecessor, measured by their
// current relative pose. Returns how many were added.
int AddOdometryPriors(const std::vector<int64_t>& run_keyframes, const MergeOptions& o, slam::WorkingMap* wm) {
  if (o.odometry_sigma_m <= 0) return 0;
  int added = 0;
  const double sr = o.odometry_sigma_deg * M_PI / 180.0;
  for (size_t i = 1; i < run_keyframes.size(); ++i) {
    auto prev = wm->keyframes.find(run_keyframes[i - 1]);
    auto kf = wm->keyframes.find(run_keyframes[i]);
    if (prev == wm->keyframes.end() || kf == wm->keyframes.end() || kf->second.dense_reference >= 0 ||
        kf->second.wheel)
      continue;
    const SE3 step = prev->second.T_wc.inverse() * kf->second.T_wc;
    const double st = o.odometry_sigma_m + o.odometry_sigma_ratio * step.translation().norm();
    Eigen::Matrix<double, 6, 1> d;
    d << Eigen::Vector3d::Constant(1.0 / (st * st)), Eigen::Vector3d::Constant(1.0 / (sr * sr));
    kf->second.dense_reference = prev->first;
    kf->second.T_ref_kf = step;
    kf->second.dense_information = d.asDiagonal();
    ++added;
  }
  return added;
}

}  // namespace

MergeResult MergeMaps(const std::vector<Map>& maps, const std::vector<std::string>& names,
                      const std::vector<std::vector<std::filesystem::path>>& image_roots, const MergeOptions& o,
                      std::vector<std::optional<slam::SavedRunWheels>> wheels) {
  o.Check();
  if (maps.empty()) throw InputError("merge: no maps given");
  if (names.size() != maps.size() || image_roots.size() != maps.size() ||
      !(wheels.empty() || wheels.size() == maps.size()))
    throw InputError("merge: one name and one list of image folders (and of wheels, if any) per map");
  wheels.resize(maps.size());
  MergeResult out;
  Map merged = maps.front();
  if (merged.keyframes.empty()) throw InputError(names.front() + ": the first map has no keyframes");
  const MapCamera* cam0 = merged.FindCamera(merged.keyframes.front().camera_id);
  if (!cam0) throw InputError(names.front() + ": keyframe names a missing camera");
  const MapCamera camera = *cam0;
  std::vector<std::filesystem::path> all_roots;
  for (const auto& r : image_roots) all_roots.insert(all_roots.end(), r.begin(), r.end());
  MergeRunReport first;
  first.name = names.front();
  first.keyframes = static_cast<int>(merged.keyframes.size());
  first.merged = true;
  first.moved = PosesOnly(merged.keyframes, 0);
  out.runs.push_back(first);
  std::vector<std::pair<int64_t, int64_t>> fuse;  // (map point kept, moved run point)
  std::vector<size_t> fuse_run;                   // run of each pair
  const auto t_loc = Clock::now();
  for (size_t r = 1; r < maps.size(); ++r) {
    const Map& B = maps[r];
    MergeRunReport rep;
    rep.name = names[r];
    rep.keyframes = static_cast<int>(B.keyframes.size());
    if (B.keyframes.empty()) {
      rep.reason = "no keyframes";
      out.runs.push_back(rep);
      continue;
    }
    for (const MapKeyframe& k : B.keyframes) {
      const MapCamera* c = B.FindCamera(k.camera_id);
      if (!c) throw InputError(names[r] + ": keyframe " + std::to_string(k.id) + " names a missing camera");
      if (!SameCamera(*c, camera))
        throw InputError(fmt::format("merge: {} was made with another camera ({}) than {} ({}); merge handles runs "
                                     "of one camera model",
                                     names[r], CameraText(*c), names.front(), CameraText(camera)));
    }
    // The map so far, with its places; the run's keyframes as queries.
    LoadedMap A = LoadMapForMatching(merged, all_roots, &out.log);
    BuildPlaces(&A, o.vocabulary, o.vocabulary_training, o.direct_index_levels_up);
    place::Database db;
    for (const place::BowVector& b : A.bows) db.Add(b);
    const PoseMatcher matcher(A, o.verify, o.covisibility_min);
    LoadedMap Bw = LoadMapForMatching(B, image_roots[r], &out.log);
    struct Hit {
      int64_t kf;
      SE3 T_map_cam;
      std::vector<std::pair<int64_t, int64_t>> pairs;  // (map point, run point)
    };
    std::vector<Hit> hits;
    const bool with_scale =
        o.alignment == "sim3" || (o.alignment == "auto" && (SystemOf(merged) == "mono" || SystemOf(B) == "mono"));
    for (int64_t id : Bw.order) {
      const slam::Keyframe& own = Bw.wm.keyframes.at(id);
      slam::Keyframe q = own;
      q.point_ids.assign(q.keypoints.size(), -1);  // the run's ids mean nothing in the map
      if (with_scale) q.depth.assign(q.keypoints.size(), 0.f);  // nor its depths when the units differ
      place::FeatureVector fq;
      const place::BowVector bow = A.vocabulary.Transform(Bw.BowDescriptors(id), &fq, o.direct_index_levels_up);
      for (const auto& [entry, score] : db.Query(bow, o.max_candidates)) {
        const PoseMatch m = matcher.Verify(q, *Bw.camera, fq, A.order[static_cast<size_t>(entry)]);
        if (!m.accepted) continue;
        Hit h{id, m.T_wc, {}};
        for (const PointMatch& pm : m.inlier_matches) {
          const int64_t run_point = own.point_ids[static_cast<size_t>(pm.query_kp)];
          if (run_point >= 0) h.pairs.emplace_back(pm.point, run_point);
        }
        hits.push_back(std::move(h));
        break;
      }
    }
    rep.localised = static_cast<int>(hits.size());
    // The alignment: RANSAC over triplets of localised keyframes (run position -> map
    // position), refitted on those that agree.
    std::vector<Eigen::Vector3d> src, dst;
    for (const Hit& h : hits) {
      src.push_back(Bw.wm.keyframes.at(h.kf).T_wc.translation());
      dst.push_back(h.T_map_cam.translation());
    }
    auto agreeing = [&](const Sim3& S) {
      std::vector<size_t> in;
      for (size_t i = 0; i < src.size(); ++i)
        if ((S * src[i] - dst[i]).norm() <= o.agree_m) in.push_back(i);
      return in;
    };
    std::vector<size_t> best;
    Sim3 S;
    const bool given = o.alignment == "none";  // the run is in the map's frame already
    if (given) best = agreeing(S);
    if (!given && static_cast<int>(hits.size()) >= o.min_agreeing_keyframes) {
      std::mt19937 rng(1);  // drawn by modulo: the same samples under every standard library
      auto pick = [&] { return static_cast<size_t>(rng() % src.size()); };
      for (int it = 0; it < o.ransac_iterations; ++it) {
        const size_t a = pick(), b = pick(), c = pick();
        if (a == b || b == c || a == c) continue;
        try {
          const Sim3 T = AlignUmeyama({src[a], src[b], src[c]}, {dst[a], dst[b], dst[c]}, with_scale);
          std::vector<size_t> in = agreeing(T);
          if (in.size() > best.size()) best = std::move(in), S = T;
        } catch (const InputError&) {
        }
      }
      // Refit on the agreeing keyframes with their orientations too: the rotation is the
      // chordal mean of each keyframe's map_from_run rotation (positions alone leave it
      // loose over a short run), the scale Umeyama's, the translation the mean residual.
      for (int round = 0; round < 2 && best.size() >= 3; ++round) {
        std::vector<Eigen::Vector3d> s2, d2;
        Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
        for (size_t i : best) {
          s2.push_back(src[i]), d2.push_back(dst[i]);
          sum += (hits[i].T_map_cam.rotation() * Bw.wm.keyframes.at(hits[i].kf).T_wc.rotation().inverse()).matrix();
        }
        double scale = 1.0;
        if (with_scale) try {
            scale = AlignUmeyama(s2, d2, true).scale();
          } catch (const InputError&) {
            break;
          }
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
        if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
        const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
        Eigen::Vector3d t = Eigen::Vector3d::Zero();
        for (size_t k = 0; k < s2.size(); ++k) t += d2[k] - scale * (R * s2[k]);
        t /= static_cast<double>(s2.size());
        S = Sim3(scale, SO3(Eigen::Quaterniond(R).normalized()), t);
        best = agreeing(S);
      }
    }
    rep.agreeing = static_cast<int>(best.size());
    if (!given && rep.agreeing < o.min_agreeing_keyframes) {
      rep.reason = fmt::format("{} of {} keyframes localised in the map, {} agree on one alignment (at least {} needed)",
                               rep.localised, rep.keyframes, rep.agreeing, o.min_agreeing_keyframes);
      out.log.push_back(names[r] + ": not merged: " + rep.reason);
      out.runs.push_back(rep);
      continue;
    }
    rep.merged = true;
    rep.map_from_run = S;
    // The run moved into the map's frame and appended under fresh ids.
    int64_t max_kf = 0, max_pt = -1;
    for (const MapKeyframe& k : merged.keyframes) max_kf = std::max(max_kf, k.id);
    for (const MapPoint& p : merged.points) max_pt = std::max(max_pt, p.id);
    rep.keyframe_id_offset = max_kf + 1;
    rep.point_id_offset = max_pt + 1;
    const size_t first_new = merged.keyframes.size();
    for (MapKeyframe k : B.keyframes) {
      k.id += rep.keyframe_id_offset;
      k.camera_id = camera.id;
      k.T_world_cam = Apply(S, k.T_world_cam);
      if (k.constraint_reference >= 0) {
        k.constraint_reference += rep.keyframe_id_offset;
        k.reference_from_this = SE3(k.reference_from_this.rotation(), S.scale() * k.reference_from_this.translation());
        // Its information in the new units: the translation rows and columns [rho; phi]
        // divided by the scale.
        Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Identity();
        D.topLeftCorner<3, 3>() /= S.scale();
        k.constraint_information = D * k.constraint_information * D;
      }
      for (MapKeypoint& kp : k.keypoints) {
        if (kp.point_id >= 0) kp.point_id += rep.point_id_offset;
        if (with_scale) kp.depth_m = static_cast<float>(kp.depth_m * S.scale());
      }
      merged.keyframes.push_back(std::move(k));
    }
    rep.moved = PosesOnly(merged.keyframes, first_new);
    for (MapPoint p : B.points) {
      p.id += rep.point_id_offset;
      p.position = S * p.position;
      for (MapObservation& ob : p.observations) ob.keyframe_id += rep.keyframe_id_offset;
      merged.points.push_back(std::move(p));
    }
    int64_t max_line = -1;
    for (const MapLine& l : merged.lines) max_line = std::max(max_line, l.id);
    for (MapLine l : B.lines) {
      l.id += max_line + 1;
      l.start = S * l.start;
      l.end = S * l.end;
      merged.lines.push_back(l);
    }
    for (size_t i : best)
      for (const auto& [map_point, run_point] : hits[i].pairs) {
        fuse.emplace_back(map_point, run_point + rep.point_id_offset);
        fuse_run.push_back(out.runs.size());
      }
    merged.metadata["run" + std::to_string(r)] = names[r];
    out.log.push_back(fmt::format("{}: {} of {} keyframes localised, {} agree; alignment scale {:.4f}, translation "
                                  "[{:.3f}, {:.3f}, {:.3f}] m",
                                  names[r], rep.localised, rep.keyframes, rep.agreeing, S.scale(),
                                  S.translation().x(), S.translation().y(), S.translation().z()));
    out.runs.push_back(rep);
  }
  out.ms_localise = MsSince(t_loc);
  std::sort(merged.points.begin(), merged.points.end(), [](const MapPoint& a, const MapPoint& b) { return a.id < b.id; });
  merged.metadata["run0"] = names.front();
  merged.metadata["producer"] = "inspectmap merge";
  const bool any = std::any_of(out.runs.begin() + 1, out.runs.end(), [](const MergeRunReport& r) { return r.merged; });
  if (!any) {
    out.map = std::move(merged);
    return out;
  }
  // Fusion of the points both runs saw, then one BA over the union.
  const auto t_ba = Clock::now();
  LoadedMap U = LoadMapForMatching(merged, all_roots, &out.log);
  std::map<int64_t, int64_t> replaced;
  auto resolve = [&](int64_t p) {
    while (replaced.count(p)) p = replaced[p];
    return p;
  };
  for (size_t i = 0; i < fuse.size(); ++i) {
    const int64_t keep = resolve(fuse[i].first), other = resolve(fuse[i].second);
    if (keep == other || !U.wm.landmarks.count(keep) || !U.wm.landmarks.count(other)) continue;
    U.wm.ReplaceLandmark(other, keep);
    replaced[other] = keep;
    ++out.runs[fuse_run[i]].fused;
  }
  for (auto& [id, kf] : U.wm.keyframes) U.wm.UpdateCovisibility(id);
  out.error_before_px = MeanReprojectionError(U);
  out.error_after_px = out.error_before_px;
  if (o.ba_iterations > 0 && U.wm.keyframes.size() >= 2) {
    const SlamOptions so = SlamOptionsOfSystem(SystemOf(merged));
    const slam::ObservationModel model(*U.camera, so, 0.0);
    // Each free run's own terms: its wheel factors where it has wheels (the first such
    // run's calibration serves all: one robot), else odometry priors. A held reference
    // needs none (its keyframes do not move).
    slam::WheelBaTerms wheel_terms;
    bool with_wheels = false;
    for (size_t r = o.ba_hold_reference ? 1 : 0; r < out.runs.size(); ++r) {
      const MergeRunReport& run = out.runs[r];
      if (!run.merged) continue;
      std::vector<int64_t> ids;
      for (const MapKeyframe& k : run.moved.keyframes) ids.push_back(k.id);
      if (wheels[r]) {
        if (!with_wheels) wheel_terms = wheels[r]->Terms();
        with_wheels = true;
        out.wheel_factors += slam::AttachWheelFactors(*wheels[r], ids, &U.wm);
      }
      out.odometry_priors += AddOdometryPriors(ids, o, &U.wm);
    }
    std::set<int64_t> held;
    if (o.ba_hold_reference)
      for (const MapKeyframe& k : out.runs.front().moved.keyframes) held.insert(k.id);
    const slam::LocalBaStats ba = slam::GlobalBundleAdjust(model, so, o.ba_iterations, &U.wm,
                                                           with_wheels ? &wheel_terms : nullptr, o.ba_threads,
                                                           slam::BaLinearSolver::kAuto, held);
    out.ba_observations = ba.observations;
    out.ba_removed = ba.removed_observations;
    out.error_after_px = MeanReprojectionError(U);
    if (!std::isfinite(out.error_after_px) ||
        out.error_after_px > o.max_error_growth * std::max(out.error_before_px, 0.5))
      throw RuntimeError(fmt::format("merge: global BA diverged: mean reprojection error {:.3f} -> {:.3f} px",
                                     out.error_before_px, out.error_after_px));
  }
  out.ms_ba = MsSince(t_ba);
  out.map = ToExchangeMap(U, merged);
  out.map.Validate();
  out.log.push_back(fmt::format("fused {} point pairs; global BA: mean reprojection error {:.3f} -> {:.3f} px, {} "
                                "observations removed, {} odometry priors, {} wheel factors",
                                replaced.size(), out.error_before_px, out.error_after_px, out.ba_removed,
                                out.odometry_priors, out.wheel_factors));
  return out;
}

}  // namespace inspectmap
