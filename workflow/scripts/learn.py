"""Learn job: (ls or sg, noise ratio) of every scene x rotation at one (kernel, N), by each configured criterion.

One factorisation per hyperparameter point serves all datasets (gpstudy.learning).
"""
from threadpoolctl import threadpool_limits

from data_synth.exr import read_values
from gpstudy.datasets import degenerate_scenes, load_sample_sets, read_scene_info
from gpstudy.evaluator import SharedEvaluator
from gpstudy.io import atomic_savez, atomic_write_json, provenance, script_logging
from gpstudy.learning import RMSE_CRITERIA, learn

log = script_logging(snakemake)
p, kernel = snakemake.params, snakemake.wildcards.kernel
with threadpool_limits(snakemake.threads):
    skipped = degenerate_scenes(read_scene_info(snakemake.input.info))  # scene -> why it is left out
    maps = {s: read_values(f, p.value) for s, f in p.scene_maps.items() if s not in skipped}
    data = load_sample_sets(snakemake.input.samples, maps, p.learning["eval_resolution"], **p.metrics,
                            skip_scenes=skipped)
    log.info("%s N=%d: %d datasets, %d eval pixels", kernel, data.n, data.targets.shape[1], len(data.eval_dirs))
    ev = SharedEvaluator(kernel, data, mean=p.learning["mean"])
    res = learn(ev, p.learning["criteria"], noise_ratio_bounds=p.learning["noise_ratio_bounds"],
                grid=p.learning["search"]["grid"],
                levels={"mle": p.learning["search"]["levels"],
                        **dict.fromkeys(RMSE_CRITERIA, p.learning["search"]["rmse_levels"])},
                progress=lambda k, a, new: log.info("round %d: %d searches active, %d new points", k, a, new))
meta = {**res.meta, "metrics": dict(p.metrics), "scene_scales": data.scales_by_scene(), "skipped_scenes": skipped,
        "provenance": provenance(snakemake.config)}
atomic_write_json(snakemake.output.json, {"meta": meta, "records": res.records})
atomic_savez(snakemake.output.points, **res.memo_arrays())
log.info("%d unique points, %d factorisations, %d RMSE passes, %.1f s (%.2f s per dataset); %d of %d flagged",
         meta["unique_points"], meta["factorizations"], meta["rmse_passes"], meta["seconds"],
         meta["seconds_per_dataset"], sum(r["flagged"] for r in res.records), len(res.records))
log.info("seconds by step: %s", ", ".join(f"{k} {v:.1f}" for k, v in meta["seconds_by_step"].items()))
