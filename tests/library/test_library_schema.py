"""The schema: a new library is created through every migration; a version-1 database written by raw SQL
is migrated in place (atomically: a failing migration leaves it as it was); a newer one is refused."""

import hashlib
import json
import sqlite3

import pytest
from library_skills import make_skill

from skilltransfer.library import SCHEMA_VERSION, Library
from skilltransfer.library.schema import MIGRATIONS
from skilltransfer.skills import save_skill

V1 = """
CREATE TABLE skills (
    id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, method TEXT NOT NULL, task TEXT, robot TEXT,
    created_at TEXT NOT NULL, file TEXT NOT NULL, sha256 TEXT NOT NULL, tags TEXT NOT NULL DEFAULT '',
    sources TEXT NOT NULL DEFAULT '[]', metrics TEXT NOT NULL DEFAULT '{}');
PRAGMA user_version = 1;
"""


def _v1_library(root, skills, tags):
    """A version-1 library: the files in skills/ and one row per skill, written with raw SQL."""
    (root / "skills").mkdir(parents=True)
    db = sqlite3.connect(root / "library.db")
    db.executescript(V1)
    for skill, tag_text in zip(skills, tags):
        staged = save_skill(skill, root / "staged.npz")
        sha = hashlib.sha256(staged.read_bytes()).hexdigest()
        staged.rename(root / "skills" / f"{sha}.npz")
        db.execute("INSERT INTO skills (name, method, task, robot, created_at, file, sha256, tags, sources, metrics) "
                   "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                   (skill.name, skill.method, skill.task, skill.robot, skill.created_at, f"{sha}.npz", sha, tag_text,
                    json.dumps(skill.sources), json.dumps(skill.metrics)))
    db.commit()
    db.close()


def _version(root):
    with sqlite3.connect(root / "library.db") as db:
        return db.execute("PRAGMA user_version").fetchone()[0]


def test_a_version_1_database_is_migrated_and_keeps_its_skills(tmp_path):
    root = tmp_path / "old"
    wood = make_skill(name="cut-wood", task="cutting", fit_rmse=0.1, created_at="2025-06-01T08:00:00+02:00")
    box = make_skill(name="push-box", task="pushing", robot="panda", fit_rmse=0.3, seed=1,
                     created_at="2025-07-01T08:00:00")
    _v1_library(root, [wood, box], ["kitchen, good", "good"])
    assert _version(root) == 1
    with Library(root) as library:
        assert _version(root) == SCHEMA_VERSION == 2
        records = library.list(order="oldest")
        assert [(r.name, r.version, r.task, r.robot, r.tags) for r in records] == [
            ("cut-wood", 1, "cutting", "iiwa", ("good", "kitchen")), ("push-box", 1, "pushing", "panda", ("good",))]
        assert records[0].created_at.isoformat() == "2025-06-01T06:00:00+00:00"  # normalised to UTC
        assert records[1].created_at.isoformat() == "2025-07-01T08:00:00+00:00"  # naive read as UTC
        assert records[0].content_sha256 is None and records[0].metrics == wood.metrics
        assert library.get("cut-wood").equals(wood) and library.get("push-box").equals(box)
        assert [r.name for r in library.search(tags=["good", "kitchen"])] == ["cut-wood"]
        assert [r.name for r in library.search(metric_max={"fit_rmse": 0.2})] == ["cut-wood"]
        assert [r.name for r in library.search(source=box.sources[1]["sha256"])] == ["push-box"]
        assert library.check().ok
        assert library.add(make_skill(name="cut-wood", seed=5)).version == 2
        library.remove("push-box")
    with Library(root) as again:  # already current: opened without migrating
        assert [(r.name, r.version) for r in again.list(all_versions=True, order="name")] == [("cut-wood", 1),
                                                                                           ("cut-wood", 2)]


def test_a_failing_migration_leaves_the_version_1_database_untouched(tmp_path):
    root = tmp_path / "old"
    _v1_library(root, [make_skill()], ["a"])
    with sqlite3.connect(root / "library.db") as db:
        db.execute("UPDATE skills SET metrics = 'not json'")
    with pytest.raises(ValueError, match=r"migrating the library from schema version 1 to 2 failed \(JSONDecodeError"):
        Library(root)
    assert _version(root) == 1
    with sqlite3.connect(root / "library.db") as db:
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        assert tables == {"skills"} and db.execute("SELECT tags FROM skills").fetchall() == [("a",)]


def test_a_new_library_goes_through_every_step_and_a_newer_one_is_refused(tmp_path):
    assert sorted(MIGRATIONS) == list(range(SCHEMA_VERSION))
    with Library(tmp_path / "new"):
        pass
    with sqlite3.connect(tmp_path / "new" / "library.db") as db:
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        columns = [r[1] for r in db.execute("PRAGMA table_info(skills)")]
        db.execute("PRAGMA user_version = 99")
    assert tables == {"skills", "tags", "sources", "metrics", "names", "state"}
    assert columns[:3] == ["id", "name", "version"] and "content_sha256" in columns
    with pytest.raises(ValueError, match="schema version 99 is newer than this skilltransfer reads"):
        Library(tmp_path / "new")
