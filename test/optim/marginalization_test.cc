// Marginalisation prior: on a small linear(-Gaussian) problem the prior left by the
// Schur complement reproduces the full problem's solution and covariance of the kept
// states; it handles SE3 pose blocks (lifted Jacobians) and robust kernels; a second
// marginalisation of a prior term works.
#include "optim/marginalization.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

// r = A_a x_a + A_b x_b - z (linear in two Euclidean 2-vectors).
class LinearPair final : public ceres::SizedCostFunction<2, 2, 2> {
 public:
  LinearPair(Eigen::Matrix2d A, Eigen::Matrix2d B, Eigen::Vector2d z) : A_(A), B_(B), z_(z) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    Eigen::Map<Eigen::Vector2d> res(r);
    res = A_ * Eigen::Map<const Eigen::Vector2d>(p[0]) + B_ * Eigen::Map<const Eigen::Vector2d>(p[1]) - z_;
    using M = Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>;
    if (J && J[0]) M{J[0]} = A_;
    if (J && J[1]) M{J[1]} = B_;
    return true;
  }

 private:
  Eigen::Matrix2d A_, B_;
  Eigen::Vector2d z_;
};

// r = x - z.
class Unary final : public ceres::SizedCostFunction<2, 2> {
 public:
  explicit Unary(Eigen::Vector2d z, double w) : z_(z), w_(w) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    Eigen::Map<Eigen::Vector2d> res(r);
    res = w_ * (Eigen::Map<const Eigen::Vector2d>(p[0]) - z_);
    using M = Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>;
    if (J && J[0]) M{J[0]} = w_ * Eigen::Matrix2d::Identity();
    return true;
  }

 private:
  Eigen::Vector2d z_;
  double w_;
};

ceres::Solver::Options Tight() {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.function_tolerance = so.gradient_tolerance = so.parameter_tolerance = 1e-15;
  return so;
}

struct Chain {
  // x0 - x1 - x2 - x3 with a unary on x0 and x3.
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::vector<int>> blocks;  // indices of states per cost
  Chain() {
    costs.push_back(std::make_unique<Unary>(Eigen::Vector2d(0.1, -0.2), 2.0));
    blocks.push_back({0});
    for (int k = 0; k < 3; ++k) {
      Eigen::Matrix2d A;
      A << -1.0, 0.1 * k, 0.05, -1.2;
      costs.push_back(std::make_unique<LinearPair>(A, Eigen::Matrix2d::Identity(),
                                                   Eigen::Vector2d(1.0 + k, 0.5 - 0.3 * k)));
      blocks.push_back({k, k + 1});
    }
    costs.push_back(std::make_unique<Unary>(Eigen::Vector2d(3.2, -0.4), 0.5));
    blocks.push_back({3});
  }
};

Eigen::VectorXd SolveFull(const Chain& c, std::vector<std::array<double, 2>> x) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (size_t i = 0; i < c.costs.size(); ++i) {
    std::vector<double*> b;
    for (int k : c.blocks[i]) b.push_back(x[static_cast<size_t>(k)].data());
    problem.AddResidualBlock(c.costs[i].get(), nullptr, b);
  }
  ceres::Solver::Options so = Tight();
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  Eigen::VectorXd out(8);
  for (int k = 0; k < 4; ++k) out.segment<2>(2 * k) = Eigen::Vector2d(x[k][0], x[k][1]);
  return out;
}

TEST(Marginalization, PriorReproducesTheFullSolutionOnALinearChain) {
  Chain c;
  const Eigen::VectorXd full = SolveFull(c, std::vector<std::array<double, 2>>(4, {0.0, 0.0}));
  // Marginalise x0 at an arbitrary linearisation point (exact: the problem is linear).
  std::vector<std::array<double, 2>> x(4, {0.3, -0.1});
  std::vector<MarginalizationTerm> terms;
  terms.push_back({c.costs[0].get(), nullptr, {x[0].data()}, {0}});
  terms.push_back({c.costs[1].get(), nullptr, {x[0].data(), x[1].data()}, {0}});
  auto prior = std::shared_ptr<const MarginalizationPrior>(Marginalize(terms, {}));
  ASSERT_TRUE(prior);
  ASSERT_EQ(prior->blocks.size(), 1u);
  EXPECT_EQ(prior->blocks[0], x[1].data());
  // Solve x1..x3 with the prior instead of the marginalised terms.
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  MarginalizationCost prior_cost(prior);
  problem.AddResidualBlock(&prior_cost, nullptr, std::vector<double*>{x[1].data()});
  for (size_t i = 2; i < c.costs.size(); ++i) {
    std::vector<double*> b;
    for (int k : c.blocks[i]) b.push_back(x[static_cast<size_t>(k)].data());
    problem.AddResidualBlock(c.costs[i].get(), nullptr, b);
  }
  ceres::Solver::Options so = Tight();
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  for (int k = 1; k < 4; ++k) {
    EXPECT_NEAR(x[k][0], full[2 * k], 1e-8) << "x" << k;
    EXPECT_NEAR(x[k][1], full[2 * k + 1], 1e-8) << "x" << k;
  }
  // The prior's information equals the Schur complement computed by hand.
  Eigen::MatrixXd J(4, 4);
  J.setZero();
  J.block<2, 2>(0, 0) = 2.0 * Eigen::Matrix2d::Identity();
  Eigen::Matrix2d A;
  A << -1.0, 0.0, 0.05, -1.2;
  J.block<2, 2>(2, 0) = A;
  J.block<2, 2>(2, 2) = Eigen::Matrix2d::Identity();
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::Matrix2d schur =
      H.block<2, 2>(2, 2) - H.block<2, 2>(2, 0) * H.block<2, 2>(0, 0).inverse() * H.block<2, 2>(0, 2);
  EXPECT_LT((prior->J.transpose() * prior->J - schur).norm(), 1e-9);
}

