# Run the same DAG on a SLURM cluster:
#   pip install .[cluster]          # snakemake-executor-plugin-slurm
#   snakemake --profile profiles/slurm
# Each job is one sbatch job; its threads and resources (mem_mb, runtime in minutes) become
# --cpus-per-task, --mem and --time. A cluster without accounting (no slurmdbd, so `sacct` has
# nothing) needs --slurm-status-command squeue; one without accounts needs --slurm-no-account.
# Jobs read and write the working directory, so it must be on a filesystem shared with the nodes.
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
default-resources:
  slurm_partition: ""  # empty: the cluster's default partition
  mem_mb: 2000
  runtime: 30
