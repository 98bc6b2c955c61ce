#include "features/line_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/line_descriptor.hpp>

namespace inspectmap {

namespace ld = cv::line_descriptor;

float LineSegment::AngleDeg() const {
  const cv::Point2f d = p1 - p0;
  float a = static_cast<float>(std::atan2(d.y, d.x) * 180.0 / CV_PI);
  if (a < 0) a += 360.0f;
  if (a >= 360.0f) a -= 360.0f;
  return a;
}

void LineMergeOptions::Check() const {
  CheckOption(max_angle_deg >= 0.0 && max_angle_deg < 90.0, "max_angle_deg", "must be in [0, 90)");
  CheckOption(max_distance_px >= 0.0, "max_distance_px", "must be >= 0");
  CheckOption(max_gap_px >= 0.0, "max_gap_px", "must be >= 0");
}

void LineDetectorOptions::Check() const {
  CheckOption(detector == "lsd" || detector == "edlines" || detector == "lsd_contrib", "detector",
              "must be lsd, edlines or lsd_contrib");
  CheckOption(lsd_scale > 0.0 && lsd_scale <= 1.0, "lsd_scale", "must be in (0, 1]");
  merging.Check();
  CheckOption(min_length_px >= 0.0, "min_length_px", "must be >= 0");
  CheckOption(min_gradient >= 0.0, "min_gradient", "must be >= 0");
  CheckOption(max_lines >= 0, "max_lines", "must be >= 0");
  CheckOption(describe_scale > 0.0 && describe_scale <= 1.0, "describe_scale", "must be in (0, 1]");
}

namespace {

// Bilinear sample of an 8-bit image (the caller keeps p inside [0, size - 1]).
inline float Sample(const cv::Mat& img, float x, float y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
  const float fx = x - x0, fy = y - y0;
  const uchar* r0 = img.ptr<uchar>(y0);
  const uchar* r1 = img.ptr<uchar>(y1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
}

// The image OpenCV's LSD works on at a scale below 1 (imgproc lsd.cpp, flsd): a Gaussian
// of sigma 0.6 / scale over a (1 + 2 ceil(sigma sqrt(6 ln 10)))^2 kernel, then
// INTER_LINEAR_EXACT resizing. Made here so that LSD runs on it at scale 1 with the same
// segments and LBD describes on the same image.
cv::Mat LsdSubsample(const cv::Mat& gray, double scale) {
  if (scale >= 1.0) return gray;
  const double sigma = 0.6 / scale;
  const int h = static_cast<int>(std::ceil(sigma * std::sqrt(6.0 * std::log(10.0))));
  cv::Mat blurred, small;
  cv::GaussianBlur(gray, blurred, cv::Size(1 + 2 * h, 1 + 2 * h), sigma);
  cv::resize(blurred, small, cv::Size(), scale, scale, cv::INTER_LINEAR_EXACT);
  return small;
}

cv::Mat ToGray(const cv::Mat& image) {
  if (image.empty() || image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return gray;
}

// A group of merged fragments: their end points weighted by fragment length.
struct MergeGroup {
  std::vector<cv::Point2f> points;
  std::vector<float> weights;
  float gradient_sum = 0, length_sum = 0;
  LineSegment line;

  void Add(const LineSegment& s) {
    const float len = s.Length();
    points.push_back(s.p0);
    points.push_back(s.p1);
    weights.push_back(len);
    weights.push_back(len);
    gradient_sum += s.gradient * len;
    length_sum += len;
  }
  // Total least squares line through the weighted end points, oriented as `direction`,
  // spanning the extreme projections.
  void Fit(const cv::Point2f& direction) {
    double sw = 0, sx = 0, sy = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      sw += weights[i];
      sx += weights[i] * points[i].x;
      sy += weights[i] * points[i].y;
    }
    if (sw <= 0) return;
    const cv::Point2d c(sx / sw, sy / sw);
    double sxx = 0, sxy = 0, syy = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      const double dx = points[i].x - c.x, dy = points[i].y - c.y;
      sxx += weights[i] * dx * dx;
      sxy += weights[i] * dx * dy;
      syy += weights[i] * dy * dy;
    }
    const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy);
    cv::Point2d u(std::cos(theta), std::sin(theta));
    if (u.x * direction.x + u.y * direction.y < 0) u = -u;
    double tmin = 1e300, tmax = -1e300;
    for (const cv::Point2f& p : points) {
      const double t = (p.x - c.x) * u.x + (p.y - c.y) * u.y;
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
    line.p0 = cv::Point2f(c + tmin * u);
    line.p1 = cv::Point2f(c + tmax * u);
    line.gradient = length_sum > 0 ? gradient_sum / length_sum : 0.f;
  }
};

// A segment's direction vector and length, computed once for the merge tests.
struct SegmentAxis {
  cv::Point2f d;
  float length = 0;
  explicit SegmentAxis(const LineSegment& s) : d(s.p1 - s.p0), length(std::hypot(d.x, d.y)) {}
};

// Can `b` (not longer) join `a`?
bool Mergeable(const LineSegment& a, const SegmentAxis& axis_a, const LineSegment& b,
               const SegmentAxis& axis_b, double cos_max_angle, const LineMergeOptions& o) {
  const float la = axis_a.length, lb = axis_b.length;
  if (la <= 0 || lb <= 0) return false;
  const cv::Point2f u = axis_a.d / la, db = axis_b.d;
  if ((u.x * db.x + u.y * db.y) / lb < cos_max_angle) return false;
  const cv::Point2f n(-u.y, u.x);
  const cv::Point2f e0 = b.p0 - a.p0, e1 = b.p1 - a.p0;
  if (std::abs(e0.dot(n)) > o.max_distance_px || std::abs(e1.dot(n)) > o.max_distance_px)
    return false;
  const float t0 = e0.dot(u), t1 = e1.dot(u);
  const float gap = std::max({0.f, std::min(t0, t1) - la, -std::max(t0, t1)});
  return gap <= o.max_gap_px;
}

}  // namespace

void MeasureSegmentGradient(const cv::Mat& gray, LineSegment* s) {
  const cv::Point2f d = s->p1 - s->p0;
  const float len = std::hypot(d.x, d.y);
  s->gradient = 0;
  if (len <= 0 || gray.empty()) return;
  const cv::Point2f u = d / len, n(-u.y, u.x);
  const int samples = std::clamp(static_cast<int>(std::lround(len)), 2, 256);
  const float max_x = gray.cols - 1.0f, max_y = gray.rows - 1.0f;
  auto inside = [&](const cv::Point2f& a, const cv::Point2f& b) {
    return std::min({a.x, a.y, b.x, b.y}) >= 0 && std::max(a.x, b.x) <= max_x &&
           std::max(a.y, b.y) <= max_y;
  };
  auto at = [&](int k) { return s->p0 + d * ((k + 0.5f) / samples); };
  // All samples lie between the first and the last: check those only if both are inside.
  const cv::Point2f first = at(0), last = at(samples - 1);
  const bool all_inside = inside(first + n, first - n) && inside(last + n, last - n);
  double sum = 0;
  int used = 0;
  for (int k = 0; k < samples; ++k) {
    const cv::Point2f q = at(k);
    const cv::Point2f a = q + n, b = q - n;
    if (!all_inside && !inside(a, b)) continue;
    sum += 0.5 * (Sample(gray, a.x, a.y) - Sample(gray, b.x, b.y));
    ++used;
  }
  if (used == 0) return;
  const double mean = sum / used;
  if (mean < 0) std::swap(s->p0, s->p1);
  s->gradient = static_cast<float>(std::abs(mean));
}

std::vector<LineSegment> MergeCollinearSegments(std::vector<LineSegment> segments,
                                                const LineMergeOptions& options) {
  options.Check();
  const double cos_max = std::cos(options.max_angle_deg * CV_PI / 180.0);
  auto longer = [](const LineSegment& a, const LineSegment& b) { return a.Length() > b.Length(); };
  for (bool changed = true; changed;) {
    changed = false;
    std::stable_sort(segments.begin(), segments.end(), longer);
    std::vector<char> alive(segments.size(), 1);
    std::vector<SegmentAxis> axes;
    axes.reserve(segments.size());
    for (const LineSegment& s : segments) axes.emplace_back(s);
    std::vector<LineSegment> out;
    out.reserve(segments.size());
    for (size_t i = 0; i < segments.size(); ++i) {
      if (!alive[i]) continue;
      MergeGroup group;
      group.Add(segments[i]);
      group.line = segments[i];
      SegmentAxis group_axis = axes[i];
      const cv::Point2f direction = segments[i].p1 - segments[i].p0;
      for (bool grown = true; grown;) {
        grown = false;
        for (size_t j = i + 1; j < segments.size(); ++j) {
          if (!alive[j] ||
              !Mergeable(group.line, group_axis, segments[j], axes[j], cos_max, options))
            continue;
          group.Add(segments[j]);
          group.Fit(direction);
          group_axis = SegmentAxis(group.line);
          alive[j] = 0;
          grown = changed = true;
        }
      }
      out.push_back(group.line);
    }
    segments = std::move(out);
  }
  std::stable_sort(segments.begin(), segments.end(), longer);
  return segments;
}

struct LineDetector::Impl {
  cv::Ptr<cv::LineSegmentDetector> lsd;
  cv::Ptr<ld::LSDDetector> lsd_contrib;
  cv::Ptr<ld::BinaryDescriptor> lbd;
};

LineDetector::LineDetector(const LineDetectorOptions& options)
    : options_(options), impl_(new Impl) {
  options_.Check();
  if (options_.detector == "lsd")
    impl_->lsd = cv::createLineSegmentDetector(
        options_.lsd_refine ? cv::LSD_REFINE_STD : cv::LSD_REFINE_NONE, 1.0);  // Scaled in Detect.
  if (options_.detector == "lsd_contrib") {
    ld::LSDParam p;
    p.scale = options_.lsd_scale;
    impl_->lsd_contrib = ld::LSDDetector::createLSDDetector(p);
  }
  impl_->lbd = ld::BinaryDescriptor::createBinaryDescriptor();
}

LineDetector::~LineDetector() = default;

namespace {

// LBD of `lines` (coordinates of the full image, `full_size`) on `small`, the full image
// resized (or the full image itself).
cv::Mat DescribeOn(ld::BinaryDescriptor& lbd, const cv::Mat& small, const cv::Size& full_size,
                   const std::vector<LineSegment>& lines) {
  cv::Mat descriptors;
  if (lines.empty() || small.empty()) return descriptors;
  const float sx = static_cast<float>(small.cols) / full_size.width,
              sy = static_cast<float>(small.rows) / full_size.height;
  std::vector<ld::KeyLine> keylines(lines.size());
  const float max_side = static_cast<float>(std::max(small.cols, small.rows));
  for (size_t i = 0; i < lines.size(); ++i) {
    LineSegment s = lines[i];
    // Pixel centres: x_small = (x + 0.5) * sx - 0.5.
    s.p0 = {(s.p0.x + 0.5f) * sx - 0.5f, (s.p0.y + 0.5f) * sy - 0.5f};
    s.p1 = {(s.p1.x + 0.5f) * sx - 0.5f, (s.p1.y + 0.5f) * sy - 0.5f};
    ld::KeyLine& kl = keylines[i];
    kl.startPointX = kl.sPointInOctaveX = s.p0.x;
    kl.startPointY = kl.sPointInOctaveY = s.p0.y;
    kl.endPointX = kl.ePointInOctaveX = s.p1.x;
    kl.endPointY = kl.ePointInOctaveY = s.p1.y;
    kl.lineLength = s.Length();
    // Pixels of the digital line, max(|dx|, |dy|) + 1 of the rounded end points, as the
    // contrib LSDDetector counts them (cv::LineIterator, without its clipping to the
    // image): compute() samples this many 1 px steps along the line, centred on it.
    kl.numOfPixels = 1 + std::max(std::abs(cvRound(s.p1.x) - cvRound(s.p0.x)),
                                  std::abs(cvRound(s.p1.y) - cvRound(s.p0.y)));
    kl.angle = static_cast<float>(std::atan2(s.p1.y - s.p0.y, s.p1.x - s.p0.x));
    kl.pt = s.Mid();
    kl.response = kl.lineLength / max_side;
    kl.size = kl.lineLength;
    kl.octave = 0;
    kl.class_id = static_cast<int>(i);  // compute() groups by class_id: one line each.
  }
  lbd.compute(small, keylines, descriptors);
  return descriptors;
}

}  // namespace

cv::Mat LineDetector::Describe(const cv::Mat& gray, const std::vector<LineSegment>& lines) const {
  if (lines.empty() || gray.empty()) return {};
  // On a smaller image the 9 bands of 7 px cover a wider strip and cost less.
  return DescribeOn(*impl_->lbd, LsdSubsample(gray, options_.describe_scale), gray.size(), lines);
}

LineFeatureSet LineDetector::Detect(const cv::Mat& image) const {
  LineFeatureSet out;
  const cv::Mat gray = ToGray(image);
  if (gray.empty()) return out;
  CV_Assert(gray.type() == CV_8UC1);
  std::vector<LineSegment> raw;
  // OpenCV's LSD on a scaled image divides its coordinates by the scale, which shifts
  // them by 0.5 (1 / scale - 1) px against pixel-centre coordinates (-0.5 px at 0.5;
  // measured on synthetic edges, docs/features.md); we divide as it does and add that.
  const float shift = 0.5f * static_cast<float>(1.0 / options_.lsd_scale - 1.0);
  cv::Mat lsd_image;  // The image LSD ran on (lsd only).
  if (options_.detector == "lsd") {
    // OpenCV's LSD at scale 1 on its own subsampling made here (the same segments as
    // at lsd_scale; test LineDetectorTest.LsdIsOpenCvsAtLsdScale), so LBD can reuse it.
    lsd_image = LsdSubsample(gray, options_.lsd_scale);
    std::vector<cv::Vec4f> found;
    impl_->lsd->detect(lsd_image, found);
    raw.reserve(found.size());
    const float scale = static_cast<float>(options_.lsd_scale);
    for (const cv::Vec4f& v : found)  // Divided as OpenCV's LSD at lsd_scale does.
      raw.push_back({{v[0] / scale + shift, v[1] / scale + shift},
                     {v[2] / scale + shift, v[3] / scale + shift}});
  } else {
    std::vector<ld::KeyLine> found;
    float s = 0;  // The contrib LSD port scales as imgproc's does.
    if (options_.detector == "edlines") {
      impl_->lbd->detect(gray, found);
    } else {
      impl_->lsd_contrib->detect(gray, found, 2, 1);
      s = shift;
    }
    raw.reserve(found.size());
    for (const ld::KeyLine& k : found)
      raw.push_back({{k.startPointX + s, k.startPointY + s}, {k.endPointX + s, k.endPointY + s}});
  }
  for (LineSegment& s : raw) MeasureSegmentGradient(gray, &s);
  // Weak segments go first, so they cannot extend strong ones.
  std::erase_if(raw, [&](const LineSegment& s) { return s.gradient < options_.min_gradient; });
  if (options_.merge) raw = MergeCollinearSegments(std::move(raw), options_.merging);
  std::erase_if(raw, [&](const LineSegment& s) { return s.Length() < options_.min_length_px; });
  std::stable_sort(raw.begin(), raw.end(), [](const LineSegment& a, const LineSegment& b) {
    return a.Length() > b.Length();
  });
  if (options_.max_lines > 0 && static_cast<int>(raw.size()) > options_.max_lines)
    raw.resize(options_.max_lines);
  out.lines = std::move(raw);
  if (options_.describe) {
    if (!lsd_image.empty() && options_.describe_scale == options_.lsd_scale)
      out.descriptors = DescribeOn(*impl_->lbd, lsd_image, gray.size(), out.lines);
    else
      out.descriptors = Describe(gray, out.lines);
  }
  return out;
}

}  // namespace inspectmap
