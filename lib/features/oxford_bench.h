// The Oxford affine-covariant benchmark (Mikolajczyk et al.): per set, img1 is matched
// against img2..img6 with the ground-truth homographies H1toNp; mismatch elimination by
// homography MAGSAC or GMS. See docs/features.md for the protocol.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace inspectmap {

// Reads an Oxford homography file (3 rows of 3 numbers). Throws InputError.
cv::Matx33d ReadOxfordHomography(const std::filesystem::path& path);

// Finds imgN.{ppm,pgm,png} in an Oxford set folder. Throws InputError if absent.
std::filesystem::path OxfordImagePath(const std::filesystem::path& set_dir, int index);

// One method on one image pair (img1, imgN).
struct OxfordPairResult {
  std::string set;
  std::string method;
  int pair = 0;                  // N of img1 vs imgN.
  int keypoints1 = 0;            // Keypoints in img1 [-].
  int keypoints2 = 0;            // Keypoints in imgN [-].
  double repeatability = 0.0;    // Share of img1 keypoints re-detected within 3 px [0, 1].
  int matches = 0;               // After ratio test and mutual check (GMS: nearest neighbours) [-].
  double accuracy_before = 0.0;  // Share of matches within 3 px of the ground truth [0, 1].
  int inliers = 0;               // After homography RANSAC (or GMS) [-].
  double accuracy_after = 0.0;   // The same share among the RANSAC inliers [0, 1].
};

// One method on one set: means over its pairs.
struct OxfordSetResult {
  std::string set;
  std::string method;
  double time_ms = 0.0;            // Detection + description per image, mean of img1..6 [ms].
  double keypoints = 0.0;          // Mean keypoints per image [-].
  double occupied_share = 0.0;     // Mean uniformity: occupied cells of a 16x12 grid [0, 1].
  double entropy = 0.0;            // Mean normalised entropy of the cell counts [0, 1].
  double repeatability = 0.0;      // Mean over pairs [0, 1].
  double accuracy_before = 0.0;    // Mean over pairs [0, 1].
  double accuracy_after = 0.0;     // Mean over pairs [0, 1].
  double accuracy_after_12 = 0.0;  // img1 vs img2 only [0, 1].
  double correct_after = 0.0;      // Correct matches after elimination, mean over pairs [-].
  std::vector<OxfordPairResult> pairs;
};

struct OxfordBenchOptions {
  std::vector<std::string> sets = {"bikes", "boat", "graf", "leuven", "bark"};
  // Extractors; "+gms" replaces ratio test + mutual check + MAGSAC by nearest
  // neighbours + GMS (gms.h), on the same features.
  std::vector<std::string> methods = {"orb",   "orb_homogenised", "sift",
                                      "akaze", "orb+gms",         "orb_homogenised+gms"};
  int num_features = 1000;    // Feature budget of ORB, homogenised ORB and SIFT [-].
  double tolerance_px = 3.0;  // Ground-truth consistency threshold [px].
};

// Runs every method on every set present under `oxford_dir` (absent sets are skipped;
// none present is an InputError). Single-threaded OpenCV for the timings.
std::vector<OxfordSetResult> RunOxfordBench(const std::filesystem::path& oxford_dir,
                                            const OxfordBenchOptions& options);

// The summary table (with the paper's correct-match rates beside ours) as Markdown,
// and every pair as CSV.
std::string OxfordBenchMarkdown(const std::vector<OxfordSetResult>& results);
std::string OxfordBenchCsv(const std::vector<OxfordSetResult>& results);

}  // namespace inspectmap
