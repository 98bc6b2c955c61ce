// Pipeline files: parsing, argument rendering, variables and --set, and every check
// that must fail before any stage runs, with the file and line it names. Also the
// SHA-256 behind the config hashes, against the FIPS 180-4 examples.
#include "pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "util/sha256.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::TempDir;
using test::WriteText;

// Loads `yaml` as FILE (not from disk) and resolves it with `settings`.
ResolvedPipeline Resolve(const std::string& yaml, PipelineSettings settings = {},
                         const fs::path& file = "pipelines/p.yaml") {
  if (settings.run_dir.empty()) settings.run_dir = "RUN";
  if (settings.source_dir.empty()) settings.source_dir = "/src";
  return ResolvePipeline(ParsePipeline(yaml, file), settings);
}

TEST(PipelineFile, ParsesStagesAndRendersArguments) {
  const std::string yaml = R"(name: demo
variables:
  n: 3
stages:
  - name: sim
    command: simulate
    args:
      scenario: a.yaml
      duration: 2.5
      seed: ${n}
      noise-free: true
      force: false
  - name: base
    command: baseline
    positional: [opencv-rgbd]
    args:
      dataset: ${stage:sim}
      set: [a=1, "b=${n}"]
      label: "true"
)";
  const Pipeline p = ParsePipeline(yaml, "pipelines/p.yaml");
  EXPECT_EQ(p.name, "demo");
  ASSERT_EQ(p.stages.size(), 2u);
  EXPECT_EQ(p.stages[0].line, 5);
  EXPECT_EQ(p.stages[1].line, 13);
  EXPECT_EQ(p.file_sha256, Sha256Hex(yaml));
  const ResolvedPipeline r = Resolve(yaml);
  EXPECT_EQ(r.run_dir, fs::path("RUN"));
  EXPECT_EQ(r.stages[0].argv,
            (std::vector<std::string>{"simulate", "--scenario", "a.yaml", "--duration", "2.5",
                                      "--seed", "3", "--noise-free", "--out", "RUN/sim"}));
  EXPECT_EQ(r.stages[0].seed, "3");
  EXPECT_TRUE(r.stages[0].inputs.empty());
  // Positional first; a list repeats the option; a quoted "true" is a value, not a flag.
  EXPECT_EQ(r.stages[1].argv,
            (std::vector<std::string>{"baseline", "opencv-rgbd", "--dataset", "RUN/sim", "--set",
                                      "a=1", "--set", "b=3", "--label", "true", "--out",
                                      "RUN/base"}));
  ASSERT_EQ(r.stages[1].inputs.size(), 1u);
  EXPECT_EQ(r.stages[1].inputs[0].stage, "sim");
  EXPECT_EQ(r.stages[1].out_dir, fs::path("RUN/base"));
}

TEST(PipelineFile, DefaultRunFolderIsRunsSlashName) {
  PipelineSettings s;
  s.source_dir = "/src";
  const ResolvedPipeline r = ResolvePipeline(
      ParsePipeline("name: demo\nstages:\n  - {name: a, command: report, args: {run: '${run}'}}\n",
                    "p.yaml"),
      s);
  EXPECT_EQ(r.run_dir, fs::path("runs/demo"));
  EXPECT_EQ(r.stages[0].argv[2], "runs/demo");
  // A trailing slash on --out is dropped.
  s.run_dir = "out/x/";
  EXPECT_EQ(ResolvePipeline(ParsePipeline("name: demo\nstages:\n  - {name: a, command: report}\n",
                                          "p.yaml"),
                            s)
                .run_dir,
            fs::path("out/x"));
}

TEST(PipelineFile, VariablesBuiltinsAndOverrides) {
  const std::string yaml = R"(name: v
variables:
  base: ${source_dir}/configs
  scenario: ${base}/sim.yaml
  literal: cost $${not_a_variable}
  count: 1
stages:
  - name: a
    command: eval
    args:
      ref: ${scenario}
      est: ${dataset}/traj.txt
      note: ${literal}
      dir: ${pipeline_dir}
      run: ${run}
      n: ${count}
)";
  PipelineSettings s;
  s.dataset = "/data/seq";
  s.overrides = {"count=7"};
  const ResolvedPipeline r = Resolve(yaml, s);
  EXPECT_EQ(r.stages[0].argv,
            (std::vector<std::string>{"eval", "--ref", "/src/configs/sim.yaml", "--est",
                                      "/data/seq/traj.txt", "--note", "cost ${not_a_variable}",
                                      "--dir", "pipelines", "--run", "RUN", "--n", "7", "--out",
                                      "RUN/a"}));
  EXPECT_EQ(r.variables.at("count"), "7");
  EXPECT_EQ(r.variables.at("scenario"), "/src/configs/sim.yaml");
  EXPECT_EQ(r.variables.at("dataset"), "/data/seq");
  // An override may use variables too.
  s.overrides = {"scenario=${base}/other.yaml"};
  EXPECT_EQ(Resolve(yaml, s).stages[0].argv[2], "/src/configs/other.yaml");
}

