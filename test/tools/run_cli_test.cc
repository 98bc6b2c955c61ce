// `inspectmap run` end to end on a tiny real pipeline: simulate 1 s at 64x48, evaluate
// the ground truth against itself, report; a second run skips every stage; a changed
// variable re-runs; bad pipeline files, a failing stage and another pipeline's run
// folder give one clear line and the right exit code.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_runner.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::ReadText;
using test::RunCli;
using test::TempDir;
using test::WriteText;

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// A fast scenario: 64x48 stereo camera at 5 Hz for 1 s in the vicon room, EuRoC layout.
void WriteScenario(const fs::path& file) {
  WriteText(file, "world: " + std::string(INSPECTMAP_SOURCE_DIR) +
                      "/configs/sim/worlds/vicon_room.yaml\n"
                      "format: euroc\n"
                      "duration_s: 1\n"
                      "trajectory:\n"
                      "  waypoints: [-2, -2, 1.2, 45, 0, -2.5, 1.5, 60, 2, -1.5, 1.8, 120, 2.2, 1, 1.5, 180]\n"
                      "camera:\n"
                      "  width: 64\n"
                      "  height: 48\n"
                      "  intrinsics: [40, 40, 31.5, 23.5]\n"
                      "  rate_hz: 5\n"
                      "render:\n"
                      "  supersampling: 1\n");
}

constexpr const char* kPipeline = R"(name: tiny
variables:
  seed: 3
stages:
  - name: simulate
    command: simulate
    args:
      scenario: "${pipeline_dir}/scenario.yaml"
      seed: "${seed}"
    inputs: ["${pipeline_dir}/scenario.yaml"]
  - name: eval
    command: eval
    args:
      ref: "${stage:simulate}/mav0/state_groundtruth_estimate0/data.csv"
      est: "${stage:simulate}/mav0/state_groundtruth_estimate0/data.csv"
      align: none
      no-plots: true
  - name: report
    command: report
    args:
      run: "${run}"
    inputs: ["stage:simulate", "stage:eval"]
)";

TEST(RunCli, TinyPipelineEndToEndThenEverythingSkipped) {
  TempDir dir;
  WriteScenario(dir / "scenario.yaml");
  WriteText(dir / "tiny.yaml", kPipeline);
  const fs::path run = dir / "run";
  const std::string cmd = "run " + (dir / "tiny.yaml").string() + " --out " + run.string();

  CliResult r = RunCli(cmd);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[1/3] simulate: simulate --scenario " + (dir / "scenario.yaml").string() +
                       " --seed 3 --out " + (run / "simulate").string()),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("simulated 1.00 s (euroc): 6 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[2/3] eval: eval --ref"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[3/3] report: report --run " + run.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 ran, 0 skipped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("report: " + (run / "report" / "index.html").string()), std::string::npos);
  EXPECT_TRUE(fs::exists(run / "simulate" / "mav0" / "cam0" / "data.csv"));
  EXPECT_TRUE(fs::exists(run / "eval" / "metrics.json"));
  EXPECT_TRUE(fs::exists(run / ".pipeline" / "state.json"));
  const std::string manifest = ReadText(run / "manifest.json");
  EXPECT_NE(manifest.find("\"status\": \"ok\""), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"simulate\": 3"), std::string::npos) << manifest;  // the seed
  // The ground truth against itself: ATE exactly 0, in the report with the stage table.
  const std::string html = ReadText(run / "report" / "index.html");
  EXPECT_NE(html.find("<td>ATE translation RMSE [m]</td><td>0.0000</td>"), std::string::npos);
  EXPECT_NE(html.find("Tracking: not produced"), std::string::npos);
  EXPECT_NE(html.find("<td>simulate</td><td>simulate</td><td>ran</td>"), std::string::npos);
  const std::string md = ReadText(run / "report" / "report.md");
  EXPECT_NE(md.find("| ATE translation RMSE [m] | 0.0000 |"), std::string::npos) << md;
  EXPECT_NE(ReadText(run / "pipeline.log").find("[2/3] eval: eval --ref"), std::string::npos);

  // Second run: nothing changed, nothing runs.
  r = RunCli(cmd);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(Count(r.out, "skipped (unchanged)"), 3u) << r.out;
  EXPECT_NE(r.out.find("0 ran, 3 skipped"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("simulated"), std::string::npos) << r.out;

  // Another seed: every stage depends on the simulation.
  r = RunCli(cmd + " --set seed=4");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("3 ran, 0 skipped"), std::string::npos) << r.out;
  EXPECT_NE(ReadText(run / "manifest.json").find("\"simulate\": 4"), std::string::npos);

  // --only report: just that stage.
  r = RunCli(cmd + " --set seed=4 --only report");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 ran, 0 skipped"), std::string::npos) << r.out;
}

