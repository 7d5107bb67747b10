"""The skill library on real SQLite files: what is stored and found again, versions, search, integrity,
leftovers of interrupted writes, export and the errors at the boundary."""

import hashlib
import json
import sqlite3
from dataclasses import replace
from datetime import UTC, datetime

import pytest
from library_skills import make_skill

from skilltransfer.library import (
    SCHEMA_VERSION,
    Library,
    LibraryError,
    SkillNotFoundError,
    default_path,
)
from skilltransfer.library.files import skill_digest
from skilltransfer.skills import load_skill, save_skill


def _sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _stored(library):
    return sorted(p.name for p in library.skills_dir.iterdir() if p.is_file())


def test_add_then_get_gives_back_the_same_skill_and_its_record(tmp_path, skill):
    with Library(tmp_path / "lib") as library:
        record = library.add(skill, tags=["kitchen", " good ", "kitchen"])
        assert (record.name, record.version, record.method, record.task, record.robot) == \
               ("reach-dmp", 1, "dmp", "reach", "iiwa")
        assert record.tags == ("good", "kitchen")
        assert record.sources == tuple({"name": s["name"], "file": s["file"], "sha256": s["sha256"]} for s in skill.sources)
        assert len(record.sources) == 2 and record.sources[0]["file"] == "synthetic-0.h5"
        assert record.metrics == skill.metrics and record.metrics["n_demonstrations"] == 2
        assert record.created_at == datetime(2026, 1, 5, 10, 0, tzinfo=UTC)
        assert abs((datetime.now(UTC) - record.added_at).total_seconds()) < 60
        # Content-addressed: the file is named by the SHA-256 of its bytes, beside the database.
        assert record.path.parent == tmp_path / "lib" / "skills"
        assert record.path.name == f"{record.file_sha256}.npz" == f"{_sha(record.path)}.npz"
        assert record.size_bytes == record.path.stat().st_size
        assert record.content_sha256 == skill_digest(skill)
        back = library.get("reach-dmp")
        assert back.equals(skill)
        assert library.record("reach-dmp") == record and len(library) == 1 and "reach-dmp" in library
    mode = sqlite3.connect(tmp_path / "lib" / "library.db").execute("PRAGMA journal_mode").fetchone()[0]
    version = sqlite3.connect(tmp_path / "lib" / "library.db").execute("PRAGMA user_version").fetchone()[0]
    assert mode == "wal" and version == SCHEMA_VERSION == 2


def test_a_taken_name_gets_a_new_version_and_an_identical_skill_is_kept_once(tmp_path):
    first, second = make_skill(seed=0), make_skill(seed=1)
    with Library(tmp_path / "lib") as library:
        assert library.add(first, tags="a").version == 1
        assert library.add(second).version == 2
        again = library.add(second, tags=["b"])  # identical to the newest version: no new one, tags extended
        assert (again.version, again.tags) == (2, ("b",))
        assert len(_stored(library)) == 2
        assert library.get("reach-dmp").equals(second) and library.get("reach-dmp", 1).equals(first)
        assert library.add(first).version == 3  # identical to an older version only: a new version
        assert [r.version for r in library.versions("reach-dmp")] == [1, 2, 3]
        assert [r.version for r in library.remove("reach-dmp", 3)] == [3]
        assert library.add(make_skill(seed=2)).version == 4  # numbers are never reused
        assert [r.version for r in library.list(all_versions=True)] == [4, 2, 1]
        assert [r.version for r in library.list()] == [4] and len(library) == 1
        removed = library.remove("reach-dmp")
        assert [r.version for r in removed] == [1, 2, 4]
        assert library.list() == [] and _stored(library) == [] and "reach-dmp" not in library


