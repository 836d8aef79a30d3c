"""Sample job: values of one scene at every rotated Fibonacci set (N, r).

Each file names its dataset (scene, n, r) for gpstudy.datasets.load_sample_sets.
"""
from data_synth.exr import read_values
from gpcore.equirect import EquirectLookup
from gpcore.sphere import rotated_fibonacci_set
from gpstudy.io import atomic_savez, script_logging

log = script_logging(snakemake)
p, scene = snakemake.params, snakemake.wildcards.scene
lookup = EquirectLookup(read_values(snakemake.input[0], p.value))
for f in p.files:
    dirs, rotation = rotated_fibonacci_set(f["n"], p.seed, f["r"])
    atomic_savez(f["path"], scene=scene, n=f["n"], r=f["r"], dirs=dirs, values=lookup(dirs), rotation=rotation,
                 seed=p.seed)
log.info("%s: %d sample sets (N, r) written", scene, len(p.files))
