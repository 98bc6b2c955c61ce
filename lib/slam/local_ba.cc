// Local bundle adjustment (see local_ba.h).
#include "slam/local_ba.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include "optim/pose_manifold.h"
#include "optim/relative_pose_residual.h"

namespace inspectmap::slam {
namespace {

struct Obs {
  int64_t lm, kf;
  int kp;
};

}  // namespace

namespace {

// The bundle adjustment of keyframes `local` (free unless in `fixed`) with every landmark
// they observe; `fixed` keyframes anchor it. `fixed` is completed by the keyframes that
// observe those landmarks (the most sharing first, up to ba_fixed_keyframes) unless
// `complete_fixed` is false.
LocalBaStats Adjust(const ObservationModel& model, const SlamOptions& options,
                    const std::vector<int64_t>& local, std::set<int64_t> fixed_in, bool complete_fixed,
                    int iterations, WorkingMap* map) {
  LocalBaStats stats;
  const MappingOptions& mo = options.mapping;
  const std::set<int64_t> local_set(local.begin(), local.end());

  std::set<int64_t> landmark_set;
  for (int64_t id : local)
    for (int64_t lm : map->keyframes.at(id).point_ids)
      if (lm >= 0 && map->landmarks.count(lm)) landmark_set.insert(lm);

  std::map<int64_t, int> fixed_counts;
  for (int64_t lm : landmark_set)
    for (const auto& [kf, kp] : map->landmarks.at(lm).observations)
      if (!local_set.count(kf)) ++fixed_counts[kf];
  std::vector<std::pair<int, int64_t>> order;
  for (const auto& [kf, n] : fixed_counts) order.emplace_back(n, kf);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second > b.second;
  });
  std::set<int64_t> fixed = std::move(fixed_in);
  for (const auto& [n, kf] : order) {
    if (!complete_fixed || static_cast<int>(fixed.size()) >= mo.ba_fixed_keyframes) break;
    fixed.insert(kf);
  }
  const int64_t first_kf = map->keyframes.begin()->first;
  if (fixed.empty()) fixed.insert(local_set.count(first_kf) ? first_kf : *local_set.begin());

  // Parameter storage.
  std::map<int64_t, std::array<double, 7>> poses;
  for (int64_t id : local) PoseToParams(map->keyframes.at(id).T_wc, poses[id].data());
  for (int64_t id : fixed) PoseToParams(map->keyframes.at(id).T_wc, poses[id].data());
  std::map<int64_t, std::array<double, 3>> points;
  for (int64_t lm : landmark_set) {
    const Eigen::Vector3d& p = map->landmarks.at(lm).p_w;
    points[lm] = {p.x(), p.y(), p.z()};
  }
  std::vector<Obs> obs;
  for (int64_t lm : landmark_set)
    for (const auto& [kf, kp] : map->landmarks.at(lm).observations)
      if (poses.count(kf)) obs.push_back({lm, kf, kp});

