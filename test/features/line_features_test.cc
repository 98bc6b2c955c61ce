// Line segments: detection against known polygon edges (within 1 px and 1 deg), LSD's
// segments equal to OpenCV's at lsd_scale, Describe equal to Detect's descriptors,
// polarity, merging of a dashed line, LBD matching under a known homography, the line
// tracker, a real EuRoC frame pair, options and degenerate inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "features/feature_report.h"
#include "features/line_detector.h"
#include "features/line_matching.h"
#include "features/oxford_bench.h"
#include "io/image_io.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;

constexpr const char* kEuroc0 = "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273262142976.png";
constexpr const char* kEuroc1 = "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273312143104.png";
constexpr int kUp = 8;  // Polygons are filled 8x larger and area-averaged down.

// A scene of filled polygons with exactly known edges.
class PolygonScene {
 public:
  PolygonScene(int w, int h, int background)
      : big_(h * kUp, w * kUp, CV_8UC1, cv::Scalar(background)), w_(w), h_(h) {}

  // Vertices in pixel-centre coordinates of the final image.
  void Fill(const std::vector<cv::Point2d>& poly, int grey) {
    std::vector<cv::Point> pts;
    for (const cv::Point2d& p : poly)
      pts.emplace_back(static_cast<int>(std::lround((p.x + 0.5) * kUp - 0.5)),
                       static_cast<int>(std::lround((p.y + 0.5) * kUp - 0.5)));
    cv::fillPoly(big_, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(grey));
    for (size_t i = 0; i < poly.size(); ++i) {
      LineSegment e;
      e.p0 = poly[i];
      e.p1 = poly[(i + 1) % poly.size()];
      edges_.push_back(e);
    }
  }
  void Rect(double x, double y, double w, double h, int grey) {
    Fill({{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}}, grey);
  }
  void Rotated(cv::Point2d c, double w, double h, double deg, int grey) {
    const double a = deg * CV_PI / 180, ca = std::cos(a), sa = std::sin(a);
    std::vector<cv::Point2d> poly;
    for (auto [u, v] :
         {std::pair{-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}})
      poly.emplace_back(c.x + ca * u - sa * v, c.y + sa * u + ca * v);
    Fill(poly, grey);
  }
  cv::Mat Render(double blur_sigma = 0.7) const {
    cv::Mat img;
    cv::resize(big_, img, cv::Size(w_, h_), 0, 0, cv::INTER_AREA);
    if (blur_sigma > 0) cv::GaussianBlur(img, img, {0, 0}, blur_sigma);
    return img;
  }
  // Edges of all polygons (a later polygon may hide parts of earlier ones; the scenes
  // here do not overlap).
  const std::vector<LineSegment>& edges() const { return edges_; }

 private:
  cv::Mat big_;
  int w_, h_;
  std::vector<LineSegment> edges_;
};

// Undirected angle between the two segments' lines [deg], in [0, 90].
double LineAngle(const LineSegment& a, const LineSegment& b) {
  double d = std::abs(a.AngleDeg() - b.AngleDeg());
  d = std::fmod(d, 180.0);
  return std::min(d, 180.0 - d);
}

double PointLineDistance(const cv::Point2f& p, const LineSegment& l) {
  const cv::Point2f d = l.p1 - l.p0;
  const float len = std::hypot(d.x, d.y);
  return std::abs((p - l.p0).cross(d)) / len;
}

bool OnEdge(const LineSegment& s, const LineSegment& edge, double max_px, double max_deg) {
  return LineAngle(s, edge) <= max_deg && PointLineDistance(s.p0, edge) <= max_px &&
         PointLineDistance(s.p1, edge) <= max_px;
}

