"""Performing a carry on the follower: joint path, variable joint impedance, gripper, load.

The robot side of :class:`~skilltransfer.sim.demonstrator.Demonstrator` (the person's intended path
and co-contraction) and of the pipeline's reproduction (:mod:`skilltransfer.pipeline`: a generalised
path and stiffness indicator): the tool-tip path becomes a joint reference, the follower tracks it with
:class:`~skilltransfer.control.JointImpedance` whose stiffness follows the person's co-contraction,
``K(t) = K_MIN + (K_MAX − K_MIN) p(t)`` per joint (:func:`~skilltransfer.control.indicator_to_stiffness`,
chapters 4–5), the gripper closes and opens at the given moments, and the held object's load on the
flange is logged at the recording rate.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ..control import JointImpedance, indicator_to_stiffness
from ..control.protocol import Reference
from ..robots.ik import track
from .rollout import Rollout, run
from .scenes._placing import GraspLoad
from .simulation import Simulation

__all__ = ["DOWN", "HOLD", "K_MAX", "K_MIN", "PHYSICS_DT", "Performance", "Unreachable"]

K_MAX = np.array([400.0, 400.0, 300.0, 300.0, 200.0, 200.0, 50.0])
"""The follower's joint stiffness at full co-contraction: the book's rigid Baxter gains, N·m/rad."""
K_MIN = 0.25 * K_MAX
"""… and when fully relaxed (the soft gain of the lift-place scene test), N·m/rad."""
HOLD = 0.5
"""Seconds recorded after the retreat (the scene judges the placement then)."""
DOWN = np.diag([1.0, -1.0, -1.0])
"""The tool's orientation throughout: pointing straight down (as the scene tests grasp from above)."""
IK_TOLERANCE = 0.002
"""Largest miss (m) of the joint path's tool tip from the intended path before the path counts as unreachable."""
PHYSICS_DT = 0.001
"""Physics and control step, s (the book's 1 kHz)."""


class Unreachable(RuntimeError):
    """A drawn demonstration the follower cannot perform: its start or its path is out of reach pointing down.

    Raised by :class:`Performance` before anything is simulated; the draw, not the demonstrator, is
    at fault, so :class:`~skilltransfer.sim.demonstrator.Demonstrator` replaces it with a new one.
    """


