// Bad JSON inputs of the command line, end to end (the real `inspectmap` binary), one
// named test per case: the garbled summary.json / timing.json / metrics.json /
// manifest.json of a run folder given to `inspectmap report --run RUN`, and a garbled
// metrics.json given to `inspectmap eval --align fixed --alignment-from FILE`. The valid
// set-up runs (exit 0); after the one change the command must exit 2 with one line of
// output, "error: FILE: ..." naming the file and saying what is wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "cli_runner.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::Lines;
using test::ReadText;
using test::RunCli;
using test::WriteText;

const char* kGroundTruth =
    "# timestamp tx ty tz qx qy qz qw\n"
    "1.0 0 0 0 0 0 0 1\n"
    "1.1 1 0 0 0 0 0 1\n"
    "1.2 2 1 0 0 0 0 1\n"
    "1.3 3 1 1 0 0 0 1\n"
    "1.4 3 2 1 0 0 0.0998334 0.9950042\n";

// A path quoted for the shell.
std::string Q(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += "'";
  return s;
}

// ---- The set-ups ------------------------------------------------------------------

// A track run folder without a manifest (summary.json + timing.json, as `track` writes).
std::string TrackRun(const fs::path& dir) {
  WriteText(dir / "run" / "summary.json",
            "{\n  \"tracked\": 12,\n  \"map_points\": 345,\n  \"lost_spans\": []\n}\n");
  WriteText(dir / "run" / "timing.json", "{\n  \"wall_s\": 1.5,\n  \"peak_rss_mb\": 40\n}\n");
  return "report --run " + Q(dir / "run");
}

// gt.txt and DIR/eval/metrics.json written by a real `inspectmap eval --out` (se3).
void EvalOut(const fs::path& dir, const fs::path& out) {
  WriteText(dir / "gt.txt", kGroundTruth);
  const CliResult r = RunCli("eval --ref " + Q(dir / "gt.txt") + " --est " + Q(dir / "gt.txt") +
                             " --align se3 --out " + Q(out));
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::is_regular_file(out / "metrics.json")) << r.out;
}

// A pipeline-like run folder: an eval stage with a real metrics.json, and a manifest.
std::string EvalRun(const fs::path& dir) {
  EvalOut(dir, dir / "run" / "eval");
  WriteText(dir / "run" / "manifest.json",
            "{\"pipeline\": {\"name\": \"tiny\", \"file\": \"tiny.yaml\", \"sha256\": \"00\"},\n"
            " \"status\": \"ok\",\n"
            " \"stages\": [{\"name\": \"eval\", \"command\": \"eval\", \"status\": \"ran\"}]}\n");
  return "report --run " + Q(dir / "run");
}

// `eval --align fixed --alignment-from DIR/eval/metrics.json`.
std::string FixedAlignment(const fs::path& dir) {
  EvalOut(dir, dir / "eval");
  return "eval --ref " + Q(dir / "gt.txt") + " --est " + Q(dir / "gt.txt") +
         " --align fixed --alignment-from " + Q(dir / "eval" / "metrics.json");
}

// `eval --ref DIR/gt.txt --est DIR/gt.txt`.
std::string SelfEval(const fs::path& dir) {
  WriteText(dir / "gt.txt", kGroundTruth);
  return "eval --ref " + Q(dir / "gt.txt") + " --est " + Q(dir / "gt.txt") + " --align se3";
}

// ---- The changes --------------------------------------------------------------------

using Change = std::function<void(const fs::path& file)>;

// Keeps the first half of the file (cut inside the JSON).
Change CutInHalf() {
  return [](const fs::path& f) {
    const std::string s = ReadText(f);
    WriteText(f, s.substr(0, s.size() / 2));
  };
}
Change Replace(std::string text) {
  return [text](const fs::path& f) { WriteText(f, text); };
}
// Replaces the first `from` in the file by `to` (fails the test when absent).
Change Substitute(std::string from, std::string to) {
  return [from, to](const fs::path& f) {
    std::string s = ReadText(f);
    const size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << f << " lacks " << from << ":\n" << s;
    WriteText(f, s.replace(at, from.size(), to));
  };
}

