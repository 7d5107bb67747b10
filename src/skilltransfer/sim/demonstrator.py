"""The simulated multimodal demonstrator: a person guides the follower through a carry task, with sEMG.

:class:`Demonstrator` produces what a kinesthetic demonstration of chapter 4's lift-place or water
lifting would record — the robot's joint and tool-tip states at ``rate_hz``, the load on the flange
and the demonstrator's raw sEMG — together with the ground truth the pipeline is never given
(:class:`GroundTruth`: the true co-contraction, endpoint and joint stiffness, muscle activations).

**How a demonstration is made.**

1. *Intention* (:mod:`~skilltransfer.sim.demonstrator_strategy`): the scene's :meth:`carry_plan`
   via points (above the object, down, grasp, lift over the obstacle, above the goal, place,
   release, retreat) with this demonstration's overall speed, per-phase timing warps and
   millimetre scatter; a minimum-jerk hand path through them; the co-contraction p(t) of the
   stiffness strategy (soft while reaching, rising with the load, higher for a heavier object,
   relaxing after release).
2. *Performance*: the follower arm tracks the hand's path (tool pointing straight down, damped
   least-squares IK at ``rate_hz``, a cubic spline to the 1 kHz control rate) with
   :class:`~skilltransfer.control.JointImpedance` whose stiffness follows the demonstrator's
   co-contraction, ``K(t) = K_min + (K_max − K_min) p(t)`` per joint
   (:func:`~skilltransfer.control.indicator_to_stiffness`, as in chapters 4–5; ``K_max`` the book's
   rigid Baxter gains, ``K_min`` a quarter of them), damping 2√K, gravity compensation of the arm only.
   The gripper closes half-way through the grasp pause and opens at the end of the release pause;
   the scene's physics decides whether the object really gets there. This single-arm loop is
   preferred for speed (measured 10–11× faster than real time on a shared 2-core machine, with
   the gripper and load logging; ~1.1 s of compute per 9–11 s lift-place demonstration); the
   dual-arm leader–follower loop of :mod:`~skilltransfer.sim.teleoperation` would model the same
   hand through the leader at a few times real time, and is not used.
3. *Muscles*: the simulated subject (:class:`~skilltransfer.emg.SimulatedSubject`, one per
   demonstrator, seeded) takes the load the person holds (the flange's load, upwards) and an endpoint
   stiffness ``K0 + p(t) · ENDPOINT_SPAN`` N/m; its non-negative activations (:meth:`activations_for`
   at ``rate_hz``, linearly interpolated to ``emg_rate_hz``) make the raw sEMG. The stiffness those
   activations *produce* (:meth:`stiffness_of`) is the ground truth.

**What is recorded** (:class:`~skilltransfer.data.Demonstration`, on the 1 kHz run sampled at
``rate_hz``), as a leader–follower teaching log has it: the *motion* is the human's — the joint
command the follower was given (the leader arm's posture, which the person moves), not the
follower's measured posture, which sags under the load by its compliance (the measured tool tip is
:attr:`GroundTruth.follower_x`). A skill learnt from the command and replayed on the follower sags
once, as the demonstration did; learnt from the measured follower it would sag twice. Fields:
``t`` (s, from 0), ``q``/``qd`` (the commanded joints, rad, rad/s), ``x`` (their tool-tip position,
(T, 3) m, robot base frame; the orientation is held pointing down, its quaternion (w, x, y, z) is
``meta["orientation_wxyz"]`` and the largest deviation from it ``meta["orientation_error_max_rad"]``),
``xd`` (m/s, finite differences of x), ``force`` ((T, 3) N: the held object's load on the follower's
flange as a wrist force sensor reads it — its weight plus inertia minus any support, the grasp weld's
translational constraint force in world axes (the vector whose magnitude
:class:`~skilltransfer.sim.scenes._placing.GraspLoad` gives: (0, 0, −m g) held still); zero while
nothing is held; contacts of the bare gripper are not included — a successful demonstration has none), ``emg`` (raw sEMG :class:`~skilltransfer.data.Signal`, (N, C) at ``emg_rate_hz``,
on the same clock) and ``meta`` — only what a real recording's log would hold: ``task``, ``robot``,
``arm``, ``object`` (the object's name), ``rate_hz``, ``emg_rate_hz``, ``attempts``, the orientation
entries, descriptions of ``x`` and ``force`` and ``units`` (:data:`META_KEYS`). The true stiffness is
*not* in the Demonstration (``stiffness`` is None), nor is anything the simulator alone knows: the
object's mass (with the public stiffness strategy it would give the true co-contraction away), the
scene's verdict and measurements and the failed draws are in the :class:`GroundTruth`.

**Failures are retried, not dropped.** A draw that the follower cannot perform (its start or path
out of reach pointing down, :class:`~skilltransfer.sim.demonstrator_performance.Unreachable`) or
whose demonstration fails the scene's success test (object not grasped, touched the obstacle,
dropped, not placed) is replaced by a new draw, up to ``max_attempts`` per demonstration;
``meta["attempts"]`` counts the draws used (as a session log counts the takes of a trial) and
:attr:`GroundTruth.failed_attempts` describes the failed ones. When every attempt fails,
:meth:`Demonstrator.demonstrate` raises ``RuntimeError`` with the last failure.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Any

import mujoco
import numpy as np

from ..data import Demonstration, DemoSet, Signal
from ..emg import SimulatedSubject
from ..io.results import json_safe
from ..validation import choice, nonnegative, positive_finite, positive_int
from .demonstrator_performance import DOWN, HOLD, K_MAX, K_MIN, PHYSICS_DT, Performance, Unreachable
from .demonstrator_strategy import co_contraction, draw_plan, intended_path
from .scenes import make

__all__ = ["ENDPOINT_SPAN", "K_MAX", "K_MIN", "META_KEYS", "DemonstrationFailed", "Demonstrator", "GroundTruth"]

TASKS = ("lift_place", "water_lifting")
ROBOTS = ("baxter",)
ENDPOINT_SPAN = np.array([800.0, 800.0, 800.0])
"""The demonstrator's endpoint stiffness rises by this at full co-contraction, N/m per axis."""
CLEARANCE = 0.05
"""Default planned gap between the object's bottom and the obstacle's top, m."""
META_KEYS = frozenset({"task", "robot", "arm", "object", "rate_hz", "emg_rate_hz", "attempts", "x", "force",
                       "orientation_wxyz", "orientation_error_max_rad", "units"})
