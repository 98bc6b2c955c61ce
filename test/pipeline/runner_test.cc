// The pipeline runner with a fake command runner (fake_runner.h, no real subcommands):
// skip when unchanged, re-run of a changed stage and its dependants only, resume after
// an interrupted or failed run with the earlier outputs kept, --from/--only, --force,
// the other-pipeline guard, and the records (state.json, manifest.json, pipeline.log).
#include "pipeline/runner.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fake_runner.h"
#include "util/sha256.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::FakeRunner;
using test::TempDir;
using test::WriteText;
using Calls = std::vector<std::string>;

// a <- b <- c, and d <- a: changing b re-runs b and c, not a or d.
constexpr const char* kChain = R"(name: chain
variables:
  a_seed: 4
  b_param: x
  d_param: 5
stages:
  - name: a
    command: simulate
    args:
      scenario: ${pipeline_dir}/input.txt
      seed: ${a_seed}
    inputs: ["${pipeline_dir}/input.txt", "${pipeline_dir}/data"]
  - name: b
    command: track
    args:
      dataset: ${stage:a}
      set: p=${b_param}
  - name: c
    command: eval
    args:
      ref: ${stage:a}/gt.csv
      est: ${stage:b}/trajectory.txt
  - name: d
    command: export
    args:
      run: ${stage:a}
      set: d=${d_param}
)";

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

class Runner : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = dir_ / "chain.yaml";
    WriteText(file_, kChain);
    WriteText(dir_ / "input.txt", "scenario v1\n");
    WriteText(dir_ / "data" / "rgb" / "1.png", "png");
    WriteText(dir_ / "data" / "rgb.txt", "1 rgb/1.png\n");
    run_ = dir_ / "run";
  }

  // Runs the pipeline file with a fresh fake runner; returns the stages it ran.
  Calls Run(PipelineRunOptions options = {}, const std::vector<std::string>& sets = {},
            const fs::path& file = {}) {
    FakeRunner fake = fake_;
    std::ostringstream out;
    options.out = &out;
    PipelineSettings s;
    s.run_dir = run_;
    s.overrides = sets;
    const ResolvedPipeline p = ResolvePipeline(LoadPipeline(file.empty() ? file_ : file), s);
    result_ = RunPipeline(p, options, fake.Fn());
    output_ = out.str();
    return fake.calls;
  }

  std::string Status(size_t i) const { return result_.stages.at(i).status; }
  json State() const { return ReadJson(PipelineStatePath(run_)); }

  TempDir dir_;
  fs::path file_, run_;
  FakeRunner fake_;  // template: fail_at / throw_at set by the tests
  PipelineRunResult result_;
  std::string output_;
};

