// inspectmap: one binary, many subcommands (`inspectmap help`).
#include <malloc.h>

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
#include "util/prefetch.h"

namespace inspectmap::tools {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"info", "detect a data set and summarise its sensors, rates, gaps and ground truth",
       &RunInfo},
      {"import", "a ROS 1 / ROS 2 / MCAP bag into an inspection run folder (images, IMU, wheels, poses)",
       &RunImport},
      {"track", "tracking and mapping (rgbd, stereo, mono, vio, wheel-*): trajectory, keyframe map",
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
      {"batch", "many runs at once on Snakemake (local or Slurm): every system x data set x repeat, one table",
       &RunBatch},
  };
  return commands;
}

namespace {

void PrintHelp(std::ostream& out) {
  out << "inspectmap — trajectories, maps and evaluation reports from recorded robot runs\n\n"
         "Usage: inspectmap <command> [options]\n       inspectmap <command> --help\n\n"
         "       inspectmap [--threads N] [--prefetch N] <command> [options]\n\n"
         "--threads N (or INSPECTMAP_THREADS=N) caps the worker threads of every stage (TBB, "
         "OpenCV); --prefetch N (or INSPECTMAP_PREFETCH=N, default 4, 0 = off) is how many "
         "frames are read and described ahead of the tracker on another thread. Outputs do not "
         "depend on either (docs/reliability.md).\n\nCommands:\n";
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
  // Every frame allocates and frees megabyte-sized buffers (decoded images, pyramids,
  // depth maps). glibc serves blocks above its mmap threshold with fresh mappings and
  // hands freed heap tops back to the kernel, so each frame paid for page faults and
  // zeroing (7 % of the wall time of an 800-frame TUM run). Keeping such blocks in the
  // heap trades a little resident memory for that; no output depends on it.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  // Process-wide settings before the command, each also from the environment:
  // --threads N / INSPECTMAP_THREADS=N caps the worker threads; --prefetch N /
  // INSPECTMAP_PREFETCH=N is how many frames are read ahead (0 = none). Neither changes
  // any output.
  std::string threads_text, prefetch_text;
  if (const char* env = std::getenv("INSPECTMAP_THREADS")) threads_text = env;
  if (const char* env = std::getenv("INSPECTMAP_PREFETCH")) prefetch_text = env;
  while (argc >= 3 && (!std::strcmp(argv[1], "--threads") || !std::strcmp(argv[1], "--prefetch"))) {
    (!std::strcmp(argv[1], "--threads") ? threads_text : prefetch_text) = argv[2];
    argv[2] = argv[0];
    argc -= 2;
    argv += 2;
  }
  // A count from lo to hi, or one error line (nullopt).
  auto parse_count = [](const std::string& text, long lo, long hi, const char* what) -> std::optional<long> {
    char* end = nullptr;
    const long n = std::strtol(text.c_str(), &end, 10);
    if (end != text.c_str() && *end == '\0' && n >= lo && n <= hi) return n;
    std::cerr << "error: " << what << ": '" << text << "' is not a count from " << lo << " to " << hi << "\n";
    return std::nullopt;
  };
  std::optional<tbb::global_control> thread_cap;
  if (!threads_text.empty()) {
    const std::optional<long> n = parse_count(threads_text, 1, 1024, "--threads / INSPECTMAP_THREADS");
    if (!n) return kExitBadInput;
    thread_cap.emplace(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(*n));
    cv::setNumThreads(static_cast<int>(*n));
  }
  if (!prefetch_text.empty()) {
    const std::optional<long> n = parse_count(prefetch_text, 0, 64, "--prefetch / INSPECTMAP_PREFETCH");
    if (!n) return kExitBadInput;
    inspectmap::PrefetchDepth().store(static_cast<int>(*n));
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