// Share of `edge` covered by the projections of the segments lying on it.
double Coverage(const LineSegment& edge, const std::vector<LineSegment>& found) {
  const cv::Point2f d = edge.p1 - edge.p0;
  const float len = std::hypot(d.x, d.y);
  const cv::Point2f u = d / len;
  std::vector<std::pair<float, float>> spans;
  for (const LineSegment& s : found) {
    if (!OnEdge(s, edge, 1.0, 1.0)) continue;
    float a = (s.p0 - edge.p0).dot(u), b = (s.p1 - edge.p0).dot(u);
    if (a > b) std::swap(a, b);
    spans.emplace_back(std::clamp(a, 0.f, len), std::clamp(b, 0.f, len));
  }
  std::sort(spans.begin(), spans.end());
  float covered = 0, end = 0;
  for (auto [a, b] : spans) {
    a = std::max(a, end);
    if (b > a) covered += b - a;
    end = std::max(end, b);
  }
  return covered / len;
}

PolygonScene ShapesScene() {
  PolygonScene scene(752, 480, 60);
  scene.Rect(40.3, 50.6, 150.2, 90.7, 200);
  scene.Rect(260.8, 30.1, 80.4, 160.3, 170);
  scene.Rect(420.2, 60.4, 250.5, 60.2, 220);
  scene.Rotated({150, 330}, 160, 90, 17.3, 190);
  scene.Rotated({400, 330}, 130, 110, 38.6, 230);
  scene.Rotated({620, 320}, 140, 70, -61.2, 160);
  return scene;
}

TEST(LineDetectorTest, FindsPolygonEdgesWithinOnePixelAndOneDegree) {
  const PolygonScene scene = ShapesScene();
  const cv::Mat img = scene.Render();
  for (const std::string detector : {"lsd", "edlines", "lsd_contrib"}) {
    LineDetectorOptions o;
    o.detector = detector;
    LineDetector det(o);
    const LineFeatureSet f = det.Detect(img);
    ASSERT_FALSE(f.lines.empty()) << detector;
    // Every edge is found and covered to at least 85 % by segments within 1 px / 1 deg.
    double worst = 1.0;
    for (const LineSegment& e : scene.edges()) worst = std::min(worst, Coverage(e, f.lines));
    // Every segment lies on an edge.
    int stray = 0;
    double worst_px = 0;
    for (const LineSegment& s : f.lines) {
      bool on = false;
      for (const LineSegment& e : scene.edges()) {
        if (!OnEdge(s, e, 1.0, 1.0)) continue;
        on = true;
        worst_px = std::max({worst_px, PointLineDistance(s.p0, e), PointLineDistance(s.p1, e)});
      }
      stray += !on;
    }
    std::printf(
        "%s: %zu segments for %zu edges, worst coverage %.3f, stray %d, worst offset %.3f px\n",
        detector.c_str(), f.lines.size(), scene.edges().size(), worst, stray, worst_px);
    if (detector == "lsd") {
      EXPECT_GT(worst, 0.85) << detector;
    } else {
      // EDLines and the contrib LSD port miss an edge or a few of the 24 here.
      int covered = 0;
      for (const LineSegment& e : scene.edges()) covered += Coverage(e, f.lines) > 0.85;
      EXPECT_GE(covered, 21) << detector;
    }
    EXPECT_EQ(stray, 0) << detector;
    EXPECT_LT(worst_px, detector == "edlines" ? 0.75 : 0.5) << detector;  // EDLines: whole pixels
    // Merged: about one segment per edge.
    EXPECT_LE(f.lines.size(), scene.edges().size() + 4) << detector;
    EXPECT_EQ(f.descriptors.rows, static_cast<int>(f.lines.size()));
    EXPECT_EQ(f.descriptors.cols, 32);
  }
}

