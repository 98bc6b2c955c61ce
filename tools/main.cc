// inspectmap: one binary, many subcommands (`inspectmap help`).
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <optional>
#include <string>

#include <opencv2/core/utility.hpp>
#include <tbb/global_control.h>

#include "commands.h"
#include "util/error.h"

namespace inspectmap::tools {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"info", "detect a data set and summarise its sensors, rates, gaps and ground truth",
       &RunInfo},
      {"track", "RGB-D tracking and mapping: trajectory, keyframe map, point cloud",
       &RunTrack},
      {"eval", "evaluate a trajectory against ground truth: ATE, RPE, drift, reports", &RunEval},
      {"compare", "tables of many systems x sequences (Markdown, CSV, LaTeX, HTML)",
       &RunCompare},
      {"simulate", "synthetic runs with exact ground truth (EuRoC, inspection, TUM, KITTI)",
       &RunSimulate},
      {"features", "feature detectors and matching; `features bench` on the Oxford sets",
       &RunFeatures},
      {"refine", "loop closure and global bundle adjustment over a finished run (all systems)",
       &RunRefine},
      {"vocab", "`vocab train`: a bag-of-words vocabulary of ORB descriptors for refine",
       &RunVocab},
      {"localise", "localise a new run in a saved map (map frame, status per frame, odometry spans)",
       &RunLocalise},
      {"merge", "merge the maps of several runs of one site into one map (alignment, fusion, global BA)",
       &RunMerge},
      {"export", "map exports: PLY, PCD, COLMAP, OctoMap, occupancy grid, GeoJSON/KML",
       &RunExport},
      {"baseline", "peer systems on the same frames: `baseline opencv-rgbd` (OpenCV RGB-D odometry)",
       &RunBaseline},
      {"run", "run a pipeline (pipelines/*.yaml): stages in one run folder, unchanged ones skipped",
       &RunRun},
      {"report", "one HTML page (and report.md) of a run folder: stages, tracking, metrics, exports",
       &RunReport},
  };
  return commands;
}

namespace {

void PrintHelp(std::ostream& out) {
  out << "inspectmap — trajectories, maps and evaluation reports from recorded robot runs\n\n"
         "Usage: inspectmap <command> [options]\n       inspectmap <command> --help\n\n"
         "       inspectmap --threads N <command> [options]   (or INSPECTMAP_THREADS=N)\n\n"
         "--threads N caps the worker threads of every stage (TBB rendering, OpenCV); outputs "
         "do not depend on it (docs/reliability.md).\n\nCommands:\n";
  for (const Command& c : Commands()) {
    std::string name = c.name;
    name.resize(12, ' ');
    out << "  " << name << c.summary << "\n";
  }
  out << "  help        show this list\n\nExit codes: 0 success, 1 failure while running, "
         "2 bad usage or bad input.\n";
}

}  // namespace
}  // namespace inspectmap::tools

int main(int argc, char** argv) {
  using namespace inspectmap::tools;
  // --threads N (before the command) or INSPECTMAP_THREADS=N: a process-wide cap.
  std::string threads_text;
  if (const char* env = std::getenv("INSPECTMAP_THREADS")) threads_text = env;
  if (argc >= 3 && !std::strcmp(argv[1], "--threads")) {
    threads_text = argv[2];
    argv[2] = argv[0];
    argc -= 2;
    argv += 2;
  }
  std::optional<tbb::global_control> thread_cap;
  if (!threads_text.empty()) {
    char* end = nullptr;
    const long n = std::strtol(threads_text.c_str(), &end, 10);
    if (end == threads_text.c_str() || *end != '\0' || n < 1 || n > 1024) {
      std::cerr << "error: --threads / INSPECTMAP_THREADS: '" << threads_text
                << "' is not a thread count from 1 to 1024\n";
      return kExitBadInput;
    }
    thread_cap.emplace(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(n));
    cv::setNumThreads(static_cast<int>(n));
  }
  if (argc < 2 || !std::strcmp(argv[1], "help") || !std::strcmp(argv[1], "--help") ||
      !std::strcmp(argv[1], "-h")) {
    PrintHelp(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? kExitBadInput : kExitOk;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::cout << "inspectmap " INSPECTMAP_VERSION "\n";
    return kExitOk;
  }
  for (const Command& c : Commands()) {
    if (std::strcmp(argv[1], c.name) != 0) continue;
    std::string prog = std::string("inspectmap ") + c.name;
    argv[1] = prog.data();
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const inspectmap::InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const inspectmap::UsageError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kExitFailure;
    }
  }
  std::cerr << "error: unknown command '" << argv[1] << "' (see `inspectmap help`)\n";
  return kExitBadInput;
}
