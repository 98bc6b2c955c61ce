#include "eval/evaluate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <tuple>

#include "geometry/align.h"
#include "geometry/interpolation.h"
#include "util/error.h"

namespace inspectmap {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::string Sec(TimeNs t) { return FormatSeconds(t, 3); }

bool Finite(const SE3& pose) {
  return pose.translation().allFinite() && pose.quaternion().coeffs().allFinite();
}

void RequireFinite(const Trajectory& trajectory, const char* what) {
  for (size_t i = 0; i < trajectory.size(); ++i) {
    if (!Finite(trajectory.poses[i].world_from_body)) {
      throw InputError(std::string(what) + " pose " + std::to_string(i) +
                       " (t = " + Sec(trajectory.poses[i].t_ns) + " s) is not finite");
    }
  }
}

std::vector<TimeNs> Stamps(const Trajectory& trajectory) {
  std::vector<TimeNs> out;
  out.reserve(trajectory.size());
  for (const TrajectoryPose& p : trajectory.poses) out.push_back(p.t_ns);
  return out;
}

// Cumulative path length along the positions of `poses` [m].
std::vector<double> PathDistances(const std::vector<SE3>& poses) {
  std::vector<double> dist(poses.size(), 0.0);
  for (size_t i = 1; i < poses.size(); ++i) {
    dist[i] = dist[i - 1] + (poses[i].translation() - poses[i - 1].translation()).norm();
  }
  return dist;
}

}  // namespace

ErrorStats ComputeStats(std::vector<double> values) {
  ErrorStats s;
  s.count = values.size();
  if (values.empty()) return s;
  double sum = 0.0, sum_sq = 0.0;
  s.min = s.max = values.front();
  for (double v : values) {
    IM_CHECK(!std::isnan(v));
    sum += v;
    sum_sq += v * v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  const double n = static_cast<double>(values.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;
  for (double v : values) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / n);
  // Median as numpy.median: the middle value, or the mean of the two middle values.
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(mid), values.end());
  s.median = values[mid];
  if (values.size() % 2 == 0) {
    s.median = 0.5 * (s.median +
                      *std::max_element(values.begin(), values.begin() + static_cast<long>(mid)));
  }
  return s;
}

std::vector<Match> AssociateByTime(const std::vector<TimeNs>& ref_stamps,
                                   const std::vector<TimeNs>& est_stamps, TimeNs max_diff_ns,
                                   TimeNs offset_ns) {
  IM_CHECK(std::is_sorted(ref_stamps.begin(), ref_stamps.end()));
  // Candidates (difference, ref index, est index); ref stamps are sorted, so a
  // window search per estimate stamp finds every |a - (b + offset)| < max_diff.
  std::vector<std::tuple<TimeNs, size_t, size_t>> candidates;
  candidates.reserve(est_stamps.size() * 2);
  for (size_t e = 0; e < est_stamps.size(); ++e) {
    const TimeNs t = est_stamps[e] + offset_ns;
    auto it = std::upper_bound(ref_stamps.begin(), ref_stamps.end(), t - max_diff_ns);
    for (; it != ref_stamps.end() && *it - t < max_diff_ns; ++it) {
      candidates.emplace_back(std::abs(*it - t), static_cast<size_t>(it - ref_stamps.begin()), e);
    }
  }
  // Greedy by increasing difference (ties by ref stamp, then est stamp, as Python's
  // tuple sort in associate.py).
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> ref_used(ref_stamps.size(), false), est_used(est_stamps.size(), false);
  std::vector<Match> matches;
  for (const auto& [diff, r, e] : candidates) {
    if (ref_used[r] || est_used[e]) continue;
    ref_used[r] = est_used[e] = true;
    matches.push_back({r, e});
  }
  std::sort(matches.begin(), matches.end(),
            [](const Match& a, const Match& b) { return a.est_index < b.est_index; });
  return matches;
}

