"""Run time against Er (eq 39) of the four SH routes (gpstudy.timing.sh_rows): results/timing/sh.{csv,json}."""
import time

import pandas as pd
from threadpoolctl import threadpool_limits

from data_synth.exr import read_values
from gpcore import kernels
from gpcore.equirect import EquirectLookup
from gpstudy import timing
from gpstudy.io import atomic_write_json, atomic_write_text, provenance, read_sh_reference, script_logging

log = script_logging(snakemake)
p, c = snakemake.params, snakemake.params.sh


t0 = time.perf_counter()
with threadpool_limits(snakemake.threads):
    lookups = {s: EquirectLookup(read_values(p.scene_maps[s], value=p.value)) for s in p.scene_maps}
    rows = timing.sh_rows(kernels.make(c["kernel"], **c["hyper"]), c["noise_ratio"], lookups,
                          {s: read_sh_reference(p.references[s], s) for s in lookups}, p.ns, c["table_degrees"],
                          c["lsq_regularization"], timing.Repeats(p.repeats["repeats"], p.repeats["budget_seconds"]),
                          log=log.info)
    info = timing.run_info(snakemake.threads, p.repeats, time.perf_counter() - t0)
atomic_write_text(snakemake.output.csv, pd.DataFrame(rows).to_csv(index=False))
atomic_write_json(snakemake.output.json, {**info, "provenance": provenance(snakemake.config)})
log.info("%d rows in %.1f s; %s", len(rows), info["seconds"], timing.machine_line(info["machine"]))
