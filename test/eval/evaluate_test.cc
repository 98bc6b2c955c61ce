// Hand-computed cases for association, alignment, ATE, RPE, drift, completeness and
// the degenerate inputs of lib/eval/evaluate.h.
#include "eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "eval/report.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

constexpr TimeNs kMs = 1'000'000;

SO3 Yaw(double rad) { return SO3::Exp(Eigen::Vector3d(0, 0, rad)); }

Trajectory Traj(const std::vector<SE3>& poses, TimeNs dt = 100 * kMs, TimeNs t0 = 0) {
  Trajectory t;
  for (size_t i = 0; i < poses.size(); ++i) {
    t.poses.push_back({t0 + static_cast<TimeNs>(i) * dt, poses[i], {}, {}, {}});
  }
  return t;
}

// A non-planar, non-collinear ground truth: a rising helix with turning orientation.
std::vector<SE3> Helix(int n) {
  std::vector<SE3> out;
  for (int i = 0; i < n; ++i) {
    const double a = 0.1 * i;
    out.emplace_back(Yaw(a) * SO3::Exp(Eigen::Vector3d(0.05 * std::sin(a), 0.02, 0)),
                     Eigen::Vector3d(3 * std::cos(a), 2 * std::sin(a), 0.05 * i));
  }
  return out;
}

// est = S^-1 * ref, so that the alignment that maps est onto ref is S.
std::vector<SE3> Transform(const Sim3& ref_from_est, const std::vector<SE3>& ref) {
  const Sim3 est_from_ref = ref_from_est.inverse();
  std::vector<SE3> out;
  for (const SE3& p : ref) {
    out.emplace_back(est_from_ref.rotation() * p.rotation(), est_from_ref * p.translation());
  }
  return out;
}

EvalOptions Opts(const std::string& align) {
  EvalOptions o;
  o.align = align;
  return o;
}

template <typename F>
std::string InputErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(Stats, HandComputed) {
  const ErrorStats a = ComputeStats({3.0, 4.0});
  EXPECT_EQ(a.count, 2u);
  EXPECT_DOUBLE_EQ(a.rmse, std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(a.mean, 3.5);
  EXPECT_DOUBLE_EQ(a.median, 3.5);
  EXPECT_DOUBLE_EQ(a.std, 0.5);
  EXPECT_DOUBLE_EQ(a.min, 3.0);
  EXPECT_DOUBLE_EQ(a.max, 4.0);
  const ErrorStats b = ComputeStats({6.0, 1.0, 2.0});
  EXPECT_DOUBLE_EQ(b.median, 2.0);
  EXPECT_DOUBLE_EQ(b.mean, 3.0);
  EXPECT_DOUBLE_EQ(b.rmse, std::sqrt(41.0 / 3.0));
  EXPECT_DOUBLE_EQ(b.std, std::sqrt(14.0 / 3.0));
  const ErrorStats none = ComputeStats({});
  EXPECT_FALSE(none.available());
  EXPECT_TRUE(std::isnan(none.rmse));
}

TEST(Associate, NearestWithinMaxDiffEachStampOnce) {
  // |10 - 12| = 2, |20 - 19| = 1, 50 has no partner within 5 ms.
  auto m = AssociateByTime({0, 10 * kMs, 20 * kMs, 30 * kMs},
                           {1 * kMs, 12 * kMs, 19 * kMs, 50 * kMs}, 5 * kMs, 0);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].ref_index, 0u);
  EXPECT_EQ(m[1].ref_index, 1u);
  EXPECT_EQ(m[2].ref_index, 2u);
  EXPECT_EQ(m[2].est_index, 2u);
  // Greedy: ref 0 is closest to est 1 ms (1) rather than 3 ms (3); est 3 ms stays single.
  m = AssociateByTime({0}, {1 * kMs, 3 * kMs}, 10 * kMs, 0);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].est_index, 0u);
  // Strictly less than max_diff, as associate.py.
  EXPECT_TRUE(AssociateByTime({0}, {5 * kMs}, 5 * kMs, 0).empty());
  // The offset is added to the estimate's stamps.
  m = AssociateByTime({0, 10 * kMs}, {100 * kMs, 110 * kMs}, 1 * kMs, -100 * kMs);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[1].ref_index, 1u);
  EXPECT_EQ(m[1].est_index, 1u);
}

