// Loop closure: candidates and the pose-graph correction (see loop_closure.h).
#include "slam/loop_closure.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>

#include "optim/four_dof_residual.h"
#include "optim/pose_manifold.h"
#include "optim/relative_pose_residual.h"

namespace inspectmap::slam {
namespace {

// Every pose graph: sparse normal Cholesky, one thread (deterministic), silent.
int SolveGraph(int iterations, ceres::Problem* problem) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  return static_cast<int>(summary.iterations.size());
}

}  // namespace

std::vector<int64_t> LoopCandidates(const WorkingMap& map, int64_t kf_id, const LoopOptions& o) {
  const Keyframe& kf = map.keyframes.at(kf_id);
  const Eigen::Vector3d c = kf.T_wc.translation();
  const Eigen::Vector3d axis = kf.T_wc.rotation() * Eigen::Vector3d::UnitZ();
  const double cos_max = std::cos(o.max_view_angle_deg * M_PI / 180.0);
  const TimeNs min_gap_ns = static_cast<TimeNs>(o.min_time_gap_s * 1e9);
  std::vector<std::pair<double, int64_t>> found;
  for (const auto& [id, other] : map.keyframes) {
    if (id > kf_id - o.min_keyframe_gap) break;  // ids grow with time
    if (kf.t_ns - other.t_ns < min_gap_ns || kf.covisible.count(id)) continue;
    const double d = (other.T_wc.translation() - c).norm();
    if (d > o.search_radius_m) continue;
    if ((other.T_wc.rotation() * Eigen::Vector3d::UnitZ()).dot(axis) < cos_max) continue;
    found.emplace_back(d, id);
  }
  std::sort(found.begin(), found.end());
  std::vector<int64_t> out;
  for (const auto& [d, id] : found) {
    if (static_cast<int>(out.size()) >= o.max_candidates) break;
    out.push_back(id);
  }
  return out;
}

std::vector<PoseGraphEdge> EssentialGraphEdges(const WorkingMap& map, int covisibility_edge_min) {
  std::vector<PoseGraphEdge> edges;
  int64_t previous = -1;
  for (const auto& [id, kf] : map.keyframes) {
    if (previous >= 0)
      edges.push_back({previous, id, map.keyframes.at(previous).T_wc.inverse() * kf.T_wc, 1.0});
    previous = id;
    for (const auto& [other, n] : kf.covisible)
      if (other < id && n >= covisibility_edge_min && map.keyframes.count(other))
        edges.push_back({other, id, map.keyframes.at(other).T_wc.inverse() * kf.T_wc, 1.0});
  }
  return edges;
}

int SolvePoseGraph(const std::vector<PoseGraphEdge>& edges, int64_t fixed_id, int iterations,
                   std::map<int64_t, SE3>* poses) {
  std::map<int64_t, std::array<double, 7>> params;
  for (const auto& [id, T] : *poses) PoseToParams(T, params[id].data());
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  SE3Manifold manifold;
  for (auto& [id, p] : params) problem.AddParameterBlock(p.data(), 7, &manifold);
  if (params.count(fixed_id)) problem.SetParameterBlockConstant(params[fixed_id].data());
  for (const PoseGraphEdge& e : edges) {
    if (!params.count(e.a) || !params.count(e.b)) continue;
    const Eigen::Matrix<double, 6, 6> info = e.weight * Eigen::Matrix<double, 6, 6>::Identity();
    problem.AddResidualBlock(new RelativePoseResidual(e.a_from_b, info), nullptr, params[e.a].data(),
                             params[e.b].data());
  }
  const int iterations_run = SolveGraph(iterations, &problem);
  for (auto& [id, T] : *poses) T = PoseFromParams(params[id].data());
  return iterations_run;
}

int SolvePoseGraph4Dof(const std::vector<PoseGraphEdge>& edges, int64_t fixed_id, int iterations,
                       std::map<int64_t, SE3>* poses) {
  struct Block {
    double yaw;
    std::array<double, 3> p;
    Eigen::Matrix3d tilt;
  };
  std::map<int64_t, Block> blocks;
  for (const auto& [id, T] : *poses) {
    const Eigen::Matrix3d R = T.rotation().matrix();
    const Eigen::Vector3d t = T.translation();
    blocks[id] = {YawOf(R), {t.x(), t.y(), t.z()}, TiltOf(R)};
  }
  ceres::Problem problem;
  for (auto& [id, b] : blocks) {
    problem.AddParameterBlock(&b.yaw, 1);
    problem.AddParameterBlock(b.p.data(), 3);
  }
  if (blocks.count(fixed_id)) {
    problem.SetParameterBlockConstant(&blocks[fixed_id].yaw);
    problem.SetParameterBlockConstant(blocks[fixed_id].p.data());
  }
  for (const PoseGraphEdge& e : edges) {
    if (!blocks.count(e.a) || !blocks.count(e.b)) continue;
    Block& a = blocks[e.a];
    Block& b = blocks[e.b];
    // The measured relative yaw: of a's current orientation composed with the edge.
    const Eigen::Matrix3d Ra = poses->at(e.a).rotation().matrix();
    const double yaw_ab = YawOf(Ra * e.a_from_b.rotation().matrix()) - YawOf(Ra);
    // The measured translation in a's frame, with a's current tilt.
    const double w = std::sqrt(e.weight);
    problem.AddResidualBlock(FourDofError::Create(e.a_from_b.translation(), yaw_ab, a.tilt, 1.0 / w, 1.0 / w), nullptr,
                             &a.yaw, a.p.data(), &b.yaw, b.p.data());
  }
  const int iterations_run = SolveGraph(iterations, &problem);
  for (auto& [id, T] : *poses) {
    const Block& b = blocks[id];
    const Eigen::Matrix3d R = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * b.tilt;
    T = SE3(Eigen::Quaterniond(R).normalized(), Eigen::Vector3d(b.p[0], b.p[1], b.p[2]));
  }
  return iterations_run;
}

