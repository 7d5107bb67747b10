"""The command line: the Quickstart's first command, info, import between all formats, and user errors."""

import subprocess
import sys
from importlib.metadata import entry_points

import numpy as np
import pytest
from typer.testing import CliRunner

import skilltransfer as st
from skilltransfer.cli import app

runner = CliRunner()


def _run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "skilltransfer", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_console_script_is_declared():
    (script,) = [e for e in entry_points(group="console_scripts") if e.name == "skilltransfer"]
    assert script.value == "skilltransfer.cli:main"


def test_quickstart_import_lasa_and_info(tmp_path):
    imported = _run("import", "lasa:Angle", "-o", "angle.h5", cwd=tmp_path)
    assert imported.returncode == 0, imported.stderr
    assert imported.stdout.strip().splitlines()[-1] == "wrote angle.h5 (hdf5, 7 demonstrations)"
    shown = _run("info", "angle.h5", cwd=tmp_path)
    assert shown.returncode == 0, shown.stderr
    assert "angle.h5 (hdf5): 7 demonstrations" in shown.stdout
    rows = [line for line in shown.stdout.splitlines() if "Angle_" in line]
    assert len(rows) == 7 and all(" 1000 " in row for row in rows)
    assert st.load(tmp_path / "angle.h5").equals(st.load("lasa:Angle"))


def test_version():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and result.stdout.strip() == f"skilltransfer {st.__version__}"


def test_import_converts_between_all_formats(tmp_path):
    rng = np.random.default_rng(5)
    demo = st.Demonstration(
        t=np.arange(50) / 50, q=rng.normal(size=(50, 7)), force=rng.normal(size=(50, 3)),
        emg=st.Signal(rng.normal(size=(200, 8)).astype(np.float32), 200.0), score=8, name="cut",
    )
    st.save(demo, tmp_path / "a.h5")
    steps = [
        ("a.h5", "b.npz", []),
        ("b.npz", "c_csv", ["--format", "csv"]),
        ("c_csv", "d_bag", ["--format", "rosbag2", "--storage", "mcap"]),
        ("d_bag", "e_bag", ["--format", "rosbag2", "--out-topic", "emg=/myo/emg"]),
        ("e_bag", "f.h5", ["--topic", "emg=/myo/emg"]),
        ("e_bag", "g.h5", []),  # a bag of ours knows its topics
    ]
    for src, dst, extra in steps:
        result = runner.invoke(app, ["import", str(tmp_path / src), "-o", str(tmp_path / dst), *extra])
        assert result.exit_code == 0, result.output
        assert result.stdout.strip().endswith("1 demonstration)")
    assert st.load(tmp_path / "f.h5")[0].equals(demo) and st.load(tmp_path / "g.h5")[0].equals(demo)


def test_info_shows_signals_and_scores(tmp_path):
    demo = st.Demonstration(t=[0.0, 0.5, 1.0], q=np.zeros((3, 2)), emg=st.Signal(np.zeros((2000, 8)), 2000.0), score=7, name="lift")
    st.save(demo, tmp_path / "a.npz")
    result = runner.invoke(app, ["info", str(tmp_path / "a.npz")], env={"COLUMNS": "200"})
    assert result.exit_code == 0
    assert "emg 2000x8 @ 2000 Hz" in result.stdout and "q 3x2" in result.stdout and " 7 " in result.stdout