TEST(Match, InterpolatesTheReference) {
  const Trajectory ref = Traj({SE3(SO3(), {0, 0, 0}), SE3(Yaw(0.2), {1, 0, 0})}, 1000 * kMs);
  Trajectory est;
  est.poses.push_back({250 * kMs, SE3(), {}, {}, {}});
  est.poses.push_back({2000 * kMs, SE3(), {}, {}, {}});  // outside: dropped
  EvalOptions o;
  o.interpolate_ref = true;
  o.max_interp_gap_s = 1.0;
  MatchedPoses m = MatchPoses(ref, est, o);
  ASSERT_EQ(m.t_ns.size(), 1u);
  EXPECT_NEAR(m.ref[0].translation().x(), 0.25, 1e-12);
  EXPECT_NEAR(m.ref[0].rotation().angle(), 0.05, 1e-12);
  o.max_interp_gap_s = 0.5;  // the 1 s gap is too long now
  EXPECT_TRUE(MatchPoses(ref, est, o).t_ns.empty());
}

TEST(Align, NoneKeepsFramesAndMeasuresOffset) {
  std::vector<SE3> ref = Helix(50), est = ref;
  for (SE3& p : est) p.translation() += Eigen::Vector3d(1, 0, 0);
  const EvalResult r = Evaluate(Traj(ref), Traj(est), Opts("none"));
  EXPECT_EQ(r.matched, 50u);
  EXPECT_DOUBLE_EQ(r.scale, 1.0);
  EXPECT_NEAR(r.ate_trans_m.rmse, 1.0, 1e-12);
  EXPECT_NEAR(r.ate_trans_m.min, 1.0, 1e-12);
  EXPECT_NEAR(r.ate_trans_m.max, 1.0, 1e-12);
  EXPECT_NEAR(r.ate_rot_deg.max, 0.0, 1e-9);
}

TEST(Align, Se3RecoversKnownTransform) {
  const Sim3 S(1.0, SO3::Exp(Eigen::Vector3d(0.3, -0.2, 1.1)), Eigen::Vector3d(4, -2, 0.5));
  const std::vector<SE3> ref = Helix(60);
  const EvalResult r = Evaluate(Traj(ref), Traj(Transform(S, ref)), Opts("se3"));
  EXPECT_MATRIX_NEAR(r.ref_from_est.matrix(), S.matrix(), 1e-9);
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.ate_rot_deg.rmse, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(r.scale, 1.0);
  EXPECT_EQ(r.align_poses, 60u);
}

TEST(Align, FixedAppliesAnotherRunsAlignment) {
  // The mapping run's alignment (fitted, written to metrics.json) applied to a second
  // estimate in the same frame: exact there, and no fit of its own.
  const Sim3 S(1.7, SO3::Exp(Eigen::Vector3d(0.2, 0.5, -0.9)), Eigen::Vector3d(1, 2, 3));
  const std::vector<SE3> ref = Helix(80);
  const std::vector<SE3> first(ref.begin(), ref.begin() + 40), second(ref.begin() + 40, ref.end());
  const EvalResult fitted = Evaluate(Traj(first), Traj(Transform(S, first)), Opts("sim3"));
  test::TempDir dir;
  test::WriteText(dir / "metrics.json", EvalMetricsJson(fitted, EvalInputs{}, Opts("sim3")));
  EvalOptions o = Opts("fixed");
  o.fixed_alignment = AlignmentFromFile((dir / "metrics.json").string());
  ASSERT_EQ(o.fixed_alignment.size(), 8u);
  EXPECT_NEAR(o.fixed_alignment[7], 1.7, 1e-9);
  const TimeNs t0 = 40 * 100 * kMs;
  const EvalResult r = Evaluate(Traj(second, 100 * kMs, t0), Traj(Transform(S, second), 100 * kMs, t0), o);
  EXPECT_EQ(r.align, AlignMode::kFixed);
  EXPECT_EQ(r.align_poses, 0u);
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.0, 1e-6);
  // A wrong alignment is not corrected by a fit: the error stays.
  o.fixed_alignment = {0, 0, 0, 0, 0, 0, 1};
  EXPECT_GT(Evaluate(Traj(second, 100 * kMs, t0), Traj(Transform(S, second), 100 * kMs, t0), o).ate_trans_m.rmse, 0.5);
  // Without numbers, align fixed is refused; a file without an alignment names itself.
  o.fixed_alignment.clear();
  EXPECT_THROW(o.Check(), InputError);
  test::WriteText(dir / "other.json", "{\"ate\": 1}");
  EXPECT_NE(InputErrorOf([&] { AlignmentFromFile((dir / "other.json").string()); }).find("other.json"),
            std::string::npos);
}