MatchedPoses MatchPoses(const Trajectory& ref, const Trajectory& est, const EvalOptions& options) {
  if (ref.empty()) throw InputError("the reference trajectory has no poses");
  if (est.empty()) throw InputError("the estimated trajectory has no poses");
  RequireFinite(ref, "reference");
  RequireFinite(est, "estimate");
  const TimeNs offset = SecondsToNs(options.offset_s);
  const TimeNs max_diff = SecondsToNs(options.max_diff_s);
  const TimeNs est_start = est.start_ns() + offset, est_end = est.end_ns() + offset;
  if (est_start > ref.end_ns() + max_diff || est_end + max_diff < ref.start_ns()) {
    throw InputError("no time overlap: the reference spans [" + Sec(ref.start_ns()) + ", " +
                     Sec(ref.end_ns()) + "] s, the estimate [" + Sec(est_start) + ", " +
                     Sec(est_end) + "] s (offset applied); check the time unit or --offset");
  }
  const SE3 cam_from_body = options.BodyFromCamera().inverse();
  MatchedPoses out;
  auto add = [&](TimeNs t, const SE3& ref_pose, const SE3& est_pose) {
    out.t_ns.push_back(t);
    out.ref.push_back(ref_pose);
    out.est.push_back(est_pose * cam_from_body);
  };
  if (options.interpolate_ref) {
    const TimeNs max_gap = SecondsToNs(options.max_interp_gap_s);
    for (const TrajectoryPose& p : est.poses) {
      const TimeNs t = p.t_ns + offset;
      if (t < ref.start_ns() || t > ref.end_ns()) continue;
      auto it = std::lower_bound(ref.poses.begin(), ref.poses.end(), t,
                                 [](const TrajectoryPose& q, TimeNs s) { return q.t_ns < s; });
      if (it->t_ns == t) {
        add(t, it->world_from_body, p.world_from_body);
        continue;
      }
      const TrajectoryPose& b = *it;
      const TrajectoryPose& a = *(it - 1);
      if (b.t_ns - a.t_ns > max_gap) continue;
      add(t, InterpolatePose(a.t_ns, a.world_from_body, b.t_ns, b.world_from_body, t),
          p.world_from_body);
    }
  } else {
    for (const Match& m : AssociateByTime(Stamps(ref), Stamps(est), max_diff, offset)) {
      add(est.poses[m.est_index].t_ns + offset, ref.poses[m.ref_index].world_from_body,
          est.poses[m.est_index].world_from_body);
    }
  }
  return out;
}

Sim3 FitAlignment(const MatchedPoses& matched, const EvalOptions& options, size_t* used_poses) {
  const AlignMode mode = options.align_mode();
  if (used_poses) *used_poses = 0;
  if (mode == AlignMode::kNone) return Sim3();
  if (mode == AlignMode::kOrigin) {
    if (matched.t_ns.empty()) throw InputError("cannot align (origin): no matched poses");
    if (used_poses) *used_poses = 1;
    return Sim3(matched.ref.front() * matched.est.front().inverse());
  }
  if (mode == AlignMode::kFixed) {
    const std::vector<double>& a = options.fixed_alignment;
    const Eigen::Quaterniond q(a[6], a[3], a[4], a[5]);
    return Sim3(a.size() > 7 ? a[7] : 1.0, SO3(q.normalized()), Eigen::Vector3d(a[0], a[1], a[2]));
  }
  std::vector<Eigen::Vector3d> source, target;
  const size_t n = matched.t_ns.size();
  const TimeNs t_limit =
      matched.t_ns.empty() ? 0 : matched.t_ns.front() + SecondsToNs(options.align_first_s);
  for (size_t i = 0; i < n; ++i) {
    if (options.align_first_n > 0 && i >= static_cast<size_t>(options.align_first_n)) break;
    if (options.align_first_s > 0 && matched.t_ns[i] > t_limit) break;
    source.push_back(matched.est[i].translation());
    target.push_back(matched.ref[i].translation());
  }
  const std::string what =
      "cannot align (" + ToString(mode) + ") on " + std::to_string(source.size()) + " poses: ";
  if (source.size() < 3) throw InputError(what + "at least 3 are needed");
  if (used_poses) *used_poses = source.size();
  try {
    switch (mode) {
      case AlignMode::kSE3:
        return AlignUmeyama(source, target, false);
      case AlignMode::kSim3:
        return AlignUmeyama(source, target, true);
      case AlignMode::kPosYaw:
        return Sim3(AlignPositionYaw(source, target));
      case AlignMode::kNone:
      case AlignMode::kOrigin:
      case AlignMode::kFixed:
        break;
    }
  } catch (const InputError& e) {
    throw InputError(what + e.message());
  }
  return Sim3();
}

