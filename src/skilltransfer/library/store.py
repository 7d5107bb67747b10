"""The skill library: an SQLite index (WAL mode) over content-addressed skill files beside it.

Writes follow one rule: **a row is committed only after the file it names is complete, read back
and durable under its final name.** Every write runs in a ``BEGIN IMMEDIATE`` transaction, so the
database's write lock also serialises the writers' work on ``skills/``; while holding it, a writer
also clears the leftovers of writers that were killed (:mod:`.files`; the files no row names only once
its own commit is in, see :meth:`Library._write`). Readers never wait for writers (WAL) and see a
consistent snapshot. A row therefore never names a missing or partial file, whenever a writer is
killed; the worst a kill leaves is a leftover file that the next write removes.
"""

from __future__ import annotations

import difflib
import json
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Self

from ..io.records import FileFormatError
from ..skills import Skill, load_skill
from ..validation import describe, positive_finite, positive_int
from . import files
from .export import export_folder, export_skill
from .paths import DATABASE, SKILLS, library_folder
from .records import (
    LibraryError,
    SkillNotFoundError,
    SkillRecord,
    from_key,
    now_key,
    utc_key,
)
from .schema import SCHEMA_VERSION, migrate, numeric_metrics, schema_version
from .search import build_query, check_tags

_CHUNK = 500  # ids per IN (...) list, well under SQLite's parameter limit


@dataclass
class _Transaction:
    conn: sqlite3.Connection
    candidates: list[Path] = field(default_factory=list)  # files to delete after the commit if still unnamed
    removed: list[Path] = field(default_factory=list)


@dataclass(frozen=True)
class CheckReport:
    """What :meth:`Library.check` found.

    Attributes
    ----------
    n_skills : int
        Rows (stored versions) checked.
    problems : tuple of str
        One line per row whose file is missing, differs from its SHA-256 or does not load as the row's
        skill, and the database's own integrity complaints. Empty for a consistent library.
    leftovers : tuple of Path
        Files of interrupted writes (harmless; :meth:`Library.repair` or the next write removes them).
    """

    n_skills: int
    problems: tuple[str, ...]
    leftovers: tuple[Path, ...]

    @property
    def ok(self) -> bool:
        return not self.problems


