"""Sample job: values of one scene at every rotated Fibonacci set (N, r)."""
from data_synth.exr import read_values
from gpcore.equirect import EquirectLookup
from gpcore.sphere import rotated_fibonacci_set
from gpstudy.io import atomic_savez, script_logging

log = script_logging(snakemake)
p = snakemake.params
lookup = EquirectLookup(read_values(snakemake.input[0], p.value))
outputs = iter(snakemake.output)
for n in p.ns:
    for r in p.rotations:
        dirs, rotation = rotated_fibonacci_set(n, p.seed, r)
        atomic_savez(next(outputs), dirs=dirs, values=lookup(dirs), rotation=rotation, n=n, r=r, seed=p.seed)
    log.info("N=%d: %d rotations sampled", n, len(p.rotations))
