"""Turn search filters into one SQL query over the index, checking every filter at the boundary."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

from ..validation import describe, positive_int
from .records import utc_key

ORDERS = {
    "newest": "s.created_at DESC, s.name, s.version DESC",
    "oldest": "s.created_at ASC, s.name, s.version ASC",
    "name": "s.name, s.version",
}
"""Orders of results: by the time the skill was learned (``created_at``), or by name then version."""

MAX_TAG_LENGTH = 64


def check_tag(value: Any, name: str = "tags") -> str:
    """A tag: a non-empty printable string of at most 64 characters, no commas, no surrounding spaces."""
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected a string tag, got {describe(value)}")
    tag = value.strip()
    if not tag or len(tag) > MAX_TAG_LENGTH or "," in tag or not tag.isprintable():
        raise ValueError(f"{name}: expected a non-empty printable tag of at most {MAX_TAG_LENGTH} characters "
                         f"without ',', got {value!r}")
    return tag


def check_tags(values: Any, name: str = "tags") -> tuple[str, ...]:
    """Tags given as one string or an iterable of strings, deduplicated and sorted."""
    if values is None:
        return ()
    if isinstance(values, str):
        values = [values]
    if not isinstance(values, Iterable) or isinstance(values, Mapping):
        raise TypeError(f"{name}: expected a tag or a list of tags, got {describe(values)}")
    return tuple(sorted({check_tag(v, name) for v in values}))


def _text(value: Any, name: str) -> str | None:
    if value is None:
        return None
    if not isinstance(value, str) or not value:
        raise TypeError(f"{name}: expected a non-empty string, got {describe(value)}")
    return value


def _thresholds(value: Any, name: str) -> dict[str, float]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise TypeError(f"{name}: expected a dict {{metric: number}}, such as {{'fit_rmse': 0.5}}, got {describe(value)}")
    out = {}
    for key, bound in value.items():
        if not isinstance(key, str) or not key:
            raise TypeError(f"{name}: expected metric names (str) as keys, got {key!r}")
        if isinstance(bound, bool) or not isinstance(bound, (int, float)) or not math.isfinite(bound):
            raise ValueError(f"{name}[{key!r}]: expected a finite number, got {bound!r}")
        out[key] = float(bound)
    return out


def build_query(*, name: Any = None, task: Any = None, robot: Any = None, method: Any = None, tags: Any = None,
                source: Any = None, metric_min: Any = None, metric_max: Any = None, since: Any = None,
                until: Any = None, all_versions: bool = False, order: str = "newest",
                limit: Any = None) -> tuple[str, list[Any]]:
    """The ``SELECT`` of the matching rows' columns (``s.*``) and its parameters.

    ``name`` is a case-insensitive (ASCII) substring; ``task``, ``robot``, ``method`` match exactly;
    every tag in ``tags`` must be present; ``source`` is a source demonstration's SHA-256, name or
    file; ``metric_min``/``metric_max`` bound numeric metrics (inclusive; a skill without the metric does
    not match); ``since``/``until`` bound ``created_at`` (inclusive). Without ``all_versions`` only each
    name's newest version is considered.
    """
    where, params = [], []
    if not isinstance(all_versions, bool):
        raise TypeError(f"all_versions: expected True or False, got {describe(all_versions)}")
    if not all_versions:
        where.append("s.version = (SELECT MAX(l.version) FROM skills l WHERE l.name = s.name)")
    if (text := _text(name, "name")) is not None:
        where.append("instr(lower(s.name), lower(?)) > 0")
        params.append(text)
    for column, value in (("task", task), ("robot", robot), ("method", method)):
        if (text := _text(value, column)) is not None:
            where.append(f"s.{column} = ?")
            params.append(text)
    for tag in check_tags(tags):
        where.append("EXISTS (SELECT 1 FROM tags t WHERE t.skill_id = s.id AND t.tag = ?)")
        params.append(tag)
    if (text := _text(source, "source")) is not None:
        where.append("EXISTS (SELECT 1 FROM sources d WHERE d.skill_id = s.id AND (d.sha256 = ? OR d.name = ? "
                     "OR d.file = ?))")
        params.extend([text, text, text])
    for option, operator, value in (("metric_min", ">=", metric_min), ("metric_max", "<=", metric_max)):
        for key, bound in _thresholds(value, option).items():
            where.append(f"EXISTS (SELECT 1 FROM metrics m WHERE m.skill_id = s.id AND m.key = ? AND m.value {operator} ?)")
            params.extend([key, bound])
    for option, operator, value in (("since", ">=", since), ("until", "<=", until)):
        if value is not None:
            where.append(f"s.created_at {operator} ?")
            params.append(utc_key(value, option))
    if order not in ORDERS:
        raise ValueError(f"order: expected one of {list(ORDERS)}, got {order!r}")
    sql = "SELECT s.* FROM skills s" + (" WHERE " + " AND ".join(where) if where else "") + f" ORDER BY {ORDERS[order]}"
    if limit is not None:
        sql += " LIMIT ?"
        params.append(positive_int(limit, "limit"))
    return sql, params
