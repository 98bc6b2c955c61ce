#include "features/point_tracker.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace inspectmap {

namespace {

constexpr float kBorderMarginPx = 2.0f;  // Tracks closer to the border are dropped.

cv::Mat ToGray(const cv::Mat& image) {
  if (image.empty() || image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return gray;
}

cv::TermCriteria SubpixelCriteria() {
  return {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 0.01};
}

}  // namespace

void PointTrackerOptions::Check() const {
  detection.Check();
  CheckOption(max_tracks >= 1 && max_tracks <= 100000, "max_tracks", "must be in 1..100000");
  CheckOption(window_px >= 5 && window_px <= 101 && window_px % 2 == 1, "window_px",
              "must be odd and in 5..101");
  CheckOption(pyramid_levels >= 0 && pyramid_levels <= 8, "pyramid_levels", "must be in 0..8");
  CheckOption(fb_pyramid_levels >= 0 && fb_pyramid_levels <= pyramid_levels, "fb_pyramid_levels",
              "must be in 0..pyramid_levels");
  CheckOption(max_iterations >= 1 && max_iterations <= 1000, "max_iterations",
              "must be in 1..1000");
  CheckOption(epsilon_px > 0.0, "epsilon_px", "must be > 0");
  CheckOption(max_fb_error_px > 0.0, "max_fb_error_px", "must be > 0");
  CheckOption(subpixel_window_px >= 1 && subpixel_window_px <= 20, "subpixel_window_px",
              "must be in 1..20");
}

PointTracker::PointTracker(const PointTrackerOptions& options) : options_(options) {
  options_.Check();
}

void PointTracker::Reset() {
  tracks_.clear();
  previous_pyramid_.clear();
  previous_size_ = {};
  stats_ = {};
}

int PointTracker::RemoveTracks(const std::vector<int64_t>& ids) {
  std::vector<int64_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  const size_t before = tracks_.size();
  std::erase_if(tracks_, [&](const PointTrack& t) {
    return std::binary_search(sorted.begin(), sorted.end(), t.id);
  });
  return static_cast<int>(before - tracks_.size());
}

const std::vector<PointTrack>& PointTracker::Track(const cv::Mat& image) {
  return TrackImpl(image, nullptr);
}

const std::vector<PointTrack>& PointTracker::Track(const cv::Mat& image,
                                                   const cv::Matx33d& current_from_previous) {
  return TrackImpl(image, &current_from_previous);
}

const std::vector<PointTrack>& PointTracker::TrackImpl(const cv::Mat& image,
                                                       const cv::Matx33d* prior) {
  stats_ = {};
  const cv::Mat gray = ToGray(image);
  if (gray.empty()) {
    Reset();
    ++frame_;
    return tracks_;
  }
  CV_Assert(gray.type() == CV_8UC1);
  const cv::Size win(options_.window_px, options_.window_px);
  // Built into the buffers of the pyramid before last (no allocation in steady state).
  std::vector<cv::Mat>& pyramid = spare_pyramid_;
  cv::buildOpticalFlowPyramid(gray, pyramid, win, options_.pyramid_levels, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);

  if (!tracks_.empty() && gray.size() == previous_size_) {
    const size_t n = tracks_.size();
    std::vector<cv::Point2f> prev(n), next(n);
    for (size_t i = 0; i < n; ++i) prev[i] = tracks_[i].pt;
    int flags = 0;
    if (prior) {
      for (size_t i = 0; i < n; ++i) {
        const cv::Vec3d q = *prior * cv::Vec3d(prev[i].x, prev[i].y, 1.0);
        next[i] = std::abs(q[2]) > 1e-12 ? cv::Point2f(q[0] / q[2], q[1] / q[2]) : prev[i];
      }
      flags = cv::OPTFLOW_USE_INITIAL_FLOW;
    }
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                                    options_.max_iterations, options_.epsilon_px);
    std::vector<uchar> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(previous_pyramid_, pyramid, prev, next, status, err, win,
                             options_.pyramid_levels, criteria, flags);

    // Forward-backward check on the points that were found and stayed inside.
    const float max_x = gray.cols - 1 - kBorderMarginPx, max_y = gray.rows - 1 - kBorderMarginPx;
    std::vector<size_t> alive;
    std::vector<cv::Point2f> fwd, back;
    alive.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      if (!status[i]) {
        ++stats_.lost_klt;
        continue;
      }
      const cv::Point2f& p = next[i];
      if (!(p.x >= kBorderMarginPx && p.y >= kBorderMarginPx && p.x <= max_x && p.y <= max_y)) {
        ++stats_.lost_border;
        continue;
      }
      alive.push_back(i);
      fwd.push_back(p);
      back.push_back(prev[i]);
    }
    std::vector<uchar> back_status;
    if (!fwd.empty())
      cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid_, fwd, back, back_status, err, win,
                               options_.fb_pyramid_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    const double max_fb2 = options_.max_fb_error_px * options_.max_fb_error_px;
    std::vector<PointTrack> kept;
    std::vector<cv::Point2f> kept_pts;
    kept.reserve(alive.size());
    for (size_t k = 0; k < alive.size(); ++k) {
      const cv::Point2f e = back[k] - prev[alive[k]];
      if (!back_status[k] || e.dot(e) > max_fb2) {
        ++stats_.lost_fb;
        continue;
      }
      PointTrack t = tracks_[alive[k]];
      t.previous_pt = t.pt;
      t.pt = fwd[k];
      ++t.length;
      kept.push_back(t);
    }
    if (options_.subpixel_tracked && !kept.empty()) {
      for (const PointTrack& t : kept) kept_pts.push_back(t.pt);
      const int w = options_.subpixel_window_px;
      cv::cornerSubPix(gray, kept_pts, cv::Size(w, w), cv::Size(-1, -1), SubpixelCriteria());
      for (size_t k = 0; k < kept.size(); ++k) kept[k].pt = kept_pts[k];
    }
    tracks_ = std::move(kept);
    stats_.tracked = static_cast<int>(tracks_.size());
  } else {
    tracks_.clear();
  }
  Replenish(gray);
  std::swap(previous_pyramid_, spare_pyramid_);
  previous_size_ = gray.size();
  ++frame_;
  return tracks_;
}

std::vector<cv::Point2f> DetectNewCorners(const cv::Mat& gray, const PointTrackerOptions& options, int want,
                                          const std::vector<PointTrack>& existing) {
  if (want <= 0) return {};
  std::vector<cv::Point2f> live;
  live.reserve(existing.size());
  for (const PointTrack& t : existing) live.push_back(t.pt);
  const std::vector<cv::KeyPoint> corners = DetectFastGrid(gray, options.detection, want, live);
  if (corners.empty()) return {};
  std::vector<cv::Point2f> pts;
  cv::KeyPoint::convert(corners, pts);
  if (options.subpixel) {
    const int w = options.subpixel_window_px;
    cv::cornerSubPix(gray, pts, cv::Size(w, w), cv::Size(-1, -1), SubpixelCriteria());
  }
  return pts;
}

void PointTracker::Replenish(const cv::Mat& gray) {
  const std::vector<cv::Point2f> pts =
      DetectNewCorners(gray, options_, options_.max_tracks - static_cast<int>(tracks_.size()), tracks_);
  if (pts.empty()) return;
  for (const cv::Point2f& p : pts) {
    PointTrack t;
    t.id = next_id_++;
    t.pt = t.previous_pt = p;
    t.length = 1;
    t.first_frame = frame_;
    tracks_.push_back(t);
  }
  stats_.added = static_cast<int>(pts.size());
}

}  // namespace inspectmap
