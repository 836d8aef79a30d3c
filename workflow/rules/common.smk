# Shared set-up: config validation (defaults filled in), file names, scene specs, resource
# formulas, target list.
import hashlib
import os

import yaml

from snakemake.logging import logger
from snakemake.utils import min_version, update_config, validate

min_version("9.0")

#: the paper-scale configuration, used when no --configfile is given
DEFAULT_CONFIGFILE = "config.yaml"


def config_files():
    """The config files of this run: those given with --configfile (in order), else config.yaml.

    A config file given on the command line *replaces* the default one: the
    Snakefile has no ``configfile:`` directive, because Snakemake deep-merges
    a ``--configfile`` into it, so a user's scene list would be added to the
    eight default scenes. Keys a file leaves out take the schema's defaults.
    """
    given = [os.path.relpath(p) for p in workflow.config_settings.configfiles]
    return given or [os.path.relpath(os.path.join(workflow.basedir, DEFAULT_CONFIGFILE))]


if not workflow.config_settings.configfiles:
    # no --configfile: config.yaml, with any --config KEY=VALUE on top
    _default = yaml.safe_load(open(config_files()[0]))
    update_config(_default, config)
    config.clear()
    config.update(_default)

validate(config, schema="../schemas/config.schema.yaml", set_default=True)


def canonical(obj):
    """``obj`` with every mapping's keys sorted, recursively.

    Snakemake compares a job's params with the previous run's including key
    order, so params built from the config go through this: reordering keys in
    a config file must not rerun anything.
    """
    if isinstance(obj, dict):
        return {k: canonical(obj[k]) for k in sorted(obj)}
    if isinstance(obj, (list, tuple)):
        return [canonical(v) for v in obj]
    return obj


def _check_config(cfg):
    """Checks JSON Schema cannot express; each error names the key."""
    errors = []
    for key in ("resolution",):
        res = cfg[key]
        if res["width"] != 2 * res["height"]:
            errors.append(f"{key}: width must be 2 x height for an equirect map, got {res['width']}x{res['height']}")
    for name, spec in cfg["scenes"].items():
        if "path" in spec and not os.path.isfile(spec["path"]):
            errors.append(f"scenes.{name}.path: no such file {spec['path']!r}")
        if "kind" in spec:
            from data_synth.scenes import default_params

            unknown = sorted(set(spec.get("params", {})) - set(default_params(spec["kind"])))
            if unknown:
                errors.append(
                    f"scenes.{name}.params: unknown parameter(s) {unknown} for kind {spec['kind']!r}; "
                    f"known: {sorted(default_params(spec['kind']))}"
                )
    # the sections that show one scene (and, but for the rotation check, one of the sampled N)
    shown = {
        "learning.figure4": cfg["learning"]["figure4"],
        "regression": cfg["regression"],
        "sh_study.rotation_check": cfg["sh_study"]["rotation_check"],
    }
    for keyname, sub in shown.items():
        _resolve_scene(cfg, keyname, sub, errors)
    for keyname in ("learning.figure4", "regression"):
        _resolve_n(cfg, keyname, shown[keyname], errors)
    lo, hi = cfg["learning"]["noise_ratio_bounds"]
    if not lo < hi:
        errors.append(f"learning.noise_ratio_bounds: lower {lo} must be below upper {hi}")
    stats = cfg["scene_statistics"]
    lo, hi = stats["slope_range"]
    if not (lo < hi <= stats["lmax"] and stats["high_from"] <= stats["lmax"]):
        errors.append(f"scene_statistics: need slope_range low < high <= lmax and high_from <= lmax, got "
                      f"slope_range {stats['slope_range']}, high_from {stats['high_from']}, lmax {stats['lmax']}")
    sh = cfg["sh_study"]
    if not sh["n_min"] < sh["n_max"]:
        errors.append(f"sh_study.n_min ({sh['n_min']}) must be below sh_study.n_max ({sh['n_max']})")
    if errors:
        raise ValueError("invalid configuration:\n  " + "\n  ".join(errors))


def _resolve_scene(cfg, keyname, sub, errors):
    """``sub["scene"]``: null means arch if configured (the paper's Figures 4 and 5), else the first scene."""
    if sub.get("scene") is None:
        sub["scene"] = "arch" if "arch" in cfg["scenes"] else next(iter(cfg["scenes"]))
    if sub["scene"] not in cfg["scenes"]:
        errors.append(f"{keyname}.scene: {sub['scene']!r} is not a configured scene")


def _resolve_n(cfg, keyname, sub, errors):
    """``sub["n"]``: null means the largest N; it must be one of sampling.n (its sample files exist)."""
    if sub.get("n") is None:
        sub["n"] = max(cfg["sampling"]["n"])
    if sub["n"] not in cfg["sampling"]["n"]:
        errors.append(f"{keyname}.n: {sub['n']} is not one of sampling.n {cfg['sampling']['n']}")


_check_config(config)
# canonical key order everywhere (see canonical): reordering a config file reruns nothing
for _key in list(config):
    config[_key] = canonical(config[_key])

