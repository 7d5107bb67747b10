"""Readers and writers behind :func:`load` and :func:`save`.

| format      | path                                        | module                                 |
|-------------|---------------------------------------------|----------------------------------------|
| "hdf5"      | ``*.h5``, ``*.hdf5``                        | :mod:`skilltransfer.io.hdf5`           |
| "npz"       | ``*.npz``                                   | :mod:`skilltransfer.io.npz`            |
| "csv"       | a directory with ``meta.json``              | :mod:`skilltransfer.io.csvdir`         |
| "rosbag2"   | a bag directory, or a folder of bags        | :mod:`skilltransfer.io.rosbag2`        |
| "lasa"      | ``lasa:<Shape>`` (read only)                | :mod:`skilltransfer.io.lasa`           |
| "robomimic" | ``*.hdf5``, ``*.h5`` with ``/data/demo_*``  | :mod:`skilltransfer.io.robomimic`      |
| "lerobot"   | a directory with ``meta/info.json``         | :mod:`skilltransfer.io.lerobot`        |

The format comes from ``format=`` or else from the path: its suffix, or for a directory its contents.
A directory to be written needs ``format="csv"``, ``"rosbag2"`` or ``"lerobot"``, or an existing output
of that format at the path. An HDF5 file is read as robomimic when it has robomimic's ``/data`` group;
writing a new one needs ``format="robomimic"`` (a new ``.hdf5`` path means this library's own layout).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..data import DemoSet, Trajectory
from . import csvdir, hdf5, lerobot, npz, robomimic
from .records import FileFormatError

__all__ = ["FORMATS", "FileFormatError", "detect_format", "load", "save"]

FORMATS = ("hdf5", "npz", "csv", "rosbag2", "lasa", "robomimic", "lerobot")
_LASA_PREFIX = "lasa:"


def _rosbag2():
    try:
        from . import rosbag2
    except ModuleNotFoundError as exc:
        raise ModuleNotFoundError(f"ROS 2 bags need the 'rosbags' package ({exc}): pip install 'skilltransfer[ros]'") from None
    return rosbag2


def _looks_like_bag(path: Path) -> bool:
    return path.is_dir() and ((path / "metadata.yaml").is_file() or (path / "demoset.json").is_file())


def detect_format(path: str | Path, *, for_writing: bool = False) -> str:
    """The format name of ``path`` (see the table above); raises ValueError when it cannot be told."""
    text = str(path)
    if text.startswith(_LASA_PREFIX):
        if for_writing:
            raise ValueError(f"path: the LASA data set is read only, cannot write {text!r}")
        return "lasa"
    p = Path(text)
    suffix = p.suffix.lower()
    if suffix in hdf5.SUFFIXES:
        # An existing robomimic file is read as one, and replaced by one only when this library wrote it.
        is_robomimic = robomimic.is_ours(p) if for_writing else robomimic.is_robomimic(p)
        return "robomimic" if is_robomimic else "hdf5"
    if suffix in npz.SUFFIXES:
        return "npz"
    if _looks_like_bag(p):
        return "rosbag2"
    if lerobot.is_lerobot(p):
        return "lerobot"
    if csvdir.is_csv_dir(p):
        return "csv"
    if not for_writing and not p.exists():
        raise FileNotFoundError(f"{p}: no such file or directory")
    hint = (
        "give format='csv' or format='rosbag2' for a directory (format='lerobot' for a LeRobot dataset)"
        if for_writing
        else "expected a .h5/.hdf5 or .npz file, a CSV directory with meta.json, a ROS 2 bag or a LeRobot dataset"
    )
    raise ValueError(f"path: cannot tell the format of {text!r}: {hint}")


def load(path: str | Path, format: str | None = None, **options: Any) -> DemoSet | Trajectory:
    """Read demonstrations (always a :class:`DemoSet`) or a :class:`Trajectory` from ``path``.

    Parameters
    ----------
    path : path-like or str
        A file, a directory, or ``"lasa:<Shape>"``.
    format : str, optional
        One of :data:`FORMATS`; default from the path.
    **options
        Passed to the reader (e.g. ``topics=``, ``clock=``, ``resample=`` for ROS 2 bags; ``rate_hz=``,
        ``keys=``, ``pose=`` for robomimic; ``fields=``, ``episodes=`` for LeRobot).

    Examples
    --------
    >>> demos = load("lasa:Angle")
    >>> len(demos), demos[0].x.shape
    (7, (1000, 2))
    """
    fmt = _check_format(format) or detect_format(path)
    if fmt == "lasa":
        from . import lasa

        return lasa.load(str(path)[len(_LASA_PREFIX):] if str(path).startswith(_LASA_PREFIX) else str(path))
    if not Path(path).exists():
        raise FileNotFoundError(f"{path}: no such file or directory")
    readers = {"hdf5": hdf5.read, "npz": npz.read, "csv": csvdir.read, "robomimic": robomimic.read, "lerobot": lerobot.read}
    reader = readers.get(fmt) or _rosbag2().read
    return reader(path, **options)


def save(obj: Any, path: str | Path, format: str | None = None, **options: Any) -> Path:
    """Write a Demonstration, DemoSet or Trajectory to ``path``; return the path.

    The output is written beside the target and moved into place when complete. An existing output
    of the same format is replaced; anything else at ``path`` is left alone and an error raised.

    Parameters
    ----------
    format : str, optional
        One of ``"hdf5"``, ``"npz"``, ``"csv"``, ``"rosbag2"``, ``"robomimic"``, ``"lerobot"``; default
        from the path.
    **options
        Passed to the writer (e.g. ``storage="mcap"``, ``topics=`` for ROS 2 bags).
    """
    fmt = _check_format(format) or detect_format(path, for_writing=True)
    if fmt == "lasa":
        raise ValueError("format: the LASA data set is read only")
    writers = {"hdf5": hdf5.write, "npz": npz.write, "csv": csvdir.write, "robomimic": robomimic.write,
               "lerobot": lerobot.write}
    writer = writers.get(fmt) or _rosbag2().write
    return writer(obj, path, **options)


def _check_format(format: str | None) -> str | None:
    if format is not None and format not in FORMATS:
        raise ValueError(f"format: expected one of {list(FORMATS)}, got {format!r}")
    return format
