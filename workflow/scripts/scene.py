"""Scene job: generate a procedural map or validate a user's map; write EXR + preview."""
from data_synth import exr, preview, scenes
from gpcore.band_limit import prefilter, resample
from gpstudy.io import script_logging

log = script_logging(snakemake)
spec, res = snakemake.params.spec, snakemake.params.resolution
if "path" in spec:
    log.info("reading user map %s", spec["path"])
    rgb = exr.read_rgb(spec["path"])
else:
    log.info("generating %s at %dx%d (seed %d)", spec["kind"], res["width"], res["height"], spec["seed"])
    rgb = scenes.generate(spec["kind"], res["width"], res["height"], spec["seed"], spec["params"])
# the scene's own band limit, applied here so that every later stage reads the same map
if "resample" in spec:
    rgb = resample(rgb, spec["resample"]["height"])
    log.info("resampled to %dx%d", rgb.shape[1], rgb.shape[0])
if "prefilter" in spec:
    rgb = prefilter(rgb, spec["prefilter"]["kind"], spec["prefilter"]["degrees"])
    log.info("prefiltered: %s, %g degrees", spec["prefilter"]["kind"], spec["prefilter"]["degrees"])
exr.write_exr(snakemake.output.exr, rgb)
preview.write_preview(rgb, snakemake.output.preview)
log.info("wrote %s (%dx%d)", snakemake.output.exr, rgb.shape[1], rgb.shape[0])