// `lsd` runs OpenCV's LSD at scale 1 on a subsampling made by LineDetector (so that LBD
// reuses it): its segments are exactly those of cv::createLineSegmentDetector at
// lsd_scale (plus the pixel-centre shift), at the default 0.5 and at 0.8.
TEST(LineDetectorTest, LsdIsOpenCvsAtLsdScale) {
  IM_REQUIRE_SHARED_DATA(kEuroc0);
  IM_REQUIRE_SHARED_DATA("oxford/boat/img1.pgm");
  for (const char* file : {kEuroc0, "oxford/boat/img1.pgm"}) {
    const cv::Mat img = LoadImage(SharedDataDir() / file, ImageLoadMode::kGray);
    for (const double scale : {0.5, 0.8}) {
      LineDetectorOptions o;  // Everything LSD finds, unmerged.
      o.lsd_scale = scale;
      o.merge = false;
      o.min_length_px = o.min_gradient = 0;
      o.max_lines = 0;
      o.describe = false;
      const LineFeatureSet f = LineDetector(o).Detect(img);
      std::vector<cv::Vec4f> ref;
      cv::createLineSegmentDetector(cv::LSD_REFINE_STD, scale)->detect(img, ref);
      const float shift = static_cast<float>(0.5 * (1.0 / scale - 1.0));
      int same = 0;
      for (const cv::Vec4f& v : ref) {
        const cv::Point2f a(v[0] + shift, v[1] + shift), b(v[2] + shift, v[3] + shift);
        for (const LineSegment& s : f.lines) {
          // Polarity may have turned ours round.
          const double d = std::min(std::max(cv::norm(s.p0 - a), cv::norm(s.p1 - b)),
                                    std::max(cv::norm(s.p0 - b), cv::norm(s.p1 - a)));
          if (d < 1e-3) {
            ++same;
            break;
          }
        }
      }
      std::printf("%s at %.1f: %zu segments, OpenCV %zu, %d the same\n", file, scale,
                  f.lines.size(), ref.size(), same);
      EXPECT_GT(ref.size(), 300u);
      EXPECT_EQ(f.lines.size(), ref.size()) << file << " " << scale;
      EXPECT_EQ(same, static_cast<int>(ref.size())) << file << " " << scale;
    }
  }
}

// Describe() gives the descriptors Detect() gives (it subsamples as Detect does for LSD).
TEST(LineDetectorTest, DescribeMatchesDetect) {
  IM_REQUIRE_SHARED_DATA(kEuroc0);
  const cv::Mat img = LoadImage(SharedDataDir() / kEuroc0, ImageLoadMode::kGray);
  for (const std::string detector : {"lsd", "edlines"}) {
    LineDetectorOptions o;
    o.detector = detector;
    LineDetector det(o);
    const LineFeatureSet f = det.Detect(img);
    ASSERT_GT(f.lines.size(), 60u) << detector;
    const cv::Mat d = det.Describe(img, f.lines);
    ASSERT_EQ(d.rows, f.descriptors.rows);
    EXPECT_EQ(cv::norm(d, f.descriptors, cv::NORM_HAMMING), 0.0) << detector;
  }
}

TEST(LineDetectorTest, PolarityPutsTheBrighterSideOnTheRight) {
  PolygonScene scene(320, 240, 50);
  scene.Rect(60.2, 50.3, 200.1, 140.4, 200);
  LineDetector det{LineDetectorOptions{}};
  const LineFeatureSet f = det.Detect(scene.Render());
  ASSERT_EQ(f.lines.size(), 4u);
  for (const LineSegment& s : f.lines) {
    EXPECT_GT(s.gradient, 40.f);  // A blurred step of 150: about 48 over +-1 px.
    // The rectangle (bright) is on the right of p0 -> p1: clockwise around it (y down).
    const cv::Point2f d = s.p1 - s.p0, n(-d.y, d.x);
    const cv::Point2f to_centre = cv::Point2f(160.25f, 120.5f) - s.Mid();
    EXPECT_GT(n.dot(to_centre), 0.f) << s.p0 << " -> " << s.p1;
  }
}

