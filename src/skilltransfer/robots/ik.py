"""Inverse kinematics by damped least squares with joint limits.

Implements the damped pseudo-inverse of (5.16), ``J⁺ = Jᵀ (J Jᵀ + λ I)⁻¹`` with λ = 0.001, iterated
on the pose error (Nakamura & Hanafusa 1986; Buss 2004): ``q ← clip(q + J⁺ e)``, with the step
bounded so that one iteration never turns a joint by more than ``max_step`` rad, and the joint
limits enforced by projection after every step. Position-only mode uses the three linear rows.
Projection can leave the search in a corner of the joint box where the target is not reached; the
search then restarts from random postures (seeded), and the best attempt is returned with its errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.spatial.transform import Rotation

from ..validation import float_array, positive_finite, positive_int, rotation_matrix

if TYPE_CHECKING:
    from .model import RobotModel

__all__ = ["IKResult", "damped_pinv", "pose_error", "position_ik_on_joints", "rotation_vector", "solve_ik", "track"]


@dataclass(frozen=True)
class IKResult:
    """Outcome of :func:`solve_ik`.

    Attributes
    ----------
    q : ndarray, shape (n,)
        The best joint values found (inside the position limits).
    success : bool
        Whether both errors are under the tolerances.
    position_error : float
        Distance of the end-effector from the target, m.
    rotation_error : float
        Angle between the end-effector and target orientations, rad (0 in position-only mode).
    iterations : int
        Iterations used in all attempts.
    """

    q: np.ndarray
    success: bool
    position_error: float
    rotation_error: float
    iterations: int


def damped_pinv(J: np.ndarray, damping: float = 1e-3) -> np.ndarray:
    """``Jᵀ (J Jᵀ + damping · I)⁻¹`` of (5.16), shape (n, m) for J of shape (m, n)."""
    JJt = J @ J.T
    JJt.flat[:: JJt.shape[0] + 1] += damping
    return np.linalg.solve(JJt, J).T


def position_ik_on_joints(arm: Any, target: Any, q: Any, joints: list[int], iterations: int = 200,
                          tolerance: float = 1e-7) -> np.ndarray:
    """Position-only damped least squares (5.16) moving ``joints`` only, from ``q`` (n,) rad; the others stay put.

    ``target`` (3,) m in the base frame. Returns the joint vector (n,) within ``tolerance`` m of it;
    raises RuntimeError (naming the miss) when ``iterations`` steps (each clipped to 0.1 rad) do not get there.
    """
    q = np.array(q, dtype=float)
    target = np.asarray(target, dtype=float)
    for _ in range(iterations):
        pose, J = arm.fk_jacobian(q)
        error = target - pose[:3, 3]
        if np.linalg.norm(error) < tolerance:
            return q
        q[joints] += np.clip(damped_pinv(J[:3, joints], 1e-4) @ error, -0.1, 0.1)
    raise RuntimeError(f"the target {target} is out of reach of joints {list(joints)}: {np.linalg.norm(error):.3g} m away")


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """``log(R)`` as a rotation vector (axis · angle, rad), shape (3,), for a rotation matrix R.

    Closed form (faster than scipy on one matrix, which matters at 1 kHz); within 1e-4 rad of a half
    turn, where the closed form loses precision, scipy's quaternion route is used.
    """
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    cos = min(1.0, max(-1.0, 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)))
    angle = math.acos(cos)
    if angle < 1e-6:
        return 0.5 * w
    if math.pi - angle < 1e-4:
        return Rotation.from_matrix(R).as_rotvec()
    return (angle / (2.0 * math.sin(angle))) * w


def pose_error(target: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Error twist ``[p* − p; log(R* Rᵀ)]``, shape (6,), world frame (m, rad)."""
    error = np.empty(6)
    error[:3] = target[:3, 3] - pose[:3, 3]
    error[3:] = rotation_vector(target[:3, :3] @ pose[:3, :3].T)
    return error


