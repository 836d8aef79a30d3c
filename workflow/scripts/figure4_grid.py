"""Figure 4 data: profiled log likelihood and RMSE over a (hyperparameter, noise ratio) grid, one kernel."""
import json

import numpy as np
from threadpoolctl import threadpool_limits

from data_synth.exr import read_values
from gpstudy.datasets import load_sample_sets, require_learnable
from gpstudy.evaluator import SharedEvaluator
from gpstudy.io import atomic_savez, script_logging
from gpstudy.grids import grid_around, grid_evaluate

log = script_logging(snakemake)
p, kernel = snakemake.params, snakemake.wildcards.kernel
require_learnable(snakemake.input.info, "learning.figure4.scene")
meta_recs = json.loads(open(snakemake.input.learned).read())
recs = [r for r in meta_recs["records"] if r["scene"] == p.scene and r["r"] == 0]
bounds = meta_recs["meta"]["bounds"]
values, ratios = grid_around(recs, bounds, p.grid)
with threadpool_limits(snakemake.threads):
    maps = {p.scene: read_values(snakemake.input.scene, p.value)}
    data = load_sample_sets([snakemake.input.samples], maps, p.eval_resolution, **p.metrics)
    ev = SharedEvaluator(kernel, data, mean=p.mean)
    g = grid_evaluate(ev, values, ratios, progress=lambda i, a: log.info("row %d of %d done", i, a))
opt = {r["criterion"]: (r["value"], r["noise_ratio"]) for r in recs}
atomic_savez(snakemake.output[0], **{k: (v[..., 0] if v.ndim == 3 else v) for k, v in g.items()},
             param=recs[0]["param"], kernel=kernel, scene=p.scene, n=data.n,
             bounds_value=np.array(bounds[recs[0]["param"]]), bounds_noise_ratio=np.array(bounds["noise_ratio"]),
             **{f"{c}_optimum": np.array(v) for c, v in opt.items()})
log.info("%s: %d x %d grid on %s N=%d", kernel, len(values), len(ratios), p.scene, data.n)
log.info("%s", ev.work_summary())
