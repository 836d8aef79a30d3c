"""Contact sheet of every scene's tone-mapped map."""
from data_synth import exr, preview
from gpstudy.io import script_logging

log = script_logging(snakemake)
items = [(name, exr.read_rgb(path)) for name, path in snakemake.params.scene_maps.items()]
preview.contact_sheet(items, snakemake.output[0])
log.info("contact sheet of %d scenes -> %s", len(items), snakemake.output[0])
