#include "cli_util.h"

#include <iostream>

#include "commands.h"
#include "util/options.h"

namespace inspectmap::tools {

int ParseCli(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::cout << app.help();
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << " (see `" << app.get_name() << " --help`)\n";
    return kExitBadInput;
  }
  return -1;
}

void AddDatasetOptions(CLI::App& app, DatasetOptions* options) {
  app.add_option("--type", options->type, "data set layout: auto, euroc, tum, kitti, inspection")
      ->capture_default_str();
  app.add_option("--ground-truth", options->ground_truth,
                 "ground-truth trajectory file (TUM, EuRoC csv, KITTI) when it sits elsewhere");
  app.add_option("--calibration", options->calibration, "rig YAML (configs/rigs/) overriding the "
                 "data set's calibration");
  app.add_option("--rgbd-max-gap", options->rgbd_max_gap_s,
                 "largest colour/depth stamp difference for an RGB-D pair [s]")
      ->capture_default_str();
  app.add_option("--tum-preset", options->tum_preset, "TUM camera preset: fr1, fr2, fr3, auto")
      ->capture_default_str();
  app.add_option_function<std::string>(
      "--config",
      [options](const std::string& file) { ReadOptionsFile(file, "dataset", options); },
      "YAML file whose `dataset:` section sets these options (flags on the command line win)")
      ->trigger_on_parse();
}

}  // namespace inspectmap::tools
