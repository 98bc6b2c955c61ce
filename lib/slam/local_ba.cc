// Local bundle adjustment (see local_ba.h).
#include "slam/local_ba.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <limits>
#include <set>

#include "optim/diagonal_prior.h"
#include "optim/pose_manifold.h"
#include "optim/relative_pose_residual.h"
#include "optim/split_pose_residual.h"
#include "optim/wheel_residual.h"

namespace inspectmap::slam {
namespace {

// A pose's 7 doubles in Adjust's contiguous storage.
struct PoseSlot {
  double* x;
  double* data() const { return x; }
};

struct Obs {
  int64_t lm, kf;
  int kp;
  // (Adjust: the parameter blocks and whether the keypoint has a depth, looked up once.)
  double* pose = nullptr;
  double* point = nullptr;
  bool depth = false;
};

// Holds the mean relative radius correction (c_l / r_l + c_r / r_r) / 2 at zero.
class MeanRadiusPrior final : public ceres::SizedCostFunction<1, 3> {
 public:
  MeanRadiusPrior(double r_l, double r_r, double sigma) : a_(0.5 / (r_l * sigma)), b_(0.5 / (r_r * sigma)) {}
  bool Evaluate(double const* const* p, double* r, double** j) const override {
    r[0] = a_ * p[0][0] + b_ * p[0][1];
    if (j && j[0]) {
      j[0][0] = a_;
      j[0][1] = b_;
      j[0][2] = 0;
    }
    return true;
  }

 private:
  double a_, b_;
};

// The whitened squared error of keyframe `kf`'s wheel factor (not inflated).
double WheelChi2(const Keyframe& kf, const SE3& camera_from_wheel, const double* pose_prev,
                 const double* pose, const double* calib) {
  const WheelResidual r(*kf.wheel, camera_from_wheel);  // plain yaw: the chi2 at the factor's own baseline
  const double* params[] = {pose_prev, pose, calib};
  double e[6];
  r.Evaluate(params, e, nullptr);
  double chi2 = 0;
  for (double x : e) chi2 += x * x;
  return chi2;
}

// A monocular observation (its third row is zero) as a 2-row residual: 2-row residuals
// get Ceres's specialised Schur eliminator <2, 3, 6> (there is none for 3 rows), about
// a fifth off a monocular local BA; the solution is the same.
class ReprojectionRows final : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  explicit ReprojectionRows(const ObservationResidual* r) : r_(r) {}
  bool Evaluate(double const* const* p, double* res, double** j) const override {
    double r3[3], j_pose[21], j_point[9];
    double* j3[2] = {j && j[0] ? j_pose : nullptr, j && j[1] ? j_point : nullptr};
    if (!r_->Evaluate(p, r3, j ? j3 : nullptr)) return false;
    res[0] = r3[0];
    res[1] = r3[1];
    if (j && j[0]) std::copy(j_pose, j_pose + 14, j[0]);
    if (j && j[1]) std::copy(j_point, j_point + 6, j[1]);
    return true;
  }

 private:
  const ObservationResidual* r_;
};

}  // namespace

