"""Reference SH coefficients of every scene (QMC IPI, Section 5.3) and each reference's own error.

One pass over the QMC points for all scenes: the basis at each point, the costly part,
is built once and projected against every scene's values (a (m, S) lookup).
"""
import json
import time

import numpy as np
from threadpoolctl import threadpool_limits

from data_synth.exr import read_values
from gpcore import metrics, sh
from gpcore.equirect import EquirectLookup
from gpstudy.io import atomic_savez, provenance, script_logging

log = script_logging(snakemake)
threadpool_limits(snakemake.threads)  # BLAS and OpenMP (sphericart) threads = the rule's threads
p = snakemake.params
maps = [read_values(p.scene_maps[s], value=p.value) for s in p.scenes]
lookups = [EquirectLookup(v) for v in maps]
t0 = time.perf_counter()
refs = sh.reference_coefficients(lambda d: np.column_stack([f(d) for f in lookups]), p.lmax, n=p.samples)
seconds = time.perf_counter() - t0
log.info("%d scenes: %d QMC samples to L=%d in %.1f s", len(maps), p.samples, p.lmax, seconds)
for scene, values, ref in zip(p.scenes, maps, refs.T):  # maps and refs follow p.scenes
    t1 = time.perf_counter()
    exact = sh.equirect_quadrature_coefficients(values, p.lmax, nodes=p.nodes)
    # an all-black map has no energy: Er (eq 39) is undefined there, not divided by its zero norm
    er = metrics.error_ratio_curves(ref, exact) if np.any(exact) else np.full(p.lmax + 1, np.nan)
    atomic_savez(p.references[scene], scene=scene, coefficients=ref, exact=exact, er_reference=er, n=p.samples,
                 seconds_reference=seconds / len(maps), seconds_exact=time.perf_counter() - t1,
                 provenance=json.dumps(provenance(p.config)))
    log.info("%s: exact quadrature %.1f s; max Er(reference) over L = %.3g", scene, time.perf_counter() - t1, er[1:].max())
