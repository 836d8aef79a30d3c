"""The scenes a stage left out, shown in its tables: degenerate maps (gpcore.values.degenerate_reason).

The learn and reconstruct jobs drop the datasets of a degenerate scene and name it, with the
reason, in their JSON ``meta["skipped_scenes"]``; the tables built from those files carry one row
per skipped scene (``status`` = :data:`SKIPPED`) and a note, so that a scene missing from an
aggregate is never silent.
"""

from __future__ import annotations

import json

import pandas as pd

__all__ = ["SKIPPED", "INCLUDED", "read_skipped", "with_skipped", "skipped_note"]

SKIPPED = "degenerate: skipped"
INCLUDED = "included"


def read_skipped(paths) -> dict:
    """``{scene: reason}`` over the ``meta["skipped_scenes"]`` of result files (absent: none skipped)."""
    out = {}
    for path in paths:
        with open(path) as fh:
            out.update(json.load(fh).get("meta", {}).get("skipped_scenes", {}))
    return dict(sorted(out.items()))


def with_skipped(table: pd.DataFrame, skipped: dict) -> pd.DataFrame:
    """``table`` with columns ``status`` (:data:`INCLUDED`) and ``reason``, and one :data:`SKIPPED` row per
    skipped scene (its other columns empty)."""
    out = table.assign(status=INCLUDED, reason="")
    extra = pd.DataFrame([{"scene": s, "status": SKIPPED, "reason": r} for s, r in skipped.items()])
    if not len(extra):
        return out
    ints = [c for c in table.columns if pd.api.types.is_integer_dtype(table[c])]  # stay integers beside the gaps
    return pd.concat([out.astype({c: "Int64" for c in ints}), extra], ignore_index=True)


def skipped_note(skipped: dict) -> str:
    """A Markdown paragraph (a blank line before it) naming each skipped scene and why ("" when none was)."""
    if not skipped:
        return ""
    items = "; ".join(f"**{s}** ({r})" for s, r in skipped.items())
    return f"\nScenes left out of these aggregates ({SKIPPED}): {items}.\n"