namespace {

// The automatic choice of the global BA's linear solver: iterative Schur beyond this many
// keyframes when each shares landmarks with more than this many others on average.
constexpr size_t kIterativeMinKeyframes = 500;
constexpr double kIterativeMinCoObserving = 150;

// The mean number of other keyframes a keyframe shares a landmark with, over `obs`
// (grouped by landmark): the block density of the reduced camera system that the Schur
// elimination of the landmarks leaves.
double MeanCoObservingKeyframes(const std::vector<Obs>& obs, size_t keyframes) {
  std::vector<uint64_t> pairs;
  for (size_t a = 0; a < obs.size();) {
    size_t b = a;
    while (b < obs.size() && obs[b].lm == obs[a].lm) ++b;
    for (size_t i = a; i < b; ++i)
      for (size_t j = i + 1; j < b; ++j) {
        const auto lo = static_cast<uint64_t>(std::min(obs[i].kf, obs[j].kf));
        const auto hi = static_cast<uint64_t>(std::max(obs[i].kf, obs[j].kf));
        pairs.push_back(lo << 32 | (hi & 0xFFFFFFFFull));
      }
    a = b;
  }
  std::sort(pairs.begin(), pairs.end());
  const size_t unique = static_cast<size_t>(std::unique(pairs.begin(), pairs.end()) - pairs.begin());
  return keyframes == 0 ? 0.0 : 2.0 * static_cast<double>(unique) / static_cast<double>(keyframes);
}
// The bundle adjustment of keyframes `local` (free unless in `fixed`) with every landmark
// they observe; `fixed` keyframes anchor it. `fixed` is completed by the keyframes that
// observe those landmarks (the most sharing first, up to ba_fixed_keyframes) unless
// `complete_fixed` is false.
LocalBaStats Adjust(const ObservationModel& model, const SlamOptions& options,
                    const std::vector<int64_t>& local, std::set<int64_t> fixed_in, bool complete_fixed,
                    int iterations, WorkingMap* map, const WheelBaTerms* wheel, bool global = false,
                    int threads = 1, BaLinearSolver solver = BaLinearSolver::kAuto) {
  LocalBaStats stats;
  const MappingOptions& mo = options.mapping;
  const std::set<int64_t> local_set(local.begin(), local.end());

  std::vector<int64_t> landmark_set;  // (sorted, unique)
  for (int64_t id : local)
    for (int64_t lm : map->keyframes.at(id).point_ids)
      if (lm >= 0) landmark_set.push_back(lm);
  std::sort(landmark_set.begin(), landmark_set.end());
  landmark_set.erase(std::unique(landmark_set.begin(), landmark_set.end()), landmark_set.end());
  landmark_set.erase(std::remove_if(landmark_set.begin(), landmark_set.end(),
                                    [&](int64_t lm) { return !map->landmarks.count(lm); }),
                     landmark_set.end());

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

  // Parameter storage, contiguous and in id order (poses, then landmarks): Ceres orders
  // an elimination group's blocks by address, so an explicit ordering is deterministic.
  // The floor plane's anchor: the first keyframe (fixed) for the global planar prior.
  const bool planar_global = wheel && wheel->calibration && wheel->options->planar_global_sigma_z_m > 0 &&
                             wheel->options->planar_global_sigma_tilt_rad > 0;
  std::set<int64_t> pose_ids(local.begin(), local.end());
  pose_ids.insert(fixed.begin(), fixed.end());
  if (planar_global && pose_ids.insert(first_kf).second) fixed.insert(first_kf);
  // (and one slot more: the wheel calibration's 3 doubles, after the poses)
  std::vector<std::array<double, 7>> pose_values(pose_ids.size() + 1);
  std::map<int64_t, PoseSlot> poses;
  for (int64_t id : pose_ids) {
    double* x = pose_values[poses.size()].data();
    PoseToParams(map->keyframes.at(id).T_wc, x);
    poses.emplace(id, PoseSlot{x});
  }
  std::vector<std::array<double, 3>> points(landmark_set.size());
  for (size_t k = 0; k < landmark_set.size(); ++k) {
    const Eigen::Vector3d& p = map->landmarks.at(landmark_set[k]).p_w;
    points[k] = {p.x(), p.y(), p.z()};
  }
  std::vector<Obs> obs;
  for (size_t k = 0; k < landmark_set.size(); ++k) {
    const int64_t lm = landmark_set[k];
    double* point = points[k].data();
    for (const auto& [kf, kp] : map->landmarks.at(lm).observations) {
      auto pose = poses.find(kf);
      if (pose == poses.end()) continue;
      Obs& o = obs.emplace_back(Obs{lm, kf, kp});
      o.pose = pose->second.data();
      o.point = point;
      o.depth = map->keyframes.at(kf).depth[static_cast<size_t>(kp)] > 0;
    }
  }

  SE3Manifold manifold;
  RotationManifold rotation_manifold;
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
  // Without any depth or right-image row (monocular), 2-row residuals.
  bool monocular = true;
  for (const Obs& o : obs)
    if (o.depth) monocular = false;
  std::vector<std::unique_ptr<ReprojectionRows>> two_rows(monocular ? obs.size() : 0);
  // With 3-row observations alone (no dense or wheel factors on the 7-double poses),
  // the poses are split in two for the <3, 3, 3> eliminator (optim/split_pose_residual.h;
  // the dynamic one for <3, 3, 6> was ~11 % of a stereo run).
  const bool wheel_calibration = wheel && wheel->calibration;
  bool split = !monocular && !wheel_calibration;
  for (const auto& [id, p] : poses) {
    const Keyframe& kf = map->keyframes.at(id);
    if (kf.dense_reference >= 0 && poses.count(kf.dense_reference) &&
        (local_set.count(id) || local_set.count(kf.dense_reference)))
      split = false;
  }
  std::vector<std::unique_ptr<SplitPoseResidual<3>>> split_rows(split ? obs.size() : 0);
  auto chi2_of = [&](size_t k, bool* ok) {
    const Obs& o = obs[k];
    const double* params[] = {o.pose, o.point};
    double r[3];
    *ok = residuals[k]->Evaluate(params, r, nullptr);
    return r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  };
  for (size_t k = 0; k < obs.size(); ++k) {
    residuals[k].reset(make_residual(obs[k]));
    if (monocular) two_rows[k] = std::make_unique<ReprojectionRows>(residuals[k].get());
    if (split) split_rows[k] = std::make_unique<SplitPoseResidual<3>>(residuals[k].get());
    bool ok = false;
    chi2_of(k, &ok);
    use[k] = ok;
  }
  double* const calib = pose_values.back().data();
  calib[0] = calib[1] = calib[2] = 0.0;
  if (wheel && wheel->calibration)
    for (int k = 0; k < 3; ++k) calib[k] = (*wheel->calibration)[k];
  // The problem is built once and, after the outlier removal, solved again without the
  // removed observations (rebuilt only when wheel factors change: new slips). The cost
  // functions and losses outlive it.
  ceres::HuberLoss huber_depth(std::sqrt(kChi2Depth)), huber_mono(std::sqrt(kChi2Mono));
  std::vector<std::unique_ptr<RelativePoseResidual>> dense;
  std::vector<std::unique_ptr<ceres::CostFunction>> wheel_costs;
  std::unique_ptr<ceres::Problem> problem_ptr;
  std::vector<ceres::ResidualBlockId> obs_block(obs.size(), nullptr);
  int n = 0;  // observations and wheel factors in the problem
  auto add_observation = [&](size_t k) {
    const Obs& o = obs[k];
    ceres::LossFunction* loss = o.depth ? &huber_depth : &huber_mono;
    if (split)
      obs_block[k] = problem_ptr->AddResidualBlock(split_rows[k].get(), loss, o.pose, o.pose + 3, o.point);
    else
      obs_block[k] = problem_ptr->AddResidualBlock(
          monocular ? static_cast<ceres::CostFunction*>(two_rows[k].get()) : residuals[k].get(), loss, o.pose,
          o.point);
    ++n;
  };
  auto build = [&](const std::vector<char>& use) {
    problem_ptr.reset();
    dense.clear();
    wheel_costs.clear();
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.enable_fast_removal = false;  // few removals: each is a scan of the residuals
    problem_ptr = std::make_unique<ceres::Problem>(po);
    ceres::Problem& problem = *problem_ptr;
    for (auto& [id, p] : poses) {
      const bool constant = !local_set.count(id) || fixed.count(id);
      if (split) {
        problem.AddParameterBlock(p.data(), 3);
        problem.AddParameterBlock(p.data() + 3, 4, &rotation_manifold);
        if (constant) problem.SetParameterBlockConstant(p.data() + 3);
      } else {
        problem.AddParameterBlock(p.data(), 7, &manifold);
      }
      if (constant) problem.SetParameterBlockConstant(p.data());
    }
    n = 0;
    std::fill(obs_block.begin(), obs_block.end(), nullptr);
    for (size_t k = 0; k < obs.size(); ++k)
      if (use[k]) add_observation(k);
    // Dense depth alignments between keyframes of the problem.
    for (auto& [id, p] : poses) {
      const Keyframe& kf = map->keyframes.at(id);
      if (kf.dense_reference < 0 || !poses.count(kf.dense_reference)) continue;
      if (!local_set.count(id) && !local_set.count(kf.dense_reference)) continue;
      dense.emplace_back(new RelativePoseResidual(kf.T_ref_kf, kf.dense_information));
      problem.AddResidualBlock(dense.back().get(), nullptr, poses[kf.dense_reference].data(), p.data());
    }
    // Wheel factors between temporally consecutive keyframes of the problem.
    if (wheel && wheel->calibration) {
      const WheelFusionOptions& wo = *wheel->options;
      problem.AddParameterBlock(calib, 3);
      bool any = false;
      for (auto& [id, p] : poses) {
        const Keyframe& kf = map->keyframes.at(id);
        if (!kf.wheel || !poses.count(kf.wheel_previous)) continue;
        const bool free_pose = local_set.count(id) && !fixed.count(id);
        const bool free_prev = local_set.count(kf.wheel_previous) && !fixed.count(kf.wheel_previous);
        if (!free_pose && !free_prev && !wheel->estimate_calibration) continue;
        PreintegratedWheel pim = *kf.wheel;
        if (kf.wheel_slip) pim.covariance *= wo.slip_inflation;
        wheel_costs.emplace_back(new WheelResidual(pim, wheel->camera_from_wheel,
                                                   wheel->estimate_calibration ? wheel->nominal.baseline_m : 0.0,
                                                   wheel->estimate_calibration ? wo.baseline_min_turn_rad : 0.0,
                                                   wheel->estimate_calibration && wo.baseline_from_rotation));
        problem.AddResidualBlock(wheel_costs.back().get(), nullptr, poses[kf.wheel_previous].data(), p.data(),
                                 calib);
        if (wo.planar_sigma_z_m > 0 && wo.planar_sigma_tilt_rad > 0 && (free_pose || free_prev)) {
          wheel_costs.emplace_back(
              new PlanarMotionResidual(wheel->camera_from_wheel, wo.planar_sigma_z_m, wo.planar_sigma_tilt_rad));
          problem.AddResidualBlock(wheel_costs.back().get(), nullptr, poses[kf.wheel_previous].data(), p.data());
        }
        any = true;
        ++n;
      }
      // The floor is one plane: each free keyframe's wheel frame stays at the first
      // one's height and tilt (SE(2)-XYZ), within planar_global_sigma_*.
      if (planar_global) {
        for (auto& [id, p] : poses) {
          if (id == first_kf || !local_set.count(id) || fixed.count(id)) continue;
          wheel_costs.emplace_back(new PlanarMotionResidual(wheel->camera_from_wheel, wo.planar_global_sigma_z_m,
                                                            wo.planar_global_sigma_tilt_rad));
          problem.AddResidualBlock(wheel_costs.back().get(), nullptr, poses[first_kf].data(), p.data());
        }
      }
      if (any && wheel->estimate_calibration) {
        const WheelCalibration& c = wheel->nominal;
        // Prior on the wheel calibration correction: c / sigma.
        wheel_costs.emplace_back(new DiagonalPrior(
            wo.calibration_prior_rel * Eigen::Vector3d(c.radius_left_m, c.radius_right_m, c.baseline_m)));
        problem.AddResidualBlock(wheel_costs.back().get(), nullptr, calib);
        if (wheel->hold_mean_radius) {
          wheel_costs.emplace_back(new MeanRadiusPrior(c.radius_left_m, c.radius_right_m, 1e-5));
          problem.AddResidualBlock(wheel_costs.back().get(), nullptr, calib);
        }
      } else {
        problem.SetParameterBlockConstant(calib);
      }
    }
  };
  // The linear solver, chosen once for both solves (they share the problem's structure).
  // Auto: dense Schur for local and small global problems, and iterative where a large
  // map's loops make the reduced camera system dense (bench_loop_refine, the synthetic
  // 1000-keyframe room, 20 iterations, docs/loop.md): with its 670 loops fused each
  // keyframe shares landmarks with 298 others on average and sparse Schur takes 62-63 s
  // against 15 s; without them (63 others, as the real maps: 84 on the 522-keyframe
  // corridor stereo map) sparse Schur is the faster (15 s against 25 s).
  BaLinearSolver chosen = solver;
  if (chosen == BaLinearSolver::kAuto) {
    if (!global || poses.size() <= 100)
      chosen = BaLinearSolver::kDenseSchur;
    else if (poses.size() > kIterativeMinKeyframes &&
             MeanCoObservingKeyframes(obs, poses.size()) > kIterativeMinCoObserving)
      chosen = BaLinearSolver::kIterativeSchur;
    else
      chosen = BaLinearSolver::kSparseSchur;
  }
  auto run = [&](bool last) {
    if (n == 0) return;
    ceres::Problem& problem = *problem_ptr;
    ceres::Solver::Options so;
    if (chosen == BaLinearSolver::kIterativeSchur) {
      // Conjugate gradients with the Schur-Jacobi preconditioner, each step solved to 3 %
      // (Ceres' default of 10 % left the 72-keyframe test room 25 % further from the
      // truth than the direct solvers after 10 iterations; 3 % and 1 % match them within
      // 0.1 mm).
      so.linear_solver_type = ceres::ITERATIVE_SCHUR;
      so.preconditioner_type = ceres::SCHUR_JACOBI;
      so.eta = 0.03;
    } else {
      so.linear_solver_type = chosen == BaLinearSolver::kSparseSchur ? ceres::SPARSE_SCHUR : ceres::DENSE_SCHUR;
    }
    if (split || wheel_calibration) {
      // The landmarks first, then the poses and the wheel calibration: the Schur ordering
      // Ceres would find for a split problem, without its graph search (~1 % of a stereo
      // run); with wheel factors Ceres's own search may eliminate the calibration block,
      // and its 6-row factors then force the dynamic eliminator. Blocks in address (= id)
      // order within a group, deterministic with the contiguous storage above. Monocular
      // and dense problems keep Ceres's own order (the same up to rounding, ~1 % of a
      // run, and mono results are chaotic: kept byte-identical).
      auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
      for (auto& p : points)
        if (problem.HasParameterBlock(p.data())) ordering->AddElementToGroup(p.data(), 0);
      for (auto& [id, p] : poses) {
        ordering->AddElementToGroup(p.data(), 1);
        if (split) ordering->AddElementToGroup(p.data() + 3, 1);
      }
      if (problem.HasParameterBlock(calib)) ordering->AddElementToGroup(calib, 1);
      so.linear_solver_ordering = ordering;
    }
    so.max_num_iterations = iterations;
    so.num_threads = threads;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (stats.initial_cost == 0) stats.initial_cost = summary.initial_cost;
    stats.final_cost = summary.final_cost;
    stats.wheel_factors = 0;
    for (const auto& c : wheel_costs) stats.wheel_factors += dynamic_cast<WheelResidual*>(c.get()) != nullptr;
    if (last && wheel && wheel->calibration_covariance && wheel->estimate_calibration &&
        problem.HasParameterBlock(calib) && !problem.IsParameterBlockConstant(calib)) {
      wheel->calibration_covariance->setConstant(std::numeric_limits<double>::quiet_NaN());
      ceres::Covariance::Options co;
      co.algorithm_type = ceres::SPARSE_QR;
      co.num_threads = 1;
      ceres::Covariance covariance(co);
      const std::vector<std::pair<const double*, const double*>> blocks = {{calib, calib}};
      if (covariance.Compute(blocks, &problem)) {
        double cov[9];
        covariance.GetCovarianceBlock(calib, calib, cov);
        // Rounded to 9 significant digits: SuiteSparseQR's result varies in its last bits
        // between identical runs (1 of 4 on the corridor; likely BLAS kernels chosen by
        // heap alignment), and only reports read it.
        for (double& v : cov)
          if (std::isfinite(v) && v != 0.0) {
            const double scale = std::pow(10.0, 8 - static_cast<int>(std::floor(std::log10(std::abs(v)))));
            v = std::round(v * scale) / scale;
          }
        *wheel->calibration_covariance = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(cov);
      }
    }
  };

  build(use);
  run(false);
  // Wheel factors beyond their covariance: slips, inflated from now on.
  int new_slips = 0;
  if (wheel && wheel->calibration) {
    for (auto& [id, p] : poses) {
      Keyframe& kf = map->keyframes.at(id);
      if (!kf.wheel || kf.wheel_slip || !poses.count(kf.wheel_previous)) continue;
      if (!local_set.count(id) || fixed.count(id)) continue;
      if (WheelChi2(kf, wheel->camera_from_wheel, poses[kf.wheel_previous].data(), p.data(), calib) >
          wheel->options->slip_chi2) {
        kf.wheel_slip = true;
        stats.new_slips.push_back(id);
        ++new_slips;
      }
    }
  }
  // Classify observations with the solved values.
  std::vector<char> bad(obs.size(), 0);
  for (size_t k = 0; k < obs.size(); ++k) {
    const bool depth = obs[k].depth;
    bool ok = false;
    const double chi2 = chi2_of(k, &ok);
    bad[k] = !ok || chi2 > (depth ? kChi2Depth : kChi2Mono);
  }
  int n_bad = 0;
  for (size_t k = 0; k < obs.size(); ++k) {
    use[k] = !bad[k];
    n_bad += bad[k];
  }
  const bool want_covariance = wheel && wheel->calibration_covariance;
  if (n_bad > 0 || new_slips > 0 || want_covariance) {
    if (new_slips > 0) {
      build(use);
    } else {
      for (size_t k = 0; k < obs.size(); ++k) {
        if (bad[k] && obs_block[k]) {
          problem_ptr->RemoveResidualBlock(obs_block[k]);
          obs_block[k] = nullptr;
          --n;
        } else if (!bad[k] && !obs_block[k]) {  // left out at the start, fine now
          add_observation(k);
        }
      }
    }
    run(true);
  }
  if (wheel && wheel->calibration) *wheel->calibration = Eigen::Vector3d(calib[0], calib[1], calib[2]);

  // Write back.
  for (int64_t id : local)
    if (!fixed.count(id)) map->keyframes.at(id).T_wc = PoseFromParams(poses[id].data());
  for (size_t k = 0; k < landmark_set.size(); ++k) {
    auto it = map->landmarks.find(landmark_set[k]);
    if (it != map->landmarks.end()) it->second.p_w = Eigen::Vector3d(points[k][0], points[k][1], points[k][2]);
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
                               int64_t keyframe_id, WorkingMap* map, const WheelBaTerms* wheel) {
  std::vector<int64_t> local = {keyframe_id};
  for (int64_t id : map->BestCovisible(keyframe_id, options.mapping.ba_keyframes)) local.push_back(id);
  std::set<int64_t> fixed;
  if (wheel) {
    // The latest keyframes in time (the wheel chain), and the one before them fixed.
    std::set<int64_t> have(local.begin(), local.end());
    auto it = map->keyframes.find(keyframe_id);
    for (int k = 0; k < wheel->options->temporal_keyframes && it != map->keyframes.begin(); ++k) {
      --it;
      if (have.insert(it->first).second) local.push_back(it->first);
    }
    if (it != map->keyframes.begin()) fixed.insert(std::prev(it)->first);
  }
  return Adjust(model, options, local, fixed, true, options.mapping.ba_iterations, map, wheel);
}

std::optional<BaLinearSolver> ParseBaLinearSolver(const std::string& name) {
  if (name == "auto") return BaLinearSolver::kAuto;
  if (name == "dense_schur") return BaLinearSolver::kDenseSchur;
  if (name == "sparse_schur") return BaLinearSolver::kSparseSchur;
  if (name == "iterative_schur") return BaLinearSolver::kIterativeSchur;
  return std::nullopt;
}

LocalBaStats GlobalBundleAdjust(const ObservationModel& model, const SlamOptions& options, int iterations,
                                WorkingMap* map, const WheelBaTerms* wheel, int threads, BaLinearSolver solver,
                                std::set<int64_t> fixed) {
  if (map->keyframes.size() < 2) return {};
  std::vector<int64_t> all;
  for (const auto& [id, kf] : map->keyframes) all.push_back(id);
  if (fixed.empty()) fixed.insert(all.front());
  return Adjust(model, options, all, std::move(fixed), false, iterations, map, wheel, true, threads, solver);
}

}  // namespace inspectmap::slam
