"""conditions/<name>/config.yaml: the derived config of one data condition (conditions.smk), as YAML."""
import yaml

from gpstudy.io import atomic_write_text, script_logging

log = script_logging(snakemake)
header = (f"# Derived by workflow/rules/conditions.smk for the data condition {snakemake.wildcards.condition!r}:\n"
          "# the run's config, conditions.scale merged in, then the condition's overlay. Do not edit: rewritten\n"
          "# whenever one of them changes.\n")
atomic_write_text(snakemake.output[0], header + yaml.safe_dump(snakemake.params.config, sort_keys=True))
log.info("wrote %s", snakemake.output[0])
