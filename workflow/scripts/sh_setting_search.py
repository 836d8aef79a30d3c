"""The Figure 6 search (GP and IPI at the table degrees) for one scene with its own MLE setting."""
import json

import numpy as np
import pandas as pd
from threadpoolctl import threadpool_limits

from data_synth.exr import read_values
from gpcore.equirect import EquirectLookup
from gpstudy import sh_setting
from gpstudy.io import atomic_savez, provenance, script_logging

log = script_logging(snakemake)
threadpool_limits(snakemake.threads)  # BLAS and OpenMP (sphericart) threads = the rule's threads
p, c = snakemake.params, snakemake.params.sh
learned = pd.read_csv(snakemake.input.learned).set_index("scene")
if p.scene not in learned.index:
    raise ValueError(f"{snakemake.input.learned}: no learned setting for scene {p.scene!r}")
value, noise_ratio = float(learned.loc[p.scene, "value"]), float(learned.loc[p.scene, "noise_ratio"])
lookup = EquirectLookup(read_values(snakemake.input.scene, value=p.value))
refs = sh_setting.load_references({p.scene: snakemake.input.reference}, [p.scene])
study = sh_setting.study_from_config(c, [lookup], refs, p.seed)
study = sh_setting.with_setting(study, study.kernel.with_value(value), noise_ratio)
res = sh_setting.search_gp_ipi(study, c["n_min"], c["n_max"], c["n_tolerance"], c["targets"], c["table_degrees"],
                               log=log.info)
atomic_savez(snakemake.output[0], scene=p.scene, value=value, noise_ratio=noise_ratio,
             provenance=json.dumps(provenance(p.config)), **res)
log.info("%s with %s=%.4g, sn'=%.4g: %d of %d lattice points evaluated", p.scene, study.kernel.param, value,
         noise_ratio, len(res["evaluated_n"]), len(res["lattice"]))