TEST(LineDetectorTest, MergingJoinsADashedLine) {
  // Dark dashes 24 px long, 8 px apart, 6 px thick, along a line at 20 deg. LSD ends
  // each edge a pixel or so short of the corner, so the gaps it sees are about 10 px.
  PolygonScene scene(752, 480, 210);
  const double a = 20.0 * CV_PI / 180;
  const cv::Point2d u(std::cos(a), std::sin(a)), n(-std::sin(a), std::cos(a));
  const cv::Point2d start(80.3, 100.6);
  for (int k = 0; k < 17; ++k) {
    const cv::Point2d p = start + u * (32.0 * k);
    const cv::Point2d q = p + u * 24.0;
    scene.Fill({p - n * 3.0, q - n * 3.0, q + n * 3.0, p + n * 3.0}, 40);
  }
  const double total = 32.0 * 16 + 24.0;  // 536 px
  LineSegment upper{cv::Point2f(start - n * 3.0), cv::Point2f(start - n * 3.0 + u * total)};
  const cv::Mat img = scene.Render();
  LineDetectorOptions o;
  o.min_length_px = 10;
  o.merging.max_gap_px = 12;
  LineDetector merged(o);
  o.merge = false;
  LineDetector unmerged(o);
  const LineFeatureSet m = merged.Detect(img), u0 = unmerged.Detect(img);
  auto longest_on = [&](const LineFeatureSet& f) {
    double best = 0;
    for (const LineSegment& s : f.lines)
      if (OnEdge(s, upper, 1.0, 1.0)) best = std::max<double>(best, s.Length());
    return best;
  };
  std::printf("dashed line (%.0f px): longest merged %.1f px, unmerged %.1f px\n", total,
              longest_on(m), longest_on(u0));
  EXPECT_GT(longest_on(m), 0.97 * total);
  EXPECT_LT(longest_on(u0), 30.0);
}

TEST(MergeCollinearSegmentsTest, AngleDistanceGapAndDirection) {
  const LineMergeOptions o;  // 2 deg, 1.5 px, 10 px
  auto seg = [](float x0, float y0, float x1, float y1) {
    return LineSegment{{x0, y0}, {x1, y1}, 20.f};
  };
  // Gap 5 px: merged into one 0..105 segment.
  auto r = MergeCollinearSegments({seg(0, 0, 50, 0), seg(55, 0.5f, 105, 0.5f)}, o);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].Length(), 105.0, 0.1);
  EXPECT_NEAR(r[0].p0.x, 0.0, 0.1);
  EXPECT_NEAR(r[0].p1.x, 105.0, 0.1);
  EXPECT_NEAR(r[0].p0.y, 0.0, 0.05);  // the line fitted through the four end points
  EXPECT_NEAR(r[0].p1.y, 0.5, 0.05);
  // Gap 15 px, 3 deg, 3 px offset, opposite direction: not merged.
  EXPECT_EQ(MergeCollinearSegments({seg(0, 0, 50, 0), seg(65, 0, 115, 0)}, o).size(), 2u);
  EXPECT_EQ(
      MergeCollinearSegments({seg(0, 0, 50, 0), seg(52, 0, 102, 50 * std::tan(3 * CV_PI / 180))}, o)
          .size(),
      2u);
  EXPECT_EQ(MergeCollinearSegments({seg(0, 0, 50, 0), seg(52, 3, 102, 3)}, o).size(), 2u);
  EXPECT_EQ(MergeCollinearSegments({seg(0, 0, 50, 0), seg(102, 0, 52, 0)}, o).size(), 2u);
  // Overlapping and chained fragments: one.
  EXPECT_EQ(MergeCollinearSegments(
                {seg(0, 0, 50, 0), seg(40, 0, 90, 0), seg(95, 0, 130, 0), seg(135, 0, 150, 0)}, o)
                .size(),
            1u);
  EXPECT_TRUE(MergeCollinearSegments({}, o).empty());
}

// Random non-overlapping rectangles and rotated squares with textured fills.
cv::Mat RectangleClutter(int seed, std::vector<LineSegment>* edges = nullptr) {
  PolygonScene scene(752, 480, 90);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<cv::Rect2d> boxes;
  for (int tries = 0; tries < 400 && boxes.size() < 30; ++tries) {
    const double w = 40 + 90 * u(rng), h = 40 + 90 * u(rng);
    const cv::Rect2d r(20 + (752 - 40 - w) * u(rng), 20 + (480 - 40 - h) * u(rng), w, h);
    bool free = true;
    for (const auto& b : boxes)
      free &= (r & cv::Rect2d(b.x - 12, b.y - 12, b.width + 24, b.height + 24)).area() <= 0;
    if (!free) continue;
    boxes.push_back(r);
    const int grey =
        u(rng) < 0.5 ? 20 + static_cast<int>(50 * u(rng)) : 140 + static_cast<int>(110 * u(rng));
    if (u(rng) < 0.5)
      scene.Rect(r.x, r.y, r.width, r.height, grey);
    else
      scene.Rotated({r.x + r.width / 2, r.y + r.height / 2}, r.width * 0.65, r.height * 0.65,
                    90 * u(rng), grey);
  }
  cv::Mat img = scene.Render();
  // Mild texture so that LBD has something to describe besides the step.
  cv::Mat noise(img.size(), CV_8UC1);
  cv::randu(noise, 0, 12);
  cv::GaussianBlur(noise, noise, {0, 0}, 2.0);
  img += noise;
  if (edges) *edges = scene.edges();
  return img;
}