"""The keys of a simulated Demonstration's ``meta``: what a real recording's log knows, nothing more."""


class DemonstrationFailed(RuntimeError):
    """Every draw of a demonstration failed (out of reach or failing the scene's test): the task as set up
    cannot be demonstrated."""


@dataclass(frozen=True)
class GroundTruth:
    """What the simulator knows about one demonstration and the pipeline never reads (evaluation only).

    Attributes
    ----------
    t : (T,) s
        The demonstration's clock.
    co_contraction : (T,)
        The demonstrator's co-contraction indicator p(t), 0–1 (the stiffness strategy).
    endpoint_stiffness : (T, 3) N/m
        The diagonal of the endpoint stiffness the subject's activations produce, (3.2)–(3.3).
    joint_stiffness : (T, n) N·m/rad
        The stiffness the follower's joint impedance used.
    activations : (T, C)
        The subject's muscle activations (envelope units) on the ``t`` grid (the sEMG follows their
        linear interpolation).
    human_force : (T, 3) N
        The endpoint force the activations were chosen for (the load the person holds up).
    intended_x : (T, 3) m
        The hand's intended tool-tip path.
    follower_x : (T, 3) m
        The follower's measured tool tip (the commanded ``x`` of the Demonstration minus the sag and lag
        of its compliance).
    phases : tuple of str
        Phase names; ``phase_ends`` (P,) s their end times.
    speed : float
        The overall speed factor of this demonstration.
    grasp_time_s, release_time_s : float
        When the gripper closed and opened.
    object_mass_kg : float
        The carried object's mass (with the public stiffness strategy it fixes the carrying
        co-contraction, so it is not in the Demonstration's meta).
    success : bool
        The scene's verdict.
    metrics : dict
        The scene's measurements.
    attempts : int
        Draws it took (1: the first one succeeded); also ``meta["attempts"]`` of the Demonstration.
    failed_attempts : list of dict
        One per failed draw, in order: ``{"reason": "unreachable", "message": …}`` when the follower
        could not perform it, else ``{"reason": "scene", "grasped": …, **metrics}`` (the scene's
        measurements, non-finite ones as None).
    """

    t: np.ndarray
    co_contraction: np.ndarray
    endpoint_stiffness: np.ndarray
    joint_stiffness: np.ndarray
    activations: np.ndarray
    human_force: np.ndarray
    intended_x: np.ndarray
    follower_x: np.ndarray
    phases: tuple[str, ...]
    phase_ends: np.ndarray
    speed: float
    grasp_time_s: float
    release_time_s: float
    object_mass_kg: float
    success: bool
    metrics: dict[str, float] = field(default_factory=dict)
    attempts: int = 1
    failed_attempts: list[dict[str, Any]] = field(default_factory=list)


