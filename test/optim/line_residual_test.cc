// Line landmarks (issue 16): the Plücker manifold's 4-DoF orthonormal update, the line
// reprojection residual (zero at the truth, analytic Jacobians against central
// differences through both manifolds), two-view triangulation and its degenerate cases,
// and a Ceres solve that pulls a perturbed line back onto the truth.
#include "optim/line_residual.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/SVD>

#include "optim/jacobian_check.h"
#include "optim/marginalization.h"
#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

const SE3 kBodyFromCamera(SO3::Exp(Eigen::Vector3d(0.02, -1.55, 0.01)), Eigen::Vector3d(-0.02, -0.06, 0.01));

// A corridor edge: from (1, -0.5, 2) to (1, 3, 2.4) in the world.
const Eigen::Vector3d kP(1.0, -0.5, 2.0), kQ(1.0, 3.0, 2.4);

SE3 CameraAt(const Eigen::Vector3d& c) {
  // Looking along +x (the camera's z) with its y down (world -z).
  Eigen::Matrix3d R;
  R.col(2) = Eigen::Vector3d::UnitX();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(0) = R.col(1).cross(R.col(2));
  return SE3(SO3(R), c);
}

// The observed segment (normalised coordinates) of the world segment p-q in the camera.
LineObservationView Observe(const SE3& world_from_camera, const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  const SE3 cw = world_from_camera.inverse();
  const Eigen::Vector3d a = cw * p, b = cw * q;
  return {world_from_camera, a.head<2>() / a.z(), b.head<2>() / b.z()};
}

std::vector<double> LineParams(const PluckerLine& l) {
  std::vector<double> x(6);
  LineToParams(l, x.data());
  return x;
}
std::vector<double> PoseParams(const SE3& T) {
  std::vector<double> x(7);
  PoseToParams(T, x.data());
  return x;
}

