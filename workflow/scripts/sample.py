"""Sample job: values of one scene at every rotated Fibonacci set (N, r).

Each file names its dataset (scene, n, r) for gpstudy.datasets.load_sample_sets. A degenerate
scene's files hold its luminance whatever `value` says (no study reads them, and the log
luminance of a black map is undefined).
"""
from data_synth.exr import read_rgb, read_values
from gpcore.equirect import EquirectLookup, luminance
from gpcore.sphere import rotated_fibonacci_set
from gpstudy.datasets import read_scene_info
from gpstudy.io import atomic_savez, script_logging

log = script_logging(snakemake)
p, scene = snakemake.params, snakemake.wildcards.scene
degenerate = read_scene_info([snakemake.input.info])[scene]["degenerate"]
values = luminance(read_rgb(snakemake.input.exr)) if degenerate else read_values(snakemake.input.exr, p.value)
lookup = EquirectLookup(values)
for f in p.files:
    dirs, rotation = rotated_fibonacci_set(f["n"], p.seed, f["r"])
    atomic_savez(f["path"], scene=scene, n=f["n"], r=f["r"], dirs=dirs, values=lookup(dirs), rotation=rotation,
                 seed=p.seed)
log.info("%s: %d sample sets (N, r) written%s", scene, len(p.files), " (degenerate: luminance)" if degenerate else "")