class Library:
    """A skill library in one folder: ``library.db`` (SQLite, WAL) and ``skills/`` (the skill files).

    Parameters
    ----------
    path : str or Path, optional
        The library folder, created when missing; default ``$SKILLTRANSFER_LIBRARY``, else the platform's
        user data folder (:func:`~skilltransfer.library.default_path`).
    timeout_s : float
        s to wait for another process's write to finish before giving up with :class:`LibraryError`.

    Names and versions: adding a skill whose name is already stored **adds a new version** (1, 2, ...;
    a number is never reused, even after removal), unless it is identical in content to the newest
    version, which is then returned unchanged (with the new tags added). ``get``/``record``/``export``
    take the newest version unless given ``version``; ``remove`` removes every version unless given one.

    One ``Library`` object per thread; any number of processes may use the same folder at once.
    """

    def __init__(self, path: str | Path | None = None, *, timeout_s: float = 60.0) -> None:
        self.path = library_folder(path)
        self.database = self.path / DATABASE
        self.skills_dir = self.path / SKILLS
        self._conn: sqlite3.Connection | None = None
        timeout = positive_finite(timeout_s, "timeout_s")
        try:
            self._open(timeout)
        except BaseException:
            self.close()
            raise

    def _open(self, timeout: float) -> None:
        with self._sqlite("opening"):
            self._conn = sqlite3.connect(self.database, timeout=timeout, isolation_level=None)
            self._conn.row_factory = sqlite3.Row
            mode = self._conn.execute("PRAGMA journal_mode = WAL").fetchone()[0]
            if str(mode).lower() != "wal":
                raise LibraryError(f"{self.database}: SQLite cannot use WAL mode here (it reports {mode!r}); put the "
                                   f"library on a local file system")
            self._conn.execute("PRAGMA synchronous = FULL")
            self._conn.execute("PRAGMA foreign_keys = ON")
            if schema_version(self._conn) != SCHEMA_VERSION:
                with self._write(sweep=False) as txn:
                    migrate(txn.conn, str(self.database))

    # ---- plumbing -------------------------------------------------------------------------------

    @property
    def _db(self) -> sqlite3.Connection:
        if self._conn is None:
            raise LibraryError(f"{self.path}: the library is closed")
        return self._conn

    @contextmanager
    def _sqlite(self, doing: str) -> Iterator[None]:
        try:
            yield
        except sqlite3.OperationalError as exc:
            if "locked" in str(exc) or "busy" in str(exc):
                raise LibraryError(f"{self.database}: another process kept the library locked for longer than the "
                                   f"timeout while {doing}; try again") from None
            raise LibraryError(f"{self.database}: {doing} failed ({exc})") from None
        except sqlite3.DatabaseError as exc:
            raise LibraryError(f"{self.database}: not a usable skill library database ({exc})") from None

    @contextmanager
    def _write(self, sweep: bool = True) -> Iterator[_Transaction]:
        """A write transaction (``BEGIN IMMEDIATE``) that also clears the leftovers of killed writers.

        Staging entries go at once. A file that no row names goes only after this transaction has
        committed, in a second one: a writer killed inside its COMMIT may have written the WAL's commit
        frame before the shared index heard of it, and SQLite revives such a transaction at the next
        recovery unless a later commit has overwritten those frames. Every commit here therefore writes
        (``state.commits``), and a file seen unnamed at the start of a committed transaction is an orphan
        for good. ``sweep=False`` (the migrations) does neither.
        """
        conn = self._db
        conn.execute("BEGIN IMMEDIATE")
        txn = _Transaction(conn)
        try:
            if sweep:
                txn.removed, txn.candidates = self._unreferenced(conn)
            yield txn
            if sweep:
                conn.execute("UPDATE state SET value = value + 1 WHERE key = 'commits'")
        except BaseException:
            if conn.in_transaction:  # SQLite rolls some failures back itself
                conn.execute("ROLLBACK")
            raise
        conn.execute("COMMIT")
        if txn.candidates:
            txn.removed += self._remove_orphans(txn.candidates)

    @contextmanager
    def _read(self) -> Iterator[sqlite3.Connection]:
        conn = self._db
        conn.execute("BEGIN")  # one snapshot for the several SELECTs of a result
        try:
            yield conn
        finally:
            if conn.in_transaction:
                conn.execute("COMMIT")

    def _unreferenced(self, conn: sqlite3.Connection) -> tuple[list[Path], list[Path]]:
        """Remove the staging leftovers; return them and the stored files no row names (the caller holds the lock)."""
        found = files.leftovers(self.skills_dir, (r[0] for r in conn.execute("SELECT file FROM skills")))
        staged = [p for p in found if p.parent != self.skills_dir]
        files.remove(staged)
        return staged, [p for p in found if p.parent == self.skills_dir]

    def _remove_orphans(self, candidates: list[Path]) -> list[Path]:
        """Delete the candidates still unnamed, under the write lock; best effort (the next write retries)."""
        conn = self._db
        try:
            conn.execute("BEGIN IMMEDIATE")
            try:
                named = {r[0] for r in conn.execute("SELECT file FROM skills")}
                orphans = [p for p in candidates if p.name not in named]
                files.remove(orphans)
            finally:
                conn.execute("COMMIT")
        except (sqlite3.Error, OSError):
            return []
        return orphans

    def _records(self, conn: sqlite3.Connection, sql: str, params: list[Any]) -> list[SkillRecord]:
        rows = conn.execute(sql, params).fetchall()
        tags: dict[int, list[str]] = {}
        sources: dict[int, list[dict[str, Any]]] = {}
        ids = [row["id"] for row in rows]
        for start in range(0, len(ids), _CHUNK):
            chunk = ids[start:start + _CHUNK]
            marks = ",".join("?" * len(chunk))
            for sid, tag in conn.execute(f"SELECT skill_id, tag FROM tags WHERE skill_id IN ({marks}) ORDER BY tag", chunk):
                tags.setdefault(sid, []).append(tag)
            for sid, name, file, sha in conn.execute(f"SELECT skill_id, name, file, sha256 FROM sources WHERE skill_id "
                                                     f"IN ({marks}) ORDER BY skill_id, position", chunk):
                sources.setdefault(sid, []).append({"name": name, "file": file, "sha256": sha})
        return [SkillRecord(name=r["name"], version=r["version"], method=r["method"], task=r["task"], robot=r["robot"],
                            tags=tuple(tags.get(r["id"], ())), sources=tuple(sources.get(r["id"], ())),
                            metrics=json.loads(r["metrics_json"]), created_at=from_key(r["created_at"]),
                            added_at=from_key(r["added_at"]), path=self.skills_dir / r["file"],
                            file_sha256=r["file_sha256"], size_bytes=r["size_bytes"],
                            content_sha256=r["content_sha256"]) for r in rows]

    def _missing(self, conn: sqlite3.Connection, name: str, version: int | None) -> SkillNotFoundError:
        versions = [r[0] for r in conn.execute("SELECT version FROM skills WHERE name = ? ORDER BY version", [name])]
        if versions:
            return SkillNotFoundError(f"version: skill {name!r} has no version {version} in the library {self.path} "
                                      f"(it has {', '.join(map(str, versions))})")
        names = [r[0] for r in conn.execute("SELECT DISTINCT name FROM skills")]
        close = difflib.get_close_matches(name, names, n=3)
        hint = (f"; did you mean {', '.join(map(repr, close))}?" if close
                else f" ({len(names)} skill{'' if len(names) == 1 else 's'} stored)")
        return SkillNotFoundError(f"name: no skill {name!r} in the library {self.path}{hint}")

    @staticmethod
    def _key(name: Any, version: Any) -> tuple[str, int | None]:
        if not isinstance(name, str) or not name:
            raise TypeError(f"name: expected a skill name (a non-empty string), got {describe(name)}")
        return name, None if version is None else positive_int(version, "version")

    # ---- the API --------------------------------------------------------------------------------

    def add(self, skill: Skill, *, tags: Any = None) -> SkillRecord:
        """Store ``skill`` (a new version when its name is taken) and return its record.

        Parameters
        ----------
        skill : Skill
            Its name, task, robot, method, sources, metrics and created_at are indexed.
        tags : str or iterable of str, optional
            Labels to search by (non-empty, at most 64 characters, no ``,``).
        """
        if not isinstance(skill, Skill):
            raise TypeError(f"skill: expected a skilltransfer.skills.Skill, got {describe(skill)}")
        skill = replace(skill)  # runs the Skill's validation again: its fields may have been changed since
        tag_list = check_tags(tags)
        digest = files.skill_digest(skill)
        created = utc_key(skill.created_at, "skill.created_at")
        with self._sqlite(f"adding {skill.name!r}"), self._write() as txn:
            conn = txn.conn
            newest = conn.execute("SELECT id, content_sha256 FROM skills WHERE name = ? ORDER BY version DESC LIMIT 1",
                                  [skill.name]).fetchone()
            if newest is not None and newest["content_sha256"] == digest:
                sid = newest["id"]
            else:
                last = conn.execute("SELECT last_version FROM names WHERE name = ?", [skill.name]).fetchone()
                version = (last[0] if last else 0) + 1
                file, sha, size = files.store(skill, digest, self.skills_dir)
                sid = conn.execute(
                    "INSERT INTO skills (name, version, method, task, robot, created_at, added_at, file, file_sha256, "
                    "size_bytes, content_sha256, metrics_json) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    [skill.name, version, skill.method, skill.task, skill.robot, created, now_key(), file, sha, size,
                     digest, json.dumps(skill.metrics, sort_keys=True)]).lastrowid
                conn.execute("INSERT INTO names VALUES (?, ?) ON CONFLICT (name) DO UPDATE SET last_version = "
                             "excluded.last_version", [skill.name, version])
                conn.executemany("INSERT INTO sources VALUES (?, ?, ?, ?, ?)",
                                 [(sid, i, s["name"], s.get("file"), s["sha256"]) for i, s in enumerate(skill.sources)])
                conn.executemany("INSERT INTO metrics VALUES (?, ?, ?)",
                                 [(sid, k, v) for k, v in numeric_metrics(skill.metrics).items()])
            conn.executemany("INSERT OR IGNORE INTO tags VALUES (?, ?)", [(sid, t) for t in tag_list])
            return self._records(conn, "SELECT * FROM skills WHERE id = ?", [sid])[0]

    def add_file(self, path: str | Path, *, tags: Any = None) -> SkillRecord:
        """Read a skill file (``.npz``/``.h5``, checked by :func:`~skilltransfer.skills.load_skill`) and :meth:`add` it."""
        return self.add(load_skill(path), tags=tags)

    def record(self, name: str, version: int | None = None) -> SkillRecord:
        """The index's record of skill ``name`` (newest version, or ``version``).

        Raises
        ------
        SkillNotFoundError
            No such skill or version (a ``KeyError``; the message names what is stored instead).
        """
        name, version = self._key(name, version)
        sql = "SELECT * FROM skills WHERE name = ? " + ("AND version = ?" if version else "ORDER BY version DESC LIMIT 1")
        with self._sqlite("reading"), self._read() as conn:
            found = self._records(conn, sql, [name, version] if version else [name])
            if not found:
                raise self._missing(conn, name, version)
        return found[0]

    def get(self, name: str, version: int | None = None, *, verify: bool = True) -> Skill:
        """Load skill ``name`` (newest version, or ``version``), after checking the file's SHA-256 (``verify``).

        Raises
        ------
        SkillNotFoundError
            No such skill or version.
        LibraryError
            Its file is missing or differs from what was stored (changed outside skilltransfer).
        """
        rec = self.record(name, version)
        try:
            if verify and files.file_sha256(rec.path) != rec.file_sha256:
                raise LibraryError(f"{rec.path}: the file of {rec.name!r} v{rec.version} differs from the one stored "
                                   f"(SHA-256 mismatch): it was changed or damaged outside skilltransfer")
            return load_skill(rec.path)
        except FileNotFoundError:
            self.record(rec.name, rec.version)  # removed meanwhile: raises SkillNotFoundError
            raise LibraryError(f"{rec.path}: the file of {rec.name!r} v{rec.version} is missing: it was deleted outside "
                               f"skilltransfer") from None

    def versions(self, name: str) -> list[SkillRecord]:
        """Every stored version of ``name``, oldest first (empty when none)."""
        name, _ = self._key(name, None)
        with self._sqlite("reading"), self._read() as conn:
            return self._records(conn, "SELECT * FROM skills WHERE name = ? ORDER BY version", [name])

    def search(self, *, name: str | None = None, task: str | None = None, robot: str | None = None,
               method: str | None = None, tags: Any = None, source: str | None = None,
               metric_min: dict[str, float] | None = None, metric_max: dict[str, float] | None = None,
               since: Any = None, until: Any = None, all_versions: bool = False, order: str = "newest",
               limit: int | None = None) -> list[SkillRecord]:
        """The records that match every filter given.

        Parameters
        ----------
        name : str, optional
            A substring of the name, ASCII case-insensitive.
        task, robot, method : str, optional
            Exact matches.
        tags : str or iterable of str, optional
            Every one must be present.
        source : str, optional
            A source demonstration's SHA-256 (lowercase hex), name or file.
        metric_min, metric_max : dict, optional
            ``{metric: bound}``: numeric metrics >= / <= the bound (``{"fit_rmse": 0.5}``); a skill lacking the
            metric does not match.
        since, until : str or datetime, optional
            Bounds on ``created_at`` (inclusive; naive times are UTC).
        all_versions : bool
            False: each name's newest version only (filters apply to it).
        order : {"newest", "oldest", "name"}
            By ``created_at`` (newest first, or oldest first), or by name then version.
        limit : int, optional
            At most this many records.
        """
        sql, params = build_query(name=name, task=task, robot=robot, method=method, tags=tags, source=source,
                                  metric_min=metric_min, metric_max=metric_max, since=since, until=until,
                                  all_versions=all_versions, order=order, limit=limit)
        with self._sqlite("searching"), self._read() as conn:
            return self._records(conn, sql, params)

    def list(self, *, all_versions: bool = False, order: str = "newest") -> list[SkillRecord]:
        """Every skill's newest version (or every version), newest ``created_at`` first by default."""
        return self.search(all_versions=all_versions, order=order)

    def remove(self, name: str, version: int | None = None) -> list[SkillRecord]:
        """Remove every version of ``name`` (or only ``version``); return the removed records, oldest first.

        The rows go in one transaction, then the files no row names any more.

        Raises
        ------
        SkillNotFoundError
            No such skill or version.
        """
        name, version = self._key(name, version)
        sql = "SELECT * FROM skills WHERE name = ?" + (" AND version = ?" if version else "") + " ORDER BY version"
        with self._sqlite(f"removing {name!r}"), self._write() as txn:
            removed = self._records(txn.conn, sql, [name, version] if version else [name])
            if not removed:
                raise self._missing(txn.conn, name, version)
            txn.conn.execute("DELETE FROM skills WHERE name = ?" + (" AND version = ?" if version else ""),
                             [name, version] if version else [name])
            txn.candidates.extend(r.path for r in removed)
        return removed

    def export(self, name: str, destination: str | Path, version: int | None = None) -> Path:
        """Write skill ``name`` (newest version, or ``version``) to a skill file (``.npz``, ``.h5``, ``.hdf5``).

        Atomic; an existing file that is not a skill file is refused. Returns ``destination``.
        """
        rec = self.record(name, version)
        return export_skill(self.get(rec.name, rec.version), rec.path, destination)

    def export_all(self, folder: str | Path, *, all_versions: bool = False) -> list[Path]:
        """Write the library's skills (newest versions, or all) as a folder of skill files plus ``library.json``.

        The folder appears complete or not at all; an existing folder is replaced only when it is such an
        export. Returns the files written, manifest last.
        """
        with self._sqlite("exporting"), self._read() as conn:
            sql, params = build_query(all_versions=all_versions, order="name")
            records = self._records(conn, sql, params)
        return export_folder(records, self.get, folder)

    def check(self, *, load: bool = True) -> CheckReport:
        """Check every row: its file exists, matches its SHA-256 and (``load``) loads as the row's skill.

        Read-only; also runs SQLite's ``quick_check`` and lists the leftovers of interrupted writes.
        """
        problems: list[str] = []
        with self._sqlite("checking"), self._read() as conn:
            verdict = [r[0] for r in conn.execute("PRAGMA quick_check")]
            records = self._records(conn, "SELECT * FROM skills ORDER BY name, version", [])
            referenced = [r.path.name for r in records]
        if verdict != ["ok"]:
            problems.extend(f"{self.database}: {line}" for line in verdict)
        for rec in records:
            problem = self._file_problem(rec, load)
            if problem is not None and self._still_stored(rec):  # not removed meanwhile by another process
                problems.append(f"{rec.name!r} v{rec.version}: {problem}")
        return CheckReport(len(records), tuple(problems), tuple(files.leftovers(self.skills_dir, referenced)))

    @staticmethod
    def _file_problem(rec: SkillRecord, load: bool) -> str | None:
        try:
            if files.file_sha256(rec.path) != rec.file_sha256:
                return f"{rec.path} differs from the stored SHA-256"
            if not load:
                return None
            skill = load_skill(rec.path)
        except FileNotFoundError:
            return f"its file {rec.path} is missing"
        except (FileFormatError, OSError) as exc:
            return f"does not load ({exc})"
        if skill.name != rec.name or skill.method != rec.method or (
                rec.content_sha256 is not None and files.skill_digest(skill) != rec.content_sha256):
            return f"{rec.path} holds another skill ({skill.name!r}, {skill.method})"
        return None

    def _still_stored(self, rec: SkillRecord) -> bool:
        with self._read() as conn:
            return conn.execute("SELECT 1 FROM skills WHERE name = ? AND version = ? AND file = ?",
                                [rec.name, rec.version, rec.path.name]).fetchone() is not None

    def repair(self) -> list[Path]:
        """Remove the leftovers of interrupted writes (under the write lock); return what was removed."""
        with self._sqlite("repairing"), self._write() as txn:
            pass
        return txn.removed

    def close(self) -> None:
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __len__(self) -> int:
        """The number of skill names stored (each with one or more versions)."""
        with self._sqlite("counting"), self._read() as conn:
            return int(conn.execute("SELECT COUNT(DISTINCT name) FROM skills").fetchone()[0])

    def __contains__(self, name: object) -> bool:
        if not isinstance(name, str):
            return False
        with self._sqlite("reading"), self._read() as conn:
            return conn.execute("SELECT 1 FROM skills WHERE name = ? LIMIT 1", [name]).fetchone() is not None

    def __repr__(self) -> str:
        return f"Library({str(self.path)!r})"
