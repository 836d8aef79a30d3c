"""Scene job: generate a procedural map or validate a user's map; write EXR + preview + whether it is degenerate."""
from data_synth import exr, preview, scenes
from gpcore.band_limit import prefilter, resample
from gpcore.equirect import luminance
from gpcore.values import degenerate_reason
from gpstudy.io import atomic_write_json, script_logging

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
reason = degenerate_reason(luminance(rgb))
if reason is not None:
    log.warning("scene %s is DEGENERATE: %s; the learning and the regression skip it, the SH study keeps it",
                snakemake.wildcards.scene, reason)
exr.write_exr(snakemake.output.exr, rgb)
preview.write_preview(rgb, snakemake.output.preview)
atomic_write_json(snakemake.output.info, {"scene": snakemake.wildcards.scene, "degenerate": reason is not None,
                                          "reason": reason})
log.info("wrote %s (%dx%d)", snakemake.output.exr, rgb.shape[1], rgb.shape[0])
