#include "features/line_matching.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>

namespace inspectmap {

void LineMatchOptions::Check() const {
  CheckOption(max_hamming >= 0 && max_hamming <= 256, "max_hamming", "must be in 0..256");
  CheckOption(ratio > 0.0 && ratio <= 1.0, "ratio", "must be in (0, 1]");
  CheckOption(max_angle_deg >= 0.0 && max_angle_deg <= 180.0, "max_angle_deg", "must be in 0..180");
  CheckOption(max_distance_px >= 0.0, "max_distance_px", "must be >= 0");
  CheckOption(max_midpoint_px >= 0.0, "max_midpoint_px", "must be >= 0");
  CheckOption(min_overlap >= 0.0 && min_overlap <= 1.0, "min_overlap", "must be in 0..1");
}

LinePairGeometry CompareLines(const LineSegment& query, const LineSegment& train) {
  LinePairGeometry g;
  const cv::Point2f dq = query.p1 - query.p0, dt = train.p1 - train.p0;
  const float lq = std::hypot(dq.x, dq.y), lt = std::hypot(dt.x, dt.y);
  if (lq <= 0 || lt <= 0) {
    g.angle_deg = 180;
    g.distance_px = g.midpoint_px = 1e9;
    return g;
  }
  const cv::Point2f u = dq / lq, n(-u.y, u.x);
  g.angle_deg = std::acos(std::clamp(u.dot(dt) / lt, -1.f, 1.f)) * 180.0 / CV_PI;
  const cv::Point2f mt = train.Mid();
  g.distance_px = std::abs((mt - query.p0).dot(n));
  g.midpoint_px = cv::norm(mt - query.Mid());
  const float t0 = (train.p0 - query.p0).dot(u), t1 = (train.p1 - query.p0).dot(u);
  const float inter = std::min(lq, std::max(t0, t1)) - std::max(0.f, std::min(t0, t1));
  g.overlap = std::max(0.f, inter) / std::min(lq, lt);
  return g;
}

LineSegment WarpSegment(const cv::Matx33d& h, const LineSegment& line) {
  auto map = [&](const cv::Point2f& p) {
    const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
    const double w = std::abs(q[2]) > 1e-12 ? q[2] : 1e-12;
    return cv::Point2f(static_cast<float>(q[0] / w), static_cast<float>(q[1] / w));
  };
  LineSegment out = line;
  out.p0 = map(line.p0);
  out.p1 = map(line.p1);
  return out;
}

std::vector<cv::DMatch> MatchLines(const LineFeatureSet& query, const LineFeatureSet& train,
                                   const LineMatchOptions& options,
                                   const cv::Matx33d* train_from_query) {
  options.Check();
  std::vector<cv::DMatch> candidates;
  if (query.lines.empty() || train.lines.empty() || query.descriptors.empty() ||
      train.descriptors.empty())
    return candidates;
  CV_Assert(query.descriptors.rows == static_cast<int>(query.lines.size()) &&
            train.descriptors.rows == static_cast<int>(train.lines.size()) &&
            query.descriptors.type() == CV_8U && train.descriptors.type() == CV_8U);
  for (size_t i = 0; i < query.lines.size(); ++i) {
    const LineSegment q =
        train_from_query ? WarpSegment(*train_from_query, query.lines[i]) : query.lines[i];
    int best = INT_MAX, second = INT_MAX, best_j = -1;
    const cv::Mat qd = query.descriptors.row(static_cast<int>(i));
    for (size_t j = 0; j < train.lines.size(); ++j) {
      const LinePairGeometry g = CompareLines(q, train.lines[j]);
      if (g.angle_deg > options.max_angle_deg || g.distance_px > options.max_distance_px ||
          g.midpoint_px > options.max_midpoint_px || g.overlap < options.min_overlap)
        continue;
      const int d = static_cast<int>(
          cv::norm(qd, train.descriptors.row(static_cast<int>(j)), cv::NORM_HAMMING));
      if (d < best) {
        second = best;
        best = d;
        best_j = static_cast<int>(j);
      } else if (d < second) {
        second = d;
      }
    }
    if (best_j < 0 || best > options.max_hamming) continue;
    if (options.ratio < 1.0 && second != INT_MAX && !(best < options.ratio * second)) continue;
    candidates.emplace_back(static_cast<int>(i), best_j, static_cast<float>(best));
  }
  if (!options.mutual) return candidates;
  std::map<int, size_t> best_of_train;  // train index -> candidate index
  for (size_t k = 0; k < candidates.size(); ++k) {
    auto [it, inserted] = best_of_train.emplace(candidates[k].trainIdx, k);
    if (!inserted && candidates[k].distance < candidates[it->second].distance) it->second = k;
  }
  std::vector<cv::DMatch> out;
  for (size_t k = 0; k < candidates.size(); ++k)
    if (best_of_train[candidates[k].trainIdx] == k) out.push_back(candidates[k]);
  return out;
}

namespace {

LineDetectorOptions Described(LineDetectorOptions o) {
  o.describe = true;
  return o;
}

}  // namespace

LineTracker::LineTracker(const LineTrackerOptions& options)
    : options_(options), detector_(Described(options.detection)) {
  options_.Check();
}

const std::vector<LineTrack>& LineTracker::Track(const cv::Mat& image,
                                                 const cv::Matx33d* current_from_previous) {
  LineFeatureSet current = detector_.Detect(image);
  std::vector<LineTrack> next(current.lines.size());
  last_matched_ = 0;
  std::vector<int> previous_of(current.lines.size(), -1);
  if (!tracks_.empty() && image.size() == size_) {
    for (const cv::DMatch& m :
         MatchLines(features_, current, options_.matching, current_from_previous))
      previous_of[m.trainIdx] = m.queryIdx;
  }
  for (size_t i = 0; i < current.lines.size(); ++i) {
    LineTrack& t = next[i];
    t.line = current.lines[i];
    if (previous_of[i] >= 0) {
      const LineTrack& old = tracks_[previous_of[i]];
      t.id = old.id;
      t.length = old.length + 1;
      t.first_frame = old.first_frame;
      ++last_matched_;
    } else {
      t.id = next_id_++;
      t.first_frame = frame_;
    }
  }
  tracks_ = std::move(next);
  features_ = std::move(current);
  size_ = image.size();
  ++frame_;
  return tracks_;
}

}  // namespace inspectmap
