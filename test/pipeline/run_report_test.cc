// The run report on hand-made run folders: the numbers of manifest.json, summary.json
// and metrics.json appear in index.html and report.md, images are embedded, files are
// linked relative to the report, and what is missing is listed as not produced.
#include "pipeline/run_report.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "eval/report.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::TempDir;
using test::WriteText;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool Has(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

constexpr const char* kManifest = R"js({
  "pipeline": {"name": "demo", "file": "pipelines/demo.yaml", "sha256": "4fdaf0e39593aaaa"},
  "inspectmap_version": "0.1.0", "compiler": "GNU 12.2.0", "dataset": "",
  "seeds": {"simulate": 7}, "started": "2026-12-14T22:34:10Z", "ended": "2026-12-14T22:35:29Z",
  "status": "ok", "seconds": 79.0,
  "stages": [
    {"name": "simulate", "command": "simulate", "status": "skipped", "seconds": 0,
     "config_hash": "8c959aa52a87ffff", "last_success": {"seconds": 69.4}},
    {"name": "track", "command": "track", "status": "ran", "seconds": 5.25, "config_hash": "61df007af918"},
    {"name": "export", "command": "export", "status": "ran", "seconds": 2.2, "config_hash": "e7df"},
    {"name": "eval", "command": "eval", "status": "ran", "seconds": 2.2, "config_hash": "3963"},
    {"name": "report", "command": "report", "status": "running", "seconds": 0, "config_hash": "9d3c"}
  ]
})js";

constexpr const char* kSummary = R"js({
  "pairs": 150, "frames_processed": 150, "tracked": 141, "lost": 9, "relocalised": 1,
  "keyframes": 12, "map_points": 1858,
  "lost_spans": [{"first_index": 40, "last_index": 48, "first_t_s": 2.667, "last_t_s": 3.2,
                  "reason": "too few inliers (4 < 15)"}],
  "ms_per_frame": {"features_mean": 12.5, "tracking_mean": 5.2, "mapping_mean": 1.8,
                   "total_mean": 19.4, "total_median": 17.6, "total_p95": 37.4},
  "wall_s": 5.2
})js";

constexpr const char* kMetrics = R"js({
  "reference": {"path": "gt.csv", "poses": 2001}, "estimate": {"path": "trajectory.txt", "poses": 150},
  "association": {"matched": 150},
  "alignment": {"mode": "posyaw", "scale": 1.0},
  "ate": {"translation_m": {"rmse": 0.00712, "mean": 0.0059, "median": 0.0047, "std": 0.004,
                            "min": 0.0007, "max": 0.0221},
          "rotation_deg": {"rmse": 0.219}},
  "rpe": [{"delta": 1, "unit": "frames", "pairs": 149, "translation_m": {"rmse": 0.0085},
           "rotation_deg": {"rmse": 0.163}}],
  "completeness": 0.993, "ref_path_length_m": 4.34, "warnings": ["short path"]
})js";

// RUN with every stage's files except the octomap, the geo exports and the eval plots.
fs::path MakeRun(const TempDir& dir) {
  const fs::path run = dir / "run";
  WriteText(run / "manifest.json", kManifest);
  WriteText(run / "simulate" / "world.yaml", "w\n");
  WriteText(run / "track" / "summary.json", kSummary);
  WriteText(run / "track" / "map.ply", "ply\n");
  WriteText(run / "eval" / "metrics.json", kMetrics);
  WriteText(run / "eval" / "report.html", "<html></html>\n");
  WriteText(run / "eval" / "plots" / "trajectory_top.png", std::string("\x89PNG top plot", 13));
  WriteText(run / "export" / "grid.png", std::string("\x89PNG grid image", 15));
  WriteText(run / "export" / "map.ply", "ply\n");
  WriteText(run / "export" / "grid.yaml", "image: grid.pgm\n");
  WriteText(run / "export" / "colmap" / "cameras.txt", "# c\n");
  return run;
}

