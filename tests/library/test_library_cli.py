"""`skilltransfer library list|show|add|rm|export|check` on a real library folder, and their one-line errors."""

import json

import pytest
from library_skills import make_skill
from typer.testing import CliRunner

import skilltransfer.cli_library  # noqa: F401 - registers the `library` group on the app
from skilltransfer.cli import app
from skilltransfer.library import Library
from skilltransfer.skills import load_skill, save_skill

runner = CliRunner()


def _ok(*args, env=None):
    result = runner.invoke(app, [str(a) for a in args], env=env)
    assert result.exit_code == 0, result.output
    return result.stdout.strip().splitlines()


def _error(*args):
    result = runner.invoke(app, [str(a) for a in args])
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    return lines[0]


@pytest.fixture
def files(tmp_path):
    wood = save_skill(make_skill(name="cut-wood", task="cutting", fit_rmse=0.1), tmp_path / "wood.npz")
    box = save_skill(make_skill(name="push-box", task="pushing", robot="panda", fit_rmse=0.3, seed=1,
                                created_at="2026-02-01T00:00:00+00:00"), tmp_path / "box.h5")
    return wood, box


def test_add_list_show_export_rm(tmp_path, files):
    lib = tmp_path / "lib"
    wood, box = files
    out = _ok("library", "add", wood, box, "--tag", "good", "-L", lib)
    with Library(lib) as library:
        stored = {r.name: r for r in library.list()}
    assert out == [f"added cut-wood v1 from {wood}: {stored['cut-wood'].path}",
                   f"added push-box v1 from {box}: {stored['push-box'].path}"]
    assert _ok("library", "add", wood, "-L", lib)[-1].startswith("already stored cut-wood v1")
    assert _ok("library", "add", wood, "--name", "cut-wood-2", "-L", lib)[-1].startswith("added cut-wood-2 v1")

    listing = _ok("library", "list", "-L", lib, "--json", tmp_path / "list.json")
    assert listing[-2:] == [f"3 skills in {lib}", f"wrote {tmp_path / 'list.json'}"]
    records = json.loads((tmp_path / "list.json").read_text())["skills"]
    assert [r["name"] for r in records] == ["push-box", "cut-wood", "cut-wood-2"]  # same created_at: by name
    assert records[0]["tags"] == ["good"] and records[0]["robot"] == "panda"
    assert _ok("library", "list", "-L", lib, "--task", "cutting", "--max", "fit_rmse=0.2")[-1] == f"2 skills in {lib}"
    assert _ok("library", "list", "-L", lib, "--tag", "good", "--robot", "panda")[-1] == f"1 skill in {lib}"
    assert _ok("library", "list", "-L", lib, "--min", "fit_rmse=0.5")[-1] == f"0 skills in {lib}"

    shown = "\n".join(_ok("library", "show", "push-box", "-L", lib))
    assert "pushing" in shown and "panda" in shown and "fit_rmse" in shown and stored["push-box"].file_sha256[:40] in shown

    exported = _ok("library", "export", "push-box", "-o", tmp_path / "out.h5", "-L", lib)
    assert exported[-1] == f"wrote {tmp_path / 'out.h5'}"
    assert load_skill(tmp_path / "out.h5").equals(load_skill(box))
    whole = _ok("library", "export", "-o", tmp_path / "shared", "-L", lib)
    assert whole[-1] == f"wrote {tmp_path / 'shared'} (3 skill files and library.json)"
    assert (tmp_path / "shared" / "cut-wood-v1.npz").is_file()

    assert _ok("library", "rm", "cut-wood", "-L", lib) == [f"removed cut-wood v1 from {lib}"]
    assert _ok("library", "check", "-L", lib) == [f"2 stored versions checked in {lib}: consistent"]
    assert _error("library", "rm", "cut-wood", "-L", lib) == \
           f"error: name: no skill 'cut-wood' in the library {lib}; did you mean 'cut-wood-2'?"


def test_the_library_folder_comes_from_the_environment(tmp_path, files):
    env = {"SKILLTRANSFER_LIBRARY": str(tmp_path / "env_lib")}
    _ok("library", "add", files[0], env=env)
    assert _ok("library", "list", env=env)[-1] == f"1 skill in {tmp_path / 'env_lib'}"


def test_user_errors_are_one_line(tmp_path, files):
    lib = tmp_path / "lib"
    _ok("library", "add", files[0], "-L", lib)
    assert _error("library", "show", "nothing", "-L", lib) == \
           f"error: name: no skill 'nothing' in the library {lib} (1 skill stored)"
    assert _error("library", "show", "cut-wood", "--version", "3", "-L", lib) == \
           "error: version: skill 'cut-wood' has no version 3 in the library " + f"{lib} (it has 1)"
    assert _error("library", "list", "--max", "fit_rmse", "-L", lib) == \
           "error: --max: expected METRIC=NUMBER such as fit_rmse=0.5, got 'fit_rmse'"
    assert _error("library", "list", "--order", "random", "-L", lib).startswith("error: order: expected one of")
    assert _error("library", "add", tmp_path / "missing.npz", "-L", lib).startswith("error: ")
    (tmp_path / "notes.txt").write_text("x")
    assert _error("library", "add", tmp_path / "notes.txt", "-L", lib).startswith("error: path: a skill file ends in")
    assert _error("library", "add", files[0], files[1], "--name", "x", "-L", lib) == \
           "error: --name: renames one skill; 2 files were given"
    assert _error("library", "add", files[0], "--tag", "a,b", "-L", lib).startswith("error: tags: expected a non-empty")
    assert _error("library", "export", "-o", tmp_path / "o", "--version", "1", "-L", lib) == \
           "error: --version: applies to exporting one skill; give its NAME"
    assert _error("library", "list", "-L", tmp_path / "notes.txt").startswith("error: path: ")
    assert [r.name for r in Library(lib).list()] == ["cut-wood"]  # nothing changed by the refused commands


def test_check_reports_a_damaged_file_with_exit_code_1(tmp_path, files):
    lib = tmp_path / "lib"
    _ok("library", "add", files[0], "-L", lib)
    with Library(lib) as library:
        path = library.record("cut-wood").path
    path.write_bytes(path.read_bytes()[:-10])
    result = runner.invoke(app, ["library", "check", "-L", str(lib)])
    assert result.exit_code == 1
    assert "differs from the stored SHA-256" in result.stderr
    assert result.stdout.strip().splitlines()[-1] == f"1 stored versions checked in {lib}: 1 problems"


@pytest.mark.parametrize("command", ["list", "show", "add", "rm", "export", "check"])
def test_every_command_has_help_with_examples(command):
    result = runner.invoke(app, ["library", command, "--help"])
    assert result.exit_code == 0 and "Examples" in result.stdout and f"skilltransfer library {command}" in result.stdout


def test_add_with_a_bad_file_among_good_ones_stores_none(tmp_path, files):
    wood, box = files
    bad = tmp_path / "bad.npz"
    bad.write_text("not a skill")
    line = _error("library", "add", wood, box, bad, "-L", tmp_path / "lib")
    assert "bad.npz" in line
    assert Library(tmp_path / "lib").list() == []  # nothing half-added before the error
