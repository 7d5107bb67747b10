"""Corrupt, truncated or foreign files give one clear line naming the path, never a deep traceback."""

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

import skilltransfer as st
from skilltransfer import Demonstration, FileFormatError, Signal


@pytest.fixture
def demos(rng):
    return [
        Demonstration(
            t=np.arange(400) / 100.0, q=rng.normal(size=(400, 7)), force=rng.normal(size=(400, 3)),
            emg=Signal(rng.normal(size=(8000, 8)).astype(np.float32), 2000.0), name=f"lift{i}",
        )
        for i in range(2)
    ]


def _truncate(path: Path, fraction: float = 0.5) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])


def _assert_one_line(exc_info, path) -> None:
    message = str(exc_info.value)
    assert "\n" not in message and message.startswith(str(path)), message


def _saved(demos, path, **options):
    st.save(st.DemoSet(demos), path, **options)
    return path


@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.9])
def test_truncated_hdf5(demos, tmp_path, fraction):
    path = _saved(demos, tmp_path / "d.h5")
    _truncate(path, fraction)
    with pytest.raises(FileFormatError) as info:
        st.load(path)
    _assert_one_line(info, path)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.9])
def test_truncated_bag(demos, tmp_path, storage, fraction):
    bag = _saved(demos[:1], tmp_path / "bag", format="rosbag2", storage=storage)
    # A single demonstration in a DemoSet is written as a folder of bags; take the bag itself.
    inner = bag / "lift0"
    (storage_file,) = [p for p in inner.iterdir() if p.suffix in (".db3", ".mcap")]
    _truncate(storage_file, fraction)
    with pytest.raises(FileFormatError) as info:
        st.load(inner)
    _assert_one_line(info, inner)


def test_truncated_and_pickled_npz(demos, tmp_path):
    path = _saved(demos, tmp_path / "d.npz")
    _truncate(path)
    with pytest.raises(FileFormatError) as info:
        st.load(path)
    _assert_one_line(info, path)

    pickled = tmp_path / "objects.npz"
    np.savez(pickled, __header__=np.array({"format": "skilltransfer"}, dtype=object))
    with pytest.raises(FileFormatError, match="pickled Python objects, which are never loaded"):
        st.load(pickled)


def test_npz_without_header_and_with_a_future_version(tmp_path):
    plain = tmp_path / "plain.npz"
    np.savez(plain, a=np.zeros(3))
    with pytest.raises(FileFormatError, match="not a skilltransfer .npz archive"):
        st.load(plain)
    future = tmp_path / "future.npz"
    np.savez(future, __header__=np.array(json.dumps({"format": "skilltransfer", "version": 99, "kind": "demos", "demos": []})))
    with pytest.raises(FileFormatError, match="format version 99 is newer than this library reads"):
        st.load(future)


def test_garbage_with_a_known_suffix(tmp_path):
    for name in ("junk.h5", "junk.npz"):
        path = tmp_path / name
        path.write_bytes(b"this is not what the suffix says" * 10)
        with pytest.raises(FileFormatError) as info:
            st.load(path)
        _assert_one_line(info, path)


def test_hdf5_without_demos_group(tmp_path):
    import h5py

    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f["images"] = np.zeros(3)
    with pytest.raises(FileFormatError, match=r"no '/demos' group"):
        st.load(path)


def test_hdf5_written_by_another_tool_reads_and_says_what_it_ignores(tmp_path):
    import h5py

    path = tmp_path / "lab.h5"
    with h5py.File(path, "w") as f:
        for name in ("trial10", "trial2"):
            g = f.create_group(f"demos/{name}")
            g["t"] = np.arange(5) / 10
            g["q"] = np.ones((5, 2))
            g["emg"] = np.zeros((20, 8))
            g["emg"].attrs["rate_hz"] = 200.0
            g["q"].attrs["unit"] = "deg"
            g["video_frames"] = np.zeros(5)
    with pytest.warns(UserWarning, match="video_frames is not a demonstration field; ignored"):
        demos = st.load(path)
    assert demos.names == ("trial2", "trial10")  # natural order
    assert demos[0].emg.rate_hz == 200.0 and demos[0].units["q"] == "deg"


