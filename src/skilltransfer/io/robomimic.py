"""robomimic-style HDF5 demonstration files (robomimic, robosuite, MimicGen, LIBERO and the like).

robomimic's layout::

    /data                        attrs: total (samples in the file), env_args (JSON: env_name, type, env_kwargs)
    /data/demo_<i>               attrs: num_samples
    /data/demo_<i>/obs/<key>     (N, ...) observations, e.g. robot0_joint_pos (N, 7), robot0_eef_pos (N, 3)
    /data/demo_<i>/actions       (N, A); rewards (N,), dones (N,), states (N, S), next_obs/<key>
    /mask/<filter key>           names of the demonstrations in a split ("train", "valid")

**Reading.** Each ``demo_<i>`` becomes a :class:`Demonstration`, in numeric order. Which dataset fills
which field is a mapping ``{field: key or [keys]}`` (keys relative to the demonstration's group;
several keys are concatenated column-wise), :data:`DEFAULT_KEYS` overridden by ``keys=`` (a value of
None leaves a field out). ``pose=True`` reads ``x`` as position + quaternion (``robot0_eef_pos`` and
``robot0_eef_quat``, which robosuite writes ``qx qy qz qw``, this library's order). A default key the
file lacks is skipped; a key you name must be there. robomimic keeps no time stamps: ``t = i / f``
with ``f`` the environment's control frequency, ``env_args["env_kwargs"]["control_freq"]``, or
``rate_hz=`` when the file does not say (a ``rate_hz`` that contradicts the file is an error).
Datasets not mapped to a field (actions, rewards, images, object state, ...) are listed in
``meta["robomimic"]["unread"]`` and in one warning; nothing is dropped without saying so.

**Writing** follows the same conventions: ``data/demo_0 …`` with ``num_samples``, ``total`` and
``env_args`` (``control_freq`` = the demonstrations' common rate, which their clocks must show
uniformly, to 1 ns unless ``tolerance_s=`` allows more). ``q`` → ``obs/robot0_joint_pos``, ``qd`` → ``obs/robot0_joint_vel``, ``x`` of 3
columns → ``obs/robot0_eef_pos`` (of 7: ``robot0_eef_pos`` + ``robot0_eef_quat``; else ``obs/x``), other
fields → ``obs/<field>``; ``keys=`` overrides. ``actions`` is a copy of one field (``actions=``,
default ``q``, else ``x``: absolute position targets); ``rewards`` are zeros and ``dones`` zeros with a
final 1. Names, scores, meta, column names and each clock's start are kept as JSON in ``skilltransfer``
attributes, so a file written here reads back identically (``t`` to the float rounding of
``t0 + i / f``).
"""

from __future__ import annotations

import json
import math
import re
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import h5py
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
    parse_json,
    to_json,
)

__all__ = ["DEFAULT_KEYS", "POSE_KEYS", "is_ours", "is_robomimic", "read", "write"]

EEF_POS, EEF_QUAT = "obs/robot0_eef_pos", "obs/robot0_eef_quat"
DEFAULT_KEYS: dict[str, tuple[str, ...]] = {
    "q": ("obs/robot0_joint_pos",),
    "qd": ("obs/robot0_joint_vel",),
    "x": (EEF_POS,),
}
"""Field ← dataset(s) of a demonstration group when reading (robosuite's observation names)."""
POSE_KEYS = (EEF_POS, EEF_QUAT)
"""``x`` with ``pose=True``: position (3) then quaternion ``qx qy qz qw`` (4)."""

_POSE_COLUMNS = ("x", "y", "z", "qx", "qy", "qz", "qw")
_KNOWN_WIDTHS = {EEF_POS: 3, EEF_QUAT: 4}
_MARKER = "skilltransfer"
CLOCK_TOLERANCE_S = 1e-9
"""Default largest distance (s) of a written clock from the uniform grid robomimic's rate gives back."""


# --------------------------------------------------------------------------------------------------
# detection


def _marker_of(group: h5py.Group) -> Any:
    raw = group.attrs.get(_MARKER)
    if raw is None:
        return None
    try:
        marker = json.loads(raw.decode("utf-8") if isinstance(raw, bytes) else raw)
    except (TypeError, ValueError):
        return None
    return marker if isinstance(marker, dict) and marker.get("format") == FORMAT_NAME else None


