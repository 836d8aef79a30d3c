"""Per-dataset cache of learning results, so that a rerun learns only the datasets that changed.

A ``learn`` job learns every scene x rotation of a ``(kernel, N)`` together,
sharing each factorisation (:func:`gpstudy.learning.learn`). Adding or
changing one scene reruns that job; with a :class:`LearningCache` it reuses
the records of every dataset whose *key* is in the cache and learns only the
others, on an evaluator of their columns.

Key. :func:`dataset_keys` hashes (SHA-256), per dataset, everything its
records depend on: :data:`SEARCH_VERSION`, the kernel, the learning settings
(:meth:`gpstudy.learning.LearningSettings.as_dict`), the mean, the evaluator's
path settings (band rows, half-turn blocks; the kernel-value path,
:data:`gpcore.kernels.KERNEL_VALUES`) and the caller's ``context``
(``eval_resolution``, ``metrics``), the base directions, the dataset's label
``(scene, r)``, its rotation and sample values and, with RMSE data, the
evaluation grid and its solid angles, the dataset's reference values there and
its scene scales (``clamp``, ``log_floor``). Arrays enter as their float64
bytes, so a key changes with any bit of the data.

Entry. One JSON file ``<directory>/<key>.json`` per dataset, holding the
version, the key, the label and the dataset's records (one per criterion, in
the order of the criteria), and beside it ``<key>.npz``, the dataset's column
of the scan (:meth:`gpstudy.learning.Scan.column`: what Figure 4 draws), both
written atomically (:mod:`gpstudy.io`), the scan first: an interrupted job
leaves either the old entry or the new one, never half of one. An entry that cannot be read or does not match its key, label and
criteria is ignored with a warning (and rewritten once recomputed). Records
round-trip through JSON exactly (floats are written with ``repr``), so a
reused record equals the one first written bit for bit.

What a rerun reproduces. A dataset's record depends on its own data alone:
the scan's lattice is the same for every dataset and each refinement reads
only its own dataset's values (:mod:`gpstudy.refinement`). So a record learned
in a rerun equals the one a fresh run of every scene gives, to rounding
(``tests/test_learning_cache.py``).

Bump :data:`SEARCH_VERSION` whenever the scan, the refinement, the evaluator
or the record fields change in a way that changes a record.
"""

from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

import numpy as np

from gpcore.kernels import KERNEL_VALUES

from .io import atomic_savez, atomic_write_json

__all__ = ["SEARCH_VERSION", "LearningCache", "dataset_keys"]

#: version of the search and its records; part of every key (bump it when a record would change)
SEARCH_VERSION = 9

_log = logging.getLogger(__name__)


def _feed(h, *arrays):
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a, dtype=np.float64))
        h.update(str(a.shape).encode())
        h.update(a.tobytes())


def dataset_keys(evaluator, settings: dict, context: dict | None = None) -> list:
    """One hex SHA-256 key per dataset of ``evaluator.data`` (see the module docstring).

    ``settings``: the learner's settings (JSON-serialisable); ``context``:
    the caller's further settings that shape the data (e.g. ``eval_resolution``
    and ``metrics``).
    """
    data = evaluator.data
    head = {"version": SEARCH_VERSION, "kernel": evaluator.kernel_name, "n": data.n, "mean": evaluator.mean,
            "band_min_points": evaluator.band_min_points, "half_turn": evaluator.half_turn,
            "kernel_values": KERNEL_VALUES, "settings": settings,
            "context": context or {}}
    common = hashlib.sha256(json.dumps(head, sort_keys=True, default=str).encode())
    _feed(common, data.X)
    if data.has_rmse:
        _feed(common, data.eval_dirs, data.weights)
    keys = []
    for d, (scene, r) in enumerate(data.labels):
        h = common.copy()
        h.update(json.dumps([str(scene), int(r)]).encode())
        _feed(h, data.targets[:, d], data.rotations[d])
        if data.has_rmse:
            _feed(h, data.reference[:, d], data.clamp[d], data.log_floor[d])
        keys.append(h.hexdigest())
    return keys


class LearningCache:
    """Learning records by dataset key, one JSON file each under ``directory``.

    ``context``: settings outside the learner that the keys must include
    (passed to :func:`dataset_keys`); ``log``: the logger that hears of
    ignored entries (default this module's).
    """

    def __init__(self, directory, context: dict | None = None, log: logging.Logger | None = None):
        self.directory = Path(directory)
        self.context = dict(context or {})
        self.log = log if log is not None else _log

    def keys(self, evaluator, settings: dict) -> list:
        return dataset_keys(evaluator, settings, self.context)

    def path(self, key: str) -> Path:
        return self.directory / f"{key}.json"

    def load(self, key: str, label, criteria) -> tuple | None:
        """``(records, scan column)`` of the entry ``key`` (one record per criterion, in order), or ``None``.

        ``None`` when there is no entry, and, with a warning, when the entry is
        malformed: unreadable JSON or scan, or a version, key, label or
        criteria that do not match.
        """
        path = self.path(key)
        if not path.exists():
            return None
        scene, r = label
        try:
            entry = json.loads(path.read_text(encoding="utf-8"))
            with np.load(path.with_suffix(".npz")) as z:
                column = {k: z[k] for k in z.files}
            records = entry["records"]
            ok = (entry["version"] == SEARCH_VERSION and entry["key"] == key
                  and entry["label"] == [str(scene), int(r)] and isinstance(records, list)
                  and [rec["criterion"] for rec in records] == list(criteria)
                  and all(rec["scene"] == scene and rec["r"] == int(r) for rec in records))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            self.log.warning("learning cache: ignoring unreadable entry %s (%s: %s)", path, type(exc).__name__, exc)
            return None
        if not ok:
            self.log.warning("learning cache: ignoring entry %s: it does not match dataset %s and criteria %s",
                         path, (scene, r), list(criteria))
            return None
        return records, column

    def store(self, key: str, label, records, column: dict) -> None:
        """Write the records of one dataset (all its criteria) and its scan column as the entry ``key``."""
        scene, r = label
        atomic_savez(self.path(key).with_suffix(".npz"), **column)
        atomic_write_json(self.path(key), {"version": SEARCH_VERSION, "key": key,
                                           "label": [str(scene), int(r)], "records": list(records)})
