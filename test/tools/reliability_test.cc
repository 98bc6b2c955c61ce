// Reliability of whole runs (issue 22, docs/reliability.md):
//  - determinism: the same input gives byte-identical outputs, with 1 and 2 threads,
//    on the built-in demo pipeline and on a real slice (TUM fr1/xyz), and with and
//    without prefetching (issue 23) in every system, export and localisation;
//  - kill-and-resume: `inspectmap run` SIGKILLed at random points inside its stages, then
//    run again, ends byte-identical to an uninterrupted run, and never takes a stage
//    that was cut short as complete.
// Timings and stamps are kept in their own files (RecordFile below); everything else
// is compared byte for byte.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fcntl.h>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace inspectmap::test {
namespace {

namespace fs = std::filesystem;

// Files that hold wall times, dates or memory peaks by design: per-frame and per-stage
// timings, the run's records and the report pages that show them.
bool RecordFile(const std::string& rel) {
  const std::string name = fs::path(rel).filename().string();
  if (name == "timing.csv" || name == "timing.json") return true;
  static const std::set<std::string> run_records = {"manifest.json", "pipeline.log", ".pipeline/state.json",
                                                    "report/index.html", "report/report.md"};
  return run_records.count(rel) > 0;
}

// Relative paths of the regular files under `root`, sorted.
std::set<std::string> Files(const fs::path& root) {
  std::set<std::string> out;
  if (!fs::exists(root)) return out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out.insert(fs::relative(e.path(), root).string());
  return out;
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Files that differ (or exist on one side only) between two trees, records aside;
// `under` restricts the comparison to one sub-folder.
std::vector<std::string> Differences(const fs::path& a, const fs::path& b, const std::string& under = "") {
  std::set<std::string> all = Files(a);
  for (const std::string& f : Files(b)) all.insert(f);
  std::vector<std::string> diff;
  for (const std::string& f : all) {
    if (RecordFile(f)) continue;
    if (!under.empty() && f.rfind(under + "/", 0) != 0) continue;
    const bool in_a = fs::exists(a / f), in_b = fs::exists(b / f);
    if (!in_a || !in_b) {
      diff.push_back(f + (in_a ? " (only in the first)" : " (only in the second)"));
    } else if (Bytes(a / f) != Bytes(b / f)) {
      diff.push_back(f);
    }
  }
  return diff;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += "  " + x + "\n";
  return s;
}

std::string DemoArgs(const fs::path& run) {
  return std::string("run ") + INSPECTMAP_SOURCE_DIR + "/pipelines/demo.yaml --out " + run.string() +
         " --set duration=3";
}

// Starts `inspectmap ARGS...` with output to `log`; returns the child's pid.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    std::vector<char*> argv;
    std::string bin = INSPECTMAP_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

std::vector<std::string> Words(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Stage name -> status in RUN/.pipeline/state.json (empty when there is none yet).
std::map<std::string, std::string> StageStatus(const fs::path& run) {
  std::map<std::string, std::string> out;
  const std::string text = ReadText(run / ".pipeline" / "state.json");
  if (text.empty()) return out;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.contains("stages")) return out;
  for (const auto& [name, st] : j["stages"].items()) out[name] = st.value("status", "");
  return out;
}

TEST(Determinism, DemoPipelineIsByteIdenticalTwiceAndWith1Or2Threads) {
  TempDir tmp;
  const fs::path run = tmp / "demo";
  const CliResult first = RunCli("--threads 2 " + DemoArgs(run));
  ASSERT_EQ(first.code, 0) << first.out;
  fs::rename(run, tmp / "first");
  const CliResult second = RunCli("--threads 2 " + DemoArgs(run));
  ASSERT_EQ(second.code, 0) << second.out;
  fs::rename(run, tmp / "second");
  const CliResult single = RunCli("--threads 1 " + DemoArgs(run));
  ASSERT_EQ(single.code, 0) << single.out;
  // Every stage wrote results, and the comparison covers them.
  const std::set<std::string> files = Files(run);
  for (const char* stage : {"simulate/", "track/", "export/", "eval/", "report/"})
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](const std::string& f) { return f.rfind(stage, 0) == 0; }))
        << stage;
  EXPECT_GT(files.size(), 20u);
  const auto twice = Differences(tmp / "first", tmp / "second");
  EXPECT_TRUE(twice.empty()) << "differ between two runs with 2 threads:\n" << Join(twice);
  const auto threads = Differences(tmp / "first", run);
  EXPECT_TRUE(threads.empty()) << "differ between 2 threads and 1 thread:\n" << Join(threads);
  // The per-stage records are there, apart: peak memory per stage in the manifest.
  const nlohmann::json m = nlohmann::json::parse(ReadText(run / "manifest.json"));
  for (const auto& s : m.at("stages")) EXPECT_GT(s.value("peak_rss_mb", 0.0), 1.0) << s.dump();
  EXPECT_TRUE(fs::exists(run / "track" / "timing.json"));
  EXPECT_EQ(ReadText(run / "track" / "summary.json").find("ms_per_frame"), std::string::npos);
}

