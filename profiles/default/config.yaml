# Local defaults (2-core machine): used when SNAKEMAKE_PROFILE or --profile points here.
cores: all
rerun-incomplete: true
printshellcmds: false
