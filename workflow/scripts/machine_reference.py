"""The run's reference operations (a Cholesky of n = 4000, a pure-Python loop) for the table of every job."""
from threadpoolctl import threadpool_limits

from gpstudy.io import atomic_write_json, script_logging
from gpstudy.timing import Repeats, machine_reference

log = script_logging(snakemake)
with threadpool_limits(snakemake.threads):
    ref = machine_reference(Repeats(snakemake.params.repeats, budget=60.0))
atomic_write_json(snakemake.output.json, ref)
log.info("Cholesky n=%d: %.3f s; Python loop of %d additions: %.3f s; %s", ref["cholesky_n"], ref["cholesky_s"],
         ref["python_loop_count"], ref["python_loop_s"], ref["machine"]["cpu"])
