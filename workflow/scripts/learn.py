"""Learn job: (ls or sg, noise ratio) of every scene x rotation at one (kernel, N), by each configured criterion.

One factorisation per hyperparameter point serves all datasets (gpstudy.learning). With
learning.cache, the records of every dataset already learned with the same data and settings are
reused from results/learning/cache/{kernel}/N{n}/ (gpstudy.learning_cache) and only the others are
searched; the cache lies outside the rule's outputs, which Snakemake deletes before a rerun.
"""
import numpy as np
from threadpoolctl import threadpool_limits

from data_synth.exr import read_values
from gpstudy.datasets import degenerate_scenes, load_sample_sets, read_scene_info
from gpstudy.evaluator import SharedEvaluator
from gpstudy.io import atomic_savez, atomic_write_json, provenance, script_logging
from gpstudy.learning import RMSE_CRITERIA, learn
from gpstudy.learning_cache import LearningCache

log = script_logging(snakemake)
p, kernel = snakemake.params, snakemake.wildcards.kernel
with threadpool_limits(snakemake.threads):
    skipped = degenerate_scenes(read_scene_info(snakemake.input.info))  # scene -> why it is left out
    maps = {s: read_values(f, p.value) for s, f in p.scene_maps.items() if s not in skipped}
    data = load_sample_sets(snakemake.input.samples, maps, p.learning["eval_resolution"], **p.metrics,
                            skip_scenes=skipped)
    log.info("%s N=%d: %d datasets, %d eval pixels", kernel, data.n, data.targets.shape[1], len(data.eval_dirs))
    ev = SharedEvaluator(kernel, data, mean=p.learning["mean"])
    cache = None
    if p.learning["cache"]:
        cache = LearningCache(p.cache_dir, context={"eval_resolution": p.learning["eval_resolution"],
                                                    "metrics": dict(p.metrics)}, log=log)
    res = learn(ev, p.learning["criteria"], noise_ratio_bounds=p.learning["noise_ratio_bounds"],
                grid=p.learning["search"]["grid"],
                levels={"mle": p.learning["search"]["levels"],
                        **dict.fromkeys(RMSE_CRITERIA, p.learning["search"]["rmse_levels"])},
                isolate=None if p.learning["search"]["isolate"] == "none" else p.learning["search"]["isolate"],
                exhaustive=p.learning["search"]["exhaustive"],
                cache=cache, progress=lambda k, a, new: log.info("round %d: %d searches active, %d new points", k, a, new))
log.info("learning cache %s: %d of %d datasets reused, %d searched",
         "on" if cache else "off", res.meta["cache"]["reused"], res.meta["datasets"], res.meta["cache"]["searched"])
meta = {**res.meta, "metrics": dict(p.metrics), "scene_scales": data.scales_by_scene(), "skipped_scenes": skipped,
        "provenance": provenance(snakemake.config)}
atomic_write_json(snakemake.output.json, {"meta": meta, "records": res.records})
searched = res.meta["cache"]["searched_datasets"]  # the points' columns: the datasets this job searched
atomic_savez(snakemake.output.points, **res.memo_arrays(), scenes=np.array([s for s, _ in searched], dtype=str),
             rs=np.array([r for _, r in searched], dtype=int))
log.info("%d unique points, %d factorisations, %d RMSE passes, %.1f s (%.2f s per dataset); %d of %d flagged",
         meta["unique_points"], meta["factorizations"], meta["rmse_passes"], meta["seconds"],
         meta["seconds_per_dataset"], sum(r["flagged"] for r in res.records), len(res.records))
log.info("seconds by step: %s", ", ".join(f"{k} {v:.1f}" for k, v in meta["seconds_by_step"].items()))
log.info("factorised in half-turn blocks: %s (%d points whole for jitter); %d band forms, %d shifts from them, "
         "%d RMSE points fetched with their rows, %d served", meta["half_turn"], meta["half_turn_fallbacks"],
         meta["band_forms"], meta["shift_factors"], meta["rmse_prefetched_points"], meta["rmse_prefetch_served"])
