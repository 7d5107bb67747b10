"""LeRobot v2.x datasets: a dataset laid out by LeRobot's conventions (written here with pyarrow directly)
reads with the right shapes and time stamps; DemoSets round-trip; a missing pyarrow names the extra."""

import json
import sys
import warnings
from dataclasses import replace

import numpy as np
import pytest
from typer.testing import CliRunner

import skilltransfer as st
from skilltransfer import Demonstration, DemoSet, FileFormatError
from skilltransfer.cli import app
from skilltransfer.io import detect_format, lerobot

JOINTS = ["shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll", "gripper"]
LENGTHS = (30, 45, 20)
TASKS = ["pick the cube", "place the cube"]
FPS = 30


def _frames(episode, n):
    rng = np.random.default_rng(episode)
    state = rng.normal(size=(n, 6)).astype(np.float32)
    return {"state": state, "action": (state + 0.01).astype(np.float32),
            "timestamp": (np.arange(n) / FPS).astype(np.float32)}


def write_lerobot_dataset(root, *, chunks_size=1000, fixed_size=False, version="v2.1", drop_frame=None, names=True):
    """A dataset as LeRobot v2.1 writes it: info.json, episodes/tasks jsonl, one parquet file per episode."""
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    frames = {}
    offset = 0
    episodes = []
    for episode, n in enumerate(LENGTHS):
        f = frames[episode] = _frames(episode, n)
        timestamp = f["timestamp"]
        if drop_frame is not None and episode == 1:  # a frame lost in recording: a 2/fps gap
            timestamp = np.r_[timestamp[:drop_frame], timestamp[drop_frame + 1:], np.float32((n) / FPS)]
            f["timestamp"] = timestamp
        vector = (lambda v: pa.FixedSizeListArray.from_arrays(pa.array(v.ravel()), 6)) if fixed_size else \
                 (lambda v: pa.array(list(v), type=pa.list_(pa.float32())))
        task = 0 if episode < 2 else 1
        table = pa.table({
            "observation.state": vector(f["state"]),
            "action": vector(f["action"]),
            "observation.images.wrist": pa.array([{"bytes": b"\x89PNG", "path": None}] * n,
                                                 type=pa.struct([("bytes", pa.binary()), ("path", pa.string())])),
            "timestamp": pa.array(timestamp, type=pa.float32()),
            "frame_index": pa.array(np.arange(n), type=pa.int64()),
            "episode_index": pa.array(np.full(n, episode), type=pa.int64()),
            "index": pa.array(offset + np.arange(n), type=pa.int64()),
            "task_index": pa.array(np.full(n, task), type=pa.int64()),
            "next.done": pa.array(np.arange(n) == n - 1),
        })
        file = root / f"data/chunk-{episode // chunks_size:03d}/episode_{episode:06d}.parquet"
        file.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(table, file)
        episodes.append({"episode_index": episode, "tasks": [TASKS[task]], "length": n})
        offset += n
    scalar = {"dtype": "int64", "shape": [1], "names": None}
    info = {
        "codebase_version": version, "robot_type": "so100", "total_episodes": len(LENGTHS), "total_frames": offset,
        "total_tasks": 2, "total_videos": 0, "total_chunks": (len(LENGTHS) - 1) // chunks_size + 1,
        "chunks_size": chunks_size, "fps": FPS, "splits": {"train": f"0:{len(LENGTHS)}"},
        "data_path": "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet",
        "video_path": "videos/chunk-{episode_chunk:03d}/{video_key}/episode_{episode_index:06d}.mp4",
        "features": {
            "observation.state": {"dtype": "float32", "shape": [6], "names": JOINTS if names else None},
            "action": {"dtype": "float32", "shape": [6], "names": {"motors": JOINTS}},
            "observation.images.wrist": {"dtype": "image", "shape": [8, 8, 3], "names": ["height", "width", "channel"]},
            "timestamp": {"dtype": "float32", "shape": [1], "names": None},
            "frame_index": scalar, "episode_index": scalar, "index": scalar, "task_index": scalar,
            "next.done": {"dtype": "bool", "shape": [1], "names": None},
        },
    }
    (root / "meta").mkdir(parents=True, exist_ok=True)
    (root / "meta/info.json").write_text(json.dumps(info, indent=4))
    (root / "meta/episodes.jsonl").write_text("".join(json.dumps(e) + "\n" for e in episodes))
    (root / "meta/tasks.jsonl").write_text("".join(json.dumps({"task_index": i, "task": s}) + "\n"
                                                   for i, s in enumerate(TASKS)))
    return frames


