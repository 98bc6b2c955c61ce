// inspectmap batch BATCH.yaml --out DIR: many runs on Snakemake (lib/pipeline/batch.h).
#include <CLI/CLI.hpp>
#include <iostream>
#include <unistd.h>

#include "cli_util.h"
#include "commands.h"
#include "pipeline/batch.h"

namespace inspectmap::tools {

int RunBatch(int argc, char** argv) {
  CLI::App app(
      "Run a batch (docs/batch.md): every system on every data set, repeated, as Snakemake "
      "jobs (each an `inspectmap run`), then one comparison table and report page in "
      "DIR/report/index.html. Re-running skips finished runs; a failed run fails only its "
      "row.",
      "inspectmap batch");
  std::string file;
  BatchRunOptions o;
  std::string out;
  app.add_option("batch", file, "batch YAML file")->required();
  app.add_option("--out", out, "batch folder")->required();
  app.add_option("--cores", o.cores, "cores Snakemake may use (jobs at once locally)")->capture_default_str();
  app.add_option("--profile", o.profile, "a Snakemake profile folder (cluster settings)");
  app.add_flag("--slurm", o.slurm, "submit each run as a Slurm job (Snakemake's Slurm executor)");
  app.add_flag("--local-fallback", o.local_fallback, "with --slurm: run locally if the cluster does not answer");
  app.add_flag("--dry-run", o.dry_run, "list the jobs, run nothing");
  app.add_flag("--retry-failed", o.retry_failed, "run the failed runs again");
  app.add_option("--snakemake", o.snakemake, "the snakemake program")->capture_default_str();
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;
  const BatchSpec spec = LoadBatch(file);  // every check before any job
  o.out = out;
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  o.inspectmap = n > 0 ? std::string(self, static_cast<size_t>(n)) : std::string(argv[0]);
  std::cout << "batch " << spec.name << ": " << spec.datasets.size() << " data sets, "
            << spec.systems.size() << " systems, " << spec.repeats << " repeats: "
            << spec.JobCount() << " runs, " << spec.baselines.size() << " baselines\n";
  const BatchRunResult r = RunBatch(spec, o);
  for (const std::string& note : r.notes) std::cout << "note: " << note << "\n";
  if (!o.dry_run) {
    const double jobs_s = r.run_seconds_summed + r.simulation_seconds_summed;
    std::cout << "batch " << spec.name << ": " << r.runs << " runs (" << r.failed << " failed), "
              << "run time summed " << r.run_seconds_summed << " s (+ " << r.simulation_seconds_summed
              << " s simulating), wall " << r.wall_s << " s at --cores " << o.cores;
    if (jobs_s > 0) std::cout << " (wall / (jobs' time / cores) = " << r.wall_s / (jobs_s / o.cores) << ")";
    std::cout << "\nreport: " << (o.out / "report" / "index.html").string() << "\n";
  }
  return r.exit_code == 0 ? (r.failed > 0 ? kExitFailure : kExitOk) : kExitFailure;
}

}  // namespace inspectmap::tools