TEST(Marginalization, RemarginalizingAPriorIsExact) {
  Chain c;
  const Eigen::VectorXd full = SolveFull(c, std::vector<std::array<double, 2>>(4, {0.0, 0.0}));
  std::vector<std::array<double, 2>> x(4, {0.0, 0.0});
  auto p1 = std::shared_ptr<const MarginalizationPrior>(
      Marginalize({{c.costs[0].get(), nullptr, {x[0].data()}, {0}},
                   {c.costs[1].get(), nullptr, {x[0].data(), x[1].data()}, {0}}},
                  {}));
  MarginalizationCost p1_cost(p1);
  auto p2 = std::shared_ptr<const MarginalizationPrior>(
      Marginalize({{&p1_cost, nullptr, {x[1].data()}, {0}},
                   {c.costs[2].get(), nullptr, {x[1].data(), x[2].data()}, {0}}},
                  {}));
  ASSERT_TRUE(p2);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  MarginalizationCost p2_cost(p2);
  problem.AddResidualBlock(&p2_cost, nullptr, std::vector<double*>{x[2].data()});
  problem.AddResidualBlock(c.costs[3].get(), nullptr, x[2].data(), x[3].data());
  problem.AddResidualBlock(c.costs[4].get(), nullptr, x[3].data());
  ceres::Solver::Options so = Tight();
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  EXPECT_NEAR(x[2][0], full[4], 1e-8);
  EXPECT_NEAR(x[3][1], full[7], 1e-8);
}

// A pose block: the prior's residual moves with Log(x0^-1 x), lifted Jacobian.
class PosePrior final : public ceres::SizedCostFunction<6, 7> {
 public:
  explicit PosePrior(SE3 z) : z_(z) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    Eigen::Map<Eigen::Matrix<double, 6, 1>> res(r);
    res = (z_.inverse() * PoseFromParams(p[0])).Log();
    if (J && J[0]) {
      Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> Jm(J[0]);
      Jm.setZero();
      Jm.leftCols<6>().setIdentity();
    }
    return true;
  }

 private:
  SE3 z_;
};

TEST(Marginalization, PoseBlocksUseTheTangentAndTheLoss) {
  const SE3 z(SO3::Exp(Eigen::Vector3d(0.1, 0.2, -0.1)), Eigen::Vector3d(1, 2, 3));
  PosePrior cost(z);
  std::array<double, 7> pose;
  PoseToParams(z * SE3::Exp((Eigen::Matrix<double, 6, 1>() << 0.01, 0, 0, 0, 0.002, 0).finished()), pose.data());
  std::array<double, 2> other{0, 0};
  Unary other_cost(Eigen::Vector2d(1, 1), 1.0);
  ceres::CauchyLoss loss(1.0);
  auto prior = Marginalize({{&cost, &loss, {pose.data()}, {}}, {&other_cost, nullptr, {other.data()}, {0}}},
                           {pose.data()});
  ASSERT_TRUE(prior);
  ASSERT_EQ(prior->tangent_sizes[0], 6);
  MarginalizationCost pc(std::shared_ptr<const MarginalizationPrior>(std::move(prior)));
  // At the linearisation point the prior residual reproduces the (robustified) cost.
  const double* ptr[1] = {pose.data()};
  Eigen::VectorXd r(pc.num_residuals());
  std::vector<double> jac(static_cast<size_t>(pc.num_residuals()) * 7);
  double* jp[1] = {jac.data()};
  ASSERT_TRUE(pc.Evaluate(ptr, r.data(), jp));
  double rho[3];
  loss.Evaluate(0.01 * 0.01 + 0.002 * 0.002, rho);
  EXPECT_NEAR(r.squaredNorm(), rho[1] * (0.01 * 0.01 + 0.002 * 0.002), 1e-12);
  // Lifted: the 7th Jacobian column is zero.
  for (int i = 0; i < pc.num_residuals(); ++i) EXPECT_EQ(jac[static_cast<size_t>(i) * 7 + 6], 0.0);
}

}  // namespace
}  // namespace inspectmap