TEST(RunCli, BadPipelineFileIsOneLineBeforeAnyWork) {
  TempDir dir;
  WriteText(dir / "bad.yaml", "name: bad\nstages:\n  - name: a\n    command: simulate\n"
                              "  - name: b\n    command: trak\n");
  const fs::path run = dir / "run";
  CliResult r = RunCli("run " + (dir / "bad.yaml").string() + " --out " + run.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(r.out, "error: " + (dir / "bad.yaml").string() +
                       ":6: stage 'b': unknown command 'trak' (known: simulate, track, refine, localise, export, "
                       "eval, report, baseline)\n");
  EXPECT_FALSE(fs::exists(run));
  // An option the stage's command does not have (read from its --help).
  WriteText(dir / "opt.yaml", "name: opt\nstages:\n  - name: a\n    command: eval\n"
                              "    args:\n      ref: x\n      aling: se3\n");
  r = RunCli("run " + (dir / "opt.yaml").string() + " --out " + run.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("opt.yaml:7: stage 'a': eval has no option --aling (its options: ref, est,"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  // A missing input, an unknown --set variable, a missing file.
  WriteText(dir / "in.yaml", "name: in\nstages:\n  - name: a\n    command: report\n"
                             "    inputs: [\"/nonexistent/file.txt\"]\n");
  r = RunCli("run " + (dir / "in.yaml").string() + " --out " + run.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("in.yaml:5: input of stage 'a' does not exist: /nonexistent/file.txt"),
            std::string::npos)
      << r.out;
  r = RunCli("run " + (dir / "bad.yaml").string() + " --set x=1");
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunCli("run " + (dir / "none.yaml").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("none.yaml: pipeline file does not exist"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(run));
}

TEST(RunCli, FailingStageStopsWithItsErrorAndKeepsEarlierResults) {
  TempDir dir;
  WriteScenario(dir / "scenario.yaml");
  std::string yaml = kPipeline;
  const std::string est = "est: \"${stage:simulate}/mav0/state_groundtruth_estimate0/data.csv\"";
  yaml.replace(yaml.find(est), est.size(), "est: \"${stage:simulate}/missing.txt\"");
  WriteText(dir / "tiny.yaml", yaml);
  const fs::path run = dir / "run";
  CliResult r = RunCli("run " + (dir / "tiny.yaml").string() + " --out " + run.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("error: stage 'eval' (eval) failed: " + (run / "simulate").string() +
                       "/missing.txt"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(run / "simulate" / "mav0"));
  EXPECT_FALSE(fs::exists(run / "report"));
  EXPECT_NE(ReadText(run / "manifest.json").find("\"status\": \"failed\""), std::string::npos);
  // Another pipeline into the same folder: refused before any work.
  WriteText(dir / "other.yaml", "name: other\nstages:\n  - {name: r, command: report, args: {run: x}}\n");
  r = RunCli("run " + (dir / "other.yaml").string() + " --out " + run.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("holds the results of pipeline 'tiny', not 'other'; pass --force"),
            std::string::npos)
      << r.out;
}

TEST(ReportCli, TrackRunFolderWithoutManifest) {
  TempDir dir;
  WriteText(dir / "run" / "summary.json", "{\"tracked\": 12, \"map_points\": 345, \"lost_spans\": []}");
  CliResult r = RunCli("report --run " + (dir / "run").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("wrote " + (dir / "run" / "report" / "index.html").string()), std::string::npos);
  EXPECT_NE(r.out.find("not produced: manifest.json"), std::string::npos) << r.out;
  EXPECT_NE(ReadText(dir / "run" / "report" / "index.html").find("<td>map points</td><td>345</td>"),
            std::string::npos);
  r = RunCli("report --run " + (dir / "none").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("none: run folder does not exist"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace inspectmap