TEST(PipelineFile, DatasetFromFileUnlessGiven) {
  const std::string yaml =
      "name: d\ndataset: ${pipeline_dir}/data\nstages:\n"
      "  - {name: a, command: track, args: {dataset: '${dataset}'}}\n";
  EXPECT_EQ(Resolve(yaml).stages[0].argv[2], "pipelines/data");
  PipelineSettings s;
  s.dataset = "elsewhere";
  EXPECT_EQ(Resolve(yaml, s).stages[0].argv[2], "elsewhere");
}

TEST(PipelineFile, StageInputsFromReferencesAndPaths) {
  TempDir dir;
  WriteText(dir / "gt.txt", "x\n");
  std::filesystem::create_directories(dir / "seq");
  const std::string yaml = "name: i\nstages:\n"
                           "  - {name: a, command: simulate}\n"
                           "  - {name: b, command: track, args: {dataset: '${stage:a}'}}\n"
                           "  - name: c\n    command: eval\n"
                           "    args: {ref: '${stage:a}/gt', est: '${stage:b}/t.txt'}\n"
                           "    inputs: ['stage:b', '${pipeline_dir}/gt.txt', '${pipeline_dir}/seq',"
                           " '${stage:a}/mav0']\n";
  const ResolvedPipeline r = Resolve(yaml, {}, dir / "p.yaml");
  const auto& in = r.stages[2].inputs;
  ASSERT_EQ(in.size(), 4u);
  EXPECT_EQ(in[0].stage, "a");  // first use in args
  EXPECT_EQ(in[1].stage, "b");
  EXPECT_EQ(in[2].stage, "");
  EXPECT_EQ(in[2].path, dir / "gt.txt");
  EXPECT_FALSE(in[2].is_directory);
  EXPECT_EQ(in[3].path, dir / "seq");
  EXPECT_TRUE(in[3].is_directory);
}

struct BadFile {
  const char* what;
  std::string yaml;
  int64_t line;
  const char* message;  // a part of the message
};

TEST(PipelineFile, EveryErrorNamesFileAndLine) {
  const std::string head = "name: p\nstages:\n";  // stages start on line 3
  const std::vector<BadFile> cases = {
      {"unknown top-level key", "name: p\nstagse: []\n", 2, "unknown key 'stagse' in the pipeline"},
      {"unknown stage key", head + "  - name: a\n    command: track\n    arg: {x: 1}\n", 5,
       "unknown key 'arg' in stage 1"},
      {"unknown command", head + "  - name: a\n    command: trak\n", 4,
       "stage 'a': unknown command 'trak' (known: simulate, track, refine, localise, export, eval, report, baseline)"},
      {"duplicate stage", head + "  - {name: a, command: track}\n  - {name: a, command: eval}\n", 4,
       "duplicate stage name 'a' (first at line 3)"},
      {"later stage input", head + "  - {name: a, command: track, inputs: ['stage:b']}\n"
                                   "  - {name: b, command: eval}\n",
       3, "stage 'a' refers to stage 'b', which does not run before it"},
      {"self reference", head + "  - name: a\n    command: track\n    args:\n      x: ${stage:a}\n", 6,
       "which does not run before it"},
      {"unknown stage in args", head + "  - name: a\n    command: track\n    args:\n"
                                       "      dataset: ${stage:zz}/x\n",
       6, "stage 'a' refers to unknown stage 'zz'"},
      {"unknown variable", head + "  - name: a\n    command: track\n    args:\n      x: ${nope}\n", 6,
       "unknown variable '${nope}'"},
      {"out in args", head + "  - name: a\n    command: track\n    args:\n      out: here\n", 6,
       "'out' is set by the runner (RUN/a)"},
      {"args not a mapping", head + "  - name: a\n    command: track\n    args: [x]\n", 5,
       "args of stage 'a' must be a mapping"},
      {"arg value a mapping", head + "  - name: a\n    command: track\n    args:\n      x: {y: 1}\n", 6,
       "not a mapping"},
      {"arg without value", head + "  - name: a\n    command: track\n    args:\n      x:\n", 6,
       "argument 'x' of stage 'a' has no value"},
      {"duplicate arg", head + "  - name: a\n    command: track\n    args:\n      x: 1\n      x: 2\n", 7,
       "duplicate key 'x' in args of stage 'a'"},
      {"bad stage name", head + "  - {name: a/b, command: track}\n", 3,
       "stage name 'a/b' must be letters"},
      {"stage without name", head + "  - {command: track}\n", 3, "stage 1 has no name"},
      {"stage without command", head + "  - {name: a}\n", 3, "stage 'a' has no command"},
      {"stage not a mapping", head + "  - track\n", 3, "stage 1 must be a mapping"},
      {"no name", "stages:\n  - {name: a, command: track}\n", 1, "the pipeline has no name"},
      {"empty stages", "name: p\nstages: []\n", 2, "stages must be a non-empty list"},
      {"builtin variable", "name: p\nvariables:\n  run: x\nstages:\n  - {name: a, command: track}\n", 3,
       "variable 'run' is built in"},
      {"variable with stage", "name: p\nvariables:\n  x: ${stage:a}\nstages:\n  - {name: a, command: track}\n",
       3, "variable 'x' refers to a stage"},
      {"unterminated reference", head + "  - name: a\n    command: track\n    args:\n      x: ${abc\n", 6,
       "unterminated '${'"},
      {"invalid YAML", "name: p\nstages:\n  - name: [a\n", 4, "invalid YAML"},
      {"list variable", "name: p\nvariables:\n  x: [1, 2]\nstages:\n  - {name: a, command: track}\n", 3,
       "variable 'x' must be a single value"},
  };
  for (const BadFile& c : cases) {
    try {
      ParsePipeline(c.yaml, "pipelines/bad.yaml");
      ADD_FAILURE() << c.what << ": no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "pipelines/bad.yaml") << c.what;
      EXPECT_EQ(e.line(), c.line) << c.what << ": " << e.what();
      EXPECT_NE(e.message().find(c.message), std::string::npos) << c.what << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("pipelines/bad.yaml:" + std::to_string(c.line) + ": ", 0), 0u)
          << e.what();
    }
  }
}