namespace {

struct Sim3EdgeError {
  Sim3EdgeError(const Sim3& measured, const Sim3& a0, const Sim3& b0, double weight)
      : m_inv(measured.inverse()), a0(a0), b0(b0), w(std::sqrt(weight)) {}
  bool operator()(const double* da, const double* db, double* r) const {
    const Sim3 a = Sim3::Exp(Eigen::Map<const Sim3::Tangent>(da)) * a0;
    const Sim3 b = Sim3::Exp(Eigen::Map<const Sim3::Tangent>(db)) * b0;
    const Sim3::Tangent e = (m_inv * a.inverse() * b).Log();
    for (int i = 0; i < 7; ++i) r[i] = w * e[i];
    return true;
  }
  Sim3 m_inv, a0, b0;
  double w;
};

}  // namespace

int SolvePoseGraphSim3(const std::vector<Sim3Edge>& edges, int64_t fixed_id, int iterations,
                       std::map<int64_t, Sim3>* poses) {
  std::map<int64_t, std::array<double, 7>> delta;
  for (const auto& [id, S] : *poses) delta[id].fill(0.0);
  ceres::Problem problem;
  for (auto& [id, d] : delta) problem.AddParameterBlock(d.data(), 7);
  if (delta.count(fixed_id)) problem.SetParameterBlockConstant(delta[fixed_id].data());
  for (const Sim3Edge& e : edges) {
    if (!delta.count(e.a) || !delta.count(e.b)) continue;
    problem.AddResidualBlock(new ceres::NumericDiffCostFunction<Sim3EdgeError, ceres::CENTRAL, 7, 7, 7>(
                                 new Sim3EdgeError(e.a_from_b, poses->at(e.a), poses->at(e.b), e.weight)),
                             nullptr, delta[e.a].data(), delta[e.b].data());
  }
  const int iterations_run = SolveGraph(iterations, &problem);
  for (auto& [id, S] : *poses) S = Sim3::Exp(Eigen::Map<const Sim3::Tangent>(delta[id].data())) * S;
  return iterations_run;
}

int ApplyKeyframeSimilarities(const std::map<int64_t, Sim3>& poses, WorkingMap* map) {
  int moved_count = 0;
  std::map<int64_t, Sim3> moved;  // new_world_from_old_world per keyframe
  for (auto& [id, kf] : map->keyframes) {
    const auto it = poses.find(id);
    if (it == poses.end()) continue;
    moved[id] = it->second * Sim3(kf.T_wc).inverse();
    const SE3 T(it->second.rotation(), it->second.translation());
    if ((T.translation() - kf.T_wc.translation()).norm() > 1e-9) ++moved_count;
    kf.T_wc = T;
  }
  for (auto& [lid, lm] : map->landmarks) {
    auto it = moved.find(lm.reference_keyframe);
    if (it != moved.end()) lm.p_w = it->second * lm.p_w;
  }
  return moved_count;
}

int ApplyKeyframePoses(const std::map<int64_t, SE3>& poses, WorkingMap* map) {
  int moved_count = 0;
  std::map<int64_t, SE3> moved;  // new_from_old world transform per keyframe
  for (auto& [id, kf] : map->keyframes) {
    const auto it = poses.find(id);
    if (it == poses.end()) continue;
    moved[id] = it->second * kf.T_wc.inverse();
    if ((it->second.translation() - kf.T_wc.translation()).norm() > 1e-9) ++moved_count;
    kf.T_wc = it->second;
    // A dense depth constraint is a measurement: it stays.
  }
  for (auto& [lid, lm] : map->landmarks) {
    auto it = moved.find(lm.reference_keyframe);
    if (it != moved.end()) lm.p_w = it->second * lm.p_w;
  }
  return moved_count;
}

LoopCorrection CorrectLoop(int64_t kf_id, int64_t loop_kf, const SE3& T_wc_corrected, const LoopOptions& o,
                           WorkingMap* map) {
  LoopCorrection out;
  const SE3 before = map->keyframes.at(kf_id).T_wc;
  const SE3 correction = T_wc_corrected * before.inverse();  // world correction at kf_id
  out.translation_m = (T_wc_corrected.translation() - before.translation()).norm();
  out.rotation_deg = correction.rotation().Log().norm() * 180.0 / M_PI;

  // Measurements: the relative poses before the correction, and the loop edge.
  std::vector<PoseGraphEdge> edges = EssentialGraphEdges(*map, o.covisibility_edge_min);
  edges.push_back({loop_kf, kf_id, map->keyframes.at(loop_kf).T_wc.inverse() * T_wc_corrected, o.loop_edge_weight});

  // Initial values: the correction spread along the chain after the old keyframe.
  const SE3::Tangent xi = correction.Log();
  const double span = static_cast<double>(std::max<int64_t>(1, kf_id - loop_kf));
  std::map<int64_t, SE3> poses;
  for (const auto& [id, kf] : map->keyframes) {
    SE3 T = kf.T_wc;
    if (id > loop_kf) T = SE3::Exp(xi * (std::min(1.0, static_cast<double>(id - loop_kf) / span))) * T;
    poses[id] = T;
  }
  out.edges = static_cast<int>(edges.size());
  SolvePoseGraph(edges, map->keyframes.begin()->first, 20, &poses);
  out.keyframes_moved = ApplyKeyframePoses(poses, map);
  return out;
}

}  // namespace inspectmap::slam