def is_robomimic(path: str | Path) -> bool:
    """True for an HDF5 file with robomimic's ``/data`` group (and not this library's ``/demos``)."""
    p = Path(path)
    try:
        if not (p.is_file() and h5py.is_hdf5(p)):
            return False
        with h5py.File(p, "r") as f:
            return isinstance(f.get("data"), h5py.Group) and "demos" not in f and "format" not in f.attrs
    except OSError:
        return False


def is_ours(path: str | Path) -> bool:
    """Only a robomimic file written by this library may be replaced."""
    path = Path(path)
    if not is_robomimic(path):
        return False
    try:
        with h5py.File(path, "r") as f:
            return _marker_of(f["data"]) is not None
    except OSError:
        return False


# --------------------------------------------------------------------------------------------------
# reading


def _key_list(value: Any, name: str) -> tuple[str, ...] | None:
    if value is None:
        return None
    items = (value,) if isinstance(value, str) else value
    if not isinstance(items, Sequence) or isinstance(items, (bytes, bytearray)) or not items:
        raise TypeError(f"{name}: expected a dataset key or a non-empty list of keys, got {describe(value)}")
    keys = []
    for item in items:
        if not isinstance(item, str) or not item.strip("/") or ".." in item.split("/"):
            raise ValueError(f"{name}: expected keys inside the demonstration group like 'obs/robot0_joint_pos', got {item!r}")
        keys.append(item.strip("/"))
    return tuple(keys)


def _check_keys(keys: Any, *, single: bool = False) -> dict[str, tuple[str, ...] | None]:
    if keys is None:
        return {}
    if not isinstance(keys, Mapping):
        raise TypeError(f"keys: expected a dict {{field: dataset key}}, got {describe(keys)}")
    checked = {}
    for field, value in keys.items():
        if field not in PER_SAMPLE_FIELDS:
            raise ValueError(f"keys: unknown field {field!r}, expected some of {list(PER_SAMPLE_FIELDS)}")
        if single and value is not None and not isinstance(value, str):
            raise TypeError(f"keys[{field!r}]: expected one dataset key (str) when writing, got {describe(value)}")
        checked[field] = _key_list(value, f"keys[{field!r}]")
    return checked


def _natural_key(name: str) -> list:
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def read(path: str | Path, *, rate_hz: float | None = None, keys: Mapping[str, Any] | None = None,
         pose: bool = False, filter_key: str | None = None) -> DemoSet:
    """Read a robomimic-style HDF5 file into a :class:`DemoSet` (see the module docstring).

    Parameters
    ----------
    path : path-like
        The ``.hdf5`` file.
    rate_hz : float, optional
        Control rate (Hz) for the time stamps when ``env_args`` has no ``env_kwargs.control_freq``.
    keys : dict, optional
        ``{field: key or [keys]}`` over :data:`DEFAULT_KEYS`, e.g. ``{"x": "obs/object", "qd": None}``.
    pose : bool
        Read ``x`` as :data:`POSE_KEYS` (7 columns ``x y z qx qy qz qw``).
    filter_key : str, optional
        Read only the demonstrations listed in ``/mask/<filter_key>`` (e.g. ``"train"``).

    Returns
    -------
    DemoSet
        ``t`` (N,) s from 0 at ``1 / rate``; fields as mapped; ``meta["robomimic"]`` holds ``env_args``
        and the ``unread`` datasets.
    """
    user = _check_keys(keys)
    if rate_hz is not None:
        rate_hz = positive_finite(rate_hz, "rate_hz")
    if not isinstance(pose, bool):
        raise TypeError(f"pose: expected True or False, got {describe(pose)}")
    if filter_key is not None and not isinstance(filter_key, str):
        raise TypeError(f"filter_key: expected the name of a group under /mask, got {describe(filter_key)}")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise file_error(path, f"not a readable HDF5 file ({exc})") from None
    with f:
        return guarded(path, lambda: _read_open(f, path, rate_hz, user, pose, filter_key))