def test_removing_or_getting_a_missing_skill_names_what_is_there(tmp_path, skill):
    with Library(tmp_path / "lib") as library:
        library.add(skill)
        with pytest.raises(SkillNotFoundError, match=r"^name: no skill 'reach-dm' .*did you mean 'reach-dmp'\?"):
            library.remove("reach-dm")
        with pytest.raises(KeyError, match=r"^name: no skill 'other' in the library .* \(1 skill stored\)"):
            library.get("other")
        with pytest.raises(SkillNotFoundError, match=r"^version: skill 'reach-dmp' has no version 7 .*\(it has 1\)"):
            library.remove("reach-dmp", 7)
        assert [r.name for r in library.list()] == ["reach-dmp"]


def _catalogue(library):
    """Six skills: name, task, robot, tags, fit_rmse, created_at (one per day of January 2026)."""
    rows = [("cut-wood", "cutting", "iiwa", ["kitchen", "good"], 0.10),
            ("cut-bread", "cutting", "panda", ["kitchen"], 0.40),
            ("push-box", "pushing", "baxter_left", ["good"], 0.25),
            ("press-button", "pressing", "iiwa", [], 0.05),
            ("Cut-Cake", "cutting", "iiwa", ["good"], 0.70),
            ("wipe", None, None, ["kitchen"], 1.5)]
    for day, (name, task, robot, tags, rmse) in enumerate(rows, start=1):
        library.add(make_skill(name=name, task=task, robot=robot, fit_rmse=rmse, seed=day,
                               created_at=f"2026-01-{day:02d}T12:00:00+00:00"), tags=tags)


def test_search_filters_and_orders(tmp_path):
    with Library(tmp_path / "lib") as library:
        _catalogue(library)

        def names(**filters):
            return [r.name for r in library.search(**filters)]

        assert names() == ["wipe", "Cut-Cake", "press-button", "push-box", "cut-bread", "cut-wood"]  # newest first
        assert names(order="oldest")[0] == "cut-wood" and names(order="name")[0] == "Cut-Cake"
        assert names(task="cutting") == ["Cut-Cake", "cut-bread", "cut-wood"]
        assert names(task="cutting", robot="iiwa") == ["Cut-Cake", "cut-wood"]
        assert names(tags="good") == ["Cut-Cake", "push-box", "cut-wood"]
        assert names(tags=["good", "kitchen"]) == ["cut-wood"]
        assert names(name="CUT") == ["Cut-Cake", "cut-bread", "cut-wood"]  # case-insensitive substring
        assert names(metric_max={"fit_rmse": 0.25}) == ["press-button", "push-box", "cut-wood"]  # inclusive
        assert names(metric_min={"fit_rmse": 0.4}, metric_max={"fit_rmse": 1.0}) == ["Cut-Cake", "cut-bread"]
        assert names(metric_max={"no_such_metric": 1e9}) == []
        assert names(since="2026-01-03T12:00:00Z", until=datetime(2026, 1, 4, 12)) == ["press-button", "push-box"]
        assert names(since="2026-01-03T13:00:00+01:00", limit=2) == ["wipe", "Cut-Cake"]  # 12:00 UTC, inclusive
        assert names(method="dmp", limit=1) == ["wipe"] and names(method="hsmm") == []
        cake = library.record("Cut-Cake")
        assert names(source=cake.sources[0]["sha256"]) == ["Cut-Cake"]
        assert names(source="synthetic-3.h5") == ["push-box"] and len(names(source="demo0")) == 6
        # A newer version replaces the old in the default search; every version is there with all_versions.
        library.add(make_skill(name="cut-wood", task="cutting", robot="panda", seed=9, created_at="2026-02-01T00:00:00"))
        assert names(task="cutting", robot="iiwa") == ["Cut-Cake"]
        hits = library.search(task="cutting", robot="iiwa", all_versions=True)
        assert [(r.name, r.version) for r in hits] == [("Cut-Cake", 1), ("cut-wood", 1)]