TEST_F(Runner, FirstRunRunsEveryStageSecondSkipsAll) {
  EXPECT_EQ(Run(), (Calls{"a", "b", "c", "d"}));
  EXPECT_EQ(result_.exit_code, 0);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(Status(i), "ran");
  // The stage lines and the argument vector given to the command.
  EXPECT_NE(output_.find("[1/4] a: simulate --scenario " + (dir_ / "input.txt").string() +
                         " --seed 4 --out " + (run_ / "a").string()),
            std::string::npos)
      << output_;
  EXPECT_NE(output_.find("[2/4] b: track --dataset " + (run_ / "a").string() +
                         " --set p=x --out " + (run_ / "b").string()),
            std::string::npos)
      << output_;
  EXPECT_EQ(ReadText(run_ / "b" / "argv.txt"),
            "track\n--dataset\n" + (run_ / "a").string() + "\n--set\np=x\n--out\n" +
                (run_ / "b").string() + "\n");
  // State: every stage ok with its hash; the hashes differ.
  const json state = State();
  EXPECT_EQ(state["pipeline"], "chain");
  std::set<std::string> hashes;
  for (const char* s : {"a", "b", "c", "d"}) {
    EXPECT_EQ(state["stages"][s]["status"], "ok") << s;
    hashes.insert(state["stages"][s]["hash"].get<std::string>());
    EXPECT_EQ(state["stages"][s]["hash"].get<std::string>().size(), 64u);
  }
  EXPECT_EQ(hashes.size(), 4u);
  // The manifest.
  const json m = ReadJson(run_ / "manifest.json");
  EXPECT_EQ(m["pipeline"]["name"], "chain");
  EXPECT_EQ(m["pipeline"]["sha256"], Sha256Hex(kChain));
  EXPECT_EQ(m["status"], "ok");
  EXPECT_EQ(m["seeds"]["a"], 4);
  EXPECT_EQ(m["inspectmap_version"], InspectmapVersion());
  EXPECT_FALSE(m["compiler"].get<std::string>().empty());
  EXPECT_FALSE(m["started"].get<std::string>().empty());
  EXPECT_FALSE(m["ended"].get<std::string>().empty());
  ASSERT_EQ(m["stages"].size(), 4u);
  EXPECT_EQ(m["stages"][1]["config_hash"], state["stages"]["b"]["hash"]);
  EXPECT_EQ(m["stages"][1]["inputs"][0]["stage"], "a");
  EXPECT_EQ(m["stages"][1]["inputs"][0]["config_hash"], state["stages"]["a"]["hash"]);
  ASSERT_EQ(m["inputs"].size(), 2u);  // input.txt and data/
  EXPECT_EQ(m["inputs"][0]["kind"], "folder");
  EXPECT_EQ(m["inputs"][0]["files"], 2);
  EXPECT_EQ(m["inputs"][1]["kind"], "file");
  EXPECT_EQ(m["inputs"][1]["bytes"], 12);
  EXPECT_EQ(m["variables"]["b_param"], "x");
  // The timing table.
  EXPECT_NE(output_.find("stage  command   status    seconds"), std::string::npos) << output_;
  EXPECT_NE(output_.find("4 ran, 0 skipped"), std::string::npos) << output_;

  EXPECT_EQ(Run(), Calls{});
  EXPECT_EQ(result_.exit_code, 0);
  EXPECT_EQ(Count(output_, "skipped (unchanged)"), 4u) << output_;
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(Status(i), "skipped");
  EXPECT_NE(output_.find("0 ran, 4 skipped"), std::string::npos) << output_;
  // pipeline.log has both runs' lines.
  const std::string log = ReadText(run_ / "pipeline.log");
  EXPECT_EQ(Count(log, "== "), 2u);
  EXPECT_EQ(Count(log, "skipped (unchanged)"), 4u);
  EXPECT_EQ(Count(log, "[3/4] c: eval --ref"), 1u);
}

TEST_F(Runner, ChangedArgumentRerunsTheStageAndItsDependantsOnly) {
  Run();
  EXPECT_EQ(Run({}, {"b_param=y"}), (Calls{"b", "c"}));
  EXPECT_EQ(Status(0), "skipped");
  EXPECT_EQ(Status(3), "skipped");
  EXPECT_NE(ReadText(run_ / "b" / "argv.txt").find("p=y"), std::string::npos);
  EXPECT_EQ(Run({}, {"b_param=y"}), Calls{});  // the same override again: unchanged
  EXPECT_EQ(Run(), (Calls{"b", "c"}));         // back to the file's value
  // A change of d's argument touches d alone; of a's, everything.
  EXPECT_EQ(Run({}, {"d_param=6"}), (Calls{"d"}));
  EXPECT_EQ(Run({}, {"d_param=6", "a_seed=5"}), (Calls{"a", "b", "c", "d"}));
}

TEST_F(Runner, EditedPipelineFileRerunsTheEditedStage) {
  Run();
  std::string edited = kChain;
  edited.replace(edited.find("d=${d_param}"), 12, "d=${d_param}-x");
  WriteText(file_, edited);
  EXPECT_EQ(Run(), (Calls{"d"}));
}

TEST_F(Runner, ChangedExternalInputRerunsEverythingUsingIt) {
  Run();
  WriteText(dir_ / "input.txt", "scenario v2, longer\n");  // another size
  EXPECT_EQ(Run(), (Calls{"a", "b", "c", "d"}));
  EXPECT_EQ(Run(), Calls{});
  // A new file inside an input folder changes its listing.
  WriteText(dir_ / "data" / "rgb" / "2.png", "png");
  EXPECT_EQ(Run(), (Calls{"a", "b", "c", "d"}));
}

TEST_F(Runner, MissingOutputFolderRerunsThatStage) {
  Run();
  fs::remove_all(run_ / "b");
  // b's config hash is unchanged, so c (which hashes b's config) stays skipped.
  EXPECT_EQ(Run(), (Calls{"b"}));
  EXPECT_TRUE(fs::exists(run_ / "b" / "argv.txt"));
}