def _control_rate(data: h5py.Group, path: str | Path, rate_hz: float | None) -> tuple[float, Any]:
    env_args = parse_json(data.attrs["env_args"], path, "data.attrs['env_args']") if "env_args" in data.attrs else None
    if env_args is not None and not isinstance(env_args, dict):
        raise file_error(path, f"data.attrs['env_args'] must be a JSON object, got {env_args!r:.80}")
    kwargs = (env_args or {}).get("env_kwargs")
    freq = kwargs.get("control_freq") if isinstance(kwargs, dict) else None
    if freq is not None and (isinstance(freq, bool) or not isinstance(freq, (int, float)) or not freq > 0
                             or not math.isfinite(freq)):
        raise file_error(path, f"env_args['env_kwargs']['control_freq'] must be a positive number of Hz, got {freq!r}")
    if freq is None and rate_hz is None:
        raise file_error(
            path,
            "no control rate for the time stamps: data.attrs['env_args'] has no env_kwargs.control_freq "
            "(robomimic files store no time stamps); pass rate_hz=, e.g. "
            "skilltransfer.load(path, format='robomimic', rate_hz=20)",
        )
    if freq is not None and rate_hz is not None and abs(freq - rate_hz) > 1e-9 * freq:
        raise file_error(
            path,
            f"rate_hz={rate_hz:g} contradicts the file's control frequency {freq:g} Hz "
            "(env_args env_kwargs.control_freq); leave rate_hz out to use the file's",
        )
    return float(freq if freq is not None else rate_hz), env_args


def _mapping(marker: dict | None, user: dict, pose: bool, path: str | Path) -> tuple[dict, set]:
    """The field → keys mapping to read, and the fields that must be present."""
    base: dict[str, tuple[str, ...]] = dict(DEFAULT_KEYS)
    required: set[str] = set()
    if marker is not None:
        stored = marker.get("keys")
        if not (isinstance(stored, dict) and all(k in PER_SAMPLE_FIELDS for k in stored)
                and all(isinstance(v, list) and v and all(isinstance(s, str) for s in v) for v in stored.values())):
            raise file_error(path, f"the 'skilltransfer' attribute's key mapping is malformed: {stored!r:.80}")
        base = {k: tuple(v) for k, v in stored.items()}
        required = set(base)
    if pose:
        base["x"] = POSE_KEYS
        required.add("x")
    for field, value in user.items():
        if value is None:
            base.pop(field, None)
            required.discard(field)
        else:
            base[field] = value
            required.add(field)
    return base, required


def _read_open(f: h5py.File, path: str | Path, rate_hz: float | None, user: dict, pose: bool,
               filter_key: str | None) -> DemoSet:
    data = f.get("data")
    if not isinstance(data, h5py.Group):
        raise file_error(path, "no '/data' group: not a robomimic-style file")
    marker = _marker_of(data)
    if marker is not None and (isinstance(marker.get("version"), bool) or not isinstance(marker.get("version"), int)
                               or marker["version"] > FORMAT_VERSION):
        raise file_error(path, f"'skilltransfer' attribute version {marker.get('version')!r} is not one this library reads")
    rate, env_args = _control_rate(data, path, rate_hz)
    mapping, required = _mapping(marker, user, pose, path)
    groups = sorted((n for n in data if isinstance(data[n], h5py.Group)), key=_natural_key)
    unread = {f"data/{n}" for n in data if not isinstance(data[n], h5py.Group)}
    if not groups:
        raise file_error(path, "'/data' holds no demonstration groups")
    names = groups
    if filter_key is not None:
        mask = f.get(f"mask/{filter_key}")
        if not isinstance(mask, h5py.Dataset):
            available = sorted(f["mask"]) if isinstance(f.get("mask"), h5py.Group) else []
            raise file_error(path, f"filter_key: no '/mask/{filter_key}' in the file; its filter keys are {available}")
        listed = [n.decode("utf-8") if isinstance(n, bytes) else str(n) for n in np.asarray(mask[()]).ravel()]
        missing = [n for n in listed if n not in groups]
        if missing:
            raise file_error(path, f"/mask/{filter_key} lists {missing}, which are not groups under /data")
        names = sorted(set(listed), key=_natural_key)
    total = data.attrs.get("total")
    counts = [data[n].attrs.get("num_samples") for n in groups]
    if total is not None and all(c is not None for c in counts) and int(total) != int(sum(int(c) for c in counts)):
        warnings.warn(f"{path}: data.attrs['total']={int(total)} but the demonstrations hold {int(sum(counts))} "
                      "samples; the arrays are taken as they are", stacklevel=5)
    derived = set(marker.get("derived", [])) if marker is not None else set()
    demos = []
    for name in names:
        demo, left = _read_demonstration(data[name], name, path, mapping, required, rate, marker is not None)
        demos.append(demo)
        unread |= left - derived
    if unread:
        warnings.warn(f"{path}: datasets not read into the DemoSet: {sorted(unread)} "
                      "(map them to fields with keys={field: key})", stacklevel=5)
    if marker is not None:
        meta = marker.get("meta")
    else:
        meta = {"source": "robomimic",
                "robomimic": {"env_args": env_args, "unread": sorted(unread), "filter_key": filter_key}}
        if isinstance(env_args, dict) and isinstance(env_args.get("env_name"), str):
            meta["task"] = env_args["env_name"]
    return demoset_from_parts(demos, meta, path)


