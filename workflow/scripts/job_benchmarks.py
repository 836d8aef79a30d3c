"""One table of every job: reports/job_benchmarks.{csv,md} from results/benchmarks/<rule>/*.tsv."""
import json

from gpreport.job_benchmarks import job_markdown, job_table, run_totals
from gpstudy.io import atomic_write_text, script_logging

log = script_logging(snakemake)
table = job_table(snakemake.params.root)
totals = run_totals(table)
with open(snakemake.input.reference, encoding="utf-8") as f:
    reference = json.load(f)
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
atomic_write_text(snakemake.output.md, job_markdown(table, totals, snakemake.rule, reference))
log.info("%d jobs, %.1f s of job time = %.0f reference Choleskys (n=%d, %.3f s)", totals["jobs"], totals["wall_s"],
         totals["wall_s"] / reference["cholesky_s"], reference["cholesky_n"], reference["cholesky_s"])