TEST_F(Runner, FailureStopsKeepsEarlierOutputsAndResumes) {
  fake_.fail_at = "b";
  EXPECT_EQ(Run(), (Calls{"a", "b"}));
  EXPECT_EQ(result_.exit_code, 1);
  EXPECT_EQ(Status(0), "ran");
  EXPECT_EQ(Status(1), "failed");
  EXPECT_EQ(Status(2), "not run");
  EXPECT_EQ(Status(3), "not run");
  EXPECT_EQ(result_.error, "stage 'b' (track) failed: exited with code 1");
  EXPECT_NE(output_.find("error: stage 'b' (track) failed: exited with code 1"), std::string::npos);
  EXPECT_NE(output_.find("pipeline stopped"), std::string::npos) << output_;
  EXPECT_TRUE(fs::exists(run_ / "a" / "argv.txt"));  // earlier results intact
  EXPECT_FALSE(fs::exists(run_ / "c"));
  const json state = State();
  EXPECT_EQ(state["stages"]["a"]["status"], "ok");
  EXPECT_EQ(state["stages"]["b"]["status"], "failed");
  EXPECT_EQ(state["stages"]["b"]["error"], "exited with code 1");
  EXPECT_FALSE(state["stages"].contains("c"));
  const json m = ReadJson(run_ / "manifest.json");
  EXPECT_EQ(m["status"], "failed");
  EXPECT_EQ(m["stages"][1]["status"], "failed");
  EXPECT_EQ(m["stages"][1]["error"], "exited with code 1");
  // Still failing: a is not run again, b is.
  EXPECT_EQ(Run(), (Calls{"b"}));
  EXPECT_EQ(result_.exit_code, 1);
  // Fixed: the run resumes at b; b's partial output was replaced.
  fake_.fail_at.clear();
  EXPECT_EQ(Run(), (Calls{"b", "c", "d"}));
  EXPECT_EQ(result_.exit_code, 0);
  EXPECT_FALSE(fs::exists(run_ / "b" / "partial.txt"));
  EXPECT_EQ(Run(), Calls{});
}

TEST_F(Runner, ThrowingStageIsAFailureWithItsMessage) {
  fake_.throw_at = "c";
  EXPECT_EQ(Run(), (Calls{"a", "b", "c"}));
  EXPECT_EQ(result_.exit_code, 1);
  EXPECT_EQ(result_.error, "stage 'c' (eval) failed: boom in c");
  EXPECT_EQ(State()["stages"]["c"]["status"], "failed");
  fake_.throw_at.clear();
  EXPECT_EQ(Run(), (Calls{"c", "d"}));
}

TEST_F(Runner, StageThatWritesNothingFails) {
  fake_.silent_at = "d";
  EXPECT_EQ(Run(), (Calls{"a", "b", "c", "d"}));
  EXPECT_EQ(result_.exit_code, 1);
  EXPECT_NE(result_.error.find("finished but wrote nothing to " + (run_ / "d").string()),
            std::string::npos)
      << result_.error;
}

TEST_F(Runner, InterruptedRunResumesAtTheFirstStageNotRecordedOk) {
  Run();
  // A run killed inside c: the runner had recorded c as "running" (and c may have left
  // files in its folder, as eval writes file by file).
  json state = State();
  state["stages"]["c"]["status"] = "running";
  std::ofstream(PipelineStatePath(run_)) << state.dump();
  WriteText(run_ / "c" / "half.txt", "x");
  WriteText(run_ / "c.tmp-12345" / "x.txt", "x");  // a subcommand's temporary folder
  WriteText(run_ / "cc.tmp-1" / "x.txt", "x");     // not c's
  EXPECT_EQ(Run(), (Calls{"c"}));  // d is recorded ok and unchanged
  EXPECT_FALSE(fs::exists(run_ / "c" / "half.txt"));
  EXPECT_FALSE(fs::exists(run_ / "c.tmp-12345"));
  EXPECT_TRUE(fs::exists(run_ / "cc.tmp-1"));
  // Killed before c wrote anything and before its state: c and d not in the state.
  state = State();
  state["stages"].erase("c");
  state["stages"].erase("d");
  std::ofstream(PipelineStatePath(run_)) << state.dump();
  fs::remove_all(run_ / "c");
  EXPECT_EQ(Run(), (Calls{"c", "d"}));
}

TEST_F(Runner, FromRunsThatStageAndLaterOnes) {
  Run();
  PipelineRunOptions o;
  o.from = "c";
  EXPECT_EQ(Run(o), (Calls{"c", "d"}));
  EXPECT_EQ(Status(0), "not run");
  EXPECT_NE(output_.find("[1/4] a: not run (--from c)"), std::string::npos) << output_;
  EXPECT_EQ(Run(), Calls{});  // nothing changed, so nothing is due
  // --from a stage whose needed earlier stage never succeeded: an error before any work.
  fs::remove_all(run_);
  try {
    Run(o);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("stage 'c' needs stage 'a', which is not selected and has no "
                               "successful run in " +
                               run_.string()),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(run_));
}