TEST(Determinism, RealSliceTrackRefineExportEvalAreByteIdenticalWith1Or2Threads) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  TempDir tmp;
  const std::string data = Shared("tum/rgbd_dataset_freiburg1_xyz");
  const fs::path run = tmp / "xyz";
  auto once = [&](int threads, const std::string& keep) {
    const std::string t = "--threads " + std::to_string(threads) + " ";
    const CliResult track = RunCli(t + "track --dataset " + data + " --out " + run.string() + " --quiet");
    ASSERT_EQ(track.code, 0) << track.out;
    const CliResult eval = RunCli(t + "eval --ref " + Shared("tum/rgbd_dataset_freiburg1_xyz/groundtruth.txt") +
                                  " --est " + (run / "trajectory.txt").string() + " --out " +
                                  (run / "eval").string());
    ASSERT_EQ(eval.code, 0) << eval.out;
    const CliResult refine = RunCli(t + "refine --run " + run.string() + " --out " + (run / "refine").string());
    ASSERT_EQ(refine.code, 0) << refine.out;
    const CliResult exp = RunCli(t + "export --run " + run.string() + " --to ply,colmap,octomap,grid --out " +
                                 (run / "export").string());
    ASSERT_EQ(exp.code, 0) << exp.out;
    if (!keep.empty()) fs::rename(run, tmp / keep);
  };
  once(2, "first");
  once(2, "second");
  once(1, "");
  EXPECT_GT(Files(run).size(), 20u);
  const auto twice = Differences(tmp / "first", tmp / "second");
  EXPECT_TRUE(twice.empty()) << Join(twice);
  const auto threads = Differences(tmp / "first", run);
  EXPECT_TRUE(threads.empty()) << Join(threads);
}

// Prefetching (util/prefetch.h: images read, decoded and described on a second thread)
// changes no output: a short corridor run with stereo, depth, IMU and wheels tracked by
// every system, refined and exported (pipelines/memory.yaml), then localised in its RGB-D
// map, once without prefetching and once with it.
TEST(Determinism, EverySystemIsByteIdenticalWithAndWithoutPrefetching) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  const std::string pipeline = std::string(INSPECTMAP_SOURCE_DIR) + "/pipelines/memory.yaml";
  auto localise = [&](const std::string& prefetch, const fs::path& dir) {
    return RunCli("--prefetch " + prefetch + " localise --map " + (dir / "rgbd").string() + " --dataset " +
                  (dir / "simulate").string() + " --out " + (dir / "localise").string() + " --quiet");
  };
  const CliResult off = RunCli("--prefetch 0 run " + pipeline + " --out " + run.string() + " --set duration=6");
  ASSERT_EQ(off.code, 0) << off.out;
  const CliResult off_l = localise("0", run);
  ASSERT_EQ(off_l.code, 0) << off_l.out;
  // Kept aside; then every stage after the simulation again in the same folder (outputs
  // name their paths), with prefetching.
  fs::copy(run, tmp / "off", fs::copy_options::recursive);
  fs::remove_all(run / "localise");
  const CliResult on = RunCli("--prefetch 3 run " + pipeline + " --out " + run.string() + " --set duration=6 --from rgbd");
  ASSERT_EQ(on.code, 0) << on.out;
  const CliResult on_l = localise("3", run);
  ASSERT_EQ(on_l.code, 0) << on_l.out;
  const std::set<std::string> files = Files(run);
  for (const char* stage : {"rgbd/", "stereo/", "mono/", "vio/", "wheel/", "refine/", "export/", "localise/"})
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](const std::string& f) { return f.rfind(stage, 0) == 0; }))
        << stage;
  const auto diff = Differences(tmp / "off", run);
  EXPECT_TRUE(diff.empty()) << "differ with and without prefetching:\n" << Join(diff);
}

