// inspectmap features bench --oxford DIR [--out DIR]: detectors and descriptors on the
// Oxford sets; features detect IMAGE... --out DIR and features match IMAGE1 IMAGE2
// --out DIR: JSON and drawings (docs/features.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <set>

#include "cli_util.h"
#include "commands.h"
#include "features/feature_report.h"
#include "features/oxford_bench.h"
#include "io/image_io.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap::tools {

namespace {

int RunDetect(const std::vector<std::string>& images, const std::string& out, bool force,
              const FeatureDetectOptions& options) {
  options.Check();
  std::set<std::string> stems;
  for (const std::string& image : images)
    if (!stems.insert(std::filesystem::path(image).stem().string()).second)
      throw InputError(image, 0,
                       "two input images share the output name '" +
                           std::filesystem::path(image).stem().string() + "'");
  AtomicOutputDir dir(out, force);
  for (const std::string& image : images) {
    const cv::Mat img = LoadImage(image, ImageLoadMode::kColor);
    const ImageFeatures f = DetectImageFeatures(img, options);
    const std::string stem = std::filesystem::path(image).stem().string();
    WriteFileAtomic(dir.temp_path() / (stem + ".json"), FeaturesJson(f, image));
    WritePng(dir.temp_path() / (stem + ".png"), DrawImageFeatures(img, f));
    std::printf("%s: %zu %s (%s)\n", image.c_str(),
                f.HasLines() ? f.lines.size() : f.keypoints.size(),
                f.HasLines() ? "lines" : "keypoints", options.detector.c_str());
  }
  dir.Commit();
  std::printf("wrote %s/<image>.json and <image>.png\n", out.c_str());
  return kExitOk;
}

int RunMatch(const std::vector<std::string>& images, const std::string& out, bool force,
             const PairMatchOptions& options) {
  options.Check();
  const cv::Mat a = LoadImage(images[0], ImageLoadMode::kColor);
  const cv::Mat b = LoadImage(images[1], ImageLoadMode::kColor);
  AtomicOutputDir dir(out, force);
  const PairMatches m = MatchImagePair(a, b, options);
  WriteFileAtomic(dir.temp_path() / "matches.json", PairMatchesJson(m, images[0], images[1]));
  WritePng(dir.temp_path() / "matches.png", DrawPairMatches(a, b, m));
  dir.Commit();
  const bool lines = m.first.HasLines();
  std::printf("%zu / %zu %s, %zu matches, %d kept by %s\nwrote %s/matches.json and matches.png\n",
              lines ? m.first.lines.size() : m.first.keypoints.size(),
              lines ? m.second.lines.size() : m.second.keypoints.size(),
              lines ? "lines" : "keypoints", m.matches.size(), m.Kept(), m.filter.c_str(),
              out.c_str());
  return kExitOk;
}

}  // namespace

int RunFeatures(int argc, char** argv) {
  CLI::App app("Feature detectors, descriptors and matching.", "inspectmap features");
  app.require_subcommand(1);
  CLI::App* bench = app.add_subcommand(
      "bench",
      "Oxford benchmark: ORB, homogenised ORB, SIFT and AKAZE, img1 against img2..img6 of each "
      "set: time per image, keypoints, uniformity, repeatability, matching accuracy (3 px of the "
      "ground-truth homography) before and after RANSAC.");
  std::string oxford, out;
  OxfordBenchOptions options;
  bench->add_option("--oxford", oxford, "folder holding the Oxford sets (bikes, boat, graf, ...)")
      ->required();
  bench->add_option("--out", out, "also write features_oxford.md and features_oxford.csv here");
  bench->add_option("--sets", options.sets, "sets to run (absent ones are skipped)")
      ->capture_default_str();
  bench
      ->add_option("--methods", options.methods,
                   "orb, orb_homogenised[_harris][_ssc|_strongest][_kN][_minN][_edgeN][_cellN]"
                   "[_levelsN], sift, akaze; a +gms suffix eliminates mismatches by GMS instead "
                   "of MAGSAC (orb+gms)")
      ->capture_default_str();
  bench
      ->add_option("--features", options.num_features,
                   "feature budget of ORB, homogenised ORB and SIFT")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));

  std::vector<std::string> images;
  std::string features_out;
  bool force = false;
  FeatureDetectOptions detect_options;
  CLI::App* detect = app.add_subcommand(
      "detect",
      "Detect keypoints or lines in images; write <image>.json and a drawing <image>.png.");
  detect->footer("--features defaults to 1000 keypoints, or 150 lines for lsd and edlines.");
  detect->add_option("images", images, "images to detect in")->required();
  detect->add_option("--out", features_out, "output folder (must not exist or be empty)")
      ->required();
  detect
      ->add_option("--detector", detect_options.detector,
                   "orb, horb (homogenised ORB), fast, lsd, edlines")
      ->capture_default_str();
  detect->add_option("--features", detect_options.max_features, "keypoints or lines at most")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  detect->add_flag("--force", force, "replace an existing, non-empty output folder");

  PairMatchOptions match_options;
  CLI::App* match = app.add_subcommand(
      "match",
      "Match two images (keypoints: ratio test + mutual check, then a mismatch filter; fast: "
      "KLT tracking; lines: LBD + geometry); write matches.json and matches.png.");
  match->add_option("images", images, "IMAGE1 IMAGE2")->required()->expected(2);
  match->add_option("--out", features_out, "output folder (must not exist or be empty)")
      ->required();
  match->add_option("--detector", match_options.detection.detector, "orb, horb, fast, lsd, edlines")
      ->capture_default_str();
  match
      ->add_option("--features", match_options.detection.max_features, "keypoints or lines at most")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  match
      ->add_option("--filter", match_options.filter,
                   "none, homography, fundamental, gms (lines: none; default for lines)")
      ->capture_default_str();
  match->add_flag("--force", force, "replace an existing, non-empty output folder");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  // Lines: 150 at most unless --features says otherwise (LBD costs about 1 ms per 30).
  auto is_lines = [](const std::string& d) { return d == "lsd" || d == "edlines"; };
  if (detect->parsed()) {
    if (is_lines(detect_options.detector) && detect->count("--features") == 0)
      detect_options.max_features = LineDetectorOptions{}.max_lines;
    return RunDetect(images, features_out, force, detect_options);
  }
  if (match->parsed()) {
    if (is_lines(match_options.detection.detector)) {
      if (match->count("--filter") == 0) match_options.filter = "none";
      if (match->count("--features") == 0)
        match_options.detection.max_features = LineDetectorOptions{}.max_lines;
    }
    return RunMatch(images, features_out, force, match_options);
  }

  const auto results = RunOxfordBench(oxford, options);
  const std::string markdown = OxfordBenchMarkdown(results);
  std::cout << markdown;
  if (!out.empty()) {
    WriteFileAtomic(std::filesystem::path(out) / "features_oxford.md", markdown);
    WriteFileAtomic(std::filesystem::path(out) / "features_oxford.csv", OxfordBenchCsv(results));
    std::cout << "wrote " << out << "/features_oxford.md and features_oxford.csv\n";
  }
  return kExitOk;
}

}  // namespace inspectmap::tools