class Performance:
    """One carry run on the follower: the 1 kHz reference, the gripper events and the load log.

    The tool-tip path is turned into joints at ``rate_hz`` (damped least squares warm-started at
    the previous sample, :func:`~skilltransfer.robots.ik.track`; the start by a full IK from the
    scene's initial posture, where the run then starts), and a clamped cubic spline gives q*, q̇*
    at every 1 ms step; the joint stiffness follows p(t) at the same steps.

    Parameters
    ----------
    scene : CarryScene
        A fresh lift-place or water-lifting scene.
    path_of : callable ``t (T,) s -> (T, 3) m``
        The tool-tip path (robot base frame), held pointing down; held at its end after it.
    p_of : callable ``t (T,) s -> p (T,)``
        The stiffness indicator (the person's co-contraction, or a skill's), 0–1; values outside are
        clipped by :func:`~skilltransfer.control.indicator_to_stiffness`, which counts them
        (:attr:`stiffness_clipped`).
    grasp_time, release_time : float
        When the gripper closes on the scene's graspable body and opens again, s (0 ≤ grasp < release).
    duration : float
        Length of the run, s.
    rate_hz : float
        The recording rate (a divisor of 1 / ``PHYSICS_DT``).

    Attributes
    ----------
    steps : int
        Physics steps of the run (S = ``duration`` at ``PHYSICS_DT``).
    every : int
        Physics steps per recorded sample (1 / (``rate_hz`` · ``PHYSICS_DT``)).
    q0 : (n,) rad
        The follower's start posture (the IK solution of the path's first point).
    q_ref, qd_ref : (S, n) rad, rad/s
        The joint reference and its velocity at every physics step.
    k_ref : (S, n) N·m/rad
        The joint stiffness at every physics step, ``K_MIN + (K_MAX − K_MIN) p(t)``.
    stiffness_clipped : float
        Fraction of the physics steps at which p(t) was outside [0, 1] and clipped.
    grasp_step, release_step : int
        The physics steps at which the gripper closes and opens.
    body : str
        The scene's graspable body.
    load : (T, 3) N
        The held object's load on the flange (the grasp weld's constraint force, world axes) at
        every recorded sample, T = ⌈S / ``every``⌉; zero while nothing is held. Filled by
        :meth:`perform`.
    grasped : bool
        Whether the gripper caught the body when it closed (set by :meth:`perform`).

    Raises
    ------
    Unreachable
        When the start cannot be held or the path cannot be followed pointing down (IK misses it by
        more than ``IK_TOLERANCE``).
    """

    def __init__(self, scene, path_of, p_of, grasp_time: float, release_time: float, duration: float, rate_hz: float):
        if not 0.0 <= grasp_time < release_time:
            raise ValueError(f"grasp_time, release_time: expected 0 <= grasp < release, got {grasp_time!r}, {release_time!r}")
        self.scene = scene
        arm = scene.arms[scene.primary]
        self.steps = int(round(duration / PHYSICS_DT))
        self.every = int(round(1.0 / (rate_hz * PHYSICS_DT)))
        coarse = np.arange(0, self.steps + self.every, self.every) * PHYSICS_DT
        self.pose = np.eye(4)
        self.pose[:3, :3] = DOWN
        path = np.asarray(path_of(coarse), dtype=float)
        q = np.empty((coarse.size, arm.n_joints))
        self.pose[:3, 3] = path[0]
        solved = arm.ik(self.pose, np.asarray(scene.initial_q[scene.primary], dtype=float), restarts=4)
        if not solved.success:
            raise Unreachable(f"the follower cannot hold its start {path[0]} pointing down: {solved}")
        q[0] = solved.q
        for k in range(1, coarse.size):
            self.pose[:3, 3] = path[k]
            q[k] = track(arm, self.pose, q[k - 1], iterations=4)
        residual = max(np.linalg.norm(arm.fk(qk)[:3, 3] - xk) for qk, xk in zip(q[::10], path[::10]))
        if residual > IK_TOLERANCE:
            raise Unreachable(f"the follower cannot follow the intended path pointing down: the IK misses it "
                               f"by {residual:.4f} m (> {IK_TOLERANCE} m)")
        self.q0 = q[0]
        fine = np.arange(self.steps) * PHYSICS_DT
        spline = CubicSpline(coarse, q, bc_type="clamped")
        self.q_ref, self.qd_ref = spline(fine), spline(fine, 1)
        mapped = indicator_to_stiffness(p_of(fine), K_MIN, K_MAX)
        self.k_ref = mapped.stiffness
        self.stiffness_clipped = float(np.mean(mapped.saturated))
        self.grasp_step = int(round(grasp_time / PHYSICS_DT))
        self.release_step = int(round(release_time / PHYSICS_DT))
        self.body = next(iter(scene.graspable))
        self.load = np.zeros((len(range(0, self.steps, self.every)), 3))
        self.grasped = False

    def reference(self, t: float) -> Reference:
        """The controller's reference at time ``t`` s: q*, q̇* and the joint stiffness of the nearest physics step.

        Times past the run hold its last step.
        """
        k = min(int(round(t / PHYSICS_DT)), self.steps - 1)
        return Reference(q=self.q_ref[k], qd=self.qd_ref[k], stiffness=self.k_ref[k])

    def callback(self, sim: Simulation, state) -> None:
        """Called by :func:`~skilltransfer.sim.rollout.run` before every physics step, with the state it starts from.

        Closes the gripper on :attr:`body` at :attr:`grasp_step` (recording in :attr:`grasped`
        whether it caught it), opens it at :attr:`release_step`, and on every ``every``-th step logs
        the grasp weld's load into :attr:`load`.
        """
        k = int(round(state.t / PHYSICS_DT))
        if k == self.grasp_step:
            self.grasped = sim.grasp(self.body)
        elif k == self.release_step:
            sim.release(self.body)
        if k % self.every == 0 and k // self.every < self.load.shape[0]:
            self.load[k // self.every] = self.weld.vector(sim.data)

    def perform(self) -> Rollout:
        """Run the attempt in a fresh simulation of the scene; the :class:`Rollout` at 1 kHz."""
        arm = self.scene.arms[self.scene.primary]
        controller = JointImpedance(arm, stiffness=K_MIN, damping="sqrt", ratio=2.0)
        sim = Simulation(self.scene, timestep=PHYSICS_DT)
        self.weld = GraspLoad(sim.model, self.scene.primary, self.body)
        sim.reset(self.q0)
        controller.reset()
        rollout = run(sim, controller, self.reference, self.steps * PHYSICS_DT, reset=False, callback=self.callback)
        return rollout
