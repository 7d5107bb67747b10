"""Arrays kept by group in one ``.npz`` (``group/field`` keys): a run directory's per-demonstration and
per-condition results."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["load_groups", "save_groups"]


def save_groups(path: str | Path, groups: dict[str, dict[str, np.ndarray]]) -> Path:
    """Write ``{group: {field: array}}`` as one compressed ``.npz`` (groups and fields in order)."""
    for group in groups:
        if "/" in group:
            raise ValueError(f"groups: a group name may not contain '/', got {group!r}")
    np.savez_compressed(path, **{f"{g}/{k}": np.asarray(v) for g, fields in groups.items() for k, v in fields.items()})
    return Path(path)


def load_groups(path: str | Path) -> dict[str, dict[str, np.ndarray]]:
    """``{group: {field: array}}`` as :func:`save_groups` wrote it, in the written order."""
    out: dict[str, dict[str, np.ndarray]] = {}
    with np.load(path, allow_pickle=False) as f:
        for key in f.files:
            group, field = key.split("/", 1)
            out.setdefault(group, {})[field] = f[key]
    return out