struct Case {
  Case(std::string name, std::function<std::string(const fs::path&)> setup, std::string file,
       Change change, std::string phrase)
      : name(std::move(name)),
        setup(std::move(setup)),
        file(std::move(file)),
        change(std::move(change)),
        phrase(std::move(phrase)) {}
  std::string name;
  std::function<std::string(const fs::path& dir)> setup;  // writes files, returns the command
  std::string file;  // the file changed, relative to the TempDir; the error must name it
  Change change;
  std::string phrase;     // what the error line must say
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> Cases() {
  std::vector<Case> c;
  // -- report --run RUN --
  c.emplace_back("ReportSummaryJsonCutInHalf", TrackRun, "run/summary.json", CutInHalf(),
                 "not valid JSON");
  c.emplace_back("ReportSummaryJsonNotJson", TrackRun, "run/summary.json",
                 Replace("tracked = 12\nmap_points = 345\n"), "not valid JSON");
  c.emplace_back("ReportSummaryJsonEmpty", TrackRun, "run/summary.json", Replace(""),
                 "not valid JSON");
  c.emplace_back("ReportSummaryJsonTrailingComma", TrackRun, "run/summary.json",
                 Substitute("\"lost_spans\": []", "\"lost_spans\": [],"), "not valid JSON");
  c.emplace_back("ReportTimingJsonCutInHalf", TrackRun, "run/timing.json", CutInHalf(),
                 "not valid JSON");
  c.emplace_back("ReportMetricsJsonCutInHalf", EvalRun, "run/eval/metrics.json", CutInHalf(),
                 "cannot parse JSON");
  c.emplace_back("ReportMetricsJsonEmpty", EvalRun, "run/eval/metrics.json", Replace(""),
                 "cannot parse JSON");
  c.emplace_back("ReportManifestJsonCutInHalf", EvalRun, "run/manifest.json", CutInHalf(),
                 "cannot parse JSON");
  // -- eval --align fixed --alignment-from metrics.json --
  c.emplace_back("AlignmentFromMetricsJsonCutInHalf", FixedAlignment, "eval/metrics.json",
                 CutInHalf(), "not valid JSON");
  c.emplace_back("AlignmentFromMetricsJsonEmpty", FixedAlignment, "eval/metrics.json", Replace(""),
                 "not valid JSON");
  c.emplace_back("AlignmentFromMetricsJsonNotJson", FixedAlignment, "eval/metrics.json",
                 Replace("alignment: se3\n"), "not valid JSON");
  c.emplace_back(
      "AlignmentFromMetricsJsonTextTranslation", FixedAlignment, "eval/metrics.json",
      Substitute("\"ref_from_est_translation\": [", "\"ref_from_est_translation\": [\"x\", "),
      "alignment: ");
  c.emplace_back("AlignmentFromMetricsJsonWithoutAlignment", FixedAlignment, "eval/metrics.json",
                 Substitute("\"ref_from_est_translation\"", "\"translation\""),
                 "no alignment.ref_from_est_*");
  c.emplace_back(
      "AlignmentFromMetricsJsonShortQuaternion", FixedAlignment, "eval/metrics.json",
      Substitute("\"ref_from_est_quaternion_xyzw\": [", "\"ref_from_est_quaternion_xyzw\": [1, "),
      "alignment: expected 3 + 4 numbers and a scale");
  // -- eval --ref of an empty file --
  c.emplace_back("EvalRefEmptyFile", SelfEval, "gt.txt", Replace(""), "no poses");
  return c;
}

class CliJsonBadInput : public ::testing::TestWithParam<Case> {};

TEST_P(CliJsonBadInput, ExitsTwoWithOneLineNamingTheFile) {
  const Case& c = GetParam();
  test::TempDir dir;
  const std::string command = c.setup(dir.path());
  if (HasFatalFailure()) return;
  const fs::path file = dir / c.file;
  ASSERT_TRUE(fs::is_regular_file(file)) << file;
  // The valid set-up runs: the error below comes from the one change.
  CliResult r = RunCli(command);
  ASSERT_EQ(r.code, 0) << command << "\n" << r.out;
  fs::remove_all(dir / "run" / "report");
  c.change(file);
  if (HasFatalFailure()) return;
  r = RunCli(command);
  RecordProperty("error", ::inspectmap::test::WithoutFolder(r.out.substr(0, r.out.find('\n')), dir.path()) +
                              " (exit " + std::to_string(r.code) + ")");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(Lines(r.out), 1u) << r.out;
  const std::string prefix = "error: " + file.string() + ": ";
  EXPECT_EQ(r.out.rfind(prefix, 0), 0u) << r.out << " does not start with " << prefix;
  EXPECT_NE(r.out.find(c.phrase), std::string::npos) << r.out << " lacks: " << c.phrase;
  // Nothing half-written: a report that failed leaves no index.html.
  EXPECT_FALSE(fs::exists(dir / "run" / "report" / "index.html"));
}

INSTANTIATE_TEST_SUITE_P(JsonInputs, CliJsonBadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace inspectmap
