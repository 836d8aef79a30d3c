"""Samples needed by GP, IPI and least squares to reach each target Er, at the table degrees."""
import numpy as np

from gpreport import sh_tables
from gpstudy.io import atomic_write_text, script_logging

log = script_logging(snakemake)
res = dict(np.load(snakemake.input.study))
table = sh_tables.samples_needed_table(res, list(res["scenes"]), snakemake.params.degrees)
atomic_write_text(snakemake.output.csv, table.to_csv(index=False))
n_min, n_max = int(res["lattice"][0]), int(res["lattice"][-1])
atomic_write_text(snakemake.output.md, sh_tables.samples_markdown(table, n_min, n_max)
                  + sh_tables.band_limit_note(res, list(res["scenes"])))
log.info("samples needed: %d rows", len(table))