TEST(PluckerManifold, PlusMinusRoundTripAndConstraints) {
  PluckerManifold m;
  const std::vector<double> x = LineParams(PluckerLine::Through(kP, kQ));
  double zero[4] = {0, 0, 0, 0}, y[6], d[4];
  ASSERT_TRUE(m.Plus(x.data(), zero, y));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(y[i], x[i], 1e-12);
  const double delta[4] = {0.01, -0.02, 0.03, 0.05};
  ASSERT_TRUE(m.Plus(x.data(), delta, y));
  const PluckerLine l = LineFromParams(y);
  EXPECT_NEAR(l.n.dot(l.v), 0.0, 1e-12);  // the Plücker constraint holds
  EXPECT_NEAR(l.n.squaredNorm() + l.v.squaredNorm(), 1.0, 1e-12);
  ASSERT_TRUE(m.Minus(y, x.data(), d));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(d[i], delta[i], 1e-9);
  // PlusJacobian against central differences of Plus; MinusJacobian is its left inverse.
  double J[24], Jm[24];
  ASSERT_TRUE(m.PlusJacobian(x.data(), J));
  ASSERT_TRUE(m.MinusJacobian(x.data(), Jm));
  const Eigen::Map<Eigen::Matrix<double, 6, 4, Eigen::RowMajor>> Jp(J);
  const Eigen::Map<Eigen::Matrix<double, 4, 6, Eigen::RowMajor>> Jmi(Jm);
  EXPECT_LT((Jmi * Jp - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  for (int k = 0; k < 4; ++k) {
    double dp[4] = {0, 0, 0, 0}, a[6], b[6];
    dp[k] = 1e-6;
    m.Plus(x.data(), dp, a);
    dp[k] = -1e-6;
    m.Plus(x.data(), dp, b);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR((a[i] - b[i]) / 2e-6, Jp(i, k), 1e-7) << i << "," << k;
  }
}

TEST(LineReprojectionResidual, ZeroAtTruthAndJacobiansMatchNumericalDifferences) {
  const SE3 T_wc = CameraAt(Eigen::Vector3d(-2.0, 0.3, 1.6));
  const SE3 T_wb = T_wc * kBodyFromCamera.inverse();
  const LineObservationView o = Observe(T_wc, kP, kQ);
  LineReprojectionResidual r(o.start, o.end, kBodyFromCamera, 400.0);
  std::vector<double> pose = PoseParams(T_wb), line = LineParams(PluckerLine::Through(kP, kQ));
  const double* ptrs[2] = {pose.data(), line.data()};
  Eigen::Vector2d res;
  ASSERT_TRUE(r.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_LT(res.norm(), 1e-9);
  // Shifting the line by 1 cm sideways moves its image: the residual sees it.
  const PluckerLine shifted = PluckerLine::Through(kP + Eigen::Vector3d(0, 0, 0.01), kQ + Eigen::Vector3d(0, 0, 0.01));
  line = LineParams(shifted);
  ptrs[1] = line.data();  // the assignment may have moved the buffer
  ASSERT_TRUE(r.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_GT(res.norm(), 0.5);
  SE3Manifold pm;
  PluckerManifold lm;
  for (const Eigen::Vector2d& noise : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.01, -0.02)}) {
    LineReprojectionResidual rn(o.start + noise, o.end - noise, kBodyFromCamera, 400.0);
    const double worst =
        test::CheckCostFunctionJacobians(rn, {PoseParams(T_wb), LineParams(shifted)}, {&pm, &lm}, 1e-5);
    EXPECT_LT(worst, 1e-5);
  }
}

TEST(LineTriangulation, TwoViewsRecoverTheLineAndDegenerateCasesAreRejected) {
  const LineObservationView a = Observe(CameraAt(Eigen::Vector3d(-2.0, 0.3, 1.6)), kP, kQ);
  const LineObservationView b = Observe(CameraAt(Eigen::Vector3d(-1.7, 0.9, 1.2)), kP, kQ);
  PluckerLine l;
  ASSERT_EQ(TriangulateLine({a, b}, {}, &l), LineTriangulationStatus::kOk);
  const PluckerLine truth = PluckerLine::Through(kP, kQ);
  const double sign = l.v.dot(truth.v) > 0 ? 1 : -1;
  EXPECT_LT((sign * l.n - truth.n).norm() + (sign * l.v - truth.v).norm(), 1e-9);
  // Endpoints for display: the observed ends back-projected onto the line.
  const auto [s, e] = LineEndpoints(l, a);
  EXPECT_LT((s - kP).norm(), 1e-6);
  EXPECT_LT((e - kQ).norm(), 1e-6);
  // One view is not enough.
  EXPECT_EQ(TriangulateLine({a}, {}, &l), LineTriangulationStatus::kTooFewViews);
  // The second camera moved along the line's direction: both planes contain the
  // baseline and the line, so they coincide (the epipolar-plane degeneracy).
  const Eigen::Vector3d c0(-2.0, 0.3, 1.6);
  const LineObservationView along = Observe(CameraAt(c0 + 0.5 * (kQ - kP).normalized()), kP, kQ);
  EXPECT_EQ(TriangulateLine({Observe(CameraAt(c0), kP, kQ), along}, {}, &l), LineTriangulationStatus::kDegenerate);
  // A far line is rejected (seen over a wide baseline, else it is degenerate first).
  const Eigen::Vector3d far(60, 0, 0);
  EXPECT_EQ(TriangulateLine({Observe(CameraAt(Eigen::Vector3d(-2.0, 0.3, 1.6)), kP + far, kQ + far),
                             Observe(CameraAt(Eigen::Vector3d(-2.0, 12.0, -3.0)), kP + far, kQ + far)},
                            {}, &l),
            LineTriangulationStatus::kTooFar);
  EXPECT_STREQ(ToString(LineTriangulationStatus::kDegenerate), "degenerate (near the epipolar plane)");
}

TEST(LineReprojectionResidual, CeresPullsAPerturbedLineOntoTheTruth) {
  std::vector<SE3> cams;
  for (int k = 0; k < 4; ++k) cams.push_back(CameraAt(Eigen::Vector3d(-2.0 + 0.2 * k, 0.3 + 0.4 * k, 1.6 - 0.1 * k)));
  std::vector<std::vector<double>> poses;
  for (const SE3& c : cams) poses.push_back(PoseParams(c * kBodyFromCamera.inverse()));
  const PluckerLine truth = PluckerLine::Through(kP, kQ);
  std::vector<double> line =
      LineParams(PluckerLine::Through(kP + Eigen::Vector3d(0.05, -0.1, 0.08), kQ + Eigen::Vector3d(-0.07, 0.1, -0.05)));
  ceres::Problem problem;
  problem.AddParameterBlock(line.data(), 6, new PluckerManifold);
  for (size_t k = 0; k < cams.size(); ++k) {
    const LineObservationView o = Observe(cams[k], kP, kQ);
    problem.AddParameterBlock(poses[k].data(), 7, new SE3Manifold);
    problem.SetParameterBlockConstant(poses[k].data());
    problem.AddResidualBlock(new LineReprojectionResidual(o.start, o.end, kBodyFromCamera, 400.0), nullptr,
                             poses[k].data(), line.data());
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 30;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const PluckerLine l = LineFromParams(line.data());
  const double sign = l.v.dot(truth.v) > 0 ? 1 : -1;
  EXPECT_LT((sign * l.n - truth.n).norm() + (sign * l.v - truth.v).norm(), 1e-7) << summary.BriefReport();
}

}  // namespace
}  // namespace inspectmap

namespace inspectmap {
namespace {

TEST(LineMarginalization, ADroppedLineLeavesAPriorOnThePosesAndAKeptOneIsRefused) {
  std::vector<std::vector<double>> poses;
  for (int k = 0; k < 3; ++k)
    poses.push_back(PoseParams(CameraAt(Eigen::Vector3d(-2.0 + 0.3 * k, 0.3 + 0.5 * k, 1.6)) * kBodyFromCamera.inverse()));
  std::vector<double> line = LineParams(PluckerLine::Through(kP, kQ));
  PluckerManifold lm;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<MarginalizationTerm> terms;
  for (int k = 0; k < 3; ++k) {
    const LineObservationView o = Observe(CameraAt(Eigen::Vector3d(-2.0 + 0.3 * k, 0.3 + 0.5 * k, 1.6)), kP, kQ);
    costs.push_back(std::make_unique<LineReprojectionResidual>(o.start, o.end, kBodyFromCamera, 400.0));
    terms.push_back({costs.back().get(), nullptr, {poses[k].data(), line.data()}, {1}});
  }
  const std::vector<const double*> pose_blocks = {poses[0].data(), poses[1].data(), poses[2].data()};
  const auto prior = Marginalize(terms, pose_blocks, {}, {{line.data(), &lm}});
  ASSERT_NE(prior, nullptr);
  EXPECT_EQ(prior->tangent_size(), 18);  // the three poses; the line's 4 DoF were eliminated
  EXPECT_FALSE(prior->Holds(line.data()));
  // 6 residuals on 18 + 4 unknowns, the line eliminated: 2 directions of information.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(prior->J);
  const Eigen::VectorXd sv = svd.singularValues();
  ASSERT_GE(sv.size(), 2);
  EXPECT_GT(sv(1), 1e-3 * sv(0));
  if (sv.size() > 2) EXPECT_LT(sv(2), 1e-5 * sv(0));
  for (auto& t : terms) t.drop.clear();
  EXPECT_THROW(Marginalize(terms, pose_blocks, {}, {{line.data(), &lm}}), std::invalid_argument);
}

}  // namespace
}  // namespace inspectmap