TEST_F(Runner, OnlyRunsOneStage) {
  Run();
  PipelineRunOptions o;
  o.only = "b";
  EXPECT_EQ(Run(o), (Calls{"b"}));
  EXPECT_EQ(Status(1), "ran");
  EXPECT_EQ(Status(2), "not run");
  EXPECT_NE(output_.find("[3/4] c: not run (--only b)"), std::string::npos) << output_;
  // --only with a changed argument: b runs with it; the next full run re-runs c, whose
  // input b now has another config hash.
  EXPECT_EQ(Run(o, {"b_param=z"}), (Calls{"b"}));
  EXPECT_EQ(Run({}, {"b_param=z"}), (Calls{"c"}));
  o.only = "nope";
  EXPECT_THROW(Run(o), UsageError);
  o.from = "c";
  o.only = "b";
  EXPECT_THROW(Run(o), UsageError);
}

TEST_F(Runner, ForceRerunsEverything) {
  Run();
  PipelineRunOptions o;
  o.force = true;
  EXPECT_EQ(Run(o), (Calls{"a", "b", "c", "d"}));
  EXPECT_EQ(Run(), Calls{});
  // With --only: that stage, even if unchanged, using the earlier stages' records.
  o.only = "c";
  EXPECT_EQ(Run(o), (Calls{"c"}));
}

TEST_F(Runner, AnotherPipelinesRunFolderNeedsForce) {
  Run();
  const fs::path other = dir_ / "other.yaml";
  WriteText(other, "name: other\nstages:\n  - {name: x, command: report}\n");
  try {
    Run({}, {}, other);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (run_ / "manifest.json").string());
    EXPECT_NE(e.message().find("holds the results of pipeline 'chain', not 'other'; pass --force"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ReadJson(run_ / "manifest.json")["pipeline"]["name"], "chain");  // untouched
  PipelineRunOptions o;
  o.force = true;
  EXPECT_EQ(Run(o, {}, other), (Calls{"x"}));
  EXPECT_EQ(ReadJson(run_ / "manifest.json")["pipeline"]["name"], "other");
  EXPECT_EQ(State()["stages"].size(), 1u);
  // Back to chain: it is "other"'s folder now.
  EXPECT_THROW(Run(), InputError);
}

TEST_F(Runner, NonPipelineFolderNeedsForceEmptyOneDoesNot) {
  WriteText(run_ / "notes.txt", "mine\n");
  try {
    Run();
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("holds no pipeline run"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(run_ / "a"));
  PipelineRunOptions o;
  o.force = true;
  EXPECT_EQ(Run(o), (Calls{"a", "b", "c", "d"}));
  EXPECT_TRUE(fs::exists(run_ / "notes.txt"));  // --force never deletes what is not a stage's
  fs::remove_all(run_);
  fs::create_directories(run_);
  EXPECT_EQ(Run(), (Calls{"a", "b", "c", "d"}));
}

TEST_F(Runner, CorruptStateIsAnErrorNamingTheFile) {
  Run();
  WriteText(PipelineStatePath(run_), "{not json");
  try {
    Run();
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), PipelineStatePath(run_).string());
  }
  PipelineRunOptions o;
  o.force = true;
  EXPECT_EQ(Run(o).size(), 4u);
}

TEST(FingerprintInput, FileAndFolder) {
  TempDir dir;
  WriteText(dir / "f.txt", "12345");
  const InputFingerprint f = FingerprintInput(dir / "f.txt");
  EXPECT_EQ(f.files, 1u);
  EXPECT_EQ(f.bytes, 5u);
  EXPECT_EQ(f.sha256, FingerprintInput(dir / "f.txt").sha256);
  WriteText(dir / "f.txt", "123456");
  EXPECT_NE(f.sha256, FingerprintInput(dir / "f.txt").sha256);
  WriteText(dir / "d" / "a.txt", "a");
  WriteText(dir / "d" / "sub" / "b.txt", "bb");
  const InputFingerprint d = FingerprintInput(dir / "d");
  EXPECT_EQ(d.files, 2u);
  EXPECT_EQ(d.bytes, 3u);
  fs::rename(dir / "d" / "sub" / "b.txt", dir / "d" / "sub" / "c.txt");
  EXPECT_NE(d.sha256, FingerprintInput(dir / "d").sha256);
}

}  // namespace
}  // namespace inspectmap
