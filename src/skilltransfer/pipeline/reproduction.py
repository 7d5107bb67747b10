"""Stage 7, ``reproduce``: every condition's carry performed on the simulated Baxter in MuJoCo.

Each :class:`~.generalisation.CarryMotion` runs in a fresh scene of the task (its light or heavy
object, :mod:`~.tasks`; the goal mark moved by ``goal_offset_m``) on the follower under variable joint impedance — the reference
path by inverse kinematics pointing down, ``K(t) = K_min + (K_max − K_min) p(t)`` per joint, damping
2√K, gravity compensation of the arm only (the object's weight is the load the stiffness must bear) —
by the same :class:`~skilltransfer.sim.demonstrator_performance.Performance` that performed the
demonstrations, with the gripper closing and opening at the motion's moments.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..data import interpolate_rows
from ..sim.demonstrator_performance import HOLD, Performance
from ..sim.scenes import make
from .config import PipelineConfig
from .generalisation import CarryMotion
from .tasks import TASKS

__all__ = ["RATE_HZ", "Trace", "reproduce_all", "reproduce_motion"]

RATE_HZ = 100.0
"""Rate of the traces kept of each reproduction, Hz."""

Trace = dict[str, np.ndarray]
"""``t`` (T,) s, ``x`` (T, 3) m the follower's measured tool tip, ``reference`` (T, 3) m, ``p`` (T,),
``load`` (T, 3) N on the flange."""


def reproduce_motion(motion: CarryMotion, config: PipelineConfig) -> tuple[dict[str, Any], Trace]:
    """Run one motion; its metrics (JSON-able) and its trace at :data:`RATE_HZ`.

    Metrics: ``success`` (the scene's: placed within 3 cm of the new mark, the obstacle never
    touched), ``goal_distance_m``, ``obstacle_clearance_m`` (negative: went into it),
    ``obstacle_contacts``, ``tracking_rms_m`` and ``tracking_max_m`` (measured tool tip − reference
    while the motion runs), ``peak_flange_force_N`` (largest load on the flange: the object's weight,
    its inertia and any impact), ``stiffness_goal``, ``stiffness_clipped_fraction``, ``heavy``, ``mass_kg``.
    """
    scene = make(config.task, robot="baxter", **TASKS[config.task].reproduction_options(motion.heavy, config.goal_offset_m,
                                                                              config.heavy_mass_kg))
    run = Performance(scene, motion.path_of, motion.p_of, motion.grasp_time, motion.release_time,
                      float(motion.t[-1] + HOLD), RATE_HZ)
    rollout = run.perform()
    every = run.every
    t = rollout.t[::every]
    m = min(t.size, run.load.shape[0])
    t, x = t[:m], rollout.ee_pose[::every, :3, 3][:m]
    reference = interpolate_rows(t, motion.t, motion.x)
    inside = t <= motion.t[-1]
    error = np.linalg.norm(x - reference, axis=1)[inside]
    load = run.load[:m]
    scene_metrics = rollout.metrics
    goal_distance = scene_metrics.get("goal_distance_m", scene_metrics.get("placement_error_m"))
    metrics = {"heavy": motion.heavy, "mass_kg": float(scene.mass), "success": bool(rollout.success and run.grasped),
               "goal_distance_m": float(goal_distance),
               "obstacle_clearance_m": float(rollout.metrics["obstacle_clearance_m"]),
               "obstacle_contacts": int(rollout.metrics["obstacle_contacts"]),
               "tracking_rms_m": float(np.sqrt(np.mean(error**2))), "tracking_max_m": float(error.max()),
               "peak_flange_force_N": float(np.linalg.norm(load, axis=1).max()),
               "stiffness_goal": motion.stiffness_goal, "stiffness_clipped_fraction": run.stiffness_clipped}
    return metrics, {"t": t, "x": x, "reference": reference, "p": motion.p_of(t), "load": load}


def reproduce_all(motions: dict[str, CarryMotion], config: PipelineConfig, progress=None
                  ) -> tuple[dict[str, dict[str, Any]], dict[str, Trace]]:
    """:func:`reproduce_motion` of every condition; ``progress(condition)`` is called before each."""
    metrics, traces = {}, {}
    for condition, motion in motions.items():
        if progress is not None:
            progress(condition)
        metrics[condition], traces[condition] = reproduce_motion(motion, config)
    return metrics, traces