def test_the_default_folder_follows_the_environment(tmp_path, monkeypatch, skill):
    monkeypatch.setenv("SKILLTRANSFER_LIBRARY", str(tmp_path / "from_env"))
    assert default_path() == tmp_path / "from_env"
    with Library() as library:
        library.add(skill)
        assert library.path == tmp_path / "from_env" and (tmp_path / "from_env" / "library.db").is_file()
    with Library(tmp_path / "explicit") as library:  # path= wins over the environment
        assert library.list() == []
    monkeypatch.setenv("SKILLTRANSFER_LIBRARY", "")
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    monkeypatch.setattr("sys.platform", "linux")
    assert default_path() == tmp_path / "data" / "skilltransfer" / "library"


def test_two_handles_on_one_folder_see_each_others_writes(tmp_path):
    with Library(tmp_path / "lib") as a, Library(tmp_path / "lib") as b:
        a.add(make_skill(name="one"))
        assert [r.name for r in b.list()] == ["one"]
        b.add(make_skill(name="two", created_at="2026-03-01T00:00:00+00:00"))
        assert [r.name for r in a.list()] == ["two", "one"]
        b.remove("one")
        assert [r.name for r in a.list()] == ["two"]


def test_a_damaged_or_deleted_file_is_refused_and_reported(tmp_path, skill):
    with Library(tmp_path / "lib") as library:
        record = library.add(skill)
        library.add(make_skill(name="other"))
        data = bytearray(record.path.read_bytes())
        data[len(data) // 2] ^= 0xFF
        record.path.write_bytes(bytes(data))
        with pytest.raises(LibraryError, match=r"differs from the one stored \(SHA-256 mismatch\)"):
            library.get("reach-dmp")
        report = library.check()
        assert not report.ok and len(report.problems) == 1 and "differs from the stored SHA-256" in report.problems[0]
        record.path.unlink()
        with pytest.raises(LibraryError, match="is missing: it was deleted outside skilltransfer"):
            library.get("reach-dmp")
        assert "is missing" in library.check().problems[0]
        assert library.get("other").name == "other"


def test_leftovers_of_interrupted_writes_are_listed_then_removed_by_the_next_write(tmp_path, skill):
    with Library(tmp_path / "lib") as library:
        kept = library.add(skill)
        staged = library.skills_dir / ".staging" / "0123abcd.npz"
        save_skill(skill, staged)  # a writer killed before its rename
        renamed = library.skills_dir / f"{'e' * 64}.npz"
        save_skill(skill, renamed)  # ... or between its rename and its commit
        scratch = library.skills_dir / ".staging" / ".x.npz.tmp1234"
        scratch.mkdir()  # save_skill's own scratch folder
        foreign = library.skills_dir / "notes.txt"
        foreign.write_text("not the library's")
        report = library.check()
        assert report.ok and set(report.leftovers) == {staged, renamed, scratch}
        library.add(make_skill(name="next"))
        assert library.check().leftovers == ()
        assert not staged.exists() and not renamed.exists() and not scratch.exists() and foreign.exists()
        assert library.get("reach-dmp").equals(skill) and kept.path.exists()
        save_skill(skill, renamed)
        assert library.repair() == [renamed] and not renamed.exists()


def test_export_one_skill_and_the_whole_library(tmp_path):
    with Library(tmp_path / "lib") as library:
        _catalogue(library)
        record = library.record("cut-wood")
        out = library.export("cut-wood", tmp_path / "wood.npz")
        assert out.read_bytes() == record.path.read_bytes()
        h5 = library.export("cut-wood", tmp_path / "wood.h5", version=1)
        assert load_skill(h5).equals(library.get("cut-wood"))
        (tmp_path / "notes.npz").write_text("mine")
        with pytest.raises(FileExistsError, match="not an output of this format"):
            library.export("cut-wood", tmp_path / "notes.npz")
        with pytest.raises(ValueError, match=r"^path: a skill file ends in one of"):
            library.export("cut-wood", tmp_path / "wood.txt")
        library.add(make_skill(name="cut-wood", seed=20))
        written = library.export_all(tmp_path / "shared")
        assert [p.name for p in written][-1] == "library.json" and len(written) == 7
        manifest = json.loads((tmp_path / "shared" / "library.json").read_text())
        assert manifest["format"] == "skilltransfer-library-export" and len(manifest["skills"]) == 6
        entry = next(e for e in manifest["skills"] if e["name"] == "cut-wood")
        assert (entry["version"], entry["file"], entry["tags"]) == (2, "cut-wood-v2.npz", [])
        assert load_skill(tmp_path / "shared" / "Cut-Cake-v1.npz").equals(library.get("Cut-Cake"))
        everything = library.export_all(tmp_path / "shared", all_versions=True)  # replaces its own export
        assert len(everything) == 8 and sorted(p.name for p in (tmp_path / "shared").iterdir()) == \
               sorted(p.name for p in everything)
        (tmp_path / "mine").mkdir()
        (tmp_path / "mine" / "thesis.tex").write_text("x")
        with pytest.raises(FileExistsError, match="refusing to overwrite"):
            library.export_all(tmp_path / "mine")


def test_errors_at_the_boundary_name_the_argument(tmp_path, skill):
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match=r"^path: .* is a file; a skill library is a folder"):
        Library(tmp_path / "file")
    (tmp_path / "home").mkdir()
    (tmp_path / "home" / "thesis.tex").write_text("x")
    with pytest.raises(ValueError, match=r"^path: .* is a folder that is not a skill library"):
        Library(tmp_path / "home")
    with pytest.raises(TypeError, match="^path: expected a library folder"):
        Library(42)
    with pytest.raises(ValueError, match="^timeout_s:"):
        Library(tmp_path / "lib", timeout_s=0)
    with Library(tmp_path / "lib") as library:
        with pytest.raises(TypeError, match="^skill: expected a skilltransfer.skills.Skill"):
            library.add(skill.model)
        for tags in (["a,b"], [""], ["x" * 65]):
            with pytest.raises(ValueError, match="^tags: expected a non-empty printable tag"):
                library.add(skill, tags=tags)
        with pytest.raises(TypeError, match="^tags: expected a string tag"):
            library.add(skill, tags=[3])
        broken = replace(skill)
        broken.name = "a/b"  # changed after construction: checked again at the boundary
        with pytest.raises(ValueError, match="^name: expected a non-empty printable string"):
            library.add(broken)
        with pytest.raises(ValueError, match="^version: expected an integer >= 1, got 0"):
            library.get("reach-dmp", 0)
        with pytest.raises(TypeError, match="^name: expected a skill name"):
            library.record(None)
        with pytest.raises(TypeError, match=r"^metric_max: expected a dict \{metric: number\}"):
            library.search(metric_max=0.5)
        with pytest.raises(ValueError, match=r"^metric_min\['fit_rmse'\]: expected a finite number, got nan"):
            library.search(metric_min={"fit_rmse": float("nan")})
        with pytest.raises(ValueError, match=r"^order: expected one of \['newest', 'oldest', 'name'\]"):
            library.search(order="random")
        with pytest.raises(ValueError, match="^since: expected an ISO 8601 time"):
            library.search(since="yesterday")
        with pytest.raises(ValueError, match="^limit: expected an integer >= 1"):
            library.search(limit=0)
        assert library.list() == []  # nothing was stored by the refused calls
        assert library.skills_dir.joinpath(".staging").is_dir() and _stored(library) == []
    library.close()
    with pytest.raises(LibraryError, match="the library is closed"):
        library.list()


def test_a_database_that_is_not_a_library_is_refused(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "library.db").write_bytes(b"this is not SQLite" * 100)
    with pytest.raises(LibraryError, match="not a usable skill library database"):
        Library(tmp_path / "lib")