def _datasets(group: h5py.Group) -> set[str]:
    found: set[str] = set()
    group.visititems(lambda name, item: found.add(name) if isinstance(item, h5py.Dataset) else None)
    return found


def _column_block(group: h5py.Group, key: str, where: str, path: str | Path) -> np.ndarray:
    values = np.asarray(group[key][()])
    if values.dtype.kind not in "iuf":
        raise file_error(path, f"{where}/{key}: expected numbers (int or float), got dtype {values.dtype}")
    if values.ndim == 1:
        values = values[:, None]
    if values.ndim != 2:
        raise file_error(path, f"{where}/{key}: has shape {values.shape}; only (N,) or (N, k) arrays map to a field")
    width = _KNOWN_WIDTHS.get(key)
    if width is not None and values.shape[1] != width:
        raise file_error(path, f"{where}/{key}: expected {width} columns, got shape {values.shape}")
    return values.astype(np.float64)


def _read_demonstration(group: h5py.Group, name: str, path: str | Path, mapping: dict, required: set, rate: float,
                        ours: bool):
    where = f"data/{name}"
    present = _datasets(group)
    arrays: dict[str, np.ndarray] = {}
    used: set[str] = set()
    for field, keys in mapping.items():
        missing = [k for k in keys if k not in present]
        if missing:
            if field in required or len(missing) < len(keys):
                raise file_error(path, f"{where}/{missing[0]} is missing (mapped to {field!r}); "
                                       f"the demonstration holds {sorted(present)}")
            continue
        blocks = [_column_block(group, k, where, path) for k in keys]
        rows = {k: b.shape[0] for k, b in zip(keys, blocks)}
        if len(set(rows.values())) > 1:
            raise file_error(path, f"{where}: the keys of {field!r} have different lengths {rows}")
        arrays[field] = np.concatenate(blocks, axis=1)
        used |= set(keys)
    if not arrays:
        raise file_error(path, f"{where}: none of the mapped keys {dict(mapping)} is there; the demonstration holds "
                               f"{sorted(present)}: map them with keys={{'q': 'obs/...'}}")
    lengths = {k: v.shape[0] for k, v in arrays.items()}
    if len(set(lengths.values())) > 1:
        raise file_error(path, f"{where}: the fields have different lengths {lengths}")
    n = next(iter(lengths.values()))
    declared = group.attrs.get("num_samples")
    if declared is not None and int(declared) != n:
        raise file_error(path, f"{where}: attrs num_samples={int(declared)} but the mapped datasets have {n} rows")
    stored = None
    if ours and _MARKER in group.attrs:
        stored = parse_json(group.attrs[_MARKER], path, f"{where} 'skilltransfer' attribute")
    header = _demo_header(stored, name, mapping, arrays, path)
    t0 = header.pop("t0")
    arrays["t"] = t0 + np.arange(n) / rate
    return demonstration_from_parts(arrays, header, path), present - used


