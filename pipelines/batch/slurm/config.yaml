# Snakemake profile for running a batch on Slurm (`inspectmap batch ... --slurm` uses
# it unless --profile names another): one sbatch job per rule instance (each run of a
# system on a data set), with the batch file's resources (threads, mem_mb,
# runtime_min); the job states from `scontrol` (status.py), so no Slurm accounting
# database is needed (Snakemake's own --slurm executor asks sacct).
cluster: "sbatch --parsable --job-name=inspectmap-{rule} --cpus-per-task={threads} --mem={resources.mem_mb} --time={resources.runtime} --output=logs/slurm/{rule}-%j.out"
cluster-status: "status.py"
cluster-cancel: "scancel"
jobs: 100
latency-wait: 30
max-status-checks-per-second: 2
keep-going: true