def test_info_of_a_trajectory(tmp_path):
    st.save(st.Trajectory(t=np.linspace(0, 2, 20), x=np.zeros((20, 3)), stiffness=np.ones((20, 1))), tmp_path / "g.h5")
    result = runner.invoke(app, ["info", str(tmp_path / "g.h5")])
    assert result.exit_code == 0 and "trajectory" in result.stdout and "x 20x3" in result.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["info", "missing.h5"], "error: missing.h5: no such file or directory"),
        (["import", "lasa:Circle", "-o", "c.h5"], "error: name: expected a LASA shape"),
        (["import", "lasa:Angle", "-o", "newdir"], "error: path: cannot tell the format of 'newdir'"),
        (["import", "lasa:Angle", "-o", "a.h5", "--resample", "linear"], "error: --resample: applies to reading ROS 2 bags only"),
        (["import", "lasa:Angle", "-o", "a.h5", "--format", "xls"], "error: --format: expected one of ['hdf5', 'npz', 'csv', 'rosbag2', 'robomimic', 'lerobot'], got 'xls'"),
        (["import", "lasa:Angle", "-o", "bag", "--format", "rosbag2", "--out-topic", "emg"], "error: --out-topic: expected FIELD=/topic, got 'emg'"),
        (["import", "lasa:Angle", "-o", "a.h5", "--topic", "emg=/e"], "error: --topic: applies to reading ROS 2 bags only"),
        (["import", "lasa:Angle", "-o", "a.h5", "--out-topic", "emg=/e"], "error: --out-topic: applies to writing ROS 2 bags only"),
        (["import", "lasa:Angle", "-o", "bag", "--format", "rosbag2", "--storage", "zip"], "error: storage: expected one of ['sqlite3', 'mcap']"),
    ],
)
def test_user_errors_are_one_line_with_exit_code_2(tmp_path, args, message, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), result.stderr


