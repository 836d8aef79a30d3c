"""The learner's records (:func:`gpstudy.learning.learn`, one JSON per ``(kernel, N)``) read and checked for the tables.

A record is one dataset (scene x rotation) and criterion. Besides its
optimum (``value`` of the kernel's ``param``, ``noise_ratio``) and objective,
it says per parameter how far the data determine it (``status``, one of
:data:`gpreport.censoring.STATUSES`) and the range of its near-optimal set
(``near_optimal``, ``[lo, hi]`` per parameter): for the MLE the points whose
eq 25 lies within half a nat of the optimum's
(:func:`gpstudy.refinement.near_optimal_set`), for an RMSE criterion the
lattice points whose RMSE is within a relative tolerance of the optimum.
:func:`read_learning_results` flattens them into one frame, a parameter's
status and range as the columns ``<col>_status``, ``<col>_near_lo``,
``<col>_near_hi`` with ``<col>`` = ``value`` or ``noise_ratio``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from gpcore.kernels import KERNEL_NAMES
from gpstudy.learning import CRITERIA, RMSE_CRITERIA

from .censoring import UNIDENTIFIED, check_status

__all__ = ["RECORD_KEY", "order_key", "read_learning_results", "read_result_list"]

#: what identifies a record; no two records of the results share it
RECORD_KEY = ["kernel", "n", "scene", "r", "criterion"]
_FIELDS = ("kernel", "n", "scene", "r", "criterion", "param", "value", "noise_ratio", "objective", "log_likelihood",
           "white_noise", "status")
_NUMBERS = ("value", "noise_ratio", "objective", "log_likelihood")
_KERNEL_ORDER = {k: i for i, k in enumerate(KERNEL_NAMES)}


def order_key(col):
    """A sort key for ``DataFrame.sort_values``: kernels in :data:`gpcore.kernels.KERNEL_NAMES` order."""
    return col.map(_KERNEL_ORDER) if col.name == "kernel" else col


def read_result_list(path, key: str, what: str) -> list:
    """The ``key`` list of the JSON result file ``path``; unreadable or without it: a ``ValueError`` naming it."""
    try:
        obj = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable {what} ({exc})") from None
    if not isinstance(obj, dict) or not isinstance(obj.get(key), list):
        raise ValueError(f"{path}: not a {what} (no '{key}' list)")
    return obj[key]


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and bool(np.isfinite(x))


def _check(rec, where: str) -> None:
    """The fields the tables read: present, finite numbers, a known criterion, statuses and intervals."""
    missing = [f for f in _FIELDS if rec.get(f) is None]
    if missing:
        raise ValueError(f"{where} lacks field(s) {missing}")
    for f in _NUMBERS:
        if not _is_number(rec[f]):
            raise ValueError(f"{where}: field {f!r} must be a finite number, got {rec[f]!r}")
    if not isinstance(rec["white_noise"], bool):
        raise ValueError(f"{where}: field 'white_noise' must be true or false, got {rec['white_noise']!r}")
    crit = rec["criterion"]
    if crit not in CRITERIA:
        raise ValueError(f"{where}: unknown criterion {crit!r}")
    if crit in RMSE_CRITERIA and not _is_number(rec.get(crit)):
        raise ValueError(f"{where}: a {crit!r} record needs a finite {crit!r}, got {rec.get(crit)!r}")
    check_status(rec, where)


def _row(rec: dict, source: str) -> dict:
    """One frame row of a checked record."""
    p, near = rec["param"], rec.get("near_optimal") or {}
    status = {"value": rec["status"][p], "noise_ratio": rec["status"]["noise_ratio"]}
    row = {k: rec[k] for k in ("kernel", "scene", "criterion", "param", "value", "noise_ratio", "objective",
                               "log_likelihood", "white_noise")}
    row.update(n=int(rec["n"]), r=int(rec["r"]), rmse=rec.get("rmse"), rmse_sa=rec.get("rmse_sa"),
               near_optimal_points=rec.get("near_optimal_points"), source=source,
               objective_valid=not rec["white_noise"] and set(status.values()) != {UNIDENTIFIED})
    for col, key in (("value", p), ("noise_ratio", "noise_ratio")):
        lo, hi = near.get(key, (np.nan, np.nan))
        row.update({f"{col}_status": status[col], f"{col}_near_lo": float(lo), f"{col}_near_hi": float(hi)})
    return row


def read_learning_results(paths) -> pd.DataFrame:
    """All records of the learning result files as one DataFrame (checked), sorted by :data:`RECORD_KEY`.

    A file that is unreadable or lacks ``records``, a record with a missing or
    non-finite field, an unknown status, an RMSE record without its
    ``near_optimal`` range around its optimum, or a repeated
    (kernel, N, scene, r, criterion) is a ``ValueError`` naming the file and record.
    ``objective_valid``: the optimum is a reference for a penalty (not a
    white-noise optimum, not unidentified in both parameters).
    """
    rows = []
    for path in paths:
        records = read_result_list(path, "records", "learning result")
        if not records:
            raise ValueError(f"{path}: no learning records")
        for i, rec in enumerate(records):
            if not isinstance(rec, dict):
                raise ValueError(f"{path}: record {i} is not a mapping")
            label = ", ".join(str(rec.get(k)) for k in RECORD_KEY)
            _check(rec, f"{path}: record {i} ({label})")
            rows.append(_row(rec, str(path)))
    if not rows:
        raise ValueError("no learning result files given")
    df = pd.DataFrame(rows)
    dup = df.duplicated(RECORD_KEY, keep=False)
    if dup.any():
        first = df[dup].iloc[0]
        raise ValueError(f"{first['source']}: record {tuple(first[RECORD_KEY])} appears more than once")
    return df.sort_values(RECORD_KEY, key=order_key).reset_index(drop=True)