// sqrt(lambda2 / lambda1) of the covariance of the first `n` positions.
double SecondExtentRatio(const std::vector<SE3>& poses, size_t n) {
  n = std::min(n, poses.size());
  if (n < 3) return 1.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) mean += poses[i].translation();
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = poses[i].translation() - mean;
    cov += d * d.transpose();
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();
  return ev[2] > 0 ? std::sqrt(std::max(0.0, ev[1]) / ev[2]) : 1.0;
}

void ApplyAlignment(const Sim3& ref_from_est, std::vector<SE3>* est) {
  for (SE3& pose : *est) {
    pose = SE3(ref_from_est.rotation() * pose.rotation(), ref_from_est * pose.translation());
  }
}

void AbsoluteErrors(const std::vector<SE3>& ref, const std::vector<SE3>& est,
                    std::vector<double>* trans_m, std::vector<double>* rot_deg) {
  IM_CHECK(ref.size() == est.size());
  trans_m->resize(ref.size());
  rot_deg->resize(ref.size());
  for (size_t i = 0; i < ref.size(); ++i) {
    (*trans_m)[i] = (ref[i].translation() - est[i].translation()).norm();
    (*rot_deg)[i] = (ref[i].rotation().inverse() * est[i].rotation()).angle() * kRadToDeg;
  }
}

std::vector<std::pair<size_t, size_t>> RpePairs(const MatchedPoses& matched, double delta,
                                                DeltaUnit unit, bool all_pairs) {
  std::vector<std::pair<size_t, size_t>> pairs;
  const size_t n = matched.t_ns.size();
  if (n < 2) return pairs;
  // next(i): the pose the pair starting at i ends at, or n if none.
  std::vector<double> dist;
  if (unit == DeltaUnit::kMetres) dist = PathDistances(matched.ref);
  const TimeNs delta_ns = SecondsToNs(delta);
  const size_t d_frames = static_cast<size_t>(std::llround(delta));
  auto next = [&](size_t i) -> size_t {
    switch (unit) {
      case DeltaUnit::kFrames:
        return i + d_frames < n ? i + d_frames : n;
      case DeltaUnit::kSeconds: {
        // TUM evaluate_rpe: the stamp closest to t_i + delta, not past the end.
        const TimeNs target = matched.t_ns[i] + delta_ns;
        if (target > matched.t_ns.back()) return n;
        auto it = std::lower_bound(matched.t_ns.begin(), matched.t_ns.end(), target);
        size_t j = static_cast<size_t>(it - matched.t_ns.begin());
        if (j > 0 && (j == n || target - matched.t_ns[j - 1] <= matched.t_ns[j] - target)) --j;
        return j > i ? j : n;
      }
      case DeltaUnit::kMetres: {
        // KITTI devkit lastFrameFromSegmentLength: first pose strictly beyond delta.
        auto it =
            std::upper_bound(dist.begin() + static_cast<long>(i), dist.end(), dist[i] + delta);
        return static_cast<size_t>(it - dist.begin());
      }
    }
    return n;
  };
  if (all_pairs) {
    for (size_t i = 0; i < n; ++i) {
      const size_t j = next(i);
      if (j < n) pairs.emplace_back(i, j);
    }
  } else {
    for (size_t i = 0; i < n;) {
      const size_t j = next(i);
      if (j >= n) break;
      pairs.emplace_back(i, j);
      i = j;
    }
  }
  return pairs;
}

RpeResult ComputeRpe(const MatchedPoses& matched, double delta, DeltaUnit unit, bool all_pairs) {
  RpeResult r;
  r.delta = delta;
  r.unit = unit;
  std::vector<double> trans, rot;
  for (const auto& [i, j] : RpePairs(matched, delta, unit, all_pairs)) {
    const SE3 ref_rel = matched.ref[i].inverse() * matched.ref[j];
    const SE3 est_rel = matched.est[i].inverse() * matched.est[j];
    const SE3 e = ref_rel.inverse() * est_rel;
    RpePair p{i, j, e.translation().norm(), e.rotation().angle() * kRadToDeg};
    trans.push_back(p.trans_m);
    rot.push_back(p.rot_deg);
    r.pairs.push_back(p);
  }
  r.trans_m = ComputeStats(std::move(trans));
  r.rot_deg = ComputeStats(std::move(rot));
  return r;
}

