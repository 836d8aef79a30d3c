"""The Figure 6 search (GP and IPI at the table degrees) for every scene with its own MLE setting."""
import json

import numpy as np
from threadpoolctl import threadpool_limits

from data_synth.exr import read_values
from gpcore.equirect import EquirectLookup
from gpstudy import sh_setting
from gpstudy.io import atomic_savez, provenance, script_logging

log = script_logging(snakemake)
threadpool_limits(snakemake.threads)  # BLAS and OpenMP (sphericart) threads = the rule's threads
p, c = snakemake.params, snakemake.params.sh
learned = sh_setting.learned_settings(snakemake.input.learned, p.scenes)
refs = sh_setting.load_references(p.references, p.scenes)
results = []
for s, scene in enumerate(p.scenes):
    value, noise_ratio = learned[s]
    lookup = EquirectLookup(read_values(p.scene_maps[scene], value=p.value))
    study = sh_setting.study_from_config(c, [lookup], refs[:, [s]], p.seed)
    study = sh_setting.with_setting(study, study.kernel.with_value(value), noise_ratio)
    results.append(sh_setting.search_gp(study, c["n_min"], c["n_max"], c["n_tolerance"], c["targets"],
                                            c["table_degrees"], log=lambda msg: log.info("%s: %s", scene, msg)))
    log.info("%s with %s=%.4g, sn'=%.4g: %d of %d lattice points evaluated", scene, study.kernel.param, value,
             noise_ratio, len(results[-1]["evaluated_n"]), len(results[-1]["lattice"]))
atomic_savez(snakemake.output[0], scenes=np.array(p.scenes), settings=learned,
             provenance=json.dumps(provenance(p.config)), **sh_setting.stack_scenes(results))