TEST(Align, OriginMakesTheFirstPosesEqual) {
  const Sim3 S(1.0, SO3::Exp(Eigen::Vector3d(0.3, -0.2, 1.1)), Eigen::Vector3d(4, -2, 0.5));
  const std::vector<SE3> ref = Helix(60);
  std::vector<SE3> est = Transform(S, ref);
  const EvalResult exact = Evaluate(Traj(ref), Traj(est), Opts("origin"));
  EXPECT_MATRIX_NEAR(exact.ref_from_est.matrix(), S.matrix(), 1e-9);
  EXPECT_EQ(exact.align_poses, 1u);
  // A yaw error in the first pose is not fitted away: it counts along the whole path.
  est.front() = SE3(est.front().rotation() * Yaw(0.01), est.front().translation());
  EXPECT_GT(Evaluate(Traj(ref), Traj(est), Opts("origin")).ate_trans_m.rmse, 0.01);
  EXPECT_LT(Evaluate(Traj(ref), Traj(est), Opts("se3")).ate_trans_m.rmse, 0.01);
}

TEST(Align, Sim3RecoversScale) {
  const Sim3 S(2.5, SO3::Exp(Eigen::Vector3d(-0.4, 0.1, 2.0)), Eigen::Vector3d(-1, 3, 2));
  const std::vector<SE3> ref = Helix(60);
  const EvalResult r = Evaluate(Traj(ref), Traj(Transform(S, ref)), Opts("sim3"));
  EXPECT_NEAR(r.scale, 2.5, 1e-9);
  EXPECT_MATRIX_NEAR(r.ref_from_est.matrix(), S.matrix(), 1e-8);
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.0, 1e-9);
  // SE(3) cannot undo the scale: the error stays.
  EXPECT_GT(Evaluate(Traj(ref), Traj(Transform(S, ref)), Opts("se3")).ate_trans_m.rmse, 0.5);
}

TEST(Align, PosYawRecoversYawAndTranslationOnly) {
  const Sim3 S(1.0, Yaw(-2.0), Eigen::Vector3d(10, 20, -3));
  const std::vector<SE3> ref = Helix(60);
  const EvalResult r = Evaluate(Traj(ref), Traj(Transform(S, ref)), Opts("posyaw"));
  EXPECT_MATRIX_NEAR(r.ref_from_est.matrix(), S.matrix(), 1e-9);
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.0, 1e-9);
  // A roll cannot be absorbed by the 4-DoF alignment.
  const Sim3 roll(1.0, SO3::Exp(Eigen::Vector3d(0.2, 0, 0)), Eigen::Vector3d::Zero());
  EXPECT_GT(Evaluate(Traj(ref), Traj(Transform(roll, ref)), Opts("posyaw")).ate_rot_deg.min, 5.0);
}

TEST(Align, OnFirstPosesOnly) {
  // Exact for 10 poses, then drifting up by 0.1 m per pose.
  const std::vector<SE3> ref = Helix(30);
  std::vector<SE3> est = ref;
  for (int i = 10; i < 30; ++i) est[i].translation().z() += 0.1 * (i - 9);
  EvalOptions o = Opts("se3");
  o.align_first_n = 10;
  EvalResult r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_EQ(r.align_poses, 10u);
  EXPECT_NEAR(r.per_pose[9].trans_m, 0.0, 1e-9);
  EXPECT_NEAR(r.per_pose[29].trans_m, 2.0, 1e-9);
  o.align_first_n = 0;
  o.align_first_s = 0.95;  // stamps 0.0 .. 0.9 s: the same 10 poses
  r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_EQ(r.align_poses, 10u);
  EXPECT_NEAR(r.per_pose[19].trans_m, 1.0, 1e-9);
  // Aligned on everything the drift spreads out, so the first pose is off.
  EXPECT_GT(Evaluate(Traj(ref), Traj(est), Opts("se3")).per_pose[0].trans_m, 0.1);
}

