// Marginalisation of a sliding window's oldest states into a linear prior (Schur
// complement), and the prior as a Ceres cost on the states that remain.
//
// Written for inspectmap after the scheme of VINS-Mono (Qin et al., T-RO 2018, sec.
// VI-D) and Sibley's sliding-window filter; no VINS code. The residual blocks that touch
// the states to drop are linearised at the current estimate x0 (robust kernels applied
// as Ceres does, with the sqrt of the kernel's first derivative), stacked into the
// Gauss-Newton system H dx = -g in the tangent space, and the dropped states are
// eliminated:
//   H* = H_rr - H_rm H_mm^-1 H_mr,   g* = g_r - H_rm H_mm^-1 g_m.
// The prior is then || J* dx + r* ||^2 with J*^T J* = H*, J*^T r* = g* (eigen-
// decomposition, eigenvalues below a threshold dropped), and dx = x (-) x0 on each kept
// block: Log(x0^-1 x) for SE3Manifold pose blocks (pose_manifold.h), x - x0 otherwise.
// The Jacobian of the prior is J* itself (first-estimate Jacobians: the linearisation
// point of the marginalised terms never moves), written lifted for pose blocks.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <Eigen/Core>
#include <map>
#include <memory>
#include <vector>

namespace inspectmap {

// One residual block to marginalise: the cost (not owned; it must outlive Marginalize()),
// an optional loss (not owned), its parameter blocks, and which of them to drop.
struct MarginalizationTerm {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;
  std::vector<double*> blocks;
  std::vector<int> drop;  // indices into `blocks` of the states eliminated
};

// The linear prior on the kept states after a marginalisation.
class MarginalizationPrior {
 public:
  // Kept parameter blocks in the prior's order, their ambient and tangent sizes,
  // and the linearisation point x0.
  std::vector<double*> blocks;
  std::vector<int> ambient_sizes, tangent_sizes;
  std::vector<std::vector<double>> x0;
  Eigen::MatrixXd J;  // rows x total tangent size
  Eigen::VectorXd r;  // rows
  int tangent_size() const;
  // True if `block` is one of the kept blocks.
  bool Holds(const double* block) const;
};

// Options of the Schur complement.
struct MarginalizationOptions {
  double eigenvalue_threshold = 1e-8;  // eigenvalues of H* below this are dropped [-]
};

// Linearises `terms` at the current parameter values and eliminates the blocks listed
// in each term's `drop`. A block given as SE3 pose (`pose_blocks` holds it) has ambient
// size 7 and tangent 6 (SE3Manifold, lifted Jacobians); any other block is Euclidean
// with its size taken from the cost. Returns nullptr if nothing is kept.
// Throws std::invalid_argument if a cost cannot be evaluated.
// `manifold_blocks`: other blocks on a manifold (e.g. lines, PluckerManifold), whose
// ambient Jacobians are multiplied by the manifold's PlusJacobian; they must be dropped
// (a kept one throws std::invalid_argument: the prior keeps poses and Euclidean blocks).
std::unique_ptr<MarginalizationPrior> Marginalize(
    const std::vector<MarginalizationTerm>& terms, const std::vector<const double*>& pose_blocks,
    const MarginalizationOptions& options = {},
    const std::map<const double*, const ceres::Manifold*>& manifold_blocks = {});

// The prior as a Ceres cost over prior.blocks (in that order), r* + J* dx.
class MarginalizationCost final : public ceres::CostFunction {
 public:
  explicit MarginalizationCost(std::shared_ptr<const MarginalizationPrior> prior);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  const MarginalizationPrior& prior() const { return *prior_; }

 private:
  std::shared_ptr<const MarginalizationPrior> prior_;
};

}  // namespace inspectmap
