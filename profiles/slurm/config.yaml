# Run the same DAG on a SLURM cluster:
#   pip install snakemake-executor-plugin-slurm
#   snakemake --profile profiles/slurm
# Each rule's threads/resources (mem_mb, runtime) become the job's request.
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
default-resources:
  slurm_partition: ""
  mem_mb: 2000
  runtime: 30
