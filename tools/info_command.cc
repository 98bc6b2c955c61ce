// inspectmap info PATH: detect the data set and summarise it.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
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
  app.add_option("path", path, "data set folder (EuRoC, TUM RGB-D, KITTI, inspection run)")
      ->required();
  AddDatasetOptions(app, &options);
  app.add_option("--json", json_out, "also write the summary as JSON to this file");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  auto dataset = OpenDataset(path, options);
  const DatasetSummary summary = Summarize(*dataset, options.rgbd_max_gap_s);
  std::cout << FormatSummary(summary);
  if (!json_out.empty()) WriteFileAtomic(json_out, SummaryToJson(summary));
  return kExitOk;
}

}  // namespace inspectmap::tools
