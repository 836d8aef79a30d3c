# Memory (mem_mb, MB) and runtime (minutes) of each rule's jobs, what a scheduler such as SLURM
# allocates (workflow/rules/common.smk, job_resources). Generated from the benchmark: files of a
# paper-scale run (config.yaml) by tools/resources_from_benchmarks.py, with the margins of
# gpreport/job_resources.py; by_n: at each N of a rule with one job per N. A config larger than
# config.yaml in anything but N (more scenes, rotations, finer maps) needs a new measurement.
claims: {mem_mb: 800, runtime: 5}
claims_by_condition: {mem_mb: 700, runtime: 5}
claims_learning: {mem_mb: 700, runtime: 5}
claims_sh: {mem_mb: 700, runtime: 5}
condition_claims: {mem_mb: 1300, runtime: 74}
condition_config: {mem_mb: 700, runtime: 5}
contact_sheet: {mem_mb: 800, runtime: 5}
eq36: {mem_mb: 800, runtime: 5}
figure1: {mem_mb: 700, runtime: 5}
figure3: {mem_mb: 800, runtime: 5}
figure4: {mem_mb: 700, runtime: 5}
figure4_grid: {mem_mb: 700, runtime: 5}
figure5: {mem_mb: 1200, runtime: 5}
figure6: {mem_mb: 800, runtime: 5}
findings: {mem_mb: 800, runtime: 5}
job_benchmarks: {mem_mb: 700, runtime: 5}
learn:
  by_n:
    500: {mem_mb: 1000, runtime: 5}
    1000: {mem_mb: 1300, runtime: 5}
    2000: {mem_mb: 1900, runtime: 5}
    4000: {mem_mb: 3200, runtime: 10}
machine_reference: {mem_mb: 1200, runtime: 5}
paper_setting: {mem_mb: 700, runtime: 5}
provenance: {mem_mb: 700, runtime: 5}
reconstruct:
  by_n:
    500: {mem_mb: 1000, runtime: 5}
    1000: {mem_mb: 1000, runtime: 5}
    2000: {mem_mb: 1100, runtime: 5}
    4000: {mem_mb: 1500, runtime: 5}
reconstruct_paper_setting:
  by_n:
    4000: {mem_mb: 1500, runtime: 5}
rotation: {mem_mb: 1100, runtime: 5}
sample: {mem_mb: 700, runtime: 5}
samples_needed: {mem_mb: 700, runtime: 5}
scene: {mem_mb: 900, runtime: 5}
scene_statistics: {mem_mb: 700, runtime: 5}
scene_statistics_report: {mem_mb: 700, runtime: 5}
search_evaluations: {mem_mb: 700, runtime: 5}
sh_errors: {mem_mb: 1600, runtime: 8}
sh_reference: {mem_mb: 800, runtime: 5}
sh_reference_error: {mem_mb: 700, runtime: 5}
sh_setting: {mem_mb: 800, runtime: 5}
sh_setting_learned: {mem_mb: 700, runtime: 5}
sh_setting_search: {mem_mb: 1400, runtime: 5}
sh_setting_sweep: {mem_mb: 900, runtime: 5}
stress: {mem_mb: 3500, runtime: 37}
stress_report: {mem_mb: 700, runtime: 5}
support_profile:
  by_n:
    500: {mem_mb: 700, runtime: 5}
    1000: {mem_mb: 700, runtime: 5}
    2000: {mem_mb: 700, runtime: 5}
    4000: {mem_mb: 700, runtime: 5}
table2: {mem_mb: 700, runtime: 5}
table3: {mem_mb: 800, runtime: 5}
timing_learning: {mem_mb: 800, runtime: 5}
timing_regression: {mem_mb: 1100, runtime: 5}
timing_report: {mem_mb: 900, runtime: 5}
timing_sh: {mem_mb: 2300, runtime: 6}
