// The offline loop closure and global BA (see refine.h).
#include "loop/refine.h"
#include "util/stopwatch.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <set>

#include "geometry/align.h"
#include "geometry/interpolation.h"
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
  verify.Check("verify.");
  CheckOption(pose_graph == "auto" || pose_graph == "se3" || pose_graph == "4dof" || pose_graph == "sim3",
              "pose_graph", "must be auto, se3, 4dof or sim3");
  CheckOption(loop_edge_weight > 0, "loop_edge_weight", "must be > 0");
  CheckOption(covisibility_edge_min >= 1, "covisibility_edge_min", "must be >= 1");
  CheckOption(pose_graph_iterations >= 1, "pose_graph_iterations", "must be >= 1");
  CheckOption(ba_iterations >= 0, "ba_iterations", "must be >= 0");
  CheckOption(ba_backend == "ceres" || ba_backend == "colmap", "ba_backend", "must be ceres or colmap");
  CheckOption(ba_threads >= 1 && ba_threads <= 64, "ba_threads", "must be in 1..64");
  CheckOption(slam::ParseBaLinearSolver(ba_solver).has_value(), "ba_solver",
              "must be auto, dense_schur, sparse_schur or iterative_schur");
  CheckOption(max_error_growth > 0, "max_error_growth", "must be > 0");
}

namespace {

using Clock = std::chrono::steady_clock;
struct Verified {
  LoopRecord record;
  std::vector<PointMatch> inliers;
  SE3 T_wc_query;  // the query camera in the candidate's map frame
};

// A loop candidate verified with the shared matcher (loop/map_matcher.h).
Verified VerifyLoop(const PoseMatcher& matcher, const LoadedMap& w, int64_t q_id, int64_t c_id, bool gravity_aligned) {
  const slam::Keyframe& q = w.wm.keyframes.at(q_id);
  const PoseMatch m = matcher.Verify(q, *w.camera, w.FeaturesOf(q_id), c_id, gravity_aligned);
  Verified out;
  out.record.query_kf = q_id;
  out.record.match_kf = c_id;
  out.record.matches = m.matches;
  out.record.inliers = m.inliers;
  out.record.accepted = m.accepted;
  out.record.reason = m.reason;
  if (m.accepted) {
    out.record.scale = m.scale;
    out.record.match_from_query = w.wm.keyframes.at(c_id).T_wc.inverse() * m.T_wc;
    out.inliers = m.inlier_matches;
    out.T_wc_query = m.T_wc;
  }
  return out;
}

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
                       const std::vector<std::filesystem::path>& image_roots, const RefineGroundTruth* gt,
                       const PhaseProgressFn& progress_fn, std::optional<slam::SavedRunWheels> wheels) {
  options.Check();
  auto progress = [&](const char* phase, size_t done, size_t total) {
    if (progress_fn) progress_fn(phase, static_cast<int64_t>(done), static_cast<int64_t>(total));
  };
  RefineResult out;
  RefineStats& st = out.stats;
  LoadedMap w = LoadMapForMatching(map, image_roots, &out.log);
  st.keyframes = static_cast<int>(w.order.size());
  st.points_before = static_cast<int>(w.wm.landmarks.size());
  st.descriptors = w.extracted ? "extracted" : "map";
  const auto sys_it = map.metadata.find("system");
  const std::string system = sys_it == map.metadata.end() ? "" : sys_it->second;
  const bool gravity_aligned = system == "vio";
  const bool monocular = system == "mono";  // wheel-mono is metric (the wheels give the scale)
  const SlamOptions slam_options = SlamOptionsOfSystem(system);

  // 1. Vocabulary and bags of words.
  progress("vocabulary", 0, 1);
  BuildPlaces(&w, options.vocabulary, options.vocabulary_training, options.direct_index_levels_up);
  progress("vocabulary", 1, 1);
  st.vocabulary = w.vocabulary_source;
  st.vocabulary_words = w.vocabulary.words();
  st.ms_vocabulary = w.ms_vocabulary;
  st.ms_bow = w.ms_bow;
  const std::vector<place::BowVector>& bows = w.bows;
  const std::map<int64_t, int>& index_of = w.index_of;
  auto t0 = Clock::now();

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
  const PoseMatcher matcher(w, options.verify, options.detection.covisibility_min);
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
    progress("candidates", i, w.order.size());
    const int64_t q_id = w.order[i];
    const slam::Keyframe& q = w.wm.keyframes.at(q_id);
    // The query's lowest score among its covisible keyframes (else its predecessor).
    double min_score = 1.0;
    std::vector<int64_t> neighbours = CovisibleKeyframes(w.wm, q_id, d.covisibility_min, d.covisible_for_score);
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
        for (int64_t k : CovisibleKeyframes(w.wm, c_id, d.covisibility_min, 10)) {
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
    progress("verification", i, w.order.size());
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
      Verified v = VerifyLoop(matcher, w, q_id, g.best_id, gravity_aligned);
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
  progress("pose graph", 0, 1);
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
        const Sim3 S_q(v.record.scale, v.T_wc_query.rotation(), v.T_wc_query.translation());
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
      for (const PointMatch& m : v.inliers) {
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
  progress("pose graph", 1, 1);

  // 6. Global BA.
  progress("bundle adjustment", 0, 1);
  t0 = Clock::now();
  st.error_before_px = MeanReprojectionError(w);
  const bool run_ba = !accepted.empty() || options.ba_without_loops || !options.loops;
  if (!run_ba) out.log.push_back("no loop accepted: the map is kept as tracked (refine.ba_without_loops to re-solve it)");
  st.ba_wanted = run_ba && options.ba_iterations > 0 && w.wm.keyframes.size() >= 2;
  if (st.ba_wanted && options.ba_backend == "ceres") {
    st.ba_backend = "ceres";
    const slam::ObservationModel model(*w.camera, slam_options, 0.0);
    // A visual-wheel run's wheel factors between its keyframes in time.
    slam::WheelBaTerms wheel_terms;
    if (wheels) {
      std::vector<int64_t> by_time;
      for (const MapKeyframe& k : map.keyframes) by_time.push_back(k.id);
      st.ba_wheel_factors = slam::AttachWheelFactors(*wheels, by_time, &w.wm);
      wheel_terms = wheels->Terms();
    }
    const slam::LocalBaStats ba =
        slam::GlobalBundleAdjust(model, slam_options, options.ba_iterations, &w.wm, wheels ? &wheel_terms : nullptr,
                                 options.ba_threads, *slam::ParseBaLinearSolver(options.ba_solver));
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
  progress("bundle adjustment", 1, 1);

  out.map = ToExchangeMap(w, map);
  out.map.Validate();
  st.points_after = static_cast<int>(out.map.points.size());
  if (st.ba_backend == "ceres")
    out.log.push_back(fmt::format("global BA: mean reprojection error {:.3f} -> {:.3f} px, {} observations removed{}",
                                  st.error_before_px, st.error_after_px, st.ba_removed,
                                  st.ba_wheel_factors ? fmt::format(", {} wheel factors", st.ba_wheel_factors)
                                                      : std::string()));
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