def _target(target: Any, position_only: bool | None) -> tuple[np.ndarray, bool]:
    arr = float_array(target, "target")
    if arr.shape == (3,):
        pose = np.eye(4)
        pose[:3, 3] = arr
        if position_only is False:
            raise ValueError("target: a full-pose solve needs a 4x4 pose, got a position of shape (3,)")
        return pose, True
    if arr.shape != (4, 4):
        raise ValueError(f"target: expected a position (3,) or a homogeneous pose (4, 4), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("target: expected finite values")
    rotation_matrix(arr[:3, :3], "target rotation block")
    return arr, bool(position_only)


def track(model: RobotModel, target: np.ndarray, q: np.ndarray, iterations: int = 3, damping: float = 1e-3,
          max_step: float = 0.2) -> np.ndarray:
    """A few damped-least-squares steps (5.16) from ``q`` towards the pose ``target`` (4, 4), in limits.

    The fast path for controllers that follow a moving target at 1 kHz: warm-started at the last
    solution, a few steps per control step keep up with it; no input checks, no restarts.
    """
    lo, hi = model.position_limits.T
    for _ in range(iterations):
        pose, J = model.fk_jacobian(q)
        dq = damped_pinv(J, damping) @ pose_error(target, pose)
        biggest = np.abs(dq).max()
        if biggest < 1e-10:
            break
        if biggest > max_step:
            dq *= max_step / biggest
        q = np.minimum(np.maximum(q + dq, lo), hi)
    return q


def _descend(model: RobotModel, target: np.ndarray, q: np.ndarray, rows: slice, damping: float,
             max_step: float, tolerances: tuple[float, float], max_iterations: int) -> tuple[np.ndarray, np.ndarray, int]:
    lo, hi = model.position_limits.T
    for it in range(1, max_iterations + 1):
        pose, J = model.fk_jacobian(q)
        err = pose_error(target, pose)
        if np.linalg.norm(err[:3]) < tolerances[0] and (rows.stop == 3 or np.linalg.norm(err[3:]) < tolerances[1]):
            return q, err, it - 1
        dq = damped_pinv(J[rows], damping) @ err[rows]
        biggest = np.abs(dq).max()
        if biggest > max_step:
            dq *= max_step / biggest
        q = np.clip(q + dq, lo, hi)
    return q, pose_error(target, model.fk(q)), max_iterations


def solve_ik(model: RobotModel, target: Any, q0: Any = None, *, position_only: bool | None = None,
             damping: float = 1e-3, position_tolerance: float = 1e-4, rotation_tolerance: float = 1e-3,
             max_iterations: int = 300, max_step: float = 0.2, restarts: int = 20,
             random_state: int | np.random.Generator | None = 0) -> IKResult:
    """Joint values that put the end-effector at ``target``.

    Parameters
    ----------
    model : RobotModel
    target : array_like, shape (3,) or (4, 4)
        A position (position-only mode) or a homogeneous pose, world frame.
    q0 : array_like, shape (n,), optional
        Start of the search (the model's home posture if omitted).
    position_only : bool, optional
        Ignore orientation even for a 4×4 target. Inferred from the target's shape if omitted.
    damping : float
        λ of (5.16).
    position_tolerance, rotation_tolerance : float
        Convergence thresholds, m and rad.
    max_iterations : int
        Per attempt.
    max_step : float
        Largest joint change per iteration, rad.
    restarts : int
        Further attempts from random postures inside the limits when the first does not converge.
    random_state : int, Generator or None
        Seed of those postures.
    """
    target, pos_only = _target(target, position_only)
    damping = positive_finite(damping, "damping")
    tolerances = (positive_finite(position_tolerance, "position_tolerance"),
                  positive_finite(rotation_tolerance, "rotation_tolerance"))
    max_iterations = positive_int(max_iterations, "max_iterations")
    max_step = positive_finite(max_step, "max_step")
    restarts = positive_int(restarts, "restarts", minimum=0)
    lo, hi = model.position_limits.T
    q = np.clip(model.home if q0 is None else model.check_q(q0, "q0"), lo, hi)
    rows = slice(0, 3) if pos_only else slice(0, 6)
    rng = np.random.default_rng(random_state)
    best, used = None, 0
    for attempt in range(restarts + 1):
        start = q if attempt == 0 else model.random_configuration(rng, margin=0.05)
        q_found, err, its = _descend(model, target, start, rows, damping, max_step, tolerances, max_iterations)
        used += its
        pos_err = float(np.linalg.norm(err[:3]))
        rot_err = 0.0 if pos_only else float(np.linalg.norm(err[3:]))
        score = pos_err + rot_err * 0.1
        if best is None or score < best[0]:
            best = (score, q_found, pos_err, rot_err)
        if pos_err < tolerances[0] and rot_err < tolerances[1]:
            break
    _, q_best, pos_err, rot_err = best
    return IKResult(q_best, pos_err < tolerances[0] and rot_err < tolerances[1], pos_err, rot_err, used)