def test_csv_malformed_rows_and_missing_files(demos, tmp_path):
    folder = _saved(demos, tmp_path / "c", format="csv")
    table = folder / "lift0.csv"
    lines = table.read_text().splitlines()
    table.write_text("\n".join(lines[:50] + [lines[50][: len(lines[50]) // 2]]) + "\n")
    with pytest.raises(FileFormatError) as info:
        st.load(folder)
    assert str(table) in str(info.value) and "\n" not in str(info.value)
    table.unlink()
    with pytest.raises(FileFormatError, match=r"lift0.csv: missing: listed in meta.json"):
        st.load(folder)


def test_csv_signal_time_column_must_agree_with_meta(demos, tmp_path):
    folder = _saved(demos[:1], tmp_path / "c", format="csv")
    meta = json.loads((folder / "meta.json").read_text())
    meta["demos"][0]["signals"]["emg"]["rate_hz"] = 1000.0
    (folder / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(FileFormatError, match="disagrees with rate_hz=1000.0"):
        st.load(folder)


def test_plain_csv_folder_without_meta_reads_with_rates_from_the_time_column(tmp_path):
    folder = tmp_path / "plain"
    folder.mkdir()
    (folder / "a.csv").write_text("t,x:px,x:py\n0,1,2\n0.5,3,4\n1,5,6\n")
    (folder / "a.emg.csv").write_text("t,emg:biceps\n" + "".join(f"{i / 100},{i}\n" for i in range(10)))
    demo = st.load(folder)[0]
    assert demo.name == "a" and demo.columns["x"] == ("px", "py")
    np.testing.assert_array_equal(demo.x, [[1, 2], [3, 4], [5, 6]])
    assert demo.emg.rate_hz == pytest.approx(100.0) and demo.emg.channels == ("biceps",)
    (folder / "a.emg.csv").write_text("t,emg:biceps\n0,1\n0.01,2\n0.05,3\n")
    with pytest.raises(FileFormatError, match="not uniformly sampled; resample it before import"):
        st.load(folder)
    (folder / "a.emg.csv").unlink()
    (folder / "a.csv").write_text("time,x:px\n0,1\n1,2\n")
    with pytest.raises(FileFormatError, match=r"the header must start with 't'"):
        st.load(folder)
    (folder / "a.csv").write_text("t,gripper:open\n0,1\n1,2\n")
    with pytest.raises(FileFormatError, match=r"unknown fields \['gripper'\]"):
        st.load(folder)


def test_file_with_invalid_content_names_the_field(tmp_path):
    folder = tmp_path / "bad"
    folder.mkdir()
    (folder / "a.csv").write_text("t,q:j0\n0,1\n0,2\n")
    with pytest.raises(FileFormatError, match=r"a.csv: demonstration 'a': t: expected strictly increasing"):
        st.load(folder)
    (folder / "a.csv").write_text("t,q:j0\n0,1\n1,nan\n")
    with pytest.raises(FileFormatError, match=r"q: expected finite values"):
        st.load(folder)


def test_unknown_paths_and_formats(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file or directory"):
        st.load(tmp_path / "nothing.h5")
    with pytest.raises(ValueError, match=r"format: expected one of \['hdf5', 'npz', 'csv', 'rosbag2', 'lasa', 'robomimic', 'lerobot'\], got 'xls'"):
        st.load(tmp_path / "a.h5", format="xls")
    (tmp_path / "notes.txt").write_text("hi")
    with pytest.raises(ValueError, match="cannot tell the format"):
        st.load(tmp_path / "notes.txt")
    demo = Demonstration(t=[0.0, 1.0], x=[[0.0], [1.0]])
    with pytest.raises(ValueError, match="give format='csv' or format='rosbag2'"):
        st.save(demo, tmp_path / "newdir")
    with pytest.raises(FileNotFoundError, match="the output's folder does not exist"):
        st.save(demo, tmp_path / "missing" / "a.h5")
    with pytest.raises(TypeError, match="obj: expected a Demonstration, DemoSet, Trajectory or fitted model, got dict"):
        st.save({"t": [0, 1]}, tmp_path / "a.h5")
    with pytest.raises(ValueError, match="LASA data set is read only"):
        st.save(demo, "lasa:Angle")


def test_zip_that_is_not_npz(tmp_path):
    path = tmp_path / "a.npz"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("readme.txt", "hello")
    with pytest.raises(FileFormatError):
        st.load(path)
