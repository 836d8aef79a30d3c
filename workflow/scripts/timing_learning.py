"""The learner's time against its likelihood gap to a continuous optimum, and scikit-learn's
(gpstudy.timing.learning_rows): results/timing/learning.{csv,json}."""
import time

import pandas as pd
from threadpoolctl import threadpool_limits

from gpstudy import timing
from gpstudy.datasets import load_sample_sets
from gpstudy.io import atomic_write_json, atomic_write_text, provenance, script_logging

log = script_logging(snakemake)
p = snakemake.params
t0 = time.perf_counter()
with threadpool_limits(snakemake.threads):
    data = {n: load_sample_sets([f for f in snakemake.input.samples if f"/N{n}_r0." in f]) for n in p.ns}
    rows = timing.learning_rows(data, [tuple(s) for s in p.settings], tuple(p.noise_ratio_bounds),
                                timing.Repeats(p.repeats["repeats"], p.repeats["budget_seconds"]), log=log.info)
    info = timing.run_info(snakemake.threads, p.repeats, time.perf_counter() - t0)
atomic_write_text(snakemake.output.csv, pd.DataFrame(rows).to_csv(index=False))
atomic_write_json(snakemake.output.json, {**info, "provenance": provenance(snakemake.config)})
log.info("%d rows in %.1f s", len(rows), info["seconds"])
