// Batch files (`inspectmap batch BATCH.yaml --out DIR`, docs/batch.md): many runs at
// once on Snakemake (pipelines/batch/Snakefile), locally or on a cluster. A batch
// names data sets (folders, or scenarios simulated by a job of their own), systems
// (a pipeline file with --set overrides, run on some or all data sets), repeats and
// baseline outputs to ingest (ORB-SLAM3 files as written); it expands into one job
// per (data set, system, repeat), each an `inspectmap run`, then one `inspectmap
// compare` over all of them and one report page.
//
//   name: season                    # letters, digits, _ and -
//   repeats: 3
//   datasets:
//     - name: corridor              # the sequence name in the tables
//       simulate: configs/sim/corridor_robot.yaml   # a job writes DIR/data/corridor
//       duration_s: 30              # optional, for simulate
//       set: ["trajectory.replay_file=${INSPECTMAP_SHARED_DATA}/euroc/groundtruth/V1_01_easy.txt"]
//       reference: mav0/state_groundtruth_estimate0/data.csv   # in the data set
//     - name: fr1_xyz
//       path: ../shared/data/tum/rgbd_dataset_freiburg1_xyz
//       reference: groundtruth.txt  # relative to the data set (or absolute / BAG:/topic)
//   systems:
//     - name: rgbd
//       pipeline: pipelines/batch/track_eval.yaml
//       set: [system=rgbd]          # --set overrides of the pipeline's variables
//       trajectory: track/trajectory.txt   # in the run folder (the default)
//       align: se3                  # compare's alignment for this system
//       datasets: [corridor, fr1_xyz]      # optional: default every data set
//   baselines:
//     - name: orbslam3
//       pattern: ../shared/data/baselines/orbslam3/{seq}/CameraTrajectory.txt
//       align: se3
//   compare: {metric: ate_rmse, align: se3, max_diff_s: 0.02}
//   resources: {threads: 1, mem_mb: 4000, runtime_min: 60}   # per job (Slurm)
//
// Relative paths are relative to the batch file; paths may use ${NAME} of the
// environment (e.g. ${INSPECTMAP_SHARED_DATA}). `set` values are the pipeline's: they
// may use its variables, such as ${source_dir}. Every error (YAML, unknown keys,
// duplicate names, a missing data set, scenario or pipeline, a system naming an unknown
// data set) is one InputError `FILE:LINE: what`, before any job starts.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace inspectmap {

struct BatchDataset {
  std::string name;
  std::string path;      // absolute; "" when simulated
  std::string simulate;  // scenario, absolute; "" for a folder
  double duration_s = 0;  // 0 = the scenario's
  std::vector<std::string> set;  // simulate --set overrides (paths: ${ENV} expanded)
  std::string reference;  // relative to the data set folder, absolute, or BAG:/topic
};

struct BatchSystem {
  std::string name;
  std::string pipeline;  // absolute
  std::vector<std::string> set;
  std::string trajectory = "track/trajectory.txt";
  std::string align;  // "" = compare's
  std::vector<std::string> datasets;  // resolved: never empty
};

struct BatchBaseline {
  std::string name, pattern, align;  // pattern absolute, with {seq} (and {run})
};

struct BatchSpec {
  std::filesystem::path file;
  std::string name;
  int repeats = 1;
  std::vector<BatchDataset> datasets;
  std::vector<BatchSystem> systems;
  std::vector<BatchBaseline> baselines;
  std::string metric = "ate_rmse", align = "se3";
  double max_diff_s = 0.02;
  int threads = 1, mem_mb = 4000, runtime_min = 60;
  // The number of (data set, system, repeat) jobs.
  size_t JobCount() const;
};

BatchSpec LoadBatch(const std::filesystem::path& file);

// The resolved batch as JSON for the Snakefile (`--configfile`), with the inspectmap
// binary to run and the interpreter for the report.
std::string BatchConfigJson(const BatchSpec& spec, const std::string& inspectmap_binary,
                            const std::string& python);

struct BatchRunOptions {
  std::filesystem::path out;   // the batch folder
  int cores = 2;
  std::string profile;         // a Snakemake profile folder ("" = none)
  bool slurm = false;          // Snakemake's Slurm executor (one cluster job per run)
  bool local_fallback = false; // with slurm: run locally when the cluster does not answer
  bool dry_run = false;        // print the jobs only
  bool retry_failed = false;   // remove failed runs' statuses first, so they run again
  std::string snakemake = "snakemake";
  std::string inspectmap;      // this binary (for the jobs)
  std::string python = "/usr/bin/python3";
};

struct BatchRunResult {
  int exit_code = 0;           // snakemake's
  double wall_s = 0;
  size_t runs = 0;             // status files present after the run
  size_t failed = 0;
  double run_seconds_summed = 0;
  double simulation_seconds_summed = 0;  // the simulate jobs
  bool ran_locally_instead = false;
  std::vector<std::string> notes;
};

// Writes OUT/batch.json and runs Snakemake on the Snakefile (its output on this
// process's stdout / stderr). Throws InputError when snakemake is missing, or, for
// slurm without local_fallback, when the cluster does not answer (`scontrol ping`).
BatchRunResult RunBatch(const BatchSpec& spec, const BatchRunOptions& options);

// The Snakefile of the source tree (pipelines/batch/Snakefile; INSPECTMAP_BATCH_DIR
// overrides the folder).
std::filesystem::path BatchSnakefile();

}  // namespace inspectmap