TEST(Align, HandEyeBodyFromCamera) {
  const SE3 body_from_cam(SO3::Exp(Eigen::Vector3d(-1.2, 0.0, -1.5)),
                          Eigen::Vector3d(0.1, -0.05, 0.2));
  const std::vector<SE3> ref = Helix(40);  // world_from_body
  std::vector<SE3> est;                    // world_from_camera
  for (const SE3& p : ref) est.push_back(p * body_from_cam);
  EvalOptions o = Opts("none");
  EvalResult r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_NEAR(r.ate_trans_m.rmse, body_from_cam.translation().norm(), 1e-9);
  const Eigen::Quaterniond q = body_from_cam.quaternion();
  const Eigen::Vector3d t = body_from_cam.translation();
  o.est_body_from_cam = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
  r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.ate_rot_deg.rmse, 0.0, 1e-6);
}

TEST(Rpe, FramesSecondsMetresOnAStraightLine) {
  // Reference: 1 m per pose along x; estimate 10 % too long.
  std::vector<SE3> ref, est;
  for (int i = 0; i < 10; ++i) {
    ref.emplace_back(SO3(), Eigen::Vector3d(i, 0, 0));
    est.emplace_back(SO3(), Eigen::Vector3d(1.1 * i, 0, 0));
  }
  EvalOptions o = Opts("none");
  o.rpe_deltas = {1, 2};
  EvalResult r = Evaluate(Traj(ref), Traj(est), o);
  ASSERT_EQ(r.rpe.size(), 2u);
  EXPECT_EQ(r.rpe[0].pairs.size(), 9u);
  EXPECT_NEAR(r.rpe[0].trans_m.rmse, 0.1, 1e-12);
  EXPECT_NEAR(r.rpe[0].trans_m.std, 0.0, 1e-12);
  EXPECT_EQ(r.rpe[1].pairs.size(), 8u);
  EXPECT_NEAR(r.rpe[1].trans_m.mean, 0.2, 1e-12);
  EXPECT_NEAR(r.rpe[1].rot_deg.max, 0.0, 1e-12);

  o.rpe_pairs = "consecutive";  // 0-2, 2-4, 4-6, 6-8
  r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_EQ(r.rpe[1].pairs.size(), 4u);
  EXPECT_EQ(r.rpe[1].pairs[3].i, 6u);

  o.rpe_pairs = "all";
  o.rpe_unit = "seconds";  // 0.1 s per pose: 0.3 s -> 3 poses
  o.rpe_deltas = {0.3};
  r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_EQ(r.rpe[0].pairs.size(), 7u);
  EXPECT_NEAR(r.rpe[0].trans_m.rmse, 0.3, 1e-12);

  o.rpe_unit = "metres";  // first pose strictly more than 2.5 m further: i + 3
  o.rpe_deltas = {2.5};
  r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_EQ(r.rpe[0].pairs.size(), 7u);
  EXPECT_EQ(r.rpe[0].pairs[0].j, 3u);
  EXPECT_NEAR(r.rpe[0].trans_m.rmse, 0.3, 1e-12);

  o.rpe_deltas = {50};  // longer than the path: n/a, with a warning
  r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_FALSE(r.rpe[0].trans_m.available());
  EXPECT_FALSE(r.warnings.empty());
}

TEST(Rpe, RotationError) {
  // Standing still; the estimate turns 1 degree per pose more than the reference.
  std::vector<SE3> ref, est;
  for (int i = 0; i < 20; ++i) {
    ref.emplace_back(Yaw(0.01 * i), Eigen::Vector3d::Zero());
    est.emplace_back(Yaw(0.01 * i + i * M_PI / 180), Eigen::Vector3d::Zero());
  }
  EvalOptions o = Opts("none");
  o.rpe_deltas = {1, 3};
  const EvalResult r = Evaluate(Traj(ref), Traj(est), o);
  EXPECT_NEAR(r.rpe[0].rot_deg.rmse, 1.0, 1e-9);
  EXPECT_NEAR(r.rpe[1].rot_deg.min, 3.0, 1e-9);
  EXPECT_NEAR(r.rpe[1].trans_m.max, 0.0, 1e-12);
  EXPECT_NEAR(r.ate_rot_deg.max, 19.0, 1e-9);
}

