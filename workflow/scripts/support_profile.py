"""Support-profile job (Table 3 rule, kp0/kp1): best noise ratio and objectives at fixed supports."""
import numpy as np
from threadpoolctl import threadpool_limits

from data_synth.exr import read_values
from gpstudy.datasets import degenerate_scenes, load_sample_sets, read_scene_info
from gpstudy.evaluator import SharedEvaluator
from gpstudy.io import atomic_savez, script_logging
from gpstudy.grids import support_profile

log = script_logging(snakemake)
p, kernel = snakemake.params, snakemake.wildcards.kernel
lo, hi = p.learning["noise_ratio_bounds"]
ratios = np.exp(np.linspace(np.log(lo), np.log(hi), p.learning["table3"]["noise_ratios"]))
with threadpool_limits(snakemake.threads):
    skipped = degenerate_scenes(read_scene_info(snakemake.input.info))  # scene -> why it is left out
    maps = {s: read_values(f, p.value) for s, f in p.scene_maps.items() if s not in skipped}
    data = load_sample_sets(snakemake.input.samples, maps, p.learning["eval_resolution"], **p.metrics,
                            skip_scenes=skipped)
    ev = SharedEvaluator(kernel, data, mean=p.learning["mean"])
    prof = support_profile(ev, p.learning["table3"]["supports"], ratios, p.learning["criteria"])
scenes, rs = zip(*data.labels)
atomic_savez(snakemake.output[0], **prof, scenes=np.array(scenes), rs=np.array(rs), n=data.n, kernel=kernel,
             skipped_scenes=np.array(sorted(skipped), dtype=str))
log.info("%s N=%d: %d supports x %d noise ratios for %d datasets", kernel, data.n, len(prof["v"]), len(ratios), len(rs))
log.info("%s", ev.work_summary())
