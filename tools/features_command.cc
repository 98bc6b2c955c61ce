// inspectmap features bench --oxford DIR [--out DIR]: detectors and descriptors on the
// Oxford sets (docs/features.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "features/oxford_bench.h"
#include "util/atomic_file.h"

namespace inspectmap::tools {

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
                   "orb, orb_homogenised, orb_homogenised_harris, sift, akaze")
      ->capture_default_str();
  bench
      ->add_option("--features", options.num_features,
                   "feature budget of ORB, homogenised ORB and SIFT")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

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
