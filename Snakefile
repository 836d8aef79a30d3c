# Reproduction of Marques, Bouville, Bouatouch, "Gaussian Process for Radiance
# Functions on the S^2 Sphere" (CGF 2022). See README.md.
#
#   snakemake --cores all                               paper scale (config.yaml)
#   snakemake --configfile config.smoke.yaml --cores 2  toy scale (CI)
#   snakemake reports/table2.md                         one target and what it needs

configfile: "config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/scenes.smk"
include: "workflow/rules/sampling.smk"


for _stage in ("spectral", "learning", "regression", "sh_study", "report"):
    if os.path.exists(os.path.join(workflow.basedir, "workflow", "rules", f"{_stage}.smk")):

        include: f"workflow/rules/{_stage}.smk"


rule all:
    input:
        ALL_TARGETS,
    default_target: True
