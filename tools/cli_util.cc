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

void AddEvalOptions(CLI::App& app, EvalOptions* o) {
  app.add_option("--align", o->align, "alignment: none, se3, sim3, posyaw (4-DoF), origin (first poses equal, as evo --align_origin), fixed (--alignment-from)")
      ->capture_default_str();
  app.add_option_function<std::string>(
      "--alignment-from",
      [o](const std::string& f) {
        o->fixed_alignment = AlignmentFromFile(f);
        o->align = "fixed";
      },
      "apply this alignment instead of fitting one: an earlier eval's metrics.json (e.g. the mapping "
      "run's, for a run localised in its map) or a transform file");
  app.add_option("--max-diff", o->max_diff_s, "largest stamp difference of a pair [s]")
      ->capture_default_str();
  app.add_option("--offset", o->offset_s, "added to the estimate's stamps [s]")
      ->capture_default_str();
  app.add_flag("--interpolate", o->interpolate_ref,
               "interpolate the reference at the estimate's stamps");
  app.add_option("--max-interp-gap", o->max_interp_gap_s,
                 "largest reference gap to interpolate across [s]")
      ->capture_default_str();
  app.add_option("--align-first-n", o->align_first_n,
                 "fit the alignment on the first N matched poses (0 = all)")
      ->capture_default_str();
  app.add_option("--align-first-s", o->align_first_s,
                 "fit the alignment on the first T seconds (0 = all) [s]")
      ->capture_default_str();
  app.add_option_function<std::string>(
      "--est-body-from-cam",
      [o](const std::string& v) { o->est_body_from_cam = ParseTransformArgument(v); },
      "hand-eye body_from_camera: \"tx ty tz qx qy qz qw\" or a file (7 numbers, 3x4 or 4x4)");
  app.add_option("--rpe-delta", o->rpe_deltas, "RPE deltas (repeat or comma-separate)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--rpe-unit", o->rpe_unit, "RPE delta unit: frames, seconds, metres")
      ->capture_default_str();
  app.add_option("--rpe-pairs", o->rpe_pairs, "RPE pairs: all (overlapping) or consecutive")
      ->capture_default_str();
  app.add_option("--drift-lengths", o->drift_lengths_m, "KITTI drift segment lengths [m]")
      ->delimiter(',');
  app.add_option_function<std::string>(
      "--config",
      [o](const std::string& file) { ReadOptionsFile(file, "eval", o); },
      "YAML file whose `eval:` section sets these options")
      ->trigger_on_parse();
}

void AddTrajectoryArgs(CLI::App& app, const std::string& prefix, const std::string& what,
                       TrajectoryArgs* args) {
  app.add_option("--" + prefix + "-format", args->format,
                 what + " format: auto, tum, euroc, kitti, kitti-timed")
      ->capture_default_str();
  app.add_option("--" + prefix + "-time-unit", args->time_unit, what + " time unit: auto, s, ns")
      ->capture_default_str();
  app.add_option("--" + prefix + "-kitti-times", args->kitti_times,
                 "times.txt for an untimed KITTI " + what + " file");
  app.add_option("--" + prefix + "-duplicates", args->duplicates,
                 "repeated stamps in the " + what +
                     ": error, drop (keep the first, warn), auto (drop for ORB-SLAM3's files)")
      ->capture_default_str();
}

TrajectoryReadOptions MakeTrajectoryReadOptions(const TrajectoryArgs& args) {
  TrajectoryReadOptions ro;
  ro.format = TrajectoryFormatFromString(args.format);
  ro.time_unit = TimeUnitFromString(args.time_unit);
  ro.kitti_times_file = args.kitti_times;
  ro.duplicates = DuplicateStampsFromString(args.duplicates);
  return ro;
}

}  // namespace inspectmap::tools
