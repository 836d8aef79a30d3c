"""Er of the GP at fixed n over a grid of (v, sn') settings, IPI and each scene's MLE setting."""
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
sw = c["setting_sweep"]
param = next(iter(c["hyper"]))
learned = sh_setting.learned_settings(snakemake.input.learned, p.scenes)
lookups = [EquirectLookup(read_values(p.scene_maps[s], value=p.value)) for s in p.scenes]
study = sh_setting.study_from_config(c, lookups, sh_setting.load_references(p.references, p.scenes), p.seed)
settings = sh_setting.setting_grid(sw["hyper"][param], sw["noise_ratio"], include=[(c["hyper"][param], c["noise_ratio"])])
res = sh_setting.sweep(study, settings, sw["n"], c["table_degrees"], own=learned,
                       log=log.info)
atomic_savez(snakemake.output[0], scenes=np.array(p.scenes), param=param,
             paper=np.array([c["hyper"][param], c["noise_ratio"]], float),
             provenance=json.dumps(provenance(p.config)), **res)
log.info("sweep: %d settings x %d n x %d scenes x %d degrees", len(settings), len(res["n"]), len(p.scenes), len(res["L"]))