def _load_quiet(path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return st.load(path, **options)


@pytest.mark.parametrize("fixed_size, version, names", [(False, "v2.1", True), (True, "v2.0", False)],
                         ids=["v2.1-list", "v2.0-fixed_size_list-unnamed"])
def test_a_lerobot_dataset_loads_with_the_right_shapes_and_time_stamps(tmp_path, fixed_size, version, names):
    root = tmp_path / "so100_pick"
    frames = write_lerobot_dataset(root, fixed_size=fixed_size, version=version, names=names)
    assert detect_format(root) == "lerobot"
    with pytest.warns(UserWarning, match="columns not read") as caught:
        demos = st.load(root)
    assert demos.names == ("episode_000000", "episode_000001", "episode_000002")
    assert demos.fields == ("q",)
    for i, demo in enumerate(demos):
        n = LENGTHS[i]
        assert demo.q.shape == (n, 6) and demo.t.shape == (n,)
        np.testing.assert_array_equal(demo.t, np.float32(np.arange(n) / FPS).astype(np.float64))  # as stored
        assert demo.t[-1] == pytest.approx((n - 1) / FPS, abs=1e-6)
        np.testing.assert_array_equal(demo.q, frames[i]["state"].astype(np.float64))
        assert demo.columns["q"] == (tuple(JOINTS) if names else tuple(f"q{k}" for k in range(6)))
        assert demo.meta == {"episode_index": i, "task": TASKS[0 if i < 2 else 1]}
    assert demos.meta["robot"] == "so100" and "task" not in demos.meta  # two tasks
    assert demos.meta["lerobot"] == {"codebase_version": version, "fps": 30, "robot_type": "so100",
                                     "unread": ["action", "next.done", "observation.images.wrist"]}
    assert "observation.images.wrist" in str(caught[0].message)


def test_fields_map_parts_of_a_vector_and_other_columns(tmp_path):
    root = tmp_path / "ds"
    frames = write_lerobot_dataset(root)
    demos = _load_quiet(root, fields={"q": ("observation.state", slice(0, 5)), "x": "action",
                                      "stiffness": ("observation.state", ["gripper"])}, units={"q": "deg"})
    demo = demos[1]
    assert demo.q.shape == (45, 5) and demo.x.shape == (45, 6) and demo.stiffness.shape == (45, 1)
    assert demo.columns["q"] == tuple(JOINTS[:5]) and demo.columns["x"] == tuple(JOINTS)  # names from {"motors": ...}
    np.testing.assert_array_equal(demo.stiffness[:, 0], frames[1]["state"][:, 5])
    assert demo.units["q"] == "deg"
    state_as_x = _load_quiet(root, fields={"q": None, "x": ("observation.state", [0, 1, 2])})
    assert state_as_x.fields == ("x",) and state_as_x[2].x.shape == (20, 3)
    with pytest.raises(FileFormatError, match=r"no column 'observation.velocity' \(mapped to 'qd'\)"):
        _load_quiet(root, fields={"qd": "observation.velocity"})
    with pytest.raises(FileFormatError, match=r"'observation.images.wrist' holds struct"):
        _load_quiet(root, fields={"x": "observation.images.wrist"})
    with pytest.raises(FileFormatError, match=r"\['elbow'\] are not names of 'observation.state'"):
        _load_quiet(root, fields={"q": ("observation.state", ["elbow"])})


def test_episodes_are_found_through_the_chunk_template(tmp_path):
    root = tmp_path / "ds"
    write_lerobot_dataset(root, chunks_size=2)
    assert (root / "data/chunk-001/episode_000002.parquet").is_file()
    demos = _load_quiet(root)
    assert [d.n_samples for d in demos] == list(LENGTHS)
    assert _load_quiet(root, episodes=[2, 0]).names == ("episode_000002", "episode_000000")


def test_a_missing_episode_file_is_an_error_naming_it(tmp_path):
    root = tmp_path / "ds"
    write_lerobot_dataset(root)
    (root / "data/chunk-000/episode_000001.parquet").unlink()
    with pytest.raises(FileFormatError, match=r"data/chunk-000/episode_000001\.parquet is missing \(episode 1 .*episodes="):
        _load_quiet(root)
    assert _load_quiet(root, episodes=[0, 2]).names == ("episode_000000", "episode_000002")
    with pytest.raises(FileFormatError, match=r"episodes \[7\] are not in meta/episodes\.jsonl"):
        _load_quiet(root, episodes=[7])


def test_time_stamps_off_the_fps_are_an_error_unless_taken_as_they_are(tmp_path):
    root = tmp_path / "ds"
    write_lerobot_dataset(root, drop_frame=10)
    with pytest.raises(FileFormatError, match=r"episode 1 .*timestamp\[10\] - timestamp\[9\] = 0\.0666667 s, but fps=30 gives 0\.0333333 s"):
        _load_quiet(root)
    demos = _load_quiet(root, tolerance_s=None)
    t = demos[1].t
    assert t.shape == (45,) and t[10] - t[9] == pytest.approx(2 / FPS, abs=1e-6)  # the gap is kept, not filled


def test_inconsistent_datasets_are_refused(tmp_path):
    root = tmp_path / "ds"
    write_lerobot_dataset(root)
    lines = (root / "meta/episodes.jsonl").read_text().splitlines()
    lines[2] = json.dumps({"episode_index": 2, "tasks": [TASKS[1]], "length": 21})
    (root / "meta/episodes.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(FileFormatError, match=r"episode 2 .*20 rows but meta/episodes\.jsonl says length 21"):
        _load_quiet(root)
    newer = tmp_path / "v3"
    write_lerobot_dataset(newer, version="v3.0")
    with pytest.raises(FileFormatError, match=r"codebase_version 'v3.0'; this reader reads LeRobot v2.0/v2.1"):
        _load_quiet(newer)


def _demoset():
    rng = np.random.default_rng(5)
    demos = [Demonstration(t=0.5 + np.arange(n) / 50.0, q=rng.normal(size=(n, 4)), qd=rng.normal(size=(n, 4)),
                           x=rng.normal(size=(n, 3)), force=rng.normal(size=(n, 3)), score=7.0, name=f"trial{i}",
                           meta={"task": "reach", "subject": "s2"}, columns={"q": ["a", "b", "c", "d"]})
             for i, n in enumerate((25, 33))]
    return DemoSet(demos, meta={"task": "reach", "robot": "panda"})


def test_round_trip_float64_is_exact_and_float32_is_lerobots(tmp_path):
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    demos = _demoset()
    st.save(demos, tmp_path / "exact", format="lerobot", dtype="float64")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert st.load(tmp_path / "exact").equals(demos)
    st.save(demos, tmp_path / "lr", format="lerobot")
    back = st.load(tmp_path / "lr")
    for a, b in zip(demos, back):
        assert b.name == a.name and b.meta == a.meta and b.columns == a.columns and b.score == a.score
        for key in ("t", "q", "qd", "x", "force"):
            np.testing.assert_allclose(getattr(b, key), getattr(a, key), rtol=1e-6, atol=1e-7)
    info = json.loads((tmp_path / "lr/meta/info.json").read_text())
    assert info["codebase_version"] == "v2.1" and info["fps"] == 50 and info["robot_type"] == "panda"
    assert info["total_episodes"] == 2 and info["total_frames"] == 58 and info["total_tasks"] == 1
    assert info["features"]["observation.state"] == {"dtype": "float32", "shape": [4], "names": ["a", "b", "c", "d"]}
    assert {"observation.velocity", "observation.x", "observation.force", "action", "timestamp", "frame_index",
            "episode_index", "index", "task_index"} <= set(info["features"])
    table = pq.read_table(tmp_path / "lr/data/chunk-000/episode_000001.parquet")
    assert table.num_rows == 33 and table.schema.field("timestamp").type == pa.float32()
    assert table.schema.field("observation.state").type.value_type == pa.float32()
    np.testing.assert_array_equal(table.column("index").to_numpy(), 25 + np.arange(33))
    np.testing.assert_array_equal(np.stack(table.column("action").to_numpy(zero_copy_only=False)),
                                  demos[1].q.astype(np.float32))
    episodes = [json.loads(line) for line in (tmp_path / "lr/meta/episodes.jsonl").read_text().splitlines()]
    assert [(e["episode_index"], e["length"], e["tasks"]) for e in episodes] == [(0, 25, ["reach"]), (1, 33, ["reach"])]
    assert (tmp_path / "lr/meta/tasks.jsonl").read_text() == '{"task_index": 0, "task": "reach"}\n'
    stats = [json.loads(line) for line in (tmp_path / "lr/meta/episodes_stats.jsonl").read_text().splitlines()]
    assert stats[0]["stats"]["observation.state"]["count"] == [25]
    np.testing.assert_allclose(stats[0]["stats"]["observation.state"]["max"], demos[0].q.max(axis=0), rtol=1e-6)


def test_a_foreign_dataset_writes_back_and_reads_the_same(tmp_path):
    root = tmp_path / "ds"
    write_lerobot_dataset(root)
    demos = _load_quiet(root)
    st.save(demos, tmp_path / "copy", format="lerobot")
    again = st.load(tmp_path / "copy")
    assert again.equals(demos)  # float32 values and time stamps survive float32 exactly


def test_the_writer_refuses_what_lerobot_cannot_hold(tmp_path):
    pytest.importorskip("pyarrow")
    demos = _demoset()
    jitter = replace(demos[0], t=demos[0].t + np.r_[0.0, 5e-4, np.zeros(23)])
    with pytest.raises(ValueError, match=r"LeRobot needs samples at one uniform rate; demonstration 'trial0' \(mean rate 50 Hz\) has t\[1\]=0.5205 s"):
        lerobot.write(jitter, tmp_path / "a")
    with pytest.raises(ValueError, match="dtype: expected one of"):
        lerobot.write(demos, tmp_path / "a", dtype="float16")
    with pytest.raises(ValueError, match="fields: each field needs its own column"):
        lerobot.write(demos, tmp_path / "a", fields={"x": "observation.state"})
    late = replace(demos[0], t=1e9 + np.arange(25) / 50.0)  # written from 0, its start kept: no float32 collision
    lerobot.write(late, tmp_path / "a")
    np.testing.assert_allclose(lerobot.read(tmp_path / "a")[0].t, late.t, rtol=0, atol=1e-6)
    mine = tmp_path / "mine"
    write_lerobot_dataset(mine)
    with pytest.raises(FileExistsError):
        st.save(demos, mine, format="lerobot")


def test_skilltransfer_import_converts_to_and_from_lerobot(tmp_path):
    root = tmp_path / "ds"
    write_lerobot_dataset(root)
    runner = CliRunner()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = runner.invoke(app, ["import", str(root), "-o", str(tmp_path / "ds.h5")])
        assert result.exit_code == 0, result.output
        result = runner.invoke(app, ["import", str(tmp_path / "ds.h5"), "-o", str(tmp_path / "back"), "--format", "lerobot"])
        assert result.exit_code == 0, result.output
    assert st.load(tmp_path / "back").equals(_load_quiet(root))


def test_without_pyarrow_the_error_names_the_extra(tmp_path, monkeypatch):
    for name in ("pyarrow", "pyarrow.parquet", "pyarrow.compute"):
        monkeypatch.setitem(sys.modules, name, None)  # what an environment without pyarrow shows import
    (tmp_path / "ds/meta").mkdir(parents=True)
    (tmp_path / "ds/meta/info.json").write_text("{}")
    assert detect_format(tmp_path / "ds") == "lerobot"  # telling the format needs no pyarrow
    with pytest.raises(ModuleNotFoundError, match=r"need the 'pyarrow' package.*pip install 'skilltransfer\[lerobot\]'"):
        st.load(tmp_path / "ds")
    with pytest.raises(ModuleNotFoundError, match=r"skilltransfer\[lerobot\]"):
        st.save(_demoset(), tmp_path / "out", format="lerobot")


def test_a_clock_that_starts_late_round_trips_and_is_written_from_zero(tmp_path):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    t = 5000.0 + np.arange(90) / 30.0  # e.g. an LSL or bag clock: float32 steps there are 0.5 ms
    demo = st.Demonstration(t=t, q=np.column_stack([np.sin(t), np.cos(t)]), name="late")
    st.save(st.DemoSet([demo]), tmp_path / "late", format="lerobot")
    stamps = pq.read_table(tmp_path / "late" / "data" / "chunk-000" / "episode_000000.parquet")["timestamp"]
    assert stamps.type == pa.float32() and stamps[0].as_py() == 0.0  # LeRobot's convention: frame_index / fps
    back = st.load(tmp_path / "late")[0]
    np.testing.assert_allclose(back.t, t, atol=1e-4)
