"""One table of every job: reports/job_benchmarks.{csv,md} from results/benchmarks/<rule>/*.tsv."""
from gpreport.job_benchmarks import job_markdown, job_table, run_totals
from gpstudy.io import atomic_write_text, script_logging

log = script_logging(snakemake)
table = job_table(snakemake.params.root)
totals = run_totals(table)
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
atomic_write_text(snakemake.output.md, job_markdown(table, totals, snakemake.rule))
log.info("%d jobs, %.1f s of job time", totals["jobs"], totals["wall_s"])
