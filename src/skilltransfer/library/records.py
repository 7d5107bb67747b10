"""What the index knows about one stored skill version, and the library's error types."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ..validation import describe


class SkillNotFoundError(KeyError):
    """No stored skill of that name (and version). A ``KeyError`` whose message reads as one line."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class LibraryError(ValueError):
    """The library itself is damaged or was changed outside skilltransfer (a row whose file is gone)."""


@dataclass(frozen=True)
class SkillRecord:
    """One stored version of a skill, as the index holds it.

    Attributes
    ----------
    name : str
    version : int
        1 for the first skill stored under ``name``, then 2, 3, ...
    method, task, robot : str or None
        As in the skill (``task``/``robot`` may be None).
    tags : tuple of str
        Sorted.
    sources : tuple of dict
        ``{"name", "file", "sha256"}`` per source demonstration, in the skill's order.
    metrics : dict
        The skill's metrics (JSON).
    created_at, added_at : datetime
        When the skill was learned and when it was stored, timezone-aware UTC.
    path : Path
        The skill file.
    file_sha256 : str
        SHA-256 (hex) of the file's bytes; :meth:`Library.get` checks it.
    size_bytes : int or None
    content_sha256 : str or None
        :func:`~skilltransfer.library.files.skill_digest` of the skill (None for rows migrated from
        schema version 1).
    """

    name: str
    version: int
    method: str
    task: str | None
    robot: str | None
    tags: tuple[str, ...]
    sources: tuple[dict[str, Any], ...]
    metrics: dict[str, Any]
    created_at: datetime
    added_at: datetime
    path: Path
    file_sha256: str
    size_bytes: int | None = None
    content_sha256: str | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able: times as ISO 8601 strings, the path as a string."""
        return {"name": self.name, "version": self.version, "method": self.method, "task": self.task,
                "robot": self.robot, "tags": list(self.tags), "sources": [dict(s) for s in self.sources],
                "metrics": dict(self.metrics), "created_at": iso(self.created_at), "added_at": iso(self.added_at),
                "file": str(self.path), "file_sha256": self.file_sha256, "size_bytes": self.size_bytes,
                "content_sha256": self.content_sha256}


def utc_key(value: Any, name: str) -> str:
    """A time (ISO 8601 string or datetime; naive means UTC) as the index stores it: UTC, fixed width,
    so that text order is time order."""
    if isinstance(value, str):
        try:
            value = datetime.fromisoformat(value)
        except ValueError:
            raise ValueError(f"{name}: expected an ISO 8601 time such as 2024-01-31T12:00:00+00:00, got {value!r}") from None
    if not isinstance(value, datetime):
        raise TypeError(f"{name}: expected an ISO 8601 string or a datetime, got {describe(value)}")
    if value.tzinfo is None:
        value = value.replace(tzinfo=UTC)
    return value.astimezone(UTC).isoformat(timespec="microseconds")


def from_key(text: str) -> datetime:
    return datetime.fromisoformat(text)


def iso(moment: datetime) -> str:
    """Seconds precision when the time has no fraction, microseconds otherwise."""
    return moment.isoformat(timespec="seconds" if moment.microsecond == 0 else "microseconds")


def now_key() -> str:
    return utc_key(datetime.now(UTC), "now")
