#include "eval/eval_options.h"

#include <Eigen/Geometry>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "util/text_file.h"

namespace inspectmap {
namespace {

std::string Lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool AllFinite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

std::string ToString(AlignMode mode) {
  switch (mode) {
    case AlignMode::kNone:
      return "none";
    case AlignMode::kSE3:
      return "se3";
    case AlignMode::kSim3:
      return "sim3";
    case AlignMode::kPosYaw:
      return "posyaw";
    case AlignMode::kOrigin:
      return "origin";
    case AlignMode::kFixed:
      return "fixed";
  }
  return "?";
}

AlignMode AlignModeFromString(std::string_view name) {
  const std::string n = Lower(name);
  if (n == "none") return AlignMode::kNone;
  if (n == "se3") return AlignMode::kSE3;
  if (n == "sim3") return AlignMode::kSim3;
  if (n == "posyaw" || n == "4dof") return AlignMode::kPosYaw;
  if (n == "fixed") return AlignMode::kFixed;
  if (n == "origin") return AlignMode::kOrigin;
  throw InputError("unknown alignment '" + std::string(name) +
                   "' (expected none, se3, sim3, posyaw, origin or fixed)");
}

std::string ToString(DeltaUnit unit) {
  switch (unit) {
    case DeltaUnit::kFrames:
      return "frames";
    case DeltaUnit::kSeconds:
      return "seconds";
    case DeltaUnit::kMetres:
      return "metres";
  }
  return "?";
}

DeltaUnit DeltaUnitFromString(std::string_view name) {
  const std::string n = Lower(name);
  if (n == "frames" || n == "f") return DeltaUnit::kFrames;
  if (n == "seconds" || n == "s") return DeltaUnit::kSeconds;
  if (n == "metres" || n == "meters" || n == "m") return DeltaUnit::kMetres;
  throw InputError("unknown RPE delta unit '" + std::string(name) +
                   "' (expected frames, seconds or metres)");
}

void EvalOptions::Visit(OptionVisitor& v) {
  v.Field("max_diff_s", &max_diff_s, "largest |t_ref - (t_est + offset)| of a pair [s]");
  v.Field("offset_s", &offset_s, "added to the estimate's stamps [s]");
  v.Field("interpolate_ref", &interpolate_ref, "interpolate the reference at estimate stamps");
  v.Field("max_interp_gap_s", &max_interp_gap_s, "largest reference gap to interpolate across [s]");
  v.Field("align", &align, "alignment: none, se3, sim3, posyaw, origin (first poses equal), fixed");
  v.Field("fixed_alignment", &fixed_alignment, "align fixed: ref_from_est tx ty tz qx qy qz qw [scale]");
  v.Field("align_first_n", &align_first_n, "fit the alignment on the first N poses (0 = all)");
  v.Field("align_first_s", &align_first_s,
          "fit the alignment on the first T seconds (0 = all) [s]");
  v.Field("est_body_from_cam", &est_body_from_cam,
          "hand-eye body_from_camera [tx ty tz qx qy qz qw] (empty = none)");
  v.Field("rpe_deltas", &rpe_deltas, "RPE deltas (in rpe_unit)");
  v.Field("rpe_unit", &rpe_unit, "RPE delta unit: frames, seconds, metres");
  v.Field("rpe_pairs", &rpe_pairs, "RPE pairs: all (overlapping) or consecutive");
  v.Field("drift_lengths_m", &drift_lengths_m, "KITTI drift segment lengths [m]");
  v.Field("drift_step_frames", &drift_step_frames, "KITTI drift: a segment every n poses");
  v.Field("completeness_max_gap_s", &completeness_max_gap_s,
          "larger gaps between estimate stamps are not covered [s]");
  v.Field("min_overlap_warn", &min_overlap_warn, "warn below this share of time overlap [0..1]");
  v.Field("collinear_warn_ratio", &collinear_warn_ratio,
          "warn when the aligned path's second/first principal extent is below this [0..1]");
}

void EvalOptions::Check() const {
  CheckOption(std::isfinite(max_diff_s) && max_diff_s > 0, "max_diff_s", "must be > 0");
  CheckOption(std::isfinite(offset_s), "offset_s", "must be finite");
  CheckOption(std::isfinite(max_interp_gap_s) && max_interp_gap_s > 0, "max_interp_gap_s",
              "must be > 0");
  try {
    (void)align_mode();
  } catch (const InputError& e) {
    CheckOption(false, "align", "is invalid: " + e.message());
  }
  CheckOption(align_first_n >= 0, "align_first_n", "must be >= 0");
  if (align_mode() == AlignMode::kFixed) {
    CheckOption(fixed_alignment.size() == 7 || fixed_alignment.size() == 8, "fixed_alignment",
                "must hold 7 or 8 numbers (tx ty tz qx qy qz qw [scale]) for align fixed");
    for (double x : fixed_alignment) CheckOption(std::isfinite(x), "fixed_alignment", "must be finite");
    CheckOption(fixed_alignment.size() == 7 || fixed_alignment[7] > 0, "fixed_alignment", "scale must be > 0");
  }
  CheckOption(std::isfinite(align_first_s) && align_first_s >= 0, "align_first_s", "must be >= 0");
  CheckOption(est_body_from_cam.empty() || est_body_from_cam.size() == 7, "est_body_from_cam",
              "must be empty or 7 numbers tx ty tz qx qy qz qw");
  if (est_body_from_cam.size() == 7) {
    CheckOption(AllFinite(est_body_from_cam), "est_body_from_cam", "must be finite");
    const double qn = Eigen::Vector4d(est_body_from_cam[3], est_body_from_cam[4],
                                      est_body_from_cam[5], est_body_from_cam[6])
                          .norm();
    CheckOption(std::abs(qn - 1.0) < 0.1, "est_body_from_cam",
                "has a quaternion far from unit norm");
  }
  CheckOption(!rpe_deltas.empty(), "rpe_deltas", "must list at least one delta");
  for (double d : rpe_deltas) CheckOption(std::isfinite(d) && d > 0, "rpe_deltas", "must be > 0");
  try {
    if (rpe_delta_unit() == DeltaUnit::kFrames) {
      for (double d : rpe_deltas) {
        CheckOption(d == std::floor(d), "rpe_deltas", "must be whole numbers of frames");
      }
    }
  } catch (const InputError& e) {
    if (e.message().rfind("option", 0) == 0) throw;
    CheckOption(false, "rpe_unit", "is invalid: " + e.message());
  }
  CheckOption(rpe_pairs == "all" || rpe_pairs == "consecutive", "rpe_pairs",
              "must be all or consecutive");
  for (double l : drift_lengths_m) {
    CheckOption(std::isfinite(l) && l > 0, "drift_lengths_m", "must be > 0");
  }
  CheckOption(drift_step_frames >= 1, "drift_step_frames", "must be >= 1");
  CheckOption(std::isfinite(completeness_max_gap_s) && completeness_max_gap_s > 0,
              "completeness_max_gap_s", "must be > 0");
  CheckOption(collinear_warn_ratio >= 0 && collinear_warn_ratio <= 1, "collinear_warn_ratio",
              "must be in [0, 1]");
  CheckOption(min_overlap_warn >= 0 && min_overlap_warn <= 1, "min_overlap_warn",
              "must be in [0, 1]");
}

SE3 EvalOptions::BodyFromCamera() const {
  if (est_body_from_cam.empty()) return SE3();
  const auto& v = est_body_from_cam;
  return SE3(Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized(),
             Eigen::Vector3d(v[0], v[1], v[2]));
}

std::vector<double> ParseTransformArgument(const std::string& text_or_file) {
  std::string text = text_or_file;
  std::string origin = "--est-body-from-cam";
  if (std::filesystem::is_regular_file(text_or_file)) {
    std::ifstream in(text_or_file);
    std::ostringstream ss;
    std::string line;
    while (std::getline(in, line)) {
      const size_t hash = line.find('#');
      ss << line.substr(0, hash) << ' ';
    }
    text = ss.str();
    origin = text_or_file;
  }
  std::vector<double> v;
  for (std::string_view field : SplitFields(text)) {
    double x = 0;
    try {
      size_t used = 0;
      x = std::stod(std::string(field), &used);
      if (used != field.size()) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw InputError(origin, 0, "transform: '" + std::string(field) + "' is not a number");
    }
    if (!std::isfinite(x)) throw InputError(origin, 0, "transform: non-finite number");
    v.push_back(x);
  }
  if (v.size() == 7) return v;
  if (v.size() == 12 || v.size() == 16) {
    Eigen::Matrix3d R;
    R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0) {
      throw InputError(origin, 0, "transform: the 3x3 block is not a rotation");
    }
    const Eigen::Quaterniond q(R);
    return {v[3], v[7], v[11], q.x(), q.y(), q.z(), q.w()};
  }
  throw InputError(origin, 0,
                   "transform: expected 7 numbers (tx ty tz qx qy qz qw), a 3x4 or a 4x4 "
                   "matrix, got " +
                       std::to_string(v.size()) + " numbers");
}

}  // namespace inspectmap