  SE3Manifold manifold;
  auto make_residual = [&](const Obs& o) {
    const Keyframe& kf = map->keyframes.at(o.kf);
    const cv::KeyPoint& kp = kf.keypoints[static_cast<size_t>(o.kp)];
    const size_t i = static_cast<size_t>(o.kp);
    return model.New(Eigen::Vector2d(kp.pt.x, kp.pt.y), kf.depth[i], kf.u_right.empty() ? -1.f : kf.u_right[i],
                     kp.octave);
  };
  // One residual per observation, built once; an observation that cannot be evaluated
  // at the start (behind a camera) is left out, as Ceres stops at a failed evaluation.
  std::vector<std::unique_ptr<ObservationResidual>> residuals(obs.size());
  std::vector<char> use(obs.size(), 1);
  auto chi2_of = [&](size_t k, bool* ok) {
    const Obs& o = obs[k];
    const double* params[] = {poses[o.kf].data(), points[o.lm].data()};
    double r[3];
    *ok = residuals[k]->Evaluate(params, r, nullptr);
    return r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  };
  for (size_t k = 0; k < obs.size(); ++k) {
    residuals[k].reset(make_residual(obs[k]));
    bool ok = false;
    chi2_of(k, &ok);
    use[k] = ok;
  }
  auto solve = [&](const std::vector<char>& use) {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (auto& [id, p] : poses) {
      problem.AddParameterBlock(p.data(), 7, &manifold);
      if (!local_set.count(id) || fixed.count(id)) problem.SetParameterBlockConstant(p.data());
    }
    int n = 0;
    for (size_t k = 0; k < obs.size(); ++k) {
      if (!use[k]) continue;
      const Obs& o = obs[k];
      const bool depth = map->keyframes.at(o.kf).depth[static_cast<size_t>(o.kp)] > 0;
      problem.AddResidualBlock(residuals[k].get(),
                               new ceres::HuberLoss(std::sqrt(depth ? kChi2Depth : kChi2Mono)),
                               poses[o.kf].data(), points[o.lm].data());
      ++n;
    }
    // Dense depth alignments between keyframes of the problem.
    std::vector<std::unique_ptr<RelativePoseResidual>> dense;
    for (auto& [id, p] : poses) {
      const Keyframe& kf = map->keyframes.at(id);
      if (kf.dense_reference < 0 || !poses.count(kf.dense_reference)) continue;
      if (!local_set.count(id) && !local_set.count(kf.dense_reference)) continue;
      dense.emplace_back(new RelativePoseResidual(kf.T_ref_kf, kf.dense_information));
      problem.AddResidualBlock(dense.back().get(), nullptr, poses[kf.dense_reference].data(), p.data());
    }
    if (n == 0) return;
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_SCHUR;
    so.max_num_iterations = iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (stats.initial_cost == 0) stats.initial_cost = summary.initial_cost;
    stats.final_cost = summary.final_cost;
  };

  solve(use);
  // Classify observations with the solved values.
  std::vector<char> bad(obs.size(), 0);
  for (size_t k = 0; k < obs.size(); ++k) {
    const Obs& o = obs[k];
    const bool depth = map->keyframes.at(o.kf).depth[static_cast<size_t>(o.kp)] > 0;
    bool ok = false;
    const double chi2 = chi2_of(k, &ok);
    bad[k] = !ok || chi2 > (depth ? kChi2Depth : kChi2Mono);
  }
  int n_bad = 0;
  for (size_t k = 0; k < obs.size(); ++k) {
    use[k] = !bad[k];
    n_bad += bad[k];
  }
  if (n_bad > 0) solve(use);

  // Write back.
  for (int64_t id : local)
    if (!fixed.count(id)) map->keyframes.at(id).T_wc = PoseFromParams(poses[id].data());
  for (auto& [lm, p] : points) {
    auto it = map->landmarks.find(lm);
    if (it != map->landmarks.end()) it->second.p_w = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  for (size_t k = 0; k < obs.size(); ++k)
    if (bad[k]) map->RemoveObservation(obs[k].lm, obs[k].kf);
  for (int64_t id : local) map->UpdateCovisibility(id);

  stats.keyframes = static_cast<int>(local.size());
  stats.fixed_keyframes = static_cast<int>(fixed.size());
  stats.landmarks = static_cast<int>(landmark_set.size());
  stats.observations = static_cast<int>(obs.size());
  stats.removed_observations = n_bad;
  return stats;
}

}  // namespace

LocalBaStats LocalBundleAdjust(const ObservationModel& model, const SlamOptions& options,
                               int64_t keyframe_id, WorkingMap* map) {
  std::vector<int64_t> local = {keyframe_id};
  for (int64_t id : map->BestCovisible(keyframe_id, options.mapping.ba_keyframes)) local.push_back(id);
  return Adjust(model, options, local, {}, true, options.mapping.ba_iterations, map);
}

LocalBaStats GlobalBundleAdjust(const ObservationModel& model, const SlamOptions& options, int iterations,
                                WorkingMap* map) {
  if (map->keyframes.size() < 2) return {};
  std::vector<int64_t> all;
  for (const auto& [id, kf] : map->keyframes) all.push_back(id);
  return Adjust(model, options, all, {all.front()}, false, iterations, map);
}

}  // namespace inspectmap::slam
