"""Datasets of many scenes and rotations on one base point set, and the files they come from.

At a given ``N`` every dataset -- scene ``s`` sampled at the rotated Fibonacci
set ``R_r x_i`` -- lives, in the base frame, on the *same* points ``x_i``
(rotations preserve distances), so one factorisation serves all of them
(:class:`gpstudy.evaluator.SharedEvaluator`). :class:`Datasets` holds the
``D`` datasets (targets ``(n, D)``, rotation and ``(scene, r)`` label per
dataset) and, for the RMSE criteria, the world pixel directions of an
equirect evaluation grid, the reference (each dataset's scene there), the
pixel solid angles and each dataset's scene scales (the clamp of
:func:`gpcore.metrics.clamped_rmse` and the floor of
:func:`gpcore.metrics.log_rmse`, from the scene's full-resolution map, so that
learning, reconstruction and Figure 5 measure alike).
:func:`load_sample_sets` builds it from the sample files, which name their own
datasets (:func:`read_sample_file`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from gpcore.equirect import EquirectLookup, pixel_directions, pixel_solid_angles
from gpcore.metrics import DEFAULT_CLAMP_QUANTILE, DEFAULT_LOG_FLOOR, scene_scales
from gpcore.sphere import check_unit_vectors, fibonacci_sphere

__all__ = ["Datasets", "SAMPLE_FIELDS", "eval_grid", "load_sample_sets", "read_sample_file"]


@dataclass(frozen=True)
class Datasets:
    """``D`` datasets on one base point set, with what the RMSE criterion needs.

    ``X`` (n, 3): base-frame directions (the Fibonacci set); ``targets`` (n, D):
    dataset ``d`` observed at world directions ``X @ rotations[d].T``;
    ``labels``: one ``(scene, r)`` per dataset. Optional (all or none):
    ``eval_dirs`` (P, 3) world pixel directions, ``reference`` (P, D) the
    scene of each dataset there, ``weights`` (P,) pixel solid angles,
    ``clamp`` and ``log_floor`` (D,) the scale constants of each dataset's
    scene (:func:`gpcore.metrics.scene_scales`).
    """

    X: np.ndarray
    targets: np.ndarray
    rotations: np.ndarray
    labels: list
    eval_dirs: np.ndarray | None = None
    reference: np.ndarray | None = None
    weights: np.ndarray | None = None
    clamp: np.ndarray | None = None
    log_floor: np.ndarray | None = None

    def __post_init__(self):
        X = check_unit_vectors(self.X, "X")
        n = len(X)
        T = np.asarray(self.targets, dtype=np.float64)
        if T.ndim != 2 or T.shape[0] != n or T.shape[1] == 0:
            raise ValueError(f"targets must have shape ({n}, D) with D >= 1, got {T.shape}")
        if not np.isfinite(T).all():
            raise ValueError(f"targets have {int((~np.isfinite(T)).sum())} non-finite value(s)")
        D = T.shape[1]
        R = np.asarray(self.rotations, dtype=np.float64)
        if R.shape != (D, 3, 3):
            raise ValueError(f"rotations must have shape ({D}, 3, 3), got {R.shape}")
        if len(self.labels) != D:
            raise ValueError(f"labels must have {D} entries, got {len(self.labels)}")
        spread = np.ptp(T, axis=0) <= 1e-12 * np.max(np.abs(T), axis=0)
        if spread.any():
            bad = [self.labels[d] for d in np.flatnonzero(spread)]
            raise ValueError(f"dataset(s) {bad} are constant: the profiled likelihood (eq 25) is unbounded")
        given = [a is not None for a in (self.eval_dirs, self.reference, self.weights, self.clamp, self.log_floor)]
        if any(given) and not all(given):
            raise ValueError("eval_dirs, reference, weights, clamp and log_floor go together: give all or none")
        if all(given):
            P = check_unit_vectors(self.eval_dirs, "eval_dirs")
            ref = np.asarray(self.reference, dtype=np.float64)
            w = np.asarray(self.weights, dtype=np.float64)
            if ref.shape != (len(P), D) or not np.isfinite(ref).all():
                raise ValueError(f"reference must be finite with shape ({len(P)}, {D}), got {ref.shape}")
            if w.shape != (len(P),) or not np.isfinite(w).all() or np.any(w < 0):
                raise ValueError(f"weights must be finite, >= 0, shape ({len(P)},), got {w.shape}")
            for name in ("clamp", "log_floor"):
                a = np.asarray(getattr(self, name), dtype=np.float64)
                ok = np.isfinite(a) | (np.isnan(a) if name == "log_floor" else False)  # NaN: no log RMSE
                if a.shape != (D,) or not ok.all() or (name == "log_floor" and np.any(a <= 0)):
                    raise ValueError(f"{name} must be finite (log_floor > 0 or NaN) with shape ({D},), got {a.shape}")

    @property
    def n(self) -> int:
        return len(self.X)

    @property
    def has_rmse(self) -> bool:
        return self.eval_dirs is not None

    def scales_by_scene(self) -> dict:
        """``{scene: {"clamp": c, "log_floor": e}}``: the scene scales the datasets carry (RMSE data only).

        ``e`` is ``None`` for a scene without a log RMSE (its map's median is not positive).
        """
        if not self.has_rmse:
            raise ValueError("the datasets carry no RMSE data, hence no scene scales")
        return {s: {"clamp": float(self.clamp[d]),
                    "log_floor": float(self.log_floor[d]) if np.isfinite(self.log_floor[d]) else None}
                for d, (s, _) in enumerate(self.labels)}

    def subset(self, columns) -> "Datasets":
        """The datasets ``columns`` only (e.g. one scene and rotation for Figure 4)."""
        c = list(columns)
        per = {k: None if getattr(self, k) is None else np.asarray(getattr(self, k))[..., c]
               for k in ("reference", "clamp", "log_floor")}
        return Datasets(self.X, self.targets[:, c], self.rotations[c], [self.labels[i] for i in c],
                        self.eval_dirs, weights=self.weights, **per)


def eval_grid(resolution) -> tuple[np.ndarray, np.ndarray]:
    """``(directions (H*W, 3), solid angles (H*W,))`` of the equirect evaluation grid.

    ``resolution`` is ``{"width": W, "height": H}`` with ``W = 2 H``.
    """
    w, h = int(resolution["width"]), int(resolution["height"])
    if w != 2 * h or h < 1:
        raise ValueError(f"eval resolution must have width = 2 x height >= 2, got {w}x{h}")
    return pixel_directions(h, w).reshape(-1, 3), pixel_solid_angles(h, w).reshape(-1)


SAMPLE_FIELDS = ("scene", "n", "r", "dirs", "values", "rotation")


def read_sample_file(path) -> dict:
    """The fields of one sample file (the sample rule's ``results/samples/{scene}/N{n}_r{r}.npz``).

    A sample file names its dataset -- ``scene``, ``n`` and rotation index
    ``r`` -- and holds ``dirs`` (n, 3) world directions, ``values`` (n,) the
    scene there and ``rotation`` (3, 3), with ``dirs = fibonacci_sphere(n) @
    rotation.T``. Fails naming the file if a field is missing or ``n`` is not
    the number of directions.
    """
    with np.load(path) as z:
        missing = [f for f in SAMPLE_FIELDS if f not in z.files]
        if missing:
            raise ValueError(f"{path}: lacks field(s) {missing}; a sample file stores {list(SAMPLE_FIELDS)}")
        rec = {f: z[f] for f in SAMPLE_FIELDS}
    rec["scene"], rec["n"], rec["r"] = str(rec["scene"]), int(rec["n"]), int(rec["r"])
    if rec["dirs"].shape != (rec["n"], 3) or rec["values"].shape != (rec["n"],):
        raise ValueError(f"{path}: n = {rec['n']} but dirs {rec['dirs'].shape} and values {rec['values'].shape}")
    return rec


def read_scene_info(paths) -> dict:
    """``{scene: {"degenerate": bool, "reason": str | None}}`` from the scene jobs' info files.

    Each file (``results/scenes/<scene>.json``, written by the scene job with
    :func:`gpcore.values.degenerate_reason`) names its scene; a file lacking a
    field is a ``ValueError`` naming it.
    """
    out = {}
    for path in paths:
        with open(path) as fh:
            rec = json.load(fh)
        missing = [k for k in ("scene", "degenerate", "reason") if k not in rec]
        if missing:
            raise ValueError(f"{path}: lacks field(s) {missing} of a scene info file")
        out[rec["scene"]] = {"degenerate": bool(rec["degenerate"]), "reason": rec["reason"]}
    return out


def degenerate_scenes(info) -> dict:
    """``{scene: reason}`` of the degenerate scenes of :func:`read_scene_info`'s ``info``, in its order."""
    return {s: rec["reason"] for s, rec in info.items() if rec["degenerate"]}


def require_learnable(info_path, key) -> None:
    """``ValueError`` naming the config ``key`` if the scene of ``info_path`` is degenerate.

    For the sections that show one scene's learned or reconstructed map
    (``learning.figure4.scene``, ``regression.scene``): a degenerate scene has none.
    """
    ((scene, rec),) = read_scene_info([info_path]).items()
    if rec["degenerate"]:
        raise ValueError(f"{key}: scene {scene!r} is degenerate ({rec['reason']}): the learning skips it, so it "
                         "has nothing to show; choose another scene")


def load_sample_sets(paths, maps=None, resolution=None, clamp_quantile=DEFAULT_CLAMP_QUANTILE,
                     log_floor=DEFAULT_LOG_FLOOR, skip_scenes=()) -> Datasets:
    """Datasets from sample files (:func:`read_sample_file`), one per file, in the order of ``paths``.

    Each dataset is labelled ``(scene, r)`` by its file's own fields, so the
    order of ``paths`` only sets the order of the datasets. Checks that every
    file has the same ``n``, that ``dirs == fibonacci_sphere(n) @ rotation.T``
    (the shared base frame the learner relies on) and that no two files hold
    the same dataset. With ``maps`` (scene name -> (H, W) value map) and
    ``resolution``, adds the RMSE reference: each dataset's scene looked up
    (bilinear, :class:`gpcore.equirect.EquirectLookup`) at the pixel centres,
    and each scene's ``clamp`` and ``log_floor`` from its full map
    (:func:`gpcore.metrics.scene_scales` with ``clamp_quantile`` and
    ``log_floor``: the config's ``metrics`` block); a file whose scene has no
    map then fails, naming the file, and so does a scene whose map has no
    positive median (naming the scene). A file whose scene is in
    ``skip_scenes`` (the degenerate ones, :func:`degenerate_scenes`) is left
    out; if none is left, ``ValueError``.
    """
    if not len(paths):
        raise ValueError("paths: need at least one sample file")
    targets, rotations, labels, source, base = [], [], [], {}, None
    for path in paths:
        rec = read_sample_file(path)
        if rec["scene"] in skip_scenes:
            continue
        label = (rec["scene"], rec["r"])
        if base is None:
            base = fibonacci_sphere(rec["n"])
        if rec["n"] != len(base):
            raise ValueError(f"{path}: {rec['n']} samples, expected {len(base)} like the other files")
        err = np.abs(rec["dirs"] - base @ rec["rotation"].T).max()
        if err > 1e-9:
            raise ValueError(f"{path}: dirs are not the Fibonacci set rotated by 'rotation' (max error {err:.3g})")
        if label in source:
            raise ValueError(f"{path}: dataset {label} is also in {source[label]}")
        if maps is not None and rec["scene"] not in maps:
            raise ValueError(f"{path}: scene {rec['scene']!r} has no map; maps given for {sorted(maps)}")
        source[label] = path
        targets.append(rec["values"])
        rotations.append(rec["rotation"])
        labels.append(label)
    if not labels:
        raise ValueError(f"no dataset left: the scenes of every sample file are skipped ({sorted(skip_scenes)} "
                         "are degenerate)")
    extra = {}
    if maps is not None:
        P, w = eval_grid(resolution)
        scenes = sorted({s for s, _ in labels})
        values = {s: EquirectLookup(maps[s])(P) for s in scenes}
        scales = {s: _scales_of(s, maps[s], clamp_quantile, log_floor) for s in scenes}
        extra = dict(eval_dirs=P, weights=w, reference=np.column_stack([values[s] for s, _ in labels]),
                     clamp=np.array([scales[s].clamp for s, _ in labels]),
                     log_floor=np.array([scales[s].log_floor for s, _ in labels]))
    return Datasets(base, np.column_stack(targets), np.stack(rotations), labels, **extra)


def _scales_of(scene, image, clamp_quantile, log_floor):
    try:
        return scene_scales(image, clamp_quantile, log_floor)
    except ValueError as exc:
        raise ValueError(f"scene {scene!r}: {exc}") from None
