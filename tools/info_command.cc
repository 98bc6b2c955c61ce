// inspectmap info PATH: detect the data set and summarise it.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "bag/bag_reader.h"
#include "bag/bag_trajectory.h"
#include "io/dataset.h"
#include "io/dataset_summary.h"
#include "util/atomic_file.h"

namespace inspectmap::tools {

int RunInfo(int argc, char** argv) {
  CLI::App app("Detect a data set's layout and print its sensors, rates, duration, gaps and "
               "dropped frames, ground-truth coverage and calibration.",
               "inspectmap info");
  std::string path;
  std::string json_out;
  DatasetOptions options;
  app.add_option("path", path,
                 "data set folder (EuRoC, TUM RGB-D, KITTI, inspection run), trajectory file "
                 "(TUM, EuRoC csv, KITTI, ORB-SLAM3 outputs), bag (.bag, .db3, .mcap: its "
                 "topics) or BAG:/topic")
      ->required();
  std::string traj_format = "auto", time_unit = "auto", kitti_times;
  app.add_option("--traj-format", traj_format,
                 "trajectory file format: auto, tum, euroc, kitti, kitti-timed")
      ->capture_default_str();
  app.add_option("--time-unit", time_unit, "trajectory time unit: auto, s, ns")->capture_default_str();
  app.add_option("--kitti-times", kitti_times, "times.txt for an untimed KITTI pose file");
  AddDatasetOptions(app, &options);
  app.add_option("--json", json_out, "also write the summary as JSON to this file");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  if (LooksLikeBag(path)) {
    std::cout << DescribeBag(*BagReader::Open(path));
    return kExitOk;
  }
  if (ParseBagTrajectorySpec(path)) {
    TrajectoryReadInfo info;
    const Trajectory trajectory = LoadTrajectory(path, {}, &info);
    std::cout << FormatTrajectorySummary(path, trajectory, info);
    for (const std::string& w : info.warnings) std::cout << "warning: " << w << "\n";
    return kExitOk;
  }
  if (std::filesystem::is_regular_file(path)) {
    TrajectoryReadOptions ro;
    ro.format = TrajectoryFormatFromString(traj_format);
    ro.time_unit = TimeUnitFromString(time_unit);
    ro.kitti_times_file = kitti_times;
    TrajectoryReadInfo info;
    const Trajectory trajectory = ReadTrajectory(path, ro, &info);
    std::cout << FormatTrajectorySummary(path, trajectory, info);
    for (const std::string& w : info.warnings) std::cout << "warning: " << w << "\n";
    return kExitOk;
  }
  auto dataset = OpenDataset(path, options);
  const DatasetSummary summary = Summarize(*dataset, options.rgbd_max_gap_s);
  std::cout << FormatSummary(summary);
  if (!json_out.empty()) WriteFileAtomic(json_out, SummaryToJson(summary));
  return kExitOk;
}

}  // namespace inspectmap::tools
