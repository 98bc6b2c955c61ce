#include "features/oxford_bench.h"

#include <chrono>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <opencv2/features2d.hpp>
#include <sstream>

#include "features/gms.h"
#include "features/matching.h"
#include "features/orb_extractor.h"
#include "features/uniformity.h"
#include "io/image_io.h"
#include "util/error.h"

namespace inspectmap {

cv::Matx33d ReadOxfordHomography(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), 0, "cannot open homography file");
  cv::Matx33d h;
  for (int i = 0; i < 9; ++i) {
    if (!(in >> h.val[i]))
      throw InputError(path.string(), i / 3 + 1, "expected 3 rows of 3 numbers");
  }
  return h;
}

std::filesystem::path OxfordImagePath(const std::filesystem::path& set_dir, int index) {
  for (const char* ext : {".ppm", ".pgm", ".png", ".jpg"}) {
    const auto p = set_dir / ("img" + std::to_string(index) + ext);
    if (std::filesystem::exists(p)) return p;
  }
  throw InputError(set_dir.string(), 0, "no img" + std::to_string(index) + ".{ppm,pgm,png,jpg}");
}

namespace {

using Extractor = std::function<FeatureSet(const cv::Mat&)>;

constexpr const char* kMethods =
    "orb, orb_homogenised[_harris][_ssc|_strongest][_kN][_minN][_edgeN][_cellN][_levelsN], sift, "
    "akaze; +gms for GMS instead of RANSAC";

// orb_homogenised with variant tokens: _harris (Harris ranking), _ssc (greedy spacing
// instead of the quadtree), _strongest (no homogenisation: plain ORB's selection in our
// pipeline, the control), _kN (N per quadtree node), _minN (fallback FAST threshold),
// _edgeN (border), _cellN (FAST cell side), _levelsN (pyramid levels).
OrbExtractorOptions ParseHomogenisedVariant(const std::string& method) {
  OrbExtractorOptions o;
  std::string rest = method.substr(std::string("orb_homogenised").size());
  while (!rest.empty()) {
    if (rest[0] != '_')
      throw InputError("unknown feature method '" + method + "' (" + kMethods + ")");
    const size_t next = rest.find('_', 1);
    const std::string token =
        rest.substr(1, next == std::string::npos ? std::string::npos : next - 1);
    rest = next == std::string::npos ? "" : rest.substr(next);
    auto number = [&](size_t skip) {
      const std::string digits = token.substr(skip);
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
        throw InputError("unknown feature method '" + method + "' (" + kMethods + ")");
      return std::stoi(digits);
    };
    if (token == "harris")
      o.harris_score = true;
    else if (token == "ssc")
      o.distribution = "ssc";
    else if (token == "strongest")
      o.distribution = "strongest";
    else if (token.rfind("min", 0) == 0)
      o.min_fast_threshold = number(3);
    else if (token.rfind("levels", 0) == 0)
      o.num_levels = number(6);
    else if (token.rfind("edge", 0) == 0)
      o.edge_threshold_px = number(4);
    else if (token.rfind("cell", 0) == 0)
      o.cell_size_px = number(4);
    else if (token.rfind("k", 0) == 0)
      o.keypoints_per_node = number(1);
    else
      throw InputError("unknown feature method '" + method + "' (" + kMethods + ")");
  }
  o.Check();
  return o;
}

Extractor MakeExtractor(const std::string& method, int num_features) {
  if (method == "orb") {
    cv::Ptr<cv::ORB> orb = cv::ORB::create(num_features);
    return [orb](const cv::Mat& img) {
      FeatureSet f;
      orb->detectAndCompute(img, cv::noArray(), f.keypoints, f.descriptors);
      return f;
    };
  }
  if (method.rfind("orb_homogenised", 0) == 0) {
    OrbExtractorOptions o = ParseHomogenisedVariant(method);
    o.num_features = num_features;
    auto ex = std::make_shared<OrbExtractor>(o);
    return [ex](const cv::Mat& img) { return ex->Extract(img); };
  }
  if (method == "sift") {
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create(num_features);
    return [sift](const cv::Mat& img) {
      FeatureSet f;
      sift->detectAndCompute(img, cv::noArray(), f.keypoints, f.descriptors);
      return f;
    };
  }
  if (method == "akaze") {
    cv::Ptr<cv::AKAZE> akaze = cv::AKAZE::create();
    return [akaze](const cv::Mat& img) {
      FeatureSet f;
      akaze->detectAndCompute(img, cv::noArray(), f.keypoints, f.descriptors);
      return f;
    };
  }
  throw InputError("unknown feature method '" + method + "' (" + kMethods + ")");
}

// The paper's correct-match rates [%] (../shared/seeds/001: "ORB" and "Our algorithm").
double PaperRate(const std::string& method, const std::string& set) {
  static const std::map<std::string, std::map<std::string, double>> rates = {
      {"orb", {{"bikes", 58.04}, {"boat", 50.95}, {"graf", 39.46}, {"leuven", 63.90}}},
      {"orb_homogenised", {{"bikes", 76.52}, {"boat", 76.39}, {"graf", 47.18}, {"leuven", 88.90}}},
  };
  const auto m = rates.find(method);
  if (m == rates.end()) return -1.0;
  const auto s = m->second.find(set);
  return s == m->second.end() ? -1.0 : s->second;
}

// Restores OpenCV's thread count on scope exit.
class SingleThreadScope {
 public:
  SingleThreadScope() : saved_(cv::getNumThreads()) { cv::setNumThreads(1); }
  ~SingleThreadScope() { cv::setNumThreads(saved_); }