TEST(Drift, KittiSegmentsHandComputed) {
  // 300 poses 1 m apart (299 m); the estimate is 1 % too long.
  std::vector<SE3> ref, est;
  for (int i = 0; i < 300; ++i) {
    ref.emplace_back(SO3(), Eigen::Vector3d(i, 0, 0));
    est.emplace_back(SO3(), Eigen::Vector3d(1.01 * i, 0, 0));
  }
  MatchedPoses m{{}, ref, est};
  for (int i = 0; i < 300; ++i) m.t_ns.push_back(i * 100 * kMs);
  // 100 m: last = first + 101 (strictly beyond), starts 0..190 -> 20 segments, error
  // 1.01 m / 100 m; 200 m: starts 0..90 -> 10 segments, 2.01 m / 200 m.
  DriftResult d = ComputeKittiDrift(m, {100, 200}, 10);
  EXPECT_EQ(d.segments, 30u);
  EXPECT_NEAR(d.trans_percent, (20 * 1.01 + 10 * 1.005) / 30, 1e-9);
  EXPECT_NEAR(d.rot_deg_per_100m, 0.0, 1e-9);
  EXPECT_FALSE(ComputeKittiDrift(m, {400}, 10).available());  // path too short: n/a

  // Rotation drift: k rad per pose, translation exact.
  const double k = 0.001;
  for (int i = 0; i < 300; ++i) m.est[i] = SE3(Yaw(k * i), ref[i].translation());
  d = ComputeKittiDrift(m, {100, 200}, 10);
  const double per_m = (20 * 101 * k / 100 + 10 * 201 * k / 200) / 30;
  EXPECT_NEAR(d.rot_deg_per_100m, per_m * 180 / M_PI * 100, 1e-9);
}

TEST(Completeness, ShareOfTheReferenceSpan) {
  const Trajectory ref = Traj(std::vector<SE3>(101), 100 * kMs);  // 0 .. 10 s
  std::vector<TimeNs> t;
  for (int i = 0; i <= 50; ++i) t.push_back(i * 100 * kMs);  // 0 .. 5 s
  EXPECT_NEAR(Completeness(ref, t, 1.0), 0.5, 1e-12);
  std::vector<TimeNs> gap;
  for (TimeNs s : t) {
    if (s <= 2000 * kMs || s >= 4000 * kMs) gap.push_back(s);  // 2 s hole
  }
  EXPECT_NEAR(Completeness(ref, gap, 1.0), 0.3, 1e-12);
  EXPECT_NEAR(Completeness(ref, gap, 3.0), 0.5, 1e-12);
}

