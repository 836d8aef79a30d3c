"""Scene job: generate a procedural map or validate a user's map; write EXR + preview."""
from data_synth import exr, preview, scenes
from gpstudy.io import script_logging

log = script_logging(snakemake)
spec, res = snakemake.params.spec, snakemake.params.resolution
if "path" in spec:
    log.info("reading user map %s", spec["path"])
    rgb = exr.read_rgb(spec["path"])
else:
    log.info("generating %s at %dx%d (seed %d)", spec["kind"], res["width"], res["height"], spec["seed"])
    rgb = scenes.generate(spec["kind"], res["width"], res["height"], spec["seed"], spec["params"])
exr.write_exr(snakemake.output.exr, rgb)
preview.write_preview(rgb, snakemake.output.preview)
log.info("wrote %s (%dx%d)", snakemake.output.exr, rgb.shape[1], rgb.shape[0])