 private:
  int saved_;
};

}  // namespace

std::vector<OxfordSetResult> RunOxfordBench(const std::filesystem::path& oxford_dir,
                                            const OxfordBenchOptions& options) {
  if (!std::filesystem::is_directory(oxford_dir))
    throw InputError(oxford_dir.string(), 0, "Oxford folder does not exist");
  SingleThreadScope single_thread;
  std::vector<OxfordSetResult> results;
  const MatchOptions match_options;
  MatchOptions nearest;
  nearest.ratio = 1.0;
  nearest.mutual = false;
  HomographyRansacOptions ransac;
  ransac.threshold_px = options.tolerance_px;
  for (const std::string& set : options.sets) {
    const auto dir = oxford_dir / set;
    if (!std::filesystem::is_directory(dir)) continue;
    std::vector<cv::Mat> images;
    for (int i = 1; i <= 6; ++i)
      images.push_back(LoadImage(OxfordImagePath(dir, i), ImageLoadMode::kGray));
    std::vector<cv::Matx33d> gt(7);
    for (int i = 2; i <= 6; ++i)
      gt[i] = ReadOxfordHomography(dir / ("H1to" + std::to_string(i) + "p"));
    // Features per extractor, shared by its "+gms" row.
    struct Extracted {
      std::vector<FeatureSet> features;
      double time_ms = 0, keypoints = 0, occupied_share = 0, entropy = 0;
    };
    std::map<std::string, Extracted> cache;
    for (const std::string& method : options.methods) {
      const size_t plus = method.find('+');
      const std::string base = method.substr(0, plus);
      const std::string elimination =
          plus == std::string::npos ? "magsac" : method.substr(plus + 1);
      if (elimination != "magsac" && elimination != "gms")
        throw InputError("unknown mismatch elimination '+" + elimination + "' in '" + method +
                         "' (+gms, or none for MAGSAC)");
      if (!cache.count(base)) {
        const Extractor extract = MakeExtractor(base, options.num_features);
        extract(images[0]);  // Warm-up (allocations, OpenCV initialisation).
        Extracted e;
        for (const cv::Mat& img : images) {
          const auto t0 = std::chrono::steady_clock::now();
          e.features.push_back(extract(img));
          const auto t1 = std::chrono::steady_clock::now();
          e.time_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
          e.keypoints += e.features.back().keypoints.size();
          const Uniformity u = MeasureUniformity(e.features.back().keypoints, img.cols, img.rows);
          e.occupied_share += u.occupied_share;
          e.entropy += u.entropy;
        }
        const double n = static_cast<double>(images.size());
        e.time_ms /= n;
        e.keypoints /= n;
        e.occupied_share /= n;
        e.entropy /= n;
        cache[base] = std::move(e);
      }
      const Extracted& e = cache[base];
      OxfordSetResult r;
      r.set = set;
      r.method = method;
      r.time_ms = e.time_ms;
      r.keypoints = e.keypoints;
      r.occupied_share = e.occupied_share;
      r.entropy = e.entropy;
      for (int i = 2; i <= 6; ++i) {
        const FeatureSet& f1 = e.features[0];
        const FeatureSet& f2 = e.features[i - 1];
        OxfordPairResult p;
        p.set = set;
        p.method = method;
        p.pair = i;
        p.keypoints1 = static_cast<int>(f1.keypoints.size());
        p.keypoints2 = static_cast<int>(f2.keypoints.size());
        p.repeatability = HomographyRepeatability(f1.keypoints, f2.keypoints, images[i - 1].size(),
                                                  gt[i], options.tolerance_px);
        // GMS takes all nearest neighbours; RANSAC the ratio-tested mutual ones.
        const auto matches = MatchDescriptors(f1.descriptors, f2.descriptors,
                                              elimination == "gms" ? nearest : match_options);
        p.matches = static_cast<int>(matches.size());
        p.accuracy_before =
            HomographyAccuracy(f1.keypoints, f2.keypoints, matches, gt[i], options.tolerance_px);
        const auto inliers = elimination == "gms"
                                 ? MatchGms(images[0].size(), f1.keypoints, images[i - 1].size(),
                                            f2.keypoints, matches, GmsOptions{})
                                 : RejectByHomography(f1.keypoints, f2.keypoints, matches, ransac);
        p.inliers = static_cast<int>(inliers.size());
        p.accuracy_after =
            HomographyAccuracy(f1.keypoints, f2.keypoints, inliers, gt[i], options.tolerance_px);
        r.repeatability += p.repeatability / 5.0;
        r.accuracy_before += p.accuracy_before / 5.0;
        r.accuracy_after += p.accuracy_after / 5.0;
        r.correct_after += p.accuracy_after * p.inliers / 5.0;
        if (i == 2) r.accuracy_after_12 = p.accuracy_after;
        r.pairs.push_back(p);
      }
      results.push_back(std::move(r));
    }
  }
  if (results.empty())
    throw InputError(oxford_dir.string(), 0,
                     "no Oxford set (bikes, boat, graf, leuven, bark) found");
  return results;
}

