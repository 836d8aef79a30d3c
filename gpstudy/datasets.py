"""Datasets of many scenes and rotations on one base point set, and the files they come from.

At a given ``N`` every dataset -- scene ``s`` sampled at the rotated Fibonacci
set ``R_r x_i`` -- lives, in the base frame, on the *same* points ``x_i``
(rotations preserve distances), so one factorisation serves all of them
(:class:`gpstudy.evaluator.SharedEvaluator`). :class:`Datasets` holds the
``D`` datasets (targets ``(n, D)``, rotation and ``(scene, r)`` label per
dataset) and, for the RMSE criterion, the world pixel directions of an
equirect evaluation grid, the reference (each dataset's scene there) and the
pixel solid angles. :func:`load_sample_sets` builds it from the sample files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gpcore.equirect import EquirectLookup, pixel_directions, pixel_solid_angles
from gpcore.sphere import check_unit_vectors, fibonacci_sphere

__all__ = ["Datasets", "eval_grid", "load_sample_sets"]


@dataclass(frozen=True)
class Datasets:
    """``D`` datasets on one base point set, with what the RMSE criterion needs.

    ``X`` (n, 3): base-frame directions (the Fibonacci set); ``targets`` (n, D):
    dataset ``d`` observed at world directions ``X @ rotations[d].T``;
    ``labels``: one ``(scene, r)`` per dataset. Optional (all or none):
    ``eval_dirs`` (P, 3) world pixel directions, ``reference`` (P, D) the
    scene of each dataset there, ``weights`` (P,) pixel solid angles.
    """

    X: np.ndarray
    targets: np.ndarray
    rotations: np.ndarray
    labels: list
    eval_dirs: np.ndarray | None = None
    reference: np.ndarray | None = None
    weights: np.ndarray | None = None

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
        given = [a is not None for a in (self.eval_dirs, self.reference, self.weights)]
        if any(given) and not all(given):
            raise ValueError("eval_dirs, reference and weights go together: give all three or none")
        if all(given):
            P = check_unit_vectors(self.eval_dirs, "eval_dirs")
            ref = np.asarray(self.reference, dtype=np.float64)
            w = np.asarray(self.weights, dtype=np.float64)
            if ref.shape != (len(P), D) or not np.isfinite(ref).all():
                raise ValueError(f"reference must be finite with shape ({len(P)}, {D}), got {ref.shape}")
            if w.shape != (len(P),) or not np.isfinite(w).all() or np.any(w < 0):
                raise ValueError(f"weights must be finite, >= 0, shape ({len(P)},), got {w.shape}")

    @property
    def n(self) -> int:
        return len(self.X)

    @property
    def has_rmse(self) -> bool:
        return self.eval_dirs is not None

    def subset(self, columns) -> "Datasets":
        """The datasets ``columns`` only (e.g. one scene and rotation for Figure 4)."""
        c = list(columns)
        return Datasets(self.X, self.targets[:, c], self.rotations[c], [self.labels[i] for i in c],
                        self.eval_dirs, None if self.reference is None else self.reference[:, c], self.weights)


def eval_grid(resolution) -> tuple[np.ndarray, np.ndarray]:
    """``(directions (H*W, 3), solid angles (H*W,))`` of the equirect evaluation grid.

    ``resolution`` is ``{"width": W, "height": H}`` with ``W = 2 H``.
    """
    w, h = int(resolution["width"]), int(resolution["height"])
    if w != 2 * h or h < 1:
        raise ValueError(f"eval resolution must have width = 2 x height >= 2, got {w}x{h}")
    return pixel_directions(h, w).reshape(-1, 3), pixel_solid_angles(h, w).reshape(-1)


def load_sample_sets(paths, scenes, maps=None, resolution=None) -> Datasets:
    """Datasets from sample files ``results/samples/{scene}/N{n}_r{r}.npz``.

    ``paths[i]`` belongs to scene ``scenes[i]``. Checks that every file has the
    same ``n`` and that ``dirs == fibonacci_sphere(n) @ rotation.T`` (the shared
    base frame the learner relies on). With ``maps`` (scene -> (H, W) value
    map) and ``resolution``, adds the RMSE reference: each scene looked up
    (bilinear, :class:`gpcore.equirect.EquirectLookup`) at the pixel centres.
    """
    if len(paths) != len(scenes) or not paths:
        raise ValueError("need one scene name per sample file, and at least one file")
    targets, rotations, labels, base = [], [], [], None
    for path, scene in zip(paths, scenes):
        with np.load(path) as z:
            dirs, values, R, r = z["dirs"], z["values"], z["rotation"], int(z["r"])
        if base is None:
            base = fibonacci_sphere(len(dirs))
        if dirs.shape != base.shape:
            raise ValueError(f"{path}: {len(dirs)} samples, expected {len(base)} like the other files")
        err = np.abs(dirs - base @ R.T).max()
        if err > 1e-9:
            raise ValueError(f"{path}: dirs are not the Fibonacci set rotated by 'rotation' (max error {err:.3g})")
        targets.append(values)
        rotations.append(R)
        labels.append((scene, r))
    extra = {}
    if maps is not None:
        P, w = eval_grid(resolution)
        lookups = {s: EquirectLookup(maps[s]) for s in set(scenes)}
        values = {s: lk(P) for s, lk in lookups.items()}
        extra = dict(eval_dirs=P, weights=w, reference=np.column_stack([values[s] for s, _ in labels]))
    return Datasets(base, np.column_stack(targets), np.stack(rotations), labels, **extra)