def _demo_header(stored: Any, name: str, mapping: dict, arrays: dict, path: str | Path) -> dict:
    columns = {}
    for field, keys in mapping.items():
        if field in arrays and keys == POSE_KEYS:
            columns[field] = list(_POSE_COLUMNS)
        elif field in arrays and keys == (EEF_POS,):
            columns[field] = list(_POSE_COLUMNS[:3])
    header = {"name": name, "score": None, "meta": {}, "columns": columns, "signals": {}, "t0": 0.0}
    if stored is not None:
        if not isinstance(stored, dict):
            raise file_error(path, f"data/{name}: the 'skilltransfer' attribute must be an object")
        kept = stored.get("columns") if isinstance(stored.get("columns"), dict) else {}
        header.update({k: stored[k] for k in ("name", "score", "meta") if k in stored})
        header["columns"] = {k: v for k, v in kept.items() if k in arrays} or columns
        t0 = stored.get("t0", 0.0)
        if isinstance(t0, bool) or not isinstance(t0, (int, float)) or not math.isfinite(t0):
            raise file_error(path, f"data/{name}: 't0' in the 'skilltransfer' attribute must be a finite number, got {t0!r}")
        header["t0"] = float(t0)
    return header


# --------------------------------------------------------------------------------------------------
# writing


def _write_keys(demos: DemoSet, user: dict) -> dict[str, tuple[str, ...]]:
    first = demos[0]
    mapping: dict[str, tuple[str, ...]] = {}
    for field in demos.fields:
        if user.get(field) is not None:
            key = user[field][0]
            if not key.startswith("obs/"):
                raise ValueError(f"keys[{field!r}]: fields are written as observations, expected 'obs/<name>', got {key!r}")
            width = _KNOWN_WIDTHS.get(key)
            if width is not None and getattr(first, field).shape[1] != width:
                raise ValueError(f"keys[{field!r}]: {key} holds {width} columns, but {field} has "
                                 f"{getattr(first, field).shape[1]}")
            mapping[field] = (key,)
        elif field in ("q", "qd"):
            mapping[field] = DEFAULT_KEYS[field]
        elif field == "x":
            width = first.x.shape[1]
            mapping[field] = (EEF_POS,) if width == 3 else POSE_KEYS if width == 7 else ("obs/x",)
        else:
            mapping[field] = (f"obs/{field}",)
    used = [k for keys in mapping.values() for k in keys]
    clashes = sorted({k for k in used if used.count(k) > 1})
    if clashes:
        raise ValueError(f"keys: each field needs its own dataset, got {clashes} for several fields")
    return mapping


def _env_args(demos: DemoSet, env_args: Any, rate: float) -> dict:
    if env_args is None:
        stored = demos.meta.get("robomimic", {}) if isinstance(demos.meta.get("robomimic"), dict) else {}
        task = demos.meta.get("task")
        env_args = stored.get("env_args") or {"env_name": task if isinstance(task, str) and task else "skilltransfer",
                                               "env_kwargs": {}}
    if not isinstance(env_args, Mapping):
        raise TypeError(f"env_args: expected a JSON-able dict (env_name, type, env_kwargs), got {describe(env_args)}")
    result = json.loads(json.dumps(dict(env_args), allow_nan=False))
    kwargs = result.setdefault("env_kwargs", {})
    if not isinstance(kwargs, dict):
        raise TypeError(f"env_args['env_kwargs']: expected a dict, got {describe(kwargs)}")
    freq = kwargs.get("control_freq")
    if freq is not None and (isinstance(freq, bool) or not isinstance(freq, (int, float)) or abs(freq - rate) > 1e-9 * rate):
        raise ValueError(f"env_args: control_freq={freq!r} Hz contradicts the demonstrations' rate {rate:.9g} Hz")
    kwargs["control_freq"] = freq if freq is not None else (int(rate) if float(rate).is_integer() else rate)
    return result