TEST(RunReport, GathersEveryStagesNumbers) {
  TempDir dir;
  const fs::path run = MakeRun(dir);
  const RunReportResult r = WriteRunReport(run);
  EXPECT_EQ(r.html, run / "report" / "index.html");
  EXPECT_EQ(r.markdown, run / "report" / "report.md");
  EXPECT_TRUE(Has(r.included, "track: track"));
  EXPECT_TRUE(Has(r.included, "eval: eval"));
  EXPECT_TRUE(Has(r.included, "export: export"));
  EXPECT_TRUE(Has(r.not_produced, "export/octomap.bt"));
  EXPECT_TRUE(Has(r.not_produced, "export/route.kml"));
  EXPECT_FALSE(Has(r.not_produced, "export/grid.png"));
  EXPECT_FALSE(Has(r.not_produced, "eval/plots"));

  const std::string html = ReadText(r.html);
  const std::string md = ReadText(r.markdown);
  for (const std::string* text : {&html, &md}) {
    const std::string& t = *text;
    EXPECT_NE(t.find("Run report: demo"), std::string::npos);
    EXPECT_NE(t.find("simulate: 7"), std::string::npos);  // seeds
    EXPECT_NE(t.find("0.1.0, built with GNU 12.2.0"), std::string::npos);
    EXPECT_NE(t.find("69.4"), std::string::npos);         // simulate's last successful run
    EXPECT_NE(t.find("5.2"), std::string::npos);
    EXPECT_NE(t.find("writing this report"), std::string::npos);
    EXPECT_NE(t.find("1858"), std::string::npos);         // map points
    EXPECT_NE(t.find("141"), std::string::npos);          // tracked
    EXPECT_NE(t.find("40..48"), std::string::npos);       // the lost span
    EXPECT_NE(t.find("37.4"), std::string::npos);         // total p95 ms
    EXPECT_NE(t.find("0.0071"), std::string::npos);       // ATE RMSE, 4 decimals
    EXPECT_NE(t.find("0.0085"), std::string::npos);       // RPE
    EXPECT_NE(t.find("99.3 %"), std::string::npos);       // completeness
    EXPECT_NE(t.find("posyaw"), std::string::npos);
    EXPECT_NE(t.find("warning: short path"), std::string::npos);
    EXPECT_NE(t.find("not produced"), std::string::npos);
  }
  EXPECT_NE(html.find("too few inliers (4 &lt; 15)"), std::string::npos);  // escaped
  EXPECT_NE(md.find("too few inliers (4 < 15)"), std::string::npos);
  // Images embedded in the page, linked from the Markdown.
  EXPECT_NE(html.find("data:image/png;base64," + Base64Encode(std::string("\x89PNG grid image", 15))),
            std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64," + Base64Encode(std::string("\x89PNG top plot", 13))),
            std::string::npos);
  EXPECT_NE(md.find("](../export/grid.png)"), std::string::npos) << md;
  // Relative links from RUN/report.
  EXPECT_NE(html.find("href=\"../export/map.ply\""), std::string::npos);
  EXPECT_NE(html.find("href=\"../export/colmap/\""), std::string::npos);
  EXPECT_NE(html.find("href=\"../export/grid.yaml\""), std::string::npos);
  EXPECT_NE(html.find("href=\"../track/map.ply\""), std::string::npos);
  EXPECT_NE(html.find("href=\"../eval/report.html\""), std::string::npos);
  EXPECT_EQ(html.find("href=\"../export/octomap.bt\""), std::string::npos);
  EXPECT_NE(md.find("[../export/map.ply](../export/map.ply)"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);  // a plain page
}

TEST(RunReport, OtherOutputFolderLinksRelativeToIt) {
  TempDir dir;
  const fs::path run = MakeRun(dir);
  const RunReportResult r = WriteRunReport(run, dir / "pages" / "demo");
  EXPECT_EQ(r.html, dir / "pages" / "demo" / "index.html");
  EXPECT_NE(ReadText(r.html).find("href=\"../../run/export/map.ply\""), std::string::npos);
}

TEST(RunReport, MissingPiecesAreNotProduced) {
  TempDir dir;
  WriteText(dir / "run" / "manifest.json",
            R"js({"pipeline": {"name": "sim_only"}, "status": "ok",
                "stages": [{"name": "simulate", "command": "simulate", "status": "ran", "seconds": 1.5},
                           {"name": "track", "command": "track", "status": "failed", "seconds": 0.5}]})js");
  const RunReportResult r = WriteRunReport(dir / "run");
  EXPECT_TRUE(Has(r.not_produced, "track/summary.json"));
  EXPECT_TRUE(Has(r.not_produced, "evaluation"));
  EXPECT_TRUE(Has(r.not_produced, "map exports"));
  EXPECT_TRUE(r.included.empty());
  const std::string html = ReadText(r.html);
  EXPECT_NE(html.find("Evaluation: not produced"), std::string::npos);
  EXPECT_NE(html.find("Map exports: not produced"), std::string::npos);
  EXPECT_NE(html.find("failed"), std::string::npos);
}

TEST(RunReport, TrackRunWithoutManifest) {
  TempDir dir;
  WriteText(dir / "run" / "summary.json", kSummary);
  WriteText(dir / "run" / "export" / "grid.yaml", "image: grid.pgm\n");
  const RunReportResult r = WriteRunReport(dir / "run");
  EXPECT_TRUE(Has(r.included, "track: ."));
  EXPECT_TRUE(Has(r.included, "export: export"));
  EXPECT_TRUE(Has(r.not_produced, "manifest.json"));
  EXPECT_NE(ReadText(r.html).find("1858"), std::string::npos);
}

// A refine stage's folder (summary.json with a `refine` block): its loops in the report.
TEST(RunReport, RefineFolderShowsItsLoops) {
  TempDir dir;
  std::string summary = kSummary;
  summary.insert(1, R"js("refine": {"loops": {"candidates": 1328, "verified": 98, "accepted": 2,
      "fused_observations": 162}, "pose_graph": "se3", "ba": {"backend": "ceres",
      "mean_error_before_px": 0.649, "mean_error_after_px": 0.644},
      "ground_truth": {"accepted_correct": 2, "revisit_keyframes": 1, "found_keyframes": 1}},)js");
  WriteText(dir / "run" / "summary.json", summary);
  WriteText(dir / "run" / "loops.csv", "query_kf,match_kf\n");
  const RunReportResult r = WriteRunReport(dir / "run");
  const std::string md = ReadText(r.markdown);
  EXPECT_NE(md.find("Loop closure and global BA"), std::string::npos) << md;
  EXPECT_NE(md.find("| loop candidates | 1328 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| loops correct (ground truth) | 2 of 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("loops.csv"), std::string::npos);
}

TEST(RunReport, BadInputs) {
  TempDir dir;
  EXPECT_THROW(WriteRunReport(dir / "none"), InputError);
  WriteText(dir / "run" / "manifest.json", "{\"stages\": [");
  try {
    WriteRunReport(dir / "run");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "run" / "manifest.json").string());
  }
}

}  // namespace
}  // namespace inspectmap