DriftResult ComputeKittiDrift(const MatchedPoses& matched, const std::vector<double>& lengths_m,
                              int step_frames) {
  DriftResult out;
  const std::vector<double> dist = PathDistances(matched.ref);
  const size_t n = dist.size();
  double sum_t = 0.0, sum_r = 0.0;
  for (size_t first = 0; first < n; first += static_cast<size_t>(step_frames)) {
    for (double len : lengths_m) {
      auto it =
          std::upper_bound(dist.begin() + static_cast<long>(first), dist.end(), dist[first] + len);
      if (it == dist.end()) continue;
      const size_t last = static_cast<size_t>(it - dist.begin());
      const SE3 delta_ref = matched.ref[first].inverse() * matched.ref[last];
      const SE3 delta_est = matched.est[first].inverse() * matched.est[last];
      const SE3 error = delta_est.inverse() * delta_ref;
      sum_t += error.translation().norm() / len;
      sum_r += error.rotation().angle() / len;
      ++out.segments;
    }
  }
  if (out.segments > 0) {
    const double k = static_cast<double>(out.segments);
    out.trans_percent = 100.0 * sum_t / k;
    out.rot_deg_per_100m = 100.0 * kRadToDeg * sum_r / k;
  }
  return out;
}

double Completeness(const Trajectory& ref, const std::vector<TimeNs>& matched_t_ns,
                    double max_gap_s) {
  if (ref.size() < 2 || matched_t_ns.size() < 2) return 0.0;
  const TimeNs span = ref.end_ns() - ref.start_ns();
  if (span <= 0) return 0.0;
  const TimeNs max_gap = SecondsToNs(max_gap_s);
  TimeNs covered = 0;
  for (size_t i = 1; i < matched_t_ns.size(); ++i) {
    const TimeNs a = std::max(matched_t_ns[i - 1], ref.start_ns());
    const TimeNs b = std::min(matched_t_ns[i], ref.end_ns());
    if (matched_t_ns[i] - matched_t_ns[i - 1] <= max_gap && b > a) covered += b - a;
  }
  return std::min(1.0, static_cast<double>(covered) / static_cast<double>(span));
}