class Demonstrator:
    """A simulated person demonstrating a chapter 4 carry task kinesthetically, with sEMG (issue #10).

    Parameters
    ----------
    task : {"lift_place", "water_lifting"}
        The scene (:func:`skilltransfer.sim.scenes.make`); its options go to :meth:`demonstrate`.
    robot : {"baxter"}
        The robot of the scene; the follower (right arm) is guided. The joint stiffness range
        (:data:`K_MIN`, :data:`K_MAX`) is Baxter's.
    n_channels : int
        sEMG electrodes (≥ 6; 8 like the MYO armband of the book).
    emg_rate_hz : float
        Raw sEMG sampling rate, Hz (the book's 2 kHz); at least 2 × 450 Hz would keep the subject's
        full 20–450 Hz band, lower rates narrow it.
    rate_hz : float
        Rate of the recorded states, Hz (100); 1000 / rate_hz must be a whole number (the physics
        runs at 1 kHz).
    variability : float
        Scale of the human variability (0: every demonstration follows the nominal plan; 1: speed
        ±15 %, per-phase timing ±12 %, via-point scatter 2 mm per axis, carrying co-contraction
        ±8 %; see :mod:`~skilltransfer.sim.demonstrator_strategy`).
    max_attempts : int
        Draws allowed per demonstration before :meth:`demonstrate` raises.
    clearance : float
        The gap the person plans between the carried object's bottom and the obstacle's top, m
        (default 5 cm; the book's lift-place tutor lifts "as low as possible", about 2 cm). The
        follower's sag under the load takes some of it.
    random_state : int, numpy Generator or None
        Seeds the subject's muscles and every draw. Successive :meth:`demonstrate` calls continue
        the same stream (more demonstrations of the same person).

    Attributes
    ----------
    subject : SimulatedSubject
        The demonstrator's muscles. Its ``calibration_trials()`` are the book's calibration protocol
        (3.1), which an estimator of the stiffness needs before reading the demonstrations' sEMG.
    """

    def __init__(self, task: str = "lift_place", robot: str = "baxter", n_channels: int = 8,
                 emg_rate_hz: float = 2000.0, rate_hz: float = 100.0, variability: float = 1.0,
                 max_attempts: int = 3, clearance: float = CLEARANCE, random_state: Any = None):
        self.task = choice(task, "task", TASKS)
        self.robot = choice(robot, "robot", ROBOTS)
        self.n_channels = positive_int(n_channels, "n_channels", 6)
        self.emg_rate_hz = positive_finite(emg_rate_hz, "emg_rate_hz")
        self.rate_hz = positive_finite(rate_hz, "rate_hz")
        ratio = 1.0 / (self.rate_hz * PHYSICS_DT)
        if self.rate_hz > 1.0 / PHYSICS_DT or abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(f"rate_hz: expected a divisor of the 1000 Hz physics rate (e.g. 100, 200, 500), "
                             f"got {rate_hz!r}")
        self.variability = nonnegative(variability, "variability")
        if self.variability > 2.0:
            raise ValueError(f"variability: expected 0 to 2 (1 = nominal human variability), got {variability!r}")
        self.max_attempts = positive_int(max_attempts, "max_attempts")
        self.clearance = positive_finite(clearance, "clearance")
        self._rng = np.random.default_rng(random_state)
        self.subject = SimulatedSubject(self.n_channels, self.emg_rate_hz,
                                        random_state=int(self._rng.integers(2**32)))

    def demonstrate(self, n: int = 1, **scene_options: Any) -> tuple[DemoSet, list[GroundTruth]]:
        """Perform ``n`` successful demonstrations in the scene built with ``scene_options``.

        Parameters
        ----------
        n : int
            Number of demonstrations (≥ 1).
        **scene_options
            Options of the task's scene (lift-place: ``obj``, ``goal_offset``, …; water lifting:
            ``water_mass``, …); ``robot`` comes from the demonstrator.

        Returns
        -------
        DemoSet
            ``demo0 … demo{n-1}``, each as described in the module docstring (no stiffness field).
        list of GroundTruth
            One per demonstration, same order.

        Raises
        ------
        DemonstrationFailed
            (a RuntimeError) When ``max_attempts`` draws of a demonstration all fail (unreachable for the follower or
            failing the scene's success test).
        """
        n = positive_int(n, "n")
        if "robot" in scene_options:
            raise ValueError("scene_options: 'robot' is the Demonstrator's own parameter; leave it out")
        make(self.task, robot=self.robot, **scene_options)  # bad options fail here, before any draw
        demos, truths = [], []
        for i in range(n):
            demo, truth = self._one(f"demo{i}", scene_options)
            demos.append(demo)
            truths.append(truth)
        return DemoSet(demos, meta={"task": self.task, "robot": self.robot, "source": "skilltransfer.sim.demonstrator"}), truths

    def _one(self, name: str, scene_options: dict[str, Any]) -> tuple[Demonstration, GroundTruth]:
        """Draw and perform until the scene's test passes (at most ``max_attempts`` draws)."""
        failed = []
        for attempt in range(1, self.max_attempts + 1):
            scene = make(self.task, robot=self.robot, **scene_options)
            arm = scene.arms[scene.primary]
            start = arm.fk(np.asarray(scene.initial_q[scene.primary], dtype=float))[:3, 3]
            plan = draw_plan(scene.carry_plan(self.clearance), start, self.variability, self._rng)
            mass = float(scene.mass)

            def p_of(t, plan=plan, mass=mass):
                return co_contraction(plan, mass, t)

            try:
                performance = Performance(scene, partial(intended_path, plan), p_of, plan.grasp_time,
                                          plan.release_time, float(plan.ends[-1] + HOLD), self.rate_hz)
            except Unreachable as error:
                failed.append({"reason": "unreachable", "message": str(error)})
                continue
            rollout = performance.perform()
            if rollout.success and performance.grasped:
                return self._record(name, scene, plan, performance, rollout, p_of, attempt, failed)
            failed.append({"reason": "scene", "grasped": performance.grasped, **json_safe(rollout.metrics)})
        raise DemonstrationFailed(f"{self.task}: demonstration {name} failed in all {self.max_attempts} attempts "
                           f"(unreachable for the follower or failing the scene's success test); "
                           f"last failure {failed[-1]}")

    def _record(self, name, scene, plan, performance, rollout, p_of, attempt, failed):
        """The Demonstration (what sensors record at ``rate_hz``, with raw sEMG) and its GroundTruth."""
        every = performance.every
        m = rollout.t[::every].size
        t = np.arange(m) / self.rate_hz
        q, qd = performance.q_ref[::every][:m], performance.qd_ref[::every][:m]
        arm = scene.arms[scene.primary]
        commanded = np.array([arm.fk(qk) for qk in q])
        x, rotation = commanded[:, :3, 3], commanded[:, :3, :3]
        deviation = np.arccos(np.clip((np.einsum("tij,ij->t", rotation, DOWN) - 1.0) / 2.0, -1.0, 1.0))
        force = performance.load[:m]
        human_force = -force
        p = p_of(t)
        target = self.subject.K0_ + p[:, None] * ENDPOINT_SPAN
        activations = self.subject.activations_for(human_force, target)
        n_emg = int(np.floor(t[-1] * self.emg_rate_hz)) + 1
        t_emg = np.arange(n_emg) / self.emg_rate_hz
        fine = np.column_stack([np.interp(t_emg, t, a) for a in activations.T])
        emg = Signal(self.subject.raw_emg(fine), self.emg_rate_hz, channels=[f"emg{c}" for c in range(self.n_channels)])
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, DOWN.reshape(-1))
        meta = {"task": self.task, "robot": self.robot, "arm": scene.primary, "object": scene.carried,
                "rate_hz": self.rate_hz, "emg_rate_hz": self.emg_rate_hz, "attempts": attempt,
                "x": "commanded tool-tip position (the leader's), robot base frame",
                "force": "held object's load on the flange (wrist force sensor), N",
                "orientation_wxyz": quat.tolist(), "orientation_error_max_rad": float(deviation.max()),
                "units": {"x": "m", "xd": "m/s", "force": "N", "emg": "sEMG (raw, a.u.)"}}
        demo = Demonstration(t=t, q=q, qd=qd, x=x, xd=np.gradient(x, t, axis=0), force=force, emg=emg,
                             name=name, meta=meta)
        truth = GroundTruth(t=t, co_contraction=p, endpoint_stiffness=self.subject.stiffness_of(activations),
                            joint_stiffness=performance.k_ref[::every][:m], activations=activations,
                            human_force=human_force, intended_x=intended_path(plan, t),
                            follower_x=rollout.ee_pose[::every, :3, 3][:m], phases=plan.names,
                            phase_ends=plan.ends, speed=plan.speed, grasp_time_s=plan.grasp_time,
                            release_time_s=plan.release_time, object_mass_kg=float(scene.mass),
                            success=bool(rollout.success), metrics=dict(rollout.metrics), attempts=attempt,
                            failed_attempts=list(failed))
        return demo, truth
