#include "features/feature_report.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "features/fast_grid.h"
#include "features/gms.h"
#include "features/matching.h"
#include "features/orb_extractor.h"
#include "features/point_tracker.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {

using nlohmann::json;

namespace {

const std::set<std::string> kDetectors = {"orb", "horb", "fast", "lsd", "edlines"};
const std::set<std::string> kFilters = {"none", "homography", "fundamental", "gms"};

cv::Mat ToGray(const cv::Mat& image) {
  if (image.empty() || image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return gray;
}

cv::Mat ToColour(const cv::Mat& image) {
  cv::Mat out;
  if (image.channels() == 1)
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else if (image.channels() == 4)
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  else
    out = image.clone();
  return out;
}

double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

// A saturated colour for index i (golden-angle hue steps).
cv::Scalar Colour(size_t i) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<int>(i * 137.508) % 180, 230, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

json KeypointsJson(const std::vector<cv::KeyPoint>& kps) {
  json a = json::array();
  for (const cv::KeyPoint& k : kps)
    a.push_back({{"x", Round3(k.pt.x)},
                 {"y", Round3(k.pt.y)},
                 {"size", Round3(k.size)},
                 {"angle", Round3(k.angle)},
                 {"response", Round3(k.response)},
                 {"octave", k.octave}});
  return a;
}

json LinesJson(const std::vector<LineSegment>& lines) {
  json a = json::array();
  for (const LineSegment& l : lines)
    a.push_back({{"x0", Round3(l.p0.x)},
                 {"y0", Round3(l.p0.y)},
                 {"x1", Round3(l.p1.x)},
                 {"y1", Round3(l.p1.y)},
                 {"length", Round3(l.Length())},
                 {"gradient", Round3(l.gradient)}});
  return a;
}

void DrawKeypoint(cv::Mat& img, const cv::KeyPoint& k, const cv::Scalar& colour,
                  cv::Point2f offset) {
  const cv::Point2f c = k.pt + offset;
  cv::circle(img, c, 3, colour, 1, cv::LINE_AA);
  if (k.angle >= 0) {
    const float a = k.angle * static_cast<float>(CV_PI / 180.0);
    cv::line(img, c, c + 8.f * cv::Point2f(std::cos(a), std::sin(a)), colour, 1, cv::LINE_AA);
  }
}

void DrawLine(cv::Mat& img, const LineSegment& l, const cv::Scalar& colour, cv::Point2f offset,
              int thickness = 2) {
  cv::line(img, l.p0 + offset, l.p1 + offset, colour, thickness, cv::LINE_AA);
  cv::circle(img, l.p0 + offset, 2, colour, cv::FILLED, cv::LINE_AA);
}

}  // namespace

LineMatchOptions WideLineGates() {
  LineMatchOptions o;
  o.max_angle_deg = 30;
  o.max_distance_px = 150;
  o.max_midpoint_px = 450;
  return o;
}

void FeatureDetectOptions::Check() const {
  CheckOption(kDetectors.count(detector) > 0, "detector",
              "must be orb, horb, fast, lsd or edlines (got '" + detector + "')");
  CheckOption(max_features >= 1 && max_features <= 100000, "max_features", "must be in 1..100000");
}

void PairMatchOptions::Check() const {
  detection.Check();
  CheckOption(kFilters.count(filter) > 0, "filter",
              "must be none, homography, fundamental or gms (got '" + filter + "')");
  const bool lines = detection.detector == "lsd" || detection.detector == "edlines";
  CheckOption(!lines || filter == "none", "filter", "line matches take no filter (use none)");
}

ImageFeatures DetectImageFeatures(const cv::Mat& image, const FeatureDetectOptions& options) {
  options.Check();
  ImageFeatures f;
  f.detector = options.detector;
  const cv::Mat gray = ToGray(image);
  if (gray.empty()) return f;
  f.size = gray.size();
  if (options.detector == "orb") {
    cv::ORB::create(options.max_features)
        ->detectAndCompute(gray, cv::noArray(), f.keypoints, f.descriptors);
  } else if (options.detector == "horb") {
    OrbExtractorOptions o;
    o.num_features = options.max_features;
    FeatureSet s = OrbExtractor(o).Extract(gray);
    f.keypoints = std::move(s.keypoints);
    f.descriptors = s.descriptors;
  } else if (options.detector == "fast") {
    f.keypoints = DetectFastGrid(gray, PointTrackerOptions{}.detection, options.max_features);
    if (!f.keypoints.empty()) {
      std::vector<cv::Point2f> pts;
      cv::KeyPoint::convert(f.keypoints, pts);
      cv::cornerSubPix(gray, pts, cv::Size(4, 4), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 20, 0.01));
      for (size_t i = 0; i < pts.size(); ++i) f.keypoints[i].pt = pts[i];
    }
  } else {
    LineDetectorOptions o;
    o.detector = options.detector;
    o.max_lines = options.max_features;
    LineFeatureSet s = LineDetector(o).Detect(gray);
    f.lines = std::move(s.lines);
    f.line_descriptors = s.descriptors;
  }
  return f;
}

