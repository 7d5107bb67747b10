"""LeRobot datasets (codebase v2.0 / v2.1): a directory of per-episode parquet files; needs ``pyarrow``.

LeRobot's layout::

    meta/info.json           codebase_version, fps, robot_type, features {name: {dtype, shape, names}},
                             data_path template, chunks_size, totals
    meta/episodes.jsonl      one line per episode: episode_index, tasks, length
    meta/tasks.jsonl         one line per task: task_index, task
    meta/episodes_stats.jsonl (v2.1) per-episode min/max/mean/std/count of every feature
    data/chunk-000/episode_000000.parquet   one row per frame: observation.state, action, timestamp,
                                            frame_index, episode_index, index, task_index, ...

**Reading.** Each episode becomes a :class:`Demonstration` named ``episode_000000 …`` with
``t`` = the ``timestamp`` column as written (float32 in LeRobot's files; nothing is resampled) and
``meta`` ``{"episode_index", "task"}``. Which column fills which field is a mapping, :data:`DEFAULT_FIELDS`
(``observation.state`` → ``q``, ``observation.velocity`` → ``qd``) overridden by ``fields=``: a value is
a column name, or ``(column, columns)`` to take part of a vector (a slice, indices, or names from the
feature's ``names``), and None leaves a field out — e.g. ``fields={"q": None, "x": "observation.state"}``
for a robot whose state is an end-effector position. Column names come from the features' ``names``.
LeRobot stores no units: pass ``units={"q": "deg"}`` for robots that record degrees. Time stamps must be
``1 / fps`` apart within ``tolerance_s`` (LeRobot's own 1e-4 s); a gap is an error naming the episode
and frame (``tolerance_s=None`` takes the time stamps as they are). Columns not mapped (``action``,
images, ...) are listed in ``meta["lerobot"]["unread"]`` and in one warning.

**Writing** produces a v2.1 dataset (no videos): the motion field (``q``, else ``x``) as
``observation.state``, ``qd`` as ``observation.velocity``, the other fields as ``observation.<field>``
(``fields=`` overrides), ``action`` a copy of one field (``action=``), ``timestamp`` = ``t``, ``fps`` the
common rate the clocks must show (within 1e-4 s), every float column as ``dtype`` (``"float32"`` as
LeRobot does, or ``"float64"`` for an exact round trip). Names, scores, meta and column names are kept
under a ``skilltransfer`` key of ``info.json`` and of each ``episodes.jsonl`` line.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..data import PER_SAMPLE_FIELDS, DemoSet, Trajectory
from ..validation import describe, nonnegative, positive_finite
from .atomic import atomic_output
from .fixed_rate import common_rate
from .records import (
    FORMAT_NAME,
    FORMAT_VERSION,
    as_demoset,
    demonstration_from_parts,
    demoset_from_parts,
    file_error,
    guarded,
)

__all__ = ["CODEBASE_VERSION", "DEFAULT_FIELDS", "is_lerobot", "is_ours", "read", "write"]

CODEBASE_VERSION = "v2.1"
"""The LeRobot dataset version :func:`write` produces."""
DEFAULT_FIELDS: dict[str, str] = {"q": "observation.state", "qd": "observation.velocity"}
"""Field ← column when reading."""
BOOKKEEPING = ("timestamp", "frame_index", "episode_index", "index", "task_index")
DATA_PATH = "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet"
INFO_FILE, EPISODES_FILE, TASKS_FILE, STATS_FILE = (
    "meta/info.json", "meta/episodes.jsonl", "meta/tasks.jsonl", "meta/episodes_stats.jsonl")
TOLERANCE_S = 1e-4
_MARKER = "skilltransfer"
_DTYPES = ("float32", "float64")


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq
    except ModuleNotFoundError as exc:
        raise ModuleNotFoundError(
            f"LeRobot datasets are parquet files and need the 'pyarrow' package ({exc}): "
            "pip install 'skilltransfer[lerobot]'"
        ) from None
    return pa, pc, pq


def is_lerobot(path: str | Path) -> bool:
    """True for a directory holding ``meta/info.json`` (needs no pyarrow)."""
    p = Path(path)
    return p.is_dir() and (p / INFO_FILE).is_file()


def is_ours(path: str | Path) -> bool:
    """Only a dataset written by this library, or an empty folder, may be replaced."""
    p = Path(path)
    if p.is_dir() and not any(p.iterdir()):
        return True
    if not is_lerobot(p):
        return False
    try:
        marker = json.loads((p / INFO_FILE).read_text(encoding="utf-8")).get(_MARKER)
    except (OSError, ValueError, AttributeError):
        return False
    return isinstance(marker, dict) and marker.get("format") == FORMAT_NAME


# --------------------------------------------------------------------------------------------------
# reading


def _check_fields(fields: Any, *, writing: bool = False) -> dict[str, tuple[str, Any] | None]:
    if fields is None:
        return {}
    if not isinstance(fields, Mapping):
        raise TypeError(f"fields: expected a dict {{field: column}}, got {describe(fields)}")
    checked: dict[str, tuple[str, Any] | None] = {}
    for field, value in fields.items():
        name = f"fields[{field!r}]"
        if field not in PER_SAMPLE_FIELDS:
            raise ValueError(f"fields: unknown field {field!r}, expected some of {list(PER_SAMPLE_FIELDS)}")
        if value is None:
            checked[field] = None
            continue
        column, select = (value, None) if isinstance(value, str) else (None, None)
        if column is None:
            if writing or not (isinstance(value, Sequence) and len(value) == 2 and isinstance(value[0], str)):
                shape = "a column name" if writing else "a column name or (column, columns)"
                raise TypeError(f"{name}: expected {shape}, got {describe(value)}")
            column, select = value
            if not isinstance(select, slice) and not (
                isinstance(select, Sequence) and not isinstance(select, str) and select
                and (all(isinstance(i, int) and not isinstance(i, bool) for i in select)
                     or all(isinstance(i, str) for i in select))
            ):
                raise TypeError(f"{name}: the columns to take must be a slice, indices or names, got {describe(select)}")
        if not column or column in BOOKKEEPING or (writing and column == "action"):
            raise ValueError(f"{name}: expected a data column name, got {column!r}")
        checked[field] = (column, select)
    return checked


def _read_json(root: Path, rel: str) -> Any:
    try:
        return json.loads((root / rel).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise file_error(root, f"{rel} is missing: not a LeRobot dataset") from None
    except (OSError, ValueError) as exc:
        raise file_error(root, f"{rel} is not readable UTF-8 JSON ({type(exc).__name__}: {exc})") from None


def _read_jsonl(root: Path, rel: str, required: bool = True) -> list[dict]:
    path = root / rel
    if not path.is_file():
        if required:
            raise file_error(root, f"{rel} is missing: a LeRobot v2 dataset lists its episodes there")
        return []
    records = []
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, ValueError) as exc:
        raise file_error(root, f"{rel} is not readable UTF-8 ({exc})") from None
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except ValueError as exc:
            raise file_error(root, f"{rel} line {number} is not JSON ({exc})") from None
        if not isinstance(record, dict):
            raise file_error(root, f"{rel} line {number}: expected an object, got {record!r:.60}")
        records.append(record)
    return records


def _integer(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _info(root: Path) -> dict:
    info = _read_json(root, INFO_FILE)
    if not isinstance(info, dict):
        raise file_error(root, f"{INFO_FILE} must hold an object")
    version = info.get("codebase_version")
    if not (isinstance(version, str) and version.startswith("v2.")):
        raise file_error(root, f"{INFO_FILE}: codebase_version {version!r}; this reader reads LeRobot v2.0/v2.1 "
                               "datasets (one parquet file per episode)")
    fps = info.get("fps")
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not (fps > 0 and math.isfinite(fps)):
        raise file_error(root, f"{INFO_FILE}: fps must be a positive number, got {fps!r}")
    if not isinstance(info.get("features", {}), dict):
        raise file_error(root, f"{INFO_FILE}: features must be an object")
    chunks = info.get("chunks_size", 1000)
    if not _integer(chunks) or chunks < 1:
        raise file_error(root, f"{INFO_FILE}: chunks_size must be a positive integer, got {chunks!r}")
    if not isinstance(info.get("data_path", DATA_PATH), str):
        raise file_error(root, f"{INFO_FILE}: data_path must be a path template")
    return info


def _episodes(root: Path) -> dict[int, dict]:
    found: dict[int, dict] = {}
    for record in _read_jsonl(root, EPISODES_FILE):
        index, length = record.get("episode_index"), record.get("length")
        if not _integer(index) or index < 0 or not _integer(length) or length < 0:
            raise file_error(root, f"{EPISODES_FILE}: expected integer episode_index and length, got {record!r:.100}")
        if index in found:
            raise file_error(root, f"{EPISODES_FILE}: episode {index} is listed twice")
        tasks = record.get("tasks", [])
        if not (isinstance(tasks, list) and all(isinstance(s, str) for s in tasks)):
            raise file_error(root, f"{EPISODES_FILE}: episode {index}: tasks must be a list of strings")
        found[index] = record
    if not found:
        raise file_error(root, f"{EPISODES_FILE} lists no episodes")
    return dict(sorted(found.items()))


def _feature_names(feature: Any, width: int) -> list[str] | None:
    names = feature.get("names") if isinstance(feature, dict) else None
    if isinstance(names, dict) and len(names) == 1:
        names = next(iter(names.values()))
    if not (isinstance(names, list) and len(names) == width and all(isinstance(n, str) and n and n.isprintable()
                                                                     for n in names)):
        return None
    return names if len(set(names)) == width else None


def _values(pa, pc, table, column: str, where: str, root: Path) -> np.ndarray:
    """A numeric column as (n, k): a scalar per row, or a list of k numbers per row."""
    array = table.column(column).combine_chunks()
    kind = array.type
    if array.null_count:
        raise file_error(root, f"{where}: column {column!r} has {array.null_count} missing values")
    if pa.types.is_list(kind) or pa.types.is_large_list(kind) or pa.types.is_fixed_size_list(kind):
        inner = kind.value_type
        if not (pa.types.is_integer(inner) or pa.types.is_floating(inner)):
            raise file_error(root, f"{where}: column {column!r} holds lists of {inner}; only numbers map to a field")
        lengths = np.asarray(pc.list_value_length(array).to_numpy(zero_copy_only=False))
        if lengths.size and np.any(lengths != lengths[0]):
            first = int(np.flatnonzero(lengths != lengths[0])[0])
            raise file_error(root, f"{where}: column {column!r} has {int(lengths[0])} values in row 0 but "
                                   f"{int(lengths[first])} in row {first}")
        flat = array.flatten()
        if flat.null_count:
            raise file_error(root, f"{where}: column {column!r} has {flat.null_count} missing values")
        width = int(lengths[0]) if lengths.size else 0
        return np.asarray(flat.to_numpy(zero_copy_only=False), dtype=np.float64).reshape(len(array), width)
    if pa.types.is_integer(kind) or pa.types.is_floating(kind):
        return np.asarray(array.to_numpy(zero_copy_only=False), dtype=np.float64)[:, None]
    raise file_error(root, f"{where}: column {column!r} holds {kind}; only numbers or lists of numbers map to a field")


def _select(values: np.ndarray, names: list[str] | None, select: Any, field: str, column: str, where: str,
            root: Path) -> tuple[np.ndarray, list[str] | None]:
    if select is None:
        return values, names
    width = values.shape[1]
    if isinstance(select, slice):
        index = list(range(width))[select]
    elif all(isinstance(i, str) for i in select):
        if names is None:
            raise file_error(root, f"fields[{field!r}]: {column!r} has no feature names in {INFO_FILE} to pick "
                                   f"{list(select)} from; use indices")
        missing = [n for n in select if n not in names]
        if missing:
            raise file_error(root, f"fields[{field!r}]: {missing} are not names of {column!r}, which are {names}")
        index = [names.index(n) for n in select]
    else:
        index = list(select)
        bad = [i for i in index if not -width <= i < width]
        if bad:
            raise file_error(root, f"{where}: fields[{field!r}] takes columns {bad} of {column!r}, which has {width}")
    if not index:
        raise file_error(root, f"{where}: fields[{field!r}] takes no columns of {column!r} ({width} wide)")
    return values[:, index], None if names is None else [names[i] for i in index]


def read(path: str | Path, *, fields: Mapping[str, Any] | None = None, episodes: Sequence[int] | None = None,
         tolerance_s: float | None = TOLERANCE_S, units: Mapping[str, str] | None = None) -> DemoSet:
    """Read a LeRobot v2.x dataset directory into a :class:`DemoSet` (see the module docstring).

    Parameters
    ----------
    path : path-like
        The dataset's root (holding ``meta/`` and ``data/``).
    fields : dict, optional
        ``{field: column or (column, columns) or None}`` over :data:`DEFAULT_FIELDS`.
    episodes : sequence of int, optional
        The episode indices to read (default all of ``meta/episodes.jsonl``).
    tolerance_s : float or None
        Largest allowed difference (s) between consecutive time stamps and ``1 / fps``; None: no check.
    units : dict, optional
        ``{field: unit}`` recorded in every demonstration's ``meta["units"]``.
    """
    pa, pc, pq = _pyarrow()
    user = _check_fields(fields)
    if tolerance_s is not None:
        tolerance_s = nonnegative(tolerance_s, "tolerance_s")
    if units is not None and not (isinstance(units, Mapping) and all(isinstance(v, str) for v in units.values())):
        raise TypeError(f"units: expected a dict {{field: unit string}}, got {describe(units)}")
    if episodes is not None and (isinstance(episodes, (str, bytes)) or not isinstance(episodes, Sequence)
                                 or not all(_integer(e) for e in episodes)):
        raise TypeError(f"episodes: expected a list of episode indices, got {describe(episodes)}")
    if episodes is not None and not episodes:
        raise ValueError("episodes: expected at least one episode index, got none")
    root = Path(path)
    if not is_lerobot(root):
        if not root.exists():
            raise FileNotFoundError(f"{root}: no such file or directory")
        raise file_error(root, f"not a LeRobot dataset (no {INFO_FILE})")
    return guarded(root, lambda: _read_root(pa, pc, pq, root, user, episodes, tolerance_s, units))


def _read_root(pa, pc, pq, root: Path, user: dict, episodes: Sequence[int] | None, tolerance_s: float | None,
               units: Mapping[str, str] | None) -> DemoSet:
    info = _info(root)
    listed = _episodes(root)
    wanted = list(listed) if episodes is None else list(episodes)
    unknown = [e for e in wanted if e not in listed]
    if unknown:
        raise file_error(root, f"episodes {unknown} are not in {EPISODES_FILE}, which lists {list(listed)[:10]}"
                               f"{' …' if len(listed) > 10 else ''}")
    marker = info.get(_MARKER) if isinstance(info.get(_MARKER), dict) and info[_MARKER].get("format") == FORMAT_NAME else None
    mapping, required = _mapping(marker, user, root)
    tasks = {r.get("task_index"): r.get("task") for r in _read_jsonl(root, TASKS_FILE, required=False)}
    derived = set(marker.get("derived", [])) if marker is not None else set()
    demos, unread = [], set()
    for index in wanted:
        demo, left = _read_episode(pa, pc, pq, root, info, listed[index], mapping, required, tasks, tolerance_s,
                                   marker is not None, units)
        demos.append(demo)
        unread |= left - derived
    if unread:
        warnings.warn(f"{root}: columns not read into the DemoSet: {sorted(unread)} "
                      "(map them to fields with fields={field: column})", stacklevel=5)
    if marker is not None:
        meta = marker.get("meta")
    else:
        robot = info.get("robot_type")
        meta = {"source": "lerobot", "lerobot": {"codebase_version": info["codebase_version"], "fps": info["fps"],
                                                 "robot_type": robot, "unread": sorted(unread)}}
        if isinstance(robot, str):
            meta["robot"] = robot
        named = {d.meta.get("task") for d in demos}
        if len(named) == 1 and isinstance(next(iter(named)), str):
            meta["task"] = next(iter(named))
    return demoset_from_parts(demos, meta, root)


def _mapping(marker: dict | None, user: dict, root: Path) -> tuple[dict, set]:
    base: dict[str, tuple[str, Any]] = {k: (v, None) for k, v in DEFAULT_FIELDS.items()}
    required: set[str] = set()
    if marker is not None:
        stored = marker.get("fields")
        if not (isinstance(stored, dict) and all(k in PER_SAMPLE_FIELDS and isinstance(v, str) for k, v in stored.items())):
            raise file_error(root, f"{INFO_FILE}: the 'skilltransfer' field mapping is malformed: {stored!r:.80}")
        base = {k: (v, None) for k, v in stored.items()}
        required = set(base)
    for field, value in user.items():
        if value is None:
            base.pop(field, None)
            required.discard(field)
        else:
            base[field] = value
            required.add(field)
    return base, required


def _read_episode(pa, pc, pq, root: Path, info: dict, record: dict, mapping: dict, required: set, tasks: dict,
                  tolerance_s: float | None, ours: bool, units: Mapping[str, str] | None):
    index = record["episode_index"]
    try:
        rel = info.get("data_path", DATA_PATH).format(episode_chunk=index // info.get("chunks_size", 1000),
                                                      episode_index=index)
    except (KeyError, IndexError, ValueError) as exc:
        raise file_error(root, f"{INFO_FILE}: data_path {info.get('data_path')!r} is not a v2 template ({exc})") from None
    where = f"episode {index} ({rel})"
    file = root / rel
    if not file.is_file():
        raise file_error(root, f"{rel} is missing (episode {index} of {EPISODES_FILE}); pass episodes=[...] to read "
                               "the episodes that are there")
    try:
        table = pq.read_table(file)
    except Exception as exc:  # noqa: BLE001 - arrow raises its own zoo of errors on corrupt files
        raise file_error(root, f"{rel} is not a readable parquet file ({type(exc).__name__}: {exc})") from None
    columns = set(table.column_names)
    n = table.num_rows
    if n != record["length"]:
        raise file_error(root, f"{where}: {n} rows but {EPISODES_FILE} says length {record['length']}")
    if "timestamp" not in columns:
        raise file_error(root, f"{where}: no 'timestamp' column; the columns are {sorted(columns)}")
    t = _values(pa, pc, table, "timestamp", where, root)[:, 0]
    for name, expected in (("episode_index", np.full(n, index)), ("frame_index", np.arange(n))):
        if name in columns:
            got = _values(pa, pc, table, name, where, root)[:, 0]
            if not np.array_equal(got, expected):
                bad = int(np.flatnonzero(got != expected)[0])
                raise file_error(root, f"{where}: {name}[{bad}] is {got[bad]:g}, expected {expected[bad]:g}")
    fps = float(info["fps"])
    if tolerance_s is not None and n > 1:
        gaps = np.diff(t)
        off = np.abs(gaps - 1.0 / fps)
        worst = int(np.argmax(off))
        if off[worst] > tolerance_s:
            raise file_error(
                root, f"{where}: timestamp[{worst + 1}] - timestamp[{worst}] = {gaps[worst]:.6g} s, but fps={fps:g} "
                      f"gives {1.0 / fps:.6g} s (tolerance {tolerance_s:g} s): frames are missing or the clock is off; "
                      "pass tolerance_s=None to take the time stamps as they are")
    features = info.get("features", {})
    arrays: dict[str, np.ndarray] = {"t": t}
    names_of: dict[str, list[str]] = {}
    used: set[str] = set()
    for field, (column, select) in mapping.items():
        if column not in columns:
            if field in required:
                raise file_error(root, f"{where}: no column {column!r} (mapped to {field!r}); the columns are "
                                       f"{sorted(columns)}")
            continue
        values = _values(pa, pc, table, column, where, root)
        names = _feature_names(features.get(column), values.shape[1])
        values, names = _select(values, names, select, field, column, where, root)
        arrays[field] = values
        used.add(column)
        if names is not None:
            names_of[field] = names
    if len(arrays) == 1:
        raise file_error(root, f"{where}: none of the mapped columns {[c for c, _ in mapping.values()]} is there; the "
                               f"columns are {sorted(columns)}: map them with fields={{'q': 'observation.state'}}")
    stored = record.get(_MARKER) if ours else None
    if isinstance(stored, dict) and isinstance(stored.get("t0"), (int, float)):
        arrays["t"] = arrays["t"].astype(np.float64) + float(stored["t0"])  # the recorded clock's start
    header = _episode_header(stored, index, record, tasks, names_of, arrays, root)
    if units:
        header["meta"] = dict(header["meta"], units={**header["meta"].get("units", {}), **dict(units)})
    videos = {k for k, f in features.items() if isinstance(f, dict) and f.get("dtype") in ("video", "image")}
    return demonstration_from_parts(arrays, header, root), (columns | videos) - used - set(BOOKKEEPING)


def _episode_header(stored: Any, index: int, record: dict, tasks: dict, names_of: dict, arrays: dict, root: Path) -> dict:
    if stored is not None:
        if not isinstance(stored, dict):
            raise file_error(root, f"{EPISODES_FILE}: episode {index}: the 'skilltransfer' entry must be an object")
        columns = stored.get("columns") if isinstance(stored.get("columns"), dict) else {}
        return {"name": stored.get("name"), "score": stored.get("score"), "meta": stored.get("meta") or {},
                "columns": {k: v for k, v in columns.items() if k in arrays}, "signals": {}}
    meta: dict[str, Any] = {"episode_index": index}
    named = record.get("tasks") or ([tasks[0]] if len(tasks) == 1 and isinstance(tasks.get(0), str) else [])
    if len(named) == 1:
        meta["task"] = named[0]
    elif named:
        meta["tasks"] = list(named)
    return {"name": f"episode_{index:06d}", "score": None, "meta": meta, "columns": names_of, "signals": {}}


# --------------------------------------------------------------------------------------------------
# writing


def _write_mapping(demos: DemoSet, user: dict) -> dict[str, str]:
    state = "q" if "q" in demos.fields else "x"
    mapping = {}
    for field in demos.fields:
        if user.get(field) is not None:
            mapping[field] = user[field][0]
        elif field == state:
            mapping[field] = "observation.state"
        elif field == "qd":
            mapping[field] = "observation.velocity"
        else:
            mapping[field] = f"observation.{field}"
    used = list(mapping.values())
    clashes = sorted({c for c in used if used.count(c) > 1})
    if clashes:
        raise ValueError(f"fields: each field needs its own column, got {clashes} for several fields")
    return mapping


def _stats(values: np.ndarray) -> dict[str, list]:
    return {"min": values.min(axis=0).tolist(), "max": values.max(axis=0).tolist(),
            "mean": values.mean(axis=0).tolist(), "std": values.std(axis=0).tolist(), "count": [int(values.shape[0])]}


def _cast(values: np.ndarray, dtype: str, what: str) -> np.ndarray:
    cast = values.astype(dtype)
    if not np.all(np.isfinite(cast)):
        raise ValueError(f"{what}: values overflow {dtype}; write with dtype='float64'")
    return cast


def write(obj: Any, path: str | Path, *, fields: Mapping[str, str | None] | None = None, action: str | None = "auto",
          fps: float | None = None, dtype: str = "float32", robot_type: str | None = None, task: str | None = None,
          chunks_size: int = 1000) -> Path:
    """Write a Demonstration or DemoSet as a LeRobot v2.1 dataset directory (replaced atomically).

    Parameters
    ----------
    obj : Demonstration or DemoSet
        Every clock uniform at one rate (within 1e-4 s); no sEMG/IMU signals.
    fields : dict, optional
        ``{field: column}`` over the defaults (module docstring).
    action : str or None
        The field copied into ``action``: ``"auto"`` (``q``, else ``x``), a field name, or None for none.
    fps : float, optional
        Frames per second; default the rate the clocks show.
    dtype : {"float32", "float64"}
        Of every float column, ``timestamp`` included.
    robot_type : str, optional
        Default ``meta["robot"]``.
    task : str, optional
        The task of every episode; default each demonstration's ``meta["task"]``, else the set's, else
        ``"demonstration"``.
    chunks_size : int
        Episodes per ``data/chunk-XXX`` folder.
    """
    pa, _, pq = _pyarrow()
    if isinstance(obj, Trajectory):
        raise TypeError("obj: LeRobot datasets hold demonstrations, got a Trajectory; save it as .h5 or .npz")
    demos = as_demoset(obj)
    if demos.signals:
        raise ValueError(f"{', '.join(demos.signals)}: LeRobot frames are sampled at one fps; a Signal at its own rate "
                         "cannot be stored; remove it (dataclasses.replace(demo, emg=None)) or save as HDF5")
    if dtype not in _DTYPES:
        raise ValueError(f"dtype: expected one of {list(_DTYPES)}, got {dtype!r}")
    if not _integer(chunks_size) or chunks_size < 1:
        raise ValueError(f"chunks_size: expected a positive integer, got {chunks_size!r}")
    for name, value in (("robot_type", robot_type), ("task", task)):
        if value is not None and (not isinstance(value, str) or not value):
            raise TypeError(f"{name}: expected a non-empty string, got {describe(value)}")
    mapping = _write_mapping(demos, _check_fields(fields, writing=True))
    if action == "auto":
        action = "q" if "q" in demos.fields else "x"
    if action is not None and action not in demos.fields:
        raise ValueError(f"action: expected 'auto', None or one of the demonstrations' fields {list(demos.fields)}, "
                         f"got {action!r}")
    rate = common_rate(demos, None if fps is None else positive_finite(fps, "fps"), tolerance_s=TOLERANCE_S,
                       fmt="LeRobot")
    rate_out = int(rate) if float(rate).is_integer() else rate
    robot = robot_type if robot_type is not None else demos.meta.get("robot")
    def named(meta: dict) -> str | None:
        value = meta.get("task")
        return value if isinstance(value, str) and value else None

    task_of = [task or named(d.meta) or named(demos.meta) or "demonstration" for d in demos]
    task_index = {s: i for i, s in enumerate(dict.fromkeys(task_of))}
    first = demos[0]
    value_type = pa.float32() if dtype == "float32" else pa.float64()
    features: dict[str, Any] = {}
    for field, column in mapping.items():
        features[column] = {"dtype": dtype, "shape": [getattr(first, field).shape[1]], "names": list(first.columns[field])}
    if action is not None:
        features["action"] = {"dtype": dtype, "shape": [getattr(first, action).shape[1]],
                              "names": list(first.columns[action])}
    features["timestamp"] = {"dtype": dtype, "shape": [1], "names": None}
    for key in BOOKKEEPING[1:]:
        features[key] = {"dtype": "int64", "shape": [1], "names": None}

    with atomic_output(path, is_ours=is_ours) as staged:
        (staged / "meta").mkdir(parents=True)
        episodes, stats, offset = [], [], 0
        for i, demo in enumerate(demos):
            n = demo.n_samples
            # LeRobot's timestamp counts from 0 in every episode (frame_index / fps); the clock's start is
            # kept in the episode's skilltransfer entry. Counting from a late start in float32 would drift.
            t = _cast(demo.t - demo.t[0], dtype, f"{demo.name}: t")
            if n > 1 and np.max(np.abs(np.diff(t.astype(np.float64)) - 1.0 / rate_out)) > TOLERANCE_S:
                raise ValueError(f"{demo.name}: t: as {dtype} the time stamps are more than {TOLERANCE_S:g} s off "
                                 f"the {rate_out:g} Hz grid LeRobot checks; write with dtype='float64'")
            blocks = {column: _cast(getattr(demo, field), dtype, f"{demo.name}: {field}") for field, column in mapping.items()}
            if action is not None:
                blocks["action"] = _cast(getattr(demo, action), dtype, f"{demo.name}: {action}")
            columns = {c: pa.FixedSizeListArray.from_arrays(pa.array(v.ravel(), type=value_type), v.shape[1])
                       for c, v in blocks.items()}
            ints = {"frame_index": np.arange(n), "episode_index": np.full(n, i), "index": offset + np.arange(n),
                    "task_index": np.full(n, task_index[task_of[i]])}
            columns["timestamp"] = pa.array(t, type=value_type)
            columns.update({k: pa.array(v.astype(np.int64), type=pa.int64()) for k, v in ints.items()})
            file = staged / DATA_PATH.format(episode_chunk=i // chunks_size, episode_index=i)
            file.parent.mkdir(parents=True, exist_ok=True)
            pq.write_table(pa.table(columns), file)
            episodes.append({"episode_index": i, "tasks": [task_of[i]], "length": n,
                             _MARKER: {"name": demo.name, "score": demo.score, "meta": demo.meta, "t0": float(demo.t[0]),
                                       "columns": {k: list(v) for k, v in demo.columns.items()}}})
            numeric = {**blocks, "timestamp": t[:, None], **{k: v[:, None].astype(np.float64) for k, v in ints.items()}}
            stats.append({"episode_index": i, "stats": {k: _stats(np.asarray(v, dtype=np.float64)) for k, v in numeric.items()}})
            offset += n
        info = {
            "codebase_version": CODEBASE_VERSION, "robot_type": robot if isinstance(robot, str) else None,
            "total_episodes": len(demos), "total_frames": offset, "total_tasks": len(task_index), "total_videos": 0,
            "total_chunks": (len(demos) - 1) // chunks_size + 1, "chunks_size": chunks_size, "fps": rate_out,
            "splits": {"train": f"0:{len(demos)}"}, "data_path": DATA_PATH, "video_path": None, "features": features,
            _MARKER: {"format": FORMAT_NAME, "version": FORMAT_VERSION, "meta": demos.meta, "fields": mapping,
                      "derived": [] if action is None else ["action"], "action": action},
        }
        (staged / INFO_FILE).write_text(json.dumps(info, indent=4, allow_nan=False) + "\n", encoding="utf-8")
        _write_jsonl(staged / EPISODES_FILE, episodes)
        _write_jsonl(staged / TASKS_FILE, [{"task_index": i, "task": s} for s, i in task_index.items()])
        _write_jsonl(staged / STATS_FILE, stats)
    return Path(path)


def _write_jsonl(path: Path, records: list[dict]) -> None:
    path.write_text("".join(json.dumps(r, allow_nan=False) + "\n" for r in records), encoding="utf-8")