std::string OxfordBenchMarkdown(const std::vector<OxfordSetResult>& results) {
  std::ostringstream out;
  out << std::fixed;
  out << "| set | method | time [ms/image] | keypoints | occupied cells [%] | entropy | "
         "repeatability [%] | matches 1-N | accuracy before [%] | accuracy after [%] "
         "| correct after 1-N | after, img1-2 [%] | paper [%] |\n"
         "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const OxfordSetResult& r : results) {
    double matches = 0;
    for (const auto& p : r.pairs) matches += p.matches / 5.0;
    const double paper = PaperRate(r.method, r.set);
    out << "| " << r.set << " | " << r.method << " | " << std::setprecision(1) << r.time_ms << " | "
        << std::setprecision(0) << r.keypoints << " | " << std::setprecision(1)
        << 100 * r.occupied_share << " | " << std::setprecision(3) << r.entropy << " | "
        << std::setprecision(1) << 100 * r.repeatability << " | " << std::setprecision(0) << matches
        << " | " << std::setprecision(1) << 100 * r.accuracy_before << " | "
        << 100 * r.accuracy_after << " | " << std::setprecision(0) << r.correct_after << " | "
        << std::setprecision(1) << 100 * r.accuracy_after_12 << " | ";
    if (paper >= 0)
      out << std::setprecision(2) << paper;
    else
      out << "–";
    out << " |\n";
  }
  return out.str();
}

std::string OxfordBenchCsv(const std::vector<OxfordSetResult>& results) {
  std::ostringstream out;
  out << "set,method,pair,time_ms,keypoints1,keypoints2,occupied_share,entropy,repeatability,"
         "matches,accuracy_before,inliers,accuracy_after\n";
  out << std::setprecision(6);
  for (const OxfordSetResult& r : results)
    for (const OxfordPairResult& p : r.pairs)
      out << p.set << "," << p.method << ",1-" << p.pair << "," << r.time_ms << "," << p.keypoints1
          << "," << p.keypoints2 << "," << r.occupied_share << "," << r.entropy << ","
          << p.repeatability << "," << p.matches << "," << p.accuracy_before << "," << p.inliers
          << "," << p.accuracy_after << "\n";
  return out.str();
}

}  // namespace inspectmap