def test_truncated_file_is_a_one_line_error(tmp_path):
    st.save(st.load("lasa:Angle"), tmp_path / "a.h5")
    data = (tmp_path / "a.h5").read_bytes()
    (tmp_path / "a.h5").write_bytes(data[: len(data) // 2])
    result = _run("info", "a.h5", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().startswith("error: a.h5: not a readable HDF5 file") and len(result.stderr.strip().splitlines()) == 1


def test_every_command_has_help_with_an_example():
    for command in ("info", "import", "experiments", "segment", "align"):
        result = runner.invoke(app, [command, "--help"])
        assert result.exit_code == 0 and "skilltransfer " + command in result.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["import", "lasa:Angle"], "error: Missing option '-o' / '--output'."),
        (["nope"], "error: No such command 'nope'."),
        (["info", "a.h5", "--colour"], "error: No such option: --colour"),
        (["import", "lasa:Angle", "-o", "x.npz", "--format", "csv"], "error: --format: csv contradicts the output x.npz, which names a npz file"),
    ],
)
def test_usage_errors_are_one_line_with_exit_code_2_too(tmp_path, args, message):
    result = _run(*args, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip() == message, result.stderr


def test_names_and_paths_are_shown_literally_not_as_markup(tmp_path):
    folder = tmp_path / "[b]"
    folder.mkdir()
    st.save(st.Demonstration(t=[0.0, 1.0], x=[0.0, 1.0], name="[red]b"), folder / "m.h5")
    result = runner.invoke(app, ["info", str(folder / "m.h5")], env={"COLUMNS": "200"})
    assert result.exit_code == 0 and "[red]b" in result.stdout and "[b]" in result.stdout


def test_experiments_lists_runs_and_writes_strict_json(tmp_path):
    listed = runner.invoke(app, ["experiments", "--list"])
    assert listed.exit_code == 0 and {"lifting", "plugging"} <= set(listed.stdout.split())
    out = tmp_path / "plugging.json"
    result = runner.invoke(app, ["experiments", "plugging", "--quick", "--json", str(out)])
    assert result.exit_code == 0, result.stdout
    assert "semg plugs in" in result.stdout and f"wrote {out}" in result.stdout
    import json

    saved = json.loads(out.read_text())
    assert saved["name"] == "plugging" and saved["quick"] is True and all(saved["agrees"].values())
    assert set(saved["measured"]) == {"soft", "rigid", "semg"}


def test_unknown_experiment_is_a_one_line_error():
    result = runner.invoke(app, ["experiments", "juggling"])
    assert result.exit_code == 2
    assert "NAME: expected one of" in result.output


def test_a_disagreeing_claim_prints_its_note_and_many_conditions_print_one_row_per_value(monkeypatch):
    """The printing only: the result of a (fast) experiment with a disagreement and six conditions."""
    from skilltransfer import experiments as catalogue

    def fake_run(name, seed=0, quick=False):
        measured = {f"condition_{i}": {"success": i % 2 == 0, "rms_error_m": 0.001 * i} for i in range(6)}
        return {"name": name, "book": {}, "measured": measured, "seed": seed, "quick": quick,
                "agrees": {"first_claim": True, "second_claim": False},
                "notes": {"second_claim": "differs from the book: because of the scene", "other": "a remark"}}

    monkeypatch.setattr(catalogue, "run", fake_run)
    result = runner.invoke(app, ["experiments", "plugging"], env={"COLUMNS": "160"})
    assert result.exit_code == 1
    assert "differs from the book: because of the scene" in result.stdout
    assert "other: a remark" in result.stdout
    assert "condition_5" in result.stdout and "rms_error_m" in result.stdout
    rows = [line for line in result.stdout.splitlines() if "rms_error_m" in line]
    assert len(rows) == 6  # one row per condition and metric, not one column per condition


def test_experiments_json_is_strict_atomic_and_never_replaces_a_foreign_file(tmp_path, monkeypatch):
    import json

    from skilltransfer import experiments as catalogue

    def fake_run(name, seed=0, quick=False):
        measured = {"soft": {"error_m": float("nan"), "peak": np.float64(2.5), "trace": np.arange(3)}}
        return {"name": name, "book": {}, "measured": measured, "seed": seed, "quick": quick,
                "agrees": {"claim": True}, "notes": {}}

    monkeypatch.setattr(catalogue, "run", fake_run)
    out = tmp_path / "r.json"
    result = runner.invoke(app, ["experiments", "plugging", "--json", str(out)], env={"COLUMNS": "160"})
    assert result.exit_code == 0, result.output
    assert "—" in result.stdout and "nan" not in result.stdout  # one formatter: NaN shown as in the reports
    assert json.loads(out.read_text())["measured"]["soft"] == {"error_m": None, "peak": 2.5, "trace": [0, 1, 2]}
    notes = tmp_path / "notes.txt"
    notes.write_text("mine")
    result = runner.invoke(app, ["experiments", "plugging", "--json", str(notes)])
    assert result.exit_code == 2 and "refusing to overwrite" in result.output and notes.read_text() == "mine"


def test_import_converts_to_and_from_robomimic_and_lerobot(tmp_path):
    pytest.importorskip("pyarrow")
    t = np.arange(40) / 20.0  # both formats store one rate, not time stamps
    demos = st.DemoSet([st.Demonstration(t=t, q=np.column_stack([np.sin(t + k), np.cos(t)]), name=f"d{k}") for k in range(2)])
    st.save(demos, tmp_path / "angle.h5")
    robo = tmp_path / "angle_robomimic.hdf5"
    made = runner.invoke(app, ["import", str(tmp_path / "angle.h5"), "-o", str(robo), "--format", "robomimic"])
    assert made.exit_code == 0, made.output
    back = runner.invoke(app, ["import", str(robo), "-o", str(tmp_path / "back.npz")])
    assert back.exit_code == 0, back.output
    assert st.load(tmp_path / "back.npz").equals(st.load(tmp_path / "angle.h5"))
    lerobot = runner.invoke(app, ["import", str(tmp_path / "angle.h5"), "-o", str(tmp_path / "angle_lerobot"), "--format", "lerobot"])
    assert lerobot.exit_code == 0, lerobot.output
    wrong = runner.invoke(app, ["import", str(tmp_path / "angle.h5"), "-o", str(tmp_path / "x.npz"), "--rate-hz", "20"])
    assert wrong.exit_code == 2 and "--rate-hz: applies to reading robomimic files only" in wrong.output
