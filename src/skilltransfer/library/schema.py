"""The library's SQLite schema and its migrations, one function per version step.

The version is ``PRAGMA user_version``. A new database runs every step from 0, so the path an old
library takes is the path every library takes. Each step runs inside the caller's ``BEGIN IMMEDIATE``
transaction together with the ``user_version`` update: a migration is applied entirely or not at all.

* **1** — one ``skills`` table, one row per name: tags as comma-separated text, sources and metrics
  as JSON text.
* **2** — versions (``UNIQUE(name, version)``, the last number given kept in ``names`` so that a
  removed version's number is never reused), the time it was added, the file's size and the skill's
  content digest; ``tags``, ``sources`` and ``metrics`` as tables (indexed for search, a numeric
  ``metrics.value`` for thresholds), deleted with their skill; ``state.commits``, which every write
  transaction increments so that its commit always writes to the WAL (see ``store.Library._write``).
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections.abc import Callable

from .records import utc_key

SCHEMA_VERSION = 2
"""The version this code writes; a database of a newer one is refused."""

_V1 = """
CREATE TABLE skills (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    method TEXT NOT NULL,
    task TEXT,
    robot TEXT,
    created_at TEXT NOT NULL,
    file TEXT NOT NULL,
    sha256 TEXT NOT NULL,
    tags TEXT NOT NULL DEFAULT '',
    sources TEXT NOT NULL DEFAULT '[]',
    metrics TEXT NOT NULL DEFAULT '{}'
);
"""

_V2 = """
CREATE TABLE skills_v2 (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL,
    version INTEGER NOT NULL CHECK (version >= 1),
    method TEXT NOT NULL,
    task TEXT,
    robot TEXT,
    created_at TEXT NOT NULL,          -- UTC, fixed width: YYYY-MM-DDTHH:MM:SS.ffffff+00:00
    added_at TEXT NOT NULL,            -- same form
    file TEXT NOT NULL,                -- a name inside skills/
    file_sha256 TEXT NOT NULL,
    size_bytes INTEGER,
    content_sha256 TEXT,               -- skill_digest(), NULL for rows migrated from version 1
    metrics_json TEXT NOT NULL DEFAULT '{}',
    UNIQUE (name, version)
);
CREATE TABLE tags (
    skill_id INTEGER NOT NULL REFERENCES skills_v2(id) ON DELETE CASCADE,
    tag TEXT NOT NULL,
    PRIMARY KEY (skill_id, tag)
);
CREATE TABLE sources (
    skill_id INTEGER NOT NULL REFERENCES skills_v2(id) ON DELETE CASCADE,
    position INTEGER NOT NULL,
    name TEXT NOT NULL,
    file TEXT,
    sha256 TEXT NOT NULL,
    PRIMARY KEY (skill_id, position)
);
CREATE TABLE names (
    name TEXT PRIMARY KEY,
    last_version INTEGER NOT NULL      -- the highest version ever given: numbers are never reused
);
CREATE TABLE state (
    key TEXT PRIMARY KEY,
    value INTEGER NOT NULL
);
INSERT INTO state VALUES ('commits', 0);
CREATE TABLE metrics (
    skill_id INTEGER NOT NULL REFERENCES skills_v2(id) ON DELETE CASCADE,
    key TEXT NOT NULL,
    value REAL NOT NULL,
    PRIMARY KEY (skill_id, key)
);
"""

_V2_INDEXES = """
CREATE INDEX skills_task ON skills (task);
CREATE INDEX skills_robot ON skills (robot);
CREATE INDEX skills_created ON skills (created_at);
CREATE INDEX skills_content ON skills (name, content_sha256);
CREATE INDEX skills_file ON skills (file);
CREATE INDEX tags_tag ON tags (tag);
CREATE INDEX sources_sha256 ON sources (sha256);
CREATE INDEX metrics_key ON metrics (key, value);
"""


def numeric_metrics(metrics: dict) -> dict[str, float]:
    """The top-level metrics that are finite numbers (bools excluded): what thresholds search."""
    return {k: float(v) for k, v in metrics.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)}


def _utc(text: str) -> str:
    try:
        return utc_key(text, "created_at")
    except (TypeError, ValueError):
        return text  # kept as written: it still sorts, and the skill file holds the original


def _create_v1(conn: sqlite3.Connection) -> None:
    _script(conn, _V1)


def _v1_to_v2(conn: sqlite3.Connection) -> None:
    _script(conn, _V2)
    rows = conn.execute("SELECT id, name, method, task, robot, created_at, file, sha256, tags, sources, metrics "
                        "FROM skills").fetchall()
    for (sid, name, method, task, robot, created, file, sha, tags, sources, metrics) in rows:
        metric_values = json.loads(metrics or "{}")
        conn.execute("INSERT INTO skills_v2 (id, name, version, method, task, robot, created_at, added_at, file, "
                     "file_sha256, metrics_json) VALUES (?, ?, 1, ?, ?, ?, ?, ?, ?, ?, ?)",
                     (sid, name, method, task, robot, _utc(created), _utc(created), file, sha, json.dumps(metric_values)))
        conn.executemany("INSERT OR IGNORE INTO tags VALUES (?, ?)",
                         [(sid, t.strip()) for t in (tags or "").split(",") if t.strip()])
        conn.executemany("INSERT INTO sources VALUES (?, ?, ?, ?, ?)",
                         [(sid, i, s["name"], s.get("file"), s["sha256"])
                          for i, s in enumerate(json.loads(sources or "[]"))])
        conn.executemany("INSERT INTO metrics VALUES (?, ?, ?)",
                         [(sid, k, v) for k, v in numeric_metrics(metric_values).items()])
    conn.execute("INSERT INTO names SELECT name, 1 FROM skills")
    conn.execute("DROP TABLE skills")
    conn.execute("ALTER TABLE skills_v2 RENAME TO skills")
    _script(conn, _V2_INDEXES)


MIGRATIONS: dict[int, Callable[[sqlite3.Connection], None]] = {0: _create_v1, 1: _v1_to_v2}
"""``MIGRATIONS[v]`` takes a database of version ``v`` to ``v + 1``."""


def _script(conn: sqlite3.Connection, sql: str) -> None:
    # executescript() would COMMIT the open transaction first; statement by statement keeps it atomic.
    statement = ""
    for line in sql.splitlines(keepends=True):
        statement += line
        if sqlite3.complete_statement(statement):
            conn.execute(statement)
            statement = ""
    if statement.strip():
        raise ValueError(f"schema: an incomplete SQL statement {statement.strip()[:60]!r}")


def schema_version(conn: sqlite3.Connection) -> int:
    return int(conn.execute("PRAGMA user_version").fetchone()[0])


def migrate(conn: sqlite3.Connection, source: str) -> list[int]:
    """Bring the database to :data:`SCHEMA_VERSION` inside the caller's write transaction.

    Returns the versions it went through (empty when already current).

    Raises
    ------
    ValueError
        The database is of a newer version than this code, or a step failed on its rows (the caller's
        rollback then leaves the database as it was); ``source`` starts the message.
    """
    version = schema_version(conn)
    if version > SCHEMA_VERSION:
        raise ValueError(f"{source}: library schema version {version} is newer than this skilltransfer reads "
                         f"({SCHEMA_VERSION}); upgrade skilltransfer")
    steps = []
    while version < SCHEMA_VERSION:
        try:
            MIGRATIONS[version](conn)
        except (ValueError, KeyError, TypeError, sqlite3.Error) as exc:
            raise ValueError(f"{source}: migrating the library from schema version {version} to {version + 1} "
                             f"failed ({type(exc).__name__}: {exc}); the database was left as it was") from None
        version += 1
        conn.execute(f"PRAGMA user_version = {version}")
        steps.append(version)
    return steps