TEST(PipelineFile, ResolveErrors) {
  TempDir dir;
  const std::string yaml = "name: p\nvariables:\n  x: 1\n  y: ${z}\n  z: ${y}\nstages:\n"
                           "  - name: a\n    command: track\n    args: {n: '${x}'}\n"
                           "    inputs: ['${pipeline_dir}/missing.txt']\n";
  // A missing external input: its line.
  try {
    Resolve(yaml, {}, dir / "p.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 10) << e.what();
    EXPECT_NE(e.message().find("input of stage 'a' does not exist: " + (dir / "missing.txt").string()),
              std::string::npos)
        << e.what();
  }
  WriteText(dir / "missing.txt", "now here\n");
  EXPECT_NO_THROW(Resolve(yaml, {}, dir / "p.yaml"));
  // --set of an undeclared variable, or of a built-in; --set without '='.
  PipelineSettings s;
  s.overrides = {"q=1"};
  try {
    Resolve(yaml, s, dir / "p.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "--set");
    EXPECT_NE(e.message().find("'q' is not a variable of"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("(variables: x, y, z)"), std::string::npos) << e.what();
  }
  s.overrides = {"dataset=/d"};
  EXPECT_THROW(
      {
        try {
          Resolve(yaml, s, dir / "p.yaml");
        } catch (const InputError& e) {
          EXPECT_NE(e.message().find("built in: use --out or --dataset"), std::string::npos);
          throw;
        }
      },
      InputError);
  s.overrides = {"x"};
  EXPECT_THROW(Resolve(yaml, s, dir / "p.yaml"), UsageError);
  // A cycle is an error only where it is used.
  s.overrides = {"x=${y}"};
  try {
    Resolve(yaml, s, dir / "p.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("cycle"), std::string::npos) << e.what();
  }
  // ${dataset} without --dataset or dataset:.
  const std::string needs_data = "name: p\nstages:\n  - name: a\n    command: track\n"
                                 "    args: {dataset: '${dataset}'}\n";
  try {
    Resolve(needs_data);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(e.message().find("${dataset} is not set: pass --dataset DIR"), std::string::npos);
  }
}

TEST(PipelineFile, ArgumentNamesCheckedAgainstTheCommandsOptions) {
  const Pipeline p = ParsePipeline(
      "name: o\nstages:\n  - name: a\n    command: simulate\n    args:\n      scenario: s.yaml\n"
      "      durration: 3\n  - name: b\n    command: baseline\n    args: {anything: 1}\n",
      "o.yaml");
  std::vector<std::string> asked;
  const OptionLister lister = [&](const std::string& command)
      -> std::optional<std::vector<std::string>> {
    asked.push_back(command);
    if (command == "simulate") return std::vector<std::string>{"help", "scenario", "duration", "out"};
    return std::nullopt;  // not checked
  };
  try {
    CheckStageOptions(p, lister);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 7);
    EXPECT_EQ(e.message(), "stage 'a': simulate has no option --durration (its options: scenario, duration)");
  }
  const Pipeline ok = ParsePipeline(
      "name: o\nstages:\n  - {name: a, command: simulate, args: {duration: 3}}\n"
      "  - {name: b, command: baseline, args: {anything: 1}}\n"
      "  - {name: c, command: simulate, args: {scenario: x}}\n",
      "o.yaml");
  asked.clear();
  EXPECT_NO_THROW(CheckStageOptions(ok, lister));
  EXPECT_EQ(asked, (std::vector<std::string>{"simulate", "baseline"}));  // once per command
}

TEST(PipelineFile, LoadReadsTheFileAndHashesIt) {
  TempDir dir;
  const std::string yaml = "name: f\nstages:\n  - {name: a, command: report}\n";
  WriteText(dir / "f.yaml", yaml);
  const Pipeline p = LoadPipeline(dir / "f.yaml");
  EXPECT_EQ(p.file_sha256, Sha256Hex(yaml));
  EXPECT_EQ(p.file, dir / "f.yaml");
  try {
    LoadPipeline(dir / "none.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "none.yaml").string());
    EXPECT_NE(e.message().find("does not exist"), std::string::npos);
  }
}

TEST(PipelineFile, ShippedPipelinesLoad) {
  const fs::path src = InspectmapSourceDir();
  for (const char* f : {"pipelines/demo.yaml", "pipelines/tum_rgbd.yaml", "pipelines/kitti_mono.yaml",
                        "pipelines/euroc_stereo.yaml", "pipelines/euroc_vio.yaml",
                        "pipelines/inspection_wvslam.yaml", "pipelines/loop_closure.yaml"}) {
    const Pipeline p = LoadPipeline(src / f);
    EXPECT_FALSE(p.stages.empty()) << f;
    EXPECT_EQ(p.stages.back().command, "report") << f;
  }
  PipelineSettings s;
  s.run_dir = "R";
  const ResolvedPipeline demo = ResolvePipeline(LoadPipeline(src / "pipelines/demo.yaml"), s);
  ASSERT_NE(demo.Find("eval"), nullptr);
  const auto& eval = demo.Find("eval")->argv;
  EXPECT_NE(std::find(eval.begin(), eval.end(), "posyaw"), eval.end());
  EXPECT_NE(std::find(eval.begin(), eval.end(), "R/simulate/mav0/state_groundtruth_estimate0/data.csv"),
            eval.end());
  // The TUM, KITTI and EuRoC pipelines need --dataset.
  for (const char* f : {"pipelines/tum_rgbd.yaml", "pipelines/kitti_mono.yaml", "pipelines/euroc_stereo.yaml",
                        "pipelines/euroc_vio.yaml", "pipelines/inspection_wvslam.yaml"})
    EXPECT_THROW(ResolvePipeline(LoadPipeline(src / f), s), InputError) << f;
  // The KITTI pipeline evaluates with Sim(3) and the sequence's times.
  TempDir seq;
  WriteText(seq / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  s.dataset = seq.path().string();
  const ResolvedPipeline kitti = ResolvePipeline(LoadPipeline(src / "pipelines/kitti_mono.yaml"), s);
  const auto& keval = kitti.Find("eval")->argv;
  EXPECT_NE(std::find(keval.begin(), keval.end(), "sim3"), keval.end());
  EXPECT_NE(std::find(keval.begin(), keval.end(), (seq.path() / "times.txt").string()), keval.end());
  // The inspection pipeline tracks with the visual-wheel system and evaluates against the
  // run's own ground truth.
  fs::create_directories(seq.path() / "mav0/state_groundtruth_estimate0");
  WriteText(seq.path() / "mav0/state_groundtruth_estimate0/data.csv", "0,0,0,0,1,0,0,0\n");
  const ResolvedPipeline wv = ResolvePipeline(LoadPipeline(src / "pipelines/inspection_wvslam.yaml"), s);
  const auto& track = wv.Find("track")->argv;
  EXPECT_NE(std::find(track.begin(), track.end(), "wheel-rgbd"), track.end());
  const auto& weval = wv.Find("eval")->argv;
  EXPECT_NE(std::find(weval.begin(), weval.end(),
                      seq.path().string() + "/mav0/state_groundtruth_estimate0/data.csv"),
            weval.end());
}

}  // namespace
}  // namespace inspectmap