SCENES = list(config["scenes"])
logger.info(f"config: {', '.join(config_files())}; {len(SCENES)} scene(s): {', '.join(SCENES)}")
NS = list(config["sampling"]["n"])
ROTATIONS = list(range(config["sampling"]["rotations"]))

# Final outputs; every stage's .smk appends its own.
ALL_TARGETS = []


wildcard_constraints:
    scene="|".join(SCENES),
    n=r"\d+",
    r=r"\d+",


# ---- file names: one pattern per kind of file. Scripts pair files with scenes by these names
# (the dicts below) or by what the files store, never by the order of an input list.


def scene_map(scene):
    """The float32 RGB OpenEXR map of ``scene`` (scene rule)."""
    return f"resources/scenes/{scene}.exr"


def sample_file(scene, n, r):
    """The samples of ``scene`` at the Fibonacci set of N = n under rotation r (sample rule).

    The file stores its ``scene``, ``n`` and ``r`` too (gpstudy.datasets.load_sample_sets reads them).
    """
    return f"results/samples/{scene}/N{n}_r{r}.npz"


SCENE_MAPS = {s: scene_map(s) for s in SCENES}  # scene -> map file


def scene_statistics_file(scene):
    """The luminance statistics of ``scene`` (scene_statistics rule); the file names its scene."""
    return f"results/scenes/statistics/{scene}.json"


def scene_spec(wildcards):
    """The job's scene's config entry with its texture seed resolved (canonical key order)."""
    spec = dict(config["scenes"][wildcards.scene])
    if "kind" in spec:
        spec.setdefault("params", {})
        spec.setdefault("seed", scene_seed(wildcards.scene))
    return canonical(spec)


def scene_seed(scene):
    """Per-scene texture seed: stable function of the master seed and the name."""
    digest = hashlib.sha256(f"{config['seed']}:{scene}".encode()).hexdigest()
    return int(digest[:8], 16)


def scene_input(wildcards):
    """A user map is an input of its scene job (so editing the file reruns it)."""
    spec = config["scenes"][wildcards.scene]
    return [spec["path"]] if "path" in spec else []


def scene_sample_files(wildcards):
    """The sample rule's outputs by name: ``[{"n", "r", "path"}]`` for every (N, r) of the job's scene."""
    return [{"n": n, "r": r, "path": sample_file(wildcards.scene, n, r)} for n in NS for r in ROTATIONS]


# ---- learning stage helpers (learning.smk, regression.smk)


def samples_of_n(wildcards):
    """Sample files of every scene and rotation at the job's N.

    The files name their datasets; this order (scene-major) only sets the
    order of the datasets, and so of the records, in the job's outputs.
    """
    return [sample_file(s, wildcards.n, r) for s in SCENES for r in ROTATIONS]


def largest_n_first(wildcards):
    """Job priority N: the cost grows ~N^3, so no big job should start last."""
    return int(wildcards.n)


# ---- resources: memory in MB and runtime in minutes of the costly jobs. Each runtime is an
# estimate at N = REFERENCE_N scaled by N^3 (factorisations) or N (prediction).

REFERENCE_N = 4000
RECONSTRUCT_CACHE_BYTES = 1e9  # the reconstruct job's cache of cross distances (SharedEvaluator)


def _pixels(res):
    return res["width"] * res["height"]


def _mem_mb(nbytes):
    """``nbytes`` of arrays in MB plus 800 MB for the interpreter and libraries."""
    return int(nbytes / 1e6) + 800


def _runtime(minutes):
    """The estimate ``minutes`` plus 5, at least 10."""
    return max(10, int(minutes) + 5)


def learn_mem_mb(wildcards):
    """Cached cross distances (8 P n bytes per rotation) + six n x n matrices."""
    n = int(wildcards.n)
    return _mem_mb(8 * _pixels(config["learning"]["eval_resolution"]) * n * len(ROTATIONS) + 6 * 8 * n * n)


def learn_runtime(wildcards):
    """An hour at N = REFERENCE_N, ~N^3."""
    return _runtime(60 * (int(wildcards.n) / REFERENCE_N) ** 3)


def figure4_grid_mem_mb(wildcards):
    """Cross distances of one dataset (8 P n bytes) + four n x n matrices, at learning.figure4.n."""
    n = config["learning"]["figure4"]["n"]
    return _mem_mb(8 * _pixels(config["learning"]["eval_resolution"]) * n + 4 * 8 * n**2)


def figure4_grid_runtime(wildcards):
    """3 minutes per point of the grid x grid at N = REFERENCE_N, ~N^3."""
    f4 = config["learning"]["figure4"]
    return _runtime(3 * f4["grid"] ** 2 * (f4["n"] / REFERENCE_N) ** 3)


def reconstruct_mem_mb(wildcards):
    """The cross-distance cache + six n x n matrices."""
    return _mem_mb(RECONSTRUCT_CACHE_BYTES + 6 * 8 * int(wildcards.n) ** 2)


def reconstruct_runtime(wildcards):
    """20 minutes at N = REFERENCE_N, ~N."""
    return _runtime(20 * int(wildcards.n) / REFERENCE_N)