TEST(Degenerate, TooFewMatchesNoOverlapIdenticalNaN) {
  const std::vector<SE3> ref = Helix(20);
  // Two matched poses only.
  Trajectory est = Traj(ref);
  est.poses.resize(2);
  EXPECT_NE(InputErrorOf([&] { Evaluate(Traj(ref), est, Opts("se3")); }).find("only 2 of 2"),
            std::string::npos);
  // Disjoint time ranges.
  EXPECT_NE(InputErrorOf([&] {
              Evaluate(Traj(ref), Traj(ref, 100 * kMs, 1000 * kMs * 1000), Opts("se3"));
            }).find("no time overlap"),
            std::string::npos);
  // All positions identical: alignment impossible (one line), but "none" works and
  // the path-based metrics are n/a.
  const std::vector<SE3> still(20, SE3(SO3(), Eigen::Vector3d(1, 2, 3)));
  for (const char* mode : {"se3", "sim3", "posyaw"}) {
    const std::string msg = InputErrorOf([&] { Evaluate(Traj(still), Traj(still), Opts(mode)); });
    EXPECT_NE(msg.find("cannot align (" + std::string(mode) + ")"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  EvalOptions o = Opts("none");
  o.rpe_unit = "metres";
  const EvalResult r = Evaluate(Traj(still), Traj(still), o);
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.0, 1e-15);
  EXPECT_FALSE(r.rpe[0].trans_m.available());
  EXPECT_FALSE(r.drift.available());
  // NaN pose.
  std::vector<SE3> bad = ref;
  bad[5].translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(InputErrorOf([&] { Evaluate(Traj(ref), Traj(bad), Opts("se3")); }).find("not finite"),
            std::string::npos);
  // Empty.
  EXPECT_NE(InputErrorOf([&] { Evaluate(Traj(ref), Trajectory{}, Opts("se3")); }).find("no poses"),
            std::string::npos);
}

TEST(Degenerate, BarelyOverlappingTimeRangesWarn) {
  // Reference 0 .. 4.9 s, estimate 4.0 .. 8.9 s: 10 poses (18 %) overlap.
  const std::vector<SE3> ref = Helix(50);
  const EvalResult r = Evaluate(Traj(ref), Traj(ref, 100 * kMs, 4000 * kMs), Opts("none"));
  EXPECT_EQ(r.matched, 10u);
  EXPECT_NEAR(r.overlap_fraction, 0.9 / 4.9, 1e-9);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("barely overlap"), std::string::npos) << r.warnings[0];
}

TEST(Degenerate, NearlyCollinearPathWarnsAboutRotation) {
  // A straight line with 1 mm of sideways wobble: position alignment cannot fix the
  // roll about the line, so the rotation ATE is flagged as unreliable.
  std::vector<SE3> line;
  for (int i = 0; i < 40; ++i)
    line.emplace_back(Yaw(0.01 * i),
                      Eigen::Vector3d(0.02 * i, 0.001 * std::sin(1.3 * i), 0.001 * std::cos(i)));
  const auto has_warning = [](const EvalResult& r) {
    for (const auto& w : r.warnings)
      if (w.find("nearly collinear") != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has_warning(Evaluate(Traj(line), Traj(line), Opts("se3"))));
  EXPECT_TRUE(has_warning(Evaluate(Traj(line), Traj(line), Opts("sim3"))));
  // The helix spans a volume; and posyaw (gravity known) is not affected.
  EXPECT_FALSE(has_warning(Evaluate(Traj(Helix(50)), Traj(Helix(50)), Opts("se3"))));
  EXPECT_FALSE(has_warning(Evaluate(Traj(line), Traj(line), Opts("posyaw"))));
}

TEST(Options, CheckNamesTheBadOption) {
  EvalOptions o;
  o.align = "affine";
  EXPECT_NE(InputErrorOf([&] { o.Check(); }).find("option 'align'"), std::string::npos);
  o = EvalOptions();
  o.rpe_deltas = {1.5};
  EXPECT_NE(InputErrorOf([&] { o.Check(); }).find("option 'rpe_deltas'"), std::string::npos);
  o = EvalOptions();
  o.rpe_unit = "furlongs";
  EXPECT_NE(InputErrorOf([&] { o.Check(); }).find("option 'rpe_unit'"), std::string::npos);
  o = EvalOptions();
  o.max_diff_s = 0;
  EXPECT_NE(InputErrorOf([&] { o.Check(); }).find("option 'max_diff_s'"), std::string::npos);
  o = EvalOptions();
  o.est_body_from_cam = {1, 2, 3};
  EXPECT_NE(InputErrorOf([&] { o.Check(); }).find("option 'est_body_from_cam'"), std::string::npos);
  EXPECT_NO_THROW(EvalOptions().Check());
}

TEST(Options, YamlRoundTrip) {
  EvalOptions o;
  o.align = "sim3";
  o.rpe_deltas = {1, 10};
  o.est_body_from_cam = {0.1, 0, 0, 0, 0, 0, 1};
  test::TempDir dir;
  test::WriteText(
      dir / "c.yaml", "eval:\n" + [&] {
        std::string y = OptionsToYaml(o), out;
        size_t start = 0;
        for (size_t nl; (nl = y.find('\n', start)) != std::string::npos; start = nl + 1) {
          out += "  " + y.substr(start, nl - start + 1);
        }
        return out;
      }());
  EvalOptions back;
  ReadOptionsFile(dir / "c.yaml", "eval", &back);
  EXPECT_EQ(back.align, "sim3");
  EXPECT_EQ(back.rpe_deltas, o.rpe_deltas);
  EXPECT_EQ(back.est_body_from_cam, o.est_body_from_cam);
}

TEST(Options, TransformArgument) {
  EXPECT_EQ(ParseTransformArgument("1 2 3 0 0 0 1"), (std::vector<double>{1, 2, 3, 0, 0, 0, 1}));
  EXPECT_EQ(ParseTransformArgument("1,2,3,0,0,0,1").size(), 7u);
  test::TempDir dir;
  test::WriteText(dir / "T.txt", "# body_from_cam\n0 -1 0 0.5\n1 0 0 0\n0 0 1 0\n0 0 0 1\n");
  const std::vector<double> v = ParseTransformArgument((dir / "T.txt").string());
  ASSERT_EQ(v.size(), 7u);
  EXPECT_DOUBLE_EQ(v[0], 0.5);
  EXPECT_NEAR(std::abs(v[5]), std::sqrt(0.5), 1e-12);  // 90 degrees about z
  EXPECT_THROW(ParseTransformArgument("1 2 3"), InputError);
  EXPECT_THROW(ParseTransformArgument("1 2 x 0 0 0 1"), InputError);
}

// Two maps in their own frames (and scales): each aligned on its own.
TEST(Maps, EachMapIsAlignedOnItsOwn) {
  const std::vector<SE3> gt = Helix(60);
  const Trajectory ref = Traj(gt);
  const std::vector<SE3> first(gt.begin(), gt.begin() + 20);
  const std::vector<SE3> second(gt.begin() + 25, gt.end());
  std::vector<SE3> est = Transform(Sim3(2.0, SO3::Exp(Eigen::Vector3d(0.1, 0.2, 0.3)),
                                        Eigen::Vector3d(1, 2, 3)),
                                   first);
  const std::vector<SE3> b =
      Transform(Sim3(0.5, SO3::Exp(Eigen::Vector3d(-0.4, 0, 1)), Eigen::Vector3d(-5, 0, 1)), second);
  est.insert(est.end(), b.begin(), b.end());
  Trajectory e = Traj(est);
  for (size_t i = 20; i < e.size(); ++i) e.poses[i].t_ns += 5 * 100 * kMs;  // lost for 0.5 s

  const EvalResult one = Evaluate(ref, e, Opts("sim3"));
  EXPECT_GT(one.ate_trans_m.rmse, 0.5);  // one alignment for both maps is meaningless
  const EvalResult r = EvaluateMaps(ref, e, {0, 20}, Opts("sim3"));
  ASSERT_EQ(r.maps.size(), 2u);
  EXPECT_EQ(r.largest_map, 1u);
  EXPECT_EQ(r.matched, 35u);
  EXPECT_NEAR(r.scale, 0.5, 1e-9);  // the largest map's
  for (const MapEvalResult& m : r.maps) {
    EXPECT_TRUE(m.evaluated);
    EXPECT_LT(m.ate_trans_m.rmse, 1e-9);
  }
  EXPECT_NEAR(r.maps[0].scale, 2.0, 1e-9);
  EXPECT_EQ(r.maps[1].first_pose, 20u);
  EXPECT_NEAR(r.maps_completeness, (19.0 + 34.0) / 59.0, 1e-9);
  EXPECT_NE(r.warnings.front().find("2 maps, each aligned on its own"), std::string::npos);

  // A map of two poses cannot be aligned: listed with a note, the others evaluated.
  const EvalResult r2 = EvaluateMaps(ref, e, {0, 18, 20}, Opts("sim3"));
  ASSERT_EQ(r2.maps.size(), 3u);
  EXPECT_FALSE(r2.maps[1].evaluated);
  EXPECT_NE(r2.maps[1].note.find("need at least 3"), std::string::npos) << r2.maps[1].note;
  EXPECT_EQ(r2.largest_map, 2u);
}

}  // namespace
}  // namespace inspectmap