// SIGKILL at points spread over every stage of the demo pipeline (fixed seed), then the
// same command again: the run resumes and ends byte-identical to an uninterrupted one.
TEST(KillAndResume, DemoPipelineKilledInsideEachStageResumesToIdenticalOutputs) {
  TempDir tmp;
  const fs::path run = tmp / "demo";
  const CliResult ref = RunCli(DemoArgs(run));
  ASSERT_EQ(ref.code, 0) << ref.out;
  // Where each stage ran in the uninterrupted run: [start, end) seconds after launch.
  const nlohmann::json m = nlohmann::json::parse(ReadText(run / "manifest.json"));
  std::vector<std::pair<std::string, std::pair<double, double>>> windows;
  double t = 0.05;  // process start-up, pipeline checks
  for (const auto& s : m.at("stages")) {
    const double d = std::max(0.02, s.value("seconds", 0.0));
    windows.push_back({s.at("name").get<std::string>(), {t, t + d}});
    t += d;
  }
  fs::rename(run, tmp / "reference");

  std::mt19937 rng(22);
  std::map<std::string, int> hit;  // stage found "running" at the kill
  int trials = 0, killed_mid_run = 0;
  for (const auto& [stage, w] : windows) {
    for (int k = 0; k < 2; ++k) {
      const double delay = std::uniform_real_distribution<double>(w.first, w.second)(rng);
      ++trials;
      const pid_t pid = Spawn(Words(DemoArgs(run)), tmp / "killed.log");
      ASSERT_GT(pid, 0);
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
      kill(pid, SIGKILL);
      int status = 0;
      waitpid(pid, &status, 0);
      const bool was_killed = WIFSIGNALED(status);
      killed_mid_run += was_killed;
      // What the killed run leaves: stages recorded "ok" are complete (identical to the
      // reference); a stage cut short is "running" and is re-run below.
      const auto st = StageStatus(run);
      for (const auto& [name, status_text] : st) {
        if (status_text == "running") ++hit[name];
        if (status_text == "ok") {
          const auto d = Differences(tmp / "reference", run, name);
          EXPECT_TRUE(d.empty()) << "stage " << name << " recorded ok after a kill at " << delay
                                 << " s but differs:\n" << Join(d);
        }
      }
      const CliResult resumed = RunCli(DemoArgs(run));
      ASSERT_EQ(resumed.code, 0) << "resume after a kill at " << delay << " s:\n" << resumed.out;
      // It resumes: the stages that were complete are not run again.
      for (const auto& [name, status_text] : st) {
        if (status_text == "ok") {
          EXPECT_NE(resumed.out.find("] " + name + ": skipped (unchanged)"), std::string::npos)
              << name << " was complete before the resume:\n" << resumed.out;
        }
      }
      const auto d = Differences(tmp / "reference", run);
      EXPECT_TRUE(d.empty()) << "after a kill at " << delay << " s (" << stage << ") and a resume:\n" << Join(d);
      for (const std::string& f : Files(run)) EXPECT_EQ(f.find(".tmp-"), std::string::npos) << f;
      fs::remove_all(run);
    }
  }
  std::string hits;
  for (const auto& [name, n] : hit) hits += " " + name + ":" + std::to_string(n);
  std::printf("kill-and-resume: %d trials, %d killed mid-run; stage running at the kill:%s\n", trials,
              killed_mid_run, hits.c_str());
  // Most kills land inside the run (the windows come from the uninterrupted run).
  EXPECT_GE(killed_mid_run, trials / 2);
  EXPECT_GE(hit.size(), 2u);
}

}  // namespace
}  // namespace inspectmap::test