std::string FeaturesJson(const ImageFeatures& f, const std::string& image_name) {
  json j = {{"image", image_name},
            {"detector", f.detector},
            {"width", f.size.width},
            {"height", f.size.height}};
  if (f.HasLines())
    j["lines"] = LinesJson(f.lines);
  else
    j["keypoints"] = KeypointsJson(f.keypoints);
  return j.dump(1) + "\n";
}

cv::Mat DrawImageFeatures(const cv::Mat& image, const ImageFeatures& f) {
  cv::Mat out = ToColour(image);
  for (size_t i = 0; i < f.lines.size(); ++i) DrawLine(out, f.lines[i], Colour(i), {0, 0});
  for (const cv::KeyPoint& k : f.keypoints)
    DrawKeypoint(out, k, Colour(std::max(0, k.octave) * 3), {0, 0});
  return out;
}

int PairMatches::Kept() const { return static_cast<int>(std::count(kept.begin(), kept.end(), 1)); }

PairMatches MatchImagePair(const cv::Mat& first, const cv::Mat& second,
                           const PairMatchOptions& options) {
  options.Check();
  PairMatches m;
  m.filter = options.filter;
  const std::string& det = options.detection.detector;
  if (det == "fast") {
    // KLT: image 1's corners tracked into image 2.
    PointTrackerOptions o;
    o.max_tracks = options.detection.max_features;
    PointTracker tracker(o);
    const std::vector<PointTrack> a = tracker.Track(ToGray(first));
    const std::vector<PointTrack> b = tracker.Track(ToGray(second));
    m.first.detector = m.second.detector = det;
    m.first.size = first.size();
    m.second.size = second.size();
    for (const PointTrack& t : a) m.first.keypoints.emplace_back(t.pt, 7.f);
    for (const PointTrack& t : b) {
      if (t.length < 2) continue;  // Replenished in image 2, not a match.
      m.matches.emplace_back(static_cast<int>(t.id), static_cast<int>(m.second.keypoints.size()),
                             0.f);
      m.second.keypoints.emplace_back(t.pt, 7.f);
    }
  } else {
    m.first = DetectImageFeatures(first, options.detection);
    m.second = DetectImageFeatures(second, options.detection);
    if (m.first.HasLines()) {
      LineFeatureSet a{m.first.lines, m.first.line_descriptors},
          b{m.second.lines, m.second.line_descriptors};
      m.matches = MatchLines(a, b, WideLineGates());
    } else {
      MatchOptions mo;
      if (options.filter == "gms") {  // GMS wants all nearest neighbours.
        mo.ratio = 1.0;
        mo.mutual = false;
      }
      m.matches = MatchDescriptors(m.first.descriptors, m.second.descriptors, mo);
    }
  }
  std::vector<cv::DMatch> kept;
  const auto& k1 = m.first.keypoints;
  const auto& k2 = m.second.keypoints;
  if (options.filter == "none")
    kept = m.matches;
  else if (options.filter == "homography")
    kept = RejectByHomography(k1, k2, m.matches, HomographyRansacOptions{});
  else if (options.filter == "fundamental")
    kept = RejectByFundamental(k1, k2, m.matches, EpipolarRansacOptions{});
  else
    kept = MatchGms(m.first.size, k1, m.second.size, k2, m.matches, GmsOptions{});
  std::set<std::pair<int, int>> survivors;
  for (const cv::DMatch& d : kept) survivors.insert({d.queryIdx, d.trainIdx});
  m.kept.reserve(m.matches.size());
  for (const cv::DMatch& d : m.matches)
    m.kept.push_back(survivors.count({d.queryIdx, d.trainIdx}) > 0);
  return m;
}