namespace inspectmap {

std::vector<double> AlignmentFromFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, 0, "alignment file does not exist");
  if (std::filesystem::path(path).extension() == ".json") {
    std::ifstream in(path);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path, 0, std::string("not valid JSON: ") + e.what());
    }
    const auto a = j.find("alignment");
    if (a == j.end() || !a->contains("ref_from_est_translation") || !a->contains("ref_from_est_quaternion_xyzw"))
      throw InputError(path, 0, "no alignment.ref_from_est_* (write it with `inspectmap eval --out`)");
    std::vector<double> v;
    try {
      for (double x : (*a)["ref_from_est_translation"].get<std::vector<double>>()) v.push_back(x);
      for (double x : (*a)["ref_from_est_quaternion_xyzw"].get<std::vector<double>>()) v.push_back(x);
      v.push_back(a->value("scale", 1.0));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path, 0, std::string("alignment: ") + e.what());
    }
    if (v.size() != 8) throw InputError(path, 0, "alignment: expected 3 + 4 numbers and a scale");
    for (double x : v)
      if (!std::isfinite(x)) throw InputError(path, 0, "alignment: non-finite number");
    return v;
  }
  std::vector<double> v = ParseTransformArgument(path);
  v.push_back(1.0);
  return v;
}

}  // namespace inspectmap