def write(obj: Any, path: str | Path, *, rate_hz: float | None = None, keys: Mapping[str, str | None] | None = None,
          actions: str | None = "auto", env_args: Mapping[str, Any] | None = None,
          tolerance_s: float = CLOCK_TOLERANCE_S) -> Path:
    """Write a Demonstration or DemoSet as a robomimic-style HDF5 file (replaced atomically).

    Parameters
    ----------
    obj : Demonstration or DemoSet
        Every clock uniform at one common rate (to 1 ns); no sEMG/IMU signals (robomimic has no
        place for samples at their own rate).
    rate_hz : float, optional
        The control rate; default the one the clocks show. Written as ``control_freq``.
    keys : dict, optional
        ``{field: "obs/<name>"}`` over the default observation names (module docstring).
    actions : str or None
        The field copied into ``actions``: ``"auto"`` (``q``, else ``x``), a field name, or None for no
        ``actions`` dataset.
    env_args : dict, optional
        robomimic's environment metadata; default the one read with the demonstrations
        (``meta["robomimic"]["env_args"]``), else ``{"env_name": meta["task"], "env_kwargs": {}}``.
        ``env_kwargs.control_freq`` is set to the rate (and must agree with it if given).
    tolerance_s : float
        How far (s) a time stamp may lie from the uniform grid ``t[0] + i / rate`` that reading the
        file gives back; default 1 ns (float rounding). Widen it on purpose, e.g. ``1e-6`` for clocks
        that went through float32 (LeRobot's time stamps), to write them as that grid.
    """
    if isinstance(obj, Trajectory):
        raise TypeError("obj: robomimic files hold demonstrations, got a Trajectory; save it as .h5 or .npz")
    demos = as_demoset(obj)
    if demos.signals:
        raise ValueError(f"{', '.join(demos.signals)}: robomimic files hold one sample per control step; a Signal at "
                         "its own rate cannot be stored; remove it (dataclasses.replace(demo, emg=None)) or save "
                         "as HDF5")
    mapping = _write_keys(demos, _check_keys(keys, single=True))
    if actions == "auto":
        actions = "q" if "q" in demos.fields else "x"
    if actions is not None and actions not in demos.fields:
        raise ValueError(f"actions: expected 'auto', None or one of the demonstrations' fields {list(demos.fields)}, "
                         f"got {actions!r}")
    rate = common_rate(demos, rate_hz, tolerance_s=nonnegative(tolerance_s, "tolerance_s"), fmt="robomimic",
                       hint=", or allow the offset with tolerance_s= (robomimic stores the rate, not time stamps)")
    args = _env_args(demos, env_args, rate)
    derived = [k for k in ("actions", "rewards", "dones") if k != "actions" or actions is not None]
    with atomic_output(path, is_ours=is_ours) as staged, h5py.File(staged, "w") as f:
        data = f.create_group("data")
        for i, demo in enumerate(demos):
            group = data.create_group(f"demo_{i}")
            n = demo.n_samples
            group.attrs["num_samples"] = n
            for field, keys_of in mapping.items():
                values, start = getattr(demo, field), 0
                widths = [_KNOWN_WIDTHS[k] for k in keys_of] if len(keys_of) > 1 else [values.shape[1]]
                for key, width in zip(keys_of, widths):
                    group.create_dataset(key, data=values[:, start:start + width])
                    start += width
            if actions is not None:
                group.create_dataset("actions", data=getattr(demo, actions))
            group.create_dataset("rewards", data=np.zeros(n))
            dones = np.zeros(n, dtype=np.int64)
            dones[-1] = 1
            group.create_dataset("dones", data=dones)
            group.attrs[_MARKER] = to_json({"name": demo.name, "score": demo.score, "meta": demo.meta,
                                            "columns": {k: list(v) for k, v in demo.columns.items()},
                                            "t0": float(demo.t[0])})
        data.attrs["total"] = int(sum(d.n_samples for d in demos))
        data.attrs["env_args"] = json.dumps(args, allow_nan=False)
        data.attrs[_MARKER] = to_json({"format": FORMAT_NAME, "version": FORMAT_VERSION, "meta": demos.meta,
                                       "keys": {k: list(v) for k, v in mapping.items()}, "derived": derived,
                                       "actions": actions})
    return Path(path)