std::string PairMatchesJson(const PairMatches& m, const std::string& first_name,
                            const std::string& second_name) {
  json j = {{"first", first_name},
            {"second", second_name},
            {"detector", m.first.detector},
            {"filter", m.filter}};
  if (m.first.HasLines()) {
    j["lines1"] = LinesJson(m.first.lines);
    j["lines2"] = LinesJson(m.second.lines);
  } else {
    j["keypoints1"] = KeypointsJson(m.first.keypoints);
    j["keypoints2"] = KeypointsJson(m.second.keypoints);
  }
  json a = json::array();
  for (size_t i = 0; i < m.matches.size(); ++i)
    a.push_back({{"i", m.matches[i].queryIdx},
                 {"j", m.matches[i].trainIdx},
                 {"distance", Round3(m.matches[i].distance)},
                 {"kept", static_cast<bool>(m.kept[i])}});
  j["matches"] = std::move(a);
  j["kept"] = m.Kept();
  return j.dump(1) + "\n";
}

cv::Mat DrawPairMatches(const cv::Mat& first, const cv::Mat& second, const PairMatches& m) {
  const cv::Mat a = ToColour(first), b = ToColour(second);
  cv::Mat out(std::max(a.rows, b.rows), a.cols + b.cols, CV_8UC3, cv::Scalar::all(0));
  a.copyTo(out(cv::Rect(0, 0, a.cols, a.rows)));
  b.copyTo(out(cv::Rect(a.cols, 0, b.cols, b.rows)));
  const cv::Point2f shift(static_cast<float>(a.cols), 0.f);
  if (m.first.HasLines()) {
    const cv::Scalar grey(128, 128, 128);
    for (const LineSegment& l : m.first.lines) DrawLine(out, l, grey, {0, 0}, 1);
    for (const LineSegment& l : m.second.lines) DrawLine(out, l, grey, shift, 1);
    for (size_t i = 0; i < m.matches.size(); ++i) {
      if (!m.kept[i]) continue;
      DrawLine(out, m.first.lines[m.matches[i].queryIdx], Colour(i), {0, 0});
      DrawLine(out, m.second.lines[m.matches[i].trainIdx], Colour(i), shift);
    }
    return out;
  }
  const cv::Scalar green(60, 220, 60), red(40, 40, 230);
  for (int pass = 0; pass < 2; ++pass)  // Rejected first, kept on top.
    for (size_t i = 0; i < m.matches.size(); ++i) {
      if (static_cast<bool>(m.kept[i]) != (pass == 1)) continue;
      const cv::Point2f p = m.first.keypoints[m.matches[i].queryIdx].pt;
      const cv::Point2f q = m.second.keypoints[m.matches[i].trainIdx].pt + shift;
      const cv::Scalar& c = pass ? green : red;
      cv::line(out, p, q, c, 1, cv::LINE_AA);
      cv::circle(out, p, 3, c, 1, cv::LINE_AA);
      cv::circle(out, q, 3, c, 1, cv::LINE_AA);
    }
  return out;
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> buf;
  if (image.empty() || !cv::imencode(".png", image, buf))
    throw RuntimeError("cannot encode PNG for " + path.string());
  AtomicFileWriter w(path, true);
  w.stream().write(reinterpret_cast<const char*>(buf.data()),
                   static_cast<std::streamsize>(buf.size()));
  w.Commit();
}

}  // namespace inspectmap