EvalResult Evaluate(const Trajectory& ref, const Trajectory& est, const EvalOptions& options) {
  options.Check();
  EvalResult r;
  r.ref_poses = ref.size();
  r.est_poses = est.size();
  r.align = options.align_mode();
  MatchedPoses matched = MatchPoses(ref, est, options);
  r.matched = matched.t_ns.size();
  if (r.matched < 3) {
    std::ostringstream ss;
    ss << "only " << r.matched << " of " << est.size() << " estimate poses match the reference"
       << (options.interpolate_ref ? " (interpolated)" : "")
       << " within max_diff_s = " << options.max_diff_s
       << " s (need at least 3); check the time unit, --offset or "
       << "--max-diff";
    throw InputError(ss.str());
  }
  // Time overlap of the estimate's span with the reference's.
  const TimeNs offset = SecondsToNs(options.offset_s);
  const TimeNs est_start = est.start_ns() + offset, est_end = est.end_ns() + offset;
  const TimeNs overlap = std::min(est_end, ref.end_ns()) - std::max(est_start, ref.start_ns());
  r.overlap_fraction =
      est_end > est_start
          ? std::clamp(static_cast<double>(overlap) / static_cast<double>(est_end - est_start), 0.0,
                       1.0)
          : 1.0;
  if (r.overlap_fraction < options.min_overlap_warn) {
    std::ostringstream ss;
    ss << "the time ranges barely overlap: " << static_cast<int>(100 * r.overlap_fraction)
       << " % of the estimate's span lies inside the reference's";
    r.warnings.push_back(ss.str());
  }
  if (2 * r.matched < est.size()) {
    r.warnings.push_back("only " + std::to_string(r.matched) + " of " + std::to_string(est.size()) +
                         " estimate poses were matched");
  }

  r.ref_from_est = FitAlignment(matched, options, &r.align_poses);
  if (options.align_mode() == AlignMode::kSE3 || options.align_mode() == AlignMode::kSim3) {
    // Nearly collinear positions leave the rotation about the path direction to
    // noise: the translation ATE stays meaningful, the rotation ATE does not.
    const double ratio = SecondExtentRatio(matched.ref, r.align_poses);
    if (ratio < options.collinear_warn_ratio) {
      std::ostringstream ss;
      ss.precision(3);
      ss << "the aligned positions are nearly collinear (second/first principal extent "
         << ratio << "): the rotation about the path direction is barely constrained, so "
         << "the ATE rotation is unreliable";
      r.warnings.push_back(ss.str());
    }
  }
  r.scale = r.ref_from_est.scale();
  ApplyAlignment(r.ref_from_est, &matched.est);

  std::vector<double> trans, rot;
  AbsoluteErrors(matched.ref, matched.est, &trans, &rot);
  r.per_pose.resize(r.matched);
  for (size_t i = 0; i < r.matched; ++i) {
    r.per_pose[i] = {matched.t_ns[i], matched.ref[i].translation(), matched.est[i].translation(),
                     trans[i], rot[i]};
  }
  r.ate_trans_m = ComputeStats(std::move(trans));
  r.ate_rot_deg = ComputeStats(std::move(rot));

  const DeltaUnit unit = options.rpe_delta_unit();
  for (double delta : options.rpe_deltas) {
    r.rpe.push_back(ComputeRpe(matched, delta, unit, options.rpe_pairs == "all"));
    if (!r.rpe.back().trans_m.available()) {
      std::ostringstream ss;
      ss << "RPE delta " << delta << " " << ToString(unit) << ": no pose pairs (n/a)";
      r.warnings.push_back(ss.str());
    }
  }
  r.drift = ComputeKittiDrift(matched, options.drift_lengths_m, options.drift_step_frames);
  r.ref_path_length_m = PathDistances(matched.ref).back();
  r.completeness = Completeness(ref, matched.t_ns, options.completeness_max_gap_s);
  return r;
}

EvalResult EvaluateMaps(const Trajectory& ref, const Trajectory& est,
                        const std::vector<size_t>& map_starts, const EvalOptions& options) {
  if (map_starts.size() <= 1) return Evaluate(ref, est, options);
  std::vector<MapEvalResult> maps;
  std::optional<EvalResult> best;
  size_t best_map = 0;
  for (size_t m = 0; m < map_starts.size(); ++m) {
    const size_t begin = map_starts[m];
    const size_t end = m + 1 < map_starts.size() ? map_starts[m + 1] : est.size();
    IM_CHECK(begin < end && end <= est.size());
    Trajectory part;
    part.poses.assign(est.poses.begin() + static_cast<std::ptrdiff_t>(begin),
                      est.poses.begin() + static_cast<std::ptrdiff_t>(end));
    MapEvalResult mr;
    mr.first_pose = begin;
    mr.poses = part.size();
    mr.start_ns = part.start_ns();
    mr.end_ns = part.end_ns();
    try {
      EvalResult r = Evaluate(ref, part, options);
      mr.evaluated = true;
      mr.matched = r.matched;
      mr.scale = r.scale;
      mr.ate_trans_m = r.ate_trans_m;
      mr.completeness = r.completeness;
      if (!best || r.matched > best->matched) {
        best = std::move(r);
        best_map = m;
      }
    } catch (const InputError& e) {
      mr.note = e.what();
    }
    maps.push_back(std::move(mr));
  }
  if (!best) throw InputError("none of the estimate's " + std::to_string(maps.size()) +
                              " maps can be evaluated: " + maps.front().note);
  EvalResult r = std::move(*best);
  r.est_poses = est.size();
  r.largest_map = best_map;
  for (const MapEvalResult& m : maps) r.maps_completeness += m.completeness;
  r.maps_completeness = std::min(1.0, r.maps_completeness);
  r.warnings.insert(r.warnings.begin(),
                    std::to_string(maps.size()) + " maps, each aligned on its own; the metrics " +
                        "are those of map " + std::to_string(best_map) +
                        " (most matched poses); all maps together cover " +
                        std::to_string(static_cast<int>(std::lround(100 * r.maps_completeness))) +
                        " % of the reference");
  r.maps = std::move(maps);
  return r;
}

}  // namespace inspectmap
