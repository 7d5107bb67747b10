"""A reproduction rollout as a :class:`Demonstration`, and as a ROS 2 bag for ROS tools (rviz, PlotJuggler).

A rollout here is anything with a simulated run's per-step arrays — :class:`skilltransfer.sim.Rollout`
(``t`` (T,), ``q``/``qd`` (T, n), ``ee_pose`` (T, 4, 4), ``wrench`` (T, 6)) — read by attribute so that
``io`` does not import the simulator. The mapping:

| Rollout   | Demonstration                                   | ROS 2 bag (default topics)                      |
|-----------|-------------------------------------------------|-------------------------------------------------|
| t, q, qd  | t, q, qd (columns = ``joint_names``)            | ``/joint_states`` ``sensor_msgs/msg/JointState`` |
| ee_pose   | x: position + quaternion ``qx qy qz qw`` (7)    | ``/ee_pose`` ``geometry_msgs/msg/PoseStamped``   |
| wrench    | force: ``fx fy fz tx ty tz`` (6)                | ``/ee_wrench`` ``geometry_msgs/msg/WrenchStamped`` |
| summary() | ``meta["rollout"]`` (success, saturation, ...)  | the bag's ``custom_data`` with the rest          |

Quaternions are kept on one hemisphere from sample to sample (``q`` and ``-q`` are the same rotation),
starting with ``qw >= 0``, so the orientation signal has no sign jumps. The commanded and applied
torques have no field in a Demonstration and are not exported.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from ..data import Demonstration
from ..validation import describe

__all__ = ["rollout_to_demonstration", "write_rollout_bag"]

_NS = 1_000_000_000


def _array(rollout: Any, name: str, tail: tuple[int, ...]) -> np.ndarray:
    if not hasattr(rollout, name):
        raise TypeError(f"rollout: expected a skilltransfer.sim.Rollout (with t, q, qd, ee_pose, wrench), got "
                        f"{describe(rollout)} without {name!r}")
    values = np.asarray(getattr(rollout, name), dtype=np.float64)
    if values.ndim != 1 + len(tail) or any(want is not None and got != want for got, want in zip(values.shape[1:], tail)):
        shape = ", ".join(["T", *("k" if w is None else str(w) for w in tail)])
        raise ValueError(f"rollout.{name}: expected shape ({shape}), got shape {values.shape}")
    return values


def _quaternions(rotations: np.ndarray) -> np.ndarray:
    err = np.abs(np.einsum("tji,tjk->tik", rotations, rotations) - np.eye(3)).max(axis=(1, 2))
    if err.size and err.max() > 1e-6:
        k = int(np.argmax(err))
        raise ValueError(f"rollout.ee_pose: the rotation part of pose {k} is not orthonormal (|RᵀR - I| = {err[k]:.3g})")
    quat = Rotation.from_matrix(rotations).as_quat()  # x y z w
    if quat[0, 3] < 0:
        quat[0] = -quat[0]
    for k in range(1, quat.shape[0]):
        if np.dot(quat[k], quat[k - 1]) < 0:
            quat[k] = -quat[k]
    return quat


def _json_safe(value: Any) -> Any:
    """Summary numbers as JSON allows them: NaN/inf (an unmeasured real-time factor) become None."""
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value if value is None or isinstance(value, str) else str(value)


def rollout_to_demonstration(rollout: Any, *, name: str = "rollout", joint_names: Any = None,
                             orientation: bool = True, meta: dict | None = None) -> Demonstration:
    """A simulated run as a Demonstration: ``t``, ``q``, ``qd``, ``x`` from ``ee_pose``, ``force`` = wrench.

    Parameters
    ----------
    rollout : skilltransfer.sim.Rollout
        Or any object with its ``t``, ``q``, ``qd``, ``ee_pose`` and ``wrench`` arrays.
    name : str
        The demonstration's name (also the bag's).
    joint_names : sequence of str, optional
        ``columns["q"]``, e.g. ``robot.joint_names``; default ``q0 …``.
    orientation : bool
        ``x`` as position + quaternion ``x y z qx qy qz qw`` (7); False: position only (3).
    meta : dict, optional
        Merged over ``{"source": "skilltransfer.sim.rollout", "rollout": rollout.summary()}``.

    Returns
    -------
    Demonstration
        ``t`` (T,) s; ``q``, ``qd`` (T, n) rad, rad/s; ``x`` (T, 7 or 3) m; ``force`` (T, 6) N, N·m.
    """
    if not isinstance(orientation, bool):
        raise TypeError(f"orientation: expected True or False, got {describe(orientation)}")
    t = _array(rollout, "t", ())
    q = _array(rollout, "q", (None,))
    qd = _array(rollout, "qd", (q.shape[1],))
    pose = _array(rollout, "ee_pose", (4, 4))
    wrench = _array(rollout, "wrench", (6,))
    x = pose[:, :3, 3]
    columns: dict[str, Any] = {"x": ["x", "y", "z"], "force": ["fx", "fy", "fz", "tx", "ty", "tz"]}
    if orientation and pose.shape[0]:
        x = np.hstack([x, _quaternions(pose[:, :3, :3])])
        columns["x"] += ["qx", "qy", "qz", "qw"]
    if joint_names is not None:
        columns["q"] = list(joint_names)
    summary = rollout.summary() if callable(getattr(rollout, "summary", None)) else None
    full_meta = {"source": "skilltransfer.sim.rollout"}
    if summary is not None:
        full_meta["rollout"] = _json_safe(summary)
    full_meta.update(meta or {})
    return Demonstration(t=t, q=q, qd=qd, x=x, force=wrench, name=name, meta=full_meta, columns=columns)


def write_rollout_bag(rollout: Any, path: str | Path, *, storage: str = "sqlite3", topics: dict[str, str] | None = None,
                      name: str = "rollout", joint_names: Any = None, orientation: bool = True,
                      meta: dict | None = None) -> Path:
    """Write a simulated run as one ROS 2 bag (see the module docstring for the topics); return the path.

    The simulator's clock (multiples of its timestep, summed in floating point) is put on ROS's
    1 ns grid first, so float noise below 1 ns raises no rounding warning. Reading the bag back with
    ``skilltransfer.load(path)`` gives :func:`rollout_to_demonstration` of the rollout with that ``t``.

    Parameters
    ----------
    storage : {"sqlite3", "mcap"}
    topics : dict, optional
        Topic per field (``q``, ``x``, ``force``), overriding the defaults.
    name, joint_names, orientation, meta
        As for :func:`rollout_to_demonstration`.
    """
    from dataclasses import replace

    from . import save

    demo = rollout_to_demonstration(rollout, name=name, joint_names=joint_names, orientation=orientation, meta=meta)
    on_grid = np.round(demo.t * _NS) / _NS
    if np.any(np.diff(on_grid) <= 0):
        raise ValueError("rollout.t: samples closer than 1 ns collide as ROS time stamps")
    return save(replace(demo, t=on_grid), path, format="rosbag2", storage=storage, topics=topics)