struct MatchScore {
  size_t matches = 0;
  double correct = 0;
};

MatchScore ScoreLineMatches(const LineFeatureSet& a, const LineFeatureSet& b,
                            const std::vector<cv::DMatch>& matches, const cv::Matx33d& h) {
  MatchScore s;
  s.matches = matches.size();
  int good = 0;
  for (const cv::DMatch& m : matches) {
    const LinePairGeometry g = CompareLines(WarpSegment(h, a.lines[m.queryIdx]), b.lines[m.trainIdx]);
    good += g.angle_deg <= 2.0 && g.distance_px <= 2.0 && g.overlap >= 0.5;
  }
  s.correct = matches.empty() ? 0.0 : static_cast<double>(good) / matches.size();
  return s;
}

TEST(LineMatchingTest, KnownHomography) {
  const cv::Mat a = RectangleClutter(11);
  const cv::Matx33d c(1, 0, -376, 0, 1, -240, 0, 0, 1);
  const double th = 6.0 * CV_PI / 180;
  const cv::Matx33d r(0.97 * std::cos(th), -0.97 * std::sin(th), 15, 0.97 * std::sin(th),
                      0.97 * std::cos(th), -10, 3e-5, -2e-5, 1);
  const cv::Matx33d h = c.inv() * r * c;
  cv::Mat b;
  cv::warpPerspective(a, b, cv::Mat(h), a.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  LineDetector det{LineDetectorOptions{}};
  const LineFeatureSet fa = det.Detect(a), fb = det.Detect(b);
  ASSERT_GT(fa.lines.size(), 60u);
  ASSERT_GT(fb.lines.size(), 60u);
  // Without a prediction: the default gates (10 deg, 40 px) and LBD.
  const MatchScore blind = ScoreLineMatches(fa, fb, MatchLines(fa, fb, LineMatchOptions{}), h);
  // With the homography as prediction and tight gates.
  LineMatchOptions tight;
  tight.max_angle_deg = 3;
  tight.max_distance_px = 3;
  tight.max_midpoint_px = 60;
  const MatchScore predicted = ScoreLineMatches(fa, fb, MatchLines(fa, fb, tight, &h), h);
  // LBD alone (no gates): what the geometry adds.
  LineMatchOptions open;
  open.max_angle_deg = 180;
  open.max_distance_px = open.max_midpoint_px = 1e6;
  open.min_overlap = 0;
  const MatchScore lbd_only = ScoreLineMatches(fa, fb, MatchLines(fa, fb, open), h);
  std::printf(
      "lines %zu / %zu; blind %zu matches %.3f correct; predicted %zu %.3f; LBD only %zu %.3f\n",
      fa.lines.size(), fb.lines.size(), blind.matches, blind.correct, predicted.matches,
      predicted.correct, lbd_only.matches, lbd_only.correct);
  EXPECT_GT(blind.matches, 60u);
  EXPECT_GT(blind.correct, 0.9);
  EXPECT_GT(predicted.matches, blind.matches * 9 / 10);
  EXPECT_GT(predicted.correct, 0.97);
  EXPECT_GE(blind.correct, lbd_only.correct);
}

// Oxford img1 vs img2 with the wide gates of `features match`: (share) correct against
// the ground-truth homography (3 deg, 3 px).
MatchScore OxfordLines(const std::string& set) {
  const auto dir = SharedDataDir() / "oxford" / set;
  const cv::Mat a = LoadImage(OxfordImagePath(dir, 1), ImageLoadMode::kGray);
  const cv::Mat b = LoadImage(OxfordImagePath(dir, 2), ImageLoadMode::kGray);
  const cv::Matx33d h = ReadOxfordHomography(dir / "H1to2p");
  LineDetectorOptions o;
  o.max_lines = 300;
  LineDetector det(o);
  const LineFeatureSet fa = det.Detect(a), fb = det.Detect(b);
  const auto m = MatchLines(fa, fb, WideLineGates());
  MatchScore s;
  s.matches = m.size();
  int good = 0;
  for (const cv::DMatch& d : m) {
    const LinePairGeometry g = CompareLines(WarpSegment(h, fa.lines[d.queryIdx]), fb.lines[d.trainIdx]);
    good += g.angle_deg < 3 && g.distance_px < 3 && g.overlap > 0.3;
  }
  s.correct = m.empty() ? 0 : static_cast<double>(good) / m.size();
  std::printf("oxford %s 1-2 lines: %zu matches, %.3f correct\n", set.c_str(), s.matches,
              s.correct);
  return s;
}

TEST(LineMatchingTest, OxfordPairs) {
  IM_REQUIRE_SHARED_DATA("oxford/boat/H1to2p");
  IM_REQUIRE_SHARED_DATA("oxford/leuven/H1to2p");
  const MatchScore boat = OxfordLines("boat");      // zoom + rotation
  const MatchScore leuven = OxfordLines("leuven");  // light
  EXPECT_GT(boat.matches, 80u);
  EXPECT_GT(boat.correct, 0.7);
  EXPECT_GT(leuven.matches, 180u);
  EXPECT_GT(leuven.correct, 0.88);
}

TEST(LineTrackerTest, IdsPersistAcrossFrames) {
  const cv::Mat a = RectangleClutter(21);
  auto shifted = [&](double dx, double dy) {
    cv::Mat out;
    cv::warpAffine(a, out, cv::Mat(cv::Matx23d(1, 0, dx, 0, 1, dy)), a.size(), cv::INTER_LINEAR,
                   cv::BORDER_REPLICATE);
    return out;
  };
  LineTracker tracker{LineTrackerOptions{}};
  const std::vector<LineTrack> f0 = tracker.Track(a);
  ASSERT_GT(f0.size(), 50u);
  for (size_t i = 0; i < f0.size(); ++i) EXPECT_EQ(f0[i].id, static_cast<int64_t>(i));
  tracker.Track(shifted(2.5, -1.5));
  const cv::Mat third = shifted(5, -3);
  const std::vector<LineTrack> f2 = tracker.Track(third);
  int long_tracks = 0;
  std::set<int64_t> ids;
  for (const LineTrack& t : f2) {
    EXPECT_TRUE(ids.insert(t.id).second);
    if (t.length == 3) {
      ++long_tracks;
      EXPECT_LT(t.id, static_cast<int64_t>(f0.size()));
      EXPECT_EQ(t.first_frame, 0);
      // The same line three frames on: f0's segment moved by (5, -3).
      const LineSegment& old = f0[t.id].line;
      const LinePairGeometry g =
          CompareLines(WarpSegment(cv::Matx33d(1, 0, 5, 0, 1, -3, 0, 0, 1), old), t.line);
      EXPECT_LT(g.angle_deg, 2.0);
      EXPECT_LT(g.distance_px, 1.5);
    } else if (t.length == 1) {
      EXPECT_GE(t.id, static_cast<int64_t>(f0.size()));
      EXPECT_EQ(t.first_frame, 2);
    }
  }
  std::printf("tracker: %zu lines, %d tracked over 3 frames, %d matched in the last\n", f2.size(),
              long_tracks, tracker.last_matched());
  EXPECT_GT(long_tracks, static_cast<int>(0.8 * f2.size()));
  EXPECT_EQ(tracker.frames(), 3);
  EXPECT_EQ(tracker.features().lines.size(), f2.size());
  // A blank frame ends all tracks.
  EXPECT_TRUE(tracker.Track(cv::Mat(480, 752, CV_8UC1, cv::Scalar(90))).empty());
}

TEST(LineTrackerTest, EurocConsecutiveFrames) {
  IM_REQUIRE_SHARED_DATA(kEuroc1);
  const cv::Mat a = LoadImage(SharedDataDir() / kEuroc0, ImageLoadMode::kGray);
  const cv::Mat b = LoadImage(SharedDataDir() / kEuroc1, ImageLoadMode::kGray);
  LineTrackerOptions o;
  LineTracker tracker(o);
  const std::vector<LineTrack> f0 = tracker.Track(a);
  const std::vector<LineTrack> f1 = tracker.Track(b);
  std::printf("euroc: %zu lines, %zu next, %d matched\n", f0.size(), f1.size(),
              tracker.last_matched());
  EXPECT_GE(f0.size(), 60u);
  EXPECT_LE(f0.size(), static_cast<size_t>(o.detection.max_lines));
  for (const LineTrack& t : f0) {
    EXPECT_GE(t.line.Length(), o.detection.min_length_px);
    EXPECT_GE(t.line.gradient, o.detection.min_gradient);
  }
  EXPECT_GT(tracker.last_matched(), static_cast<int>(0.6 * f1.size()));
  // The MAV stands still: matched lines stay on the same line (2 px); their direction
  // may differ where a line was detected in pieces in one frame and whole in the other.
  int far = 0, very_far = 0;
  for (const LineTrack& t : f1) {
    if (t.length < 2) continue;
    const LinePairGeometry g = CompareLines(f0[t.id].line, t.line);
    far += g.angle_deg > 2.0 || g.distance_px > 2.0;
    very_far += g.angle_deg > 10.0 || g.distance_px > 2.0;
  }
  std::printf("euroc: %d of %d matches differ by > 2 deg or > 2 px, %d by > 10 deg or > 2 px\n",
              far, tracker.last_matched(), very_far);
  EXPECT_LE(far, tracker.last_matched() / 10);
  EXPECT_EQ(very_far, 0);
}

TEST(LineDetectorTest, OptionsAndDegenerateInputs) {
  LineDetector det{LineDetectorOptions{}};
  EXPECT_TRUE(det.Detect(cv::Mat()).lines.empty());
  const LineFeatureSet flat = det.Detect(cv::Mat(480, 752, CV_8UC1, cv::Scalar(77)));
  EXPECT_TRUE(flat.lines.empty());
  EXPECT_TRUE(flat.descriptors.empty());
  cv::Mat colour;
  cv::cvtColor(ShapesScene().Render(), colour, cv::COLOR_GRAY2BGR);
  EXPECT_GT(det.Detect(colour).lines.size(), 20u);
  EXPECT_TRUE(MatchLines(flat, flat, LineMatchOptions{}).empty());
  auto expect_bad = [](auto mutate, const std::string& name) {
    LineTrackerOptions o;
    mutate(o);
    try {
      o.Check();
      ADD_FAILURE() << "accepted bad " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    EXPECT_THROW(LineTracker{o}, InputError);
  };
  expect_bad([](LineTrackerOptions& o) { o.detection.detector = "hough"; }, "detector");
  expect_bad([](LineTrackerOptions& o) { o.detection.lsd_scale = 0; }, "lsd_scale");
  expect_bad([](LineTrackerOptions& o) { o.detection.min_length_px = -1; }, "min_length_px");
  expect_bad([](LineTrackerOptions& o) { o.detection.min_gradient = -1; }, "min_gradient");
  expect_bad([](LineTrackerOptions& o) { o.detection.max_lines = -1; }, "max_lines");
  expect_bad([](LineTrackerOptions& o) { o.detection.merging.max_angle_deg = 95; },
             "max_angle_deg");
  expect_bad([](LineTrackerOptions& o) { o.detection.merging.max_gap_px = -1; }, "max_gap_px");
  expect_bad([](LineTrackerOptions& o) { o.matching.max_hamming = 300; }, "max_hamming");
  expect_bad([](LineTrackerOptions& o) { o.matching.ratio = 0; }, "ratio");
  expect_bad([](LineTrackerOptions& o) { o.matching.min_overlap = 2; }, "min_overlap");
  expect_bad([](LineTrackerOptions& o) { o.matching.max_distance_px = -1; }, "max_distance_px");
}

}  // namespace
}  // namespace inspectmap
