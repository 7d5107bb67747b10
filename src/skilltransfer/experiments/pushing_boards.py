"""Chapter 4 pushing (section 4.7.2): a DMP from 10 Kinect demonstrations pushes a board off a table.

**Scene.** :class:`~skilltransfer.sim.scenes.push_off.PushOffScene` with its two 16 × 10 × 3 cm
boards; Baxter's right arm (the book uses the left one in V-REP, without the pillar and ball) sweeps
the left (+y) board off the table's edge with the bare flange. As in the book only S0, S1 and E1
move (:data:`JOINTS`); the other four joints are held at the scene's start posture.

**Demonstrations** (``N_DEMOS`` = 10, seeded). The tutor's hand, as the Kinect maps it onto the
robot, goes from the start (10 cm above the table centre) down to ``CLEARANCE_M`` above the table
(``SEGMENTS_S[0]`` s), sweeps along +y by ``SWEEP_M`` (``SEGMENTS_S[1]`` s) and is held for
``HOLD_S``; minimum jerk along straight lines (:func:`~skilltransfer.sim.profiles.piecewise_minimum_jerk`),
converted to S0, S1, E1 by IK on those joints. A person teaching through a Kinect sees the scene but
not its depth, and stops a push by eye: every demonstration has its own height error of the hand over
the table (σ ``HEIGHT_SPREAD_M``: about 2 cm too high and the flange passes over the 3 cm board, too
low and it drags on the table), its own sweep length (σ ``SWEEP_SPREAD`` relative: a push that ends
before the board's centre passes the edge leaves it on the table), a lateral error (σ
``LATERAL_SPREAD_M``) and its own pace (σ ``DURATION_SPREAD`` per segment). The Kinect adds a
per-trial angle bias (σ ``KINECT_BIAS_DEG``) and jitter (``KINECT_JITTER_DEG``, smoothed by the
skeleton tracker) at 30 Hz. The spreads were chosen as those of an imprecise Kinect teacher; whether a
demonstration pushes the board off is the physics' verdict (contact, sliding, falling). Over seeds
0–9, 4–8 (mean 6.1) of the ten single-demonstration DMPs failed and the fused DMP succeeded every
time: the demonstrations' errors are independent, so their weighted mean is close to the intended
push.

**Scores** (4.20). During teaching the robot imitates the tutor in real time (the book's Fig. 4.7),
so each demonstration has an outcome; three observers score it 1..10 from what they see — how far
the left board went towards the edge (off: top marks) and whether the right one was disturbed — with
a judging noise of σ ``JUDGE_NOISE``; π_i is their mean.

**Learning** (4.12)–(4.21). Every demonstration is resampled to ``N_STEPS`` = 100 samples on one
clock (0..``CLOCK_S`` s); :class:`~skilltransfer.primitives.DMP` (K = 150, D = 25, ``N_BASIS``
basis functions) with the scores gives the fused DMP (``mixing="outputs"``, Ω = Σ κ_i Ω_i); the ten
single-demonstration DMPs are the book's comparison.

**Replays** (all in MuJoCo, joint impedance 10 × K_rmax of chapter 5 with σ √K damping, the DMP
rolled out at 1 kHz, then ``SETTLE_S`` for the board to fall): the fused DMP; each single DMP to its
own goal, and each failed one again with its goal moved to the fused goal (the book: "after
modulating the goal of these DMP to an appropriate position, the robot can also complete the task");
the fused DMP with S0's start moved by ``START_OFFSETS_RAD`` (Fig. 4.10); the fused DMP to the other
board's goal (Figs. 4.11–4.12); the fused DMP with τ = 0.5 (Figs. 4.13–4.14). "Reaching the goal" is
staying within ``REACH_TOLERANCE_RAD`` of it, counted in steps of the 100-step clock. ``quick`` moves
the start by ±0.1 rad, the full run by ±0.1 and ±0.2 rad; nothing else differs.

**Claims** (``agrees``) are decided by the arm and the boards in MuJoCo: the pushes (fused, single,
rescued, to the other board, at τ = 0.5, the board's time off the table), and whether the *arm* —
not its reference — settles within ``REACH_TOLERANCE_RAD`` of the goal from every moved start and by
step 50 at τ = 0.5 (:func:`executed_reach`). What the rolled-out DMP itself does from a moved start,
under a goal change (|r| of the shapes) or at τ = 0.5 (the reach step halves) holds for any fitted DMP
(:data:`STRUCTURAL`): it is measured and reported in ``notes``, not counted as agreement. A start
replay that fails, does not settle, presses on top of a board or moves the right one gets a note
(:func:`start_note`) built from what was measured in that run.

**The book's goal values.** [−0.755, 0.652, 0.664] rad are the book's left-arm S0, S1, E1 at the end
of its push; mirrored to the right arm (S0 → −S0) with the other joints at our start posture they
put the flange about 0.26 m *below* our table top, so they cannot be used as such. They are mapped
by their role instead: the demonstrated goal is where our push ends, and the new goal is the S0,
S1, E1 posture that ends the same push mirrored onto the right board (IK on the three joints),
reached by modulating the fused DMP's goal only. Both the book's and our goal change are reported.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.signal import butter, sosfiltfilt

from ..control import JointImpedance
from ..control.protocol import Reference
from ..data import Demonstration, DemoSet, interpolate_rows
from ..primitives import DMP
from ..robots import position_ik_on_joints
from ..sim import Simulation
from ..sim.profiles import piecewise_minimum_jerk
from ..sim.rollout import Rollout
from ..sim.rollout import run as run_controller
from ..sim.scenes.push_off import SIDES, PushOffScene
from .block_pushing_elm import JOINT_INDEX, K_RMAX

BOOK = {
    "setup": "Baxter in V-REP, Kinect demonstrations in joint space (shoulder joints and elbow: 3 joints), "
             "10 demonstrations, each converted to 100 time steps",
    "multi_demonstration_dmp": "pushes the left board off the table without knocking the pillar and ball down",
    "single_demonstration_dmps": "6 of the 10 cannot push the left board off or push both boards",
    "single_failures": 6,
    "single_dmps": 10,
    "start_modulation": "joint 1's start modulated: the motions are still stable at the goal (Fig. 4.10)",
    "goal_rad": [-0.755, 0.652, 0.664],
    "new_goal_rad": [-0.987, 0.564, 0.635],
    "new_goal": "the trajectories keep their shape, reach the goals accurately, and the arm pushes the other board",
    "tau": "tau 1 -> 0.5: the three joint angles reach their goals at time step 50 (of 100); the task twice as fast",
    "tau_goal_step": 50,
}

JOINTS = ("s0", "s1", "e1")
N_DEMOS, N_STEPS, N_BASIS = 10, 100, 30
K_DMP, D_DMP = 150.0, 25.0
SEGMENTS_S = (1.0, 1.5)
"""Down to the table, sweep along +y (s)."""
CLEARANCE_M, SWEEP_M = 0.01, 0.18
HEIGHT_SPREAD_M, SWEEP_SPREAD, LATERAL_SPREAD_M, DURATION_SPREAD = 0.03, 0.30, 0.01, 0.10
KINECT_HZ, KINECT_BIAS_DEG, KINECT_JITTER_DEG, KINECT_SMOOTHING_HZ = 30.0, 0.5, 0.2, 2.0
_SMOOTHING = butter(2, KINECT_SMOOTHING_HZ, fs=KINECT_HZ, output="sos")
"""The skeleton tracker's smoothing of the angle jitter (the Kinect SDK filters its joints)."""
N_JUDGES, JUDGE_NOISE = 3, 0.7
GAINS = 10.0 * K_RMAX
"""Joint stiffness of the replays, N·m/rad (σ √K damping, σ = 2)."""
SETTLE_S = 1.0
HOLD_S = 0.3
"""The tutor holds the final posture this long before the recording stops, s."""
CLOCK_S = float(np.sum(SEGMENTS_S)) + HOLD_S
"""The common clock every demonstration is put on (100 steps), s."""
START_OFFSETS_RAD = (-0.1, 0.1)
"""S0's start moved by these (rad) in the quick run; the full run adds ±0.2 (from +0.2 the flange starts over
the left board's inner edge and comes down on it)."""
FULL_START_OFFSETS_RAD = (-0.2, -0.1, 0.1, 0.2)
REACH_TOLERANCE_RAD = 0.01
"""A joint has reached its goal when it stays within this of it, rad (0.6°)."""
EDGE_TRAVEL_M = 0.07
"""How far a board must move along y before its centre passes the table's edge, m."""
PRESS_N, ON_BOARD_M = 5.0, 0.02
"""The flange is pressing on top of a board when the contact pushes it up by more than this (N) while it is
more than this above the table (m; the boards are 3 cm thick, a flange on the table is below 1 cm)."""


# ---- demonstrations ---------------------------------------------------------------------------------------
def hand_path(scene: PushOffScene, t: np.ndarray, ends: np.ndarray, low: np.ndarray, end: np.ndarray) -> np.ndarray:
    """The hand's path (T, 3), m: start → ``low`` by ``ends[0]`` s → ``end`` by ``ends[1]`` s (straight, minimum jerk)."""
    return piecewise_minimum_jerk([scene.start_position, low, end], [ends[0], ends[1] - ends[0]], t)


def three_joint_path(scene: PushOffScene, x: np.ndarray) -> np.ndarray:
    """S0, S1, E1 (T, 3), rad, putting the flange on ``x`` (T, 3) with the other joints at the start posture."""
    arm = scene.arms[scene.primary]
    q, out = scene.start_q.copy(), []
    for target in x:
        q = position_ik_on_joints(arm, target, q, JOINT_INDEX)
        out.append(q[JOINT_INDEX])
    return np.array(out)


def push_points(scene: PushOffScene, sweep: float = SWEEP_M, side: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The nominal low point and end of the push (m); ``side`` −1 mirrors it onto the right board."""
    low = np.array([scene.start_position[0], scene.start_position[1], scene.table.z + CLEARANCE_M])
    return low, low + [0.0, side * sweep, 0.0]


def kinect_demonstrations(scene: PushOffScene, rng: np.random.Generator, n: int = N_DEMOS) -> DemoSet:
    """``n`` demonstrations as the Kinect records them: own pace, 30 Hz, S0, S1, E1 in rad."""
    nominal_low, _ = push_points(scene)
    demos = []
    for i in range(n):
        ends = np.cumsum(np.array(SEGMENTS_S) * (1.0 + DURATION_SPREAD * np.clip(rng.standard_normal(2), -2, 2)))
        t = np.arange(0.0, ends[-1] + HOLD_S + 1e-9, 1.0 / KINECT_HZ)
        height = HEIGHT_SPREAD_M * rng.standard_normal()
        low = nominal_low + [LATERAL_SPREAD_M * rng.standard_normal(), 0.0, height]
        sweep = SWEEP_M * max(0.2, 1.0 + SWEEP_SPREAD * rng.standard_normal())
        end = low + [LATERAL_SPREAD_M * rng.standard_normal(), sweep, 0.5 * HEIGHT_SPREAD_M * rng.standard_normal()]
        q = three_joint_path(scene, hand_path(scene, t, ends, low, end))
        pad = int(KINECT_HZ)  # a second of noise either side keeps the filter's edges out of the recording
        jitter = sosfiltfilt(_SMOOTHING, rng.standard_normal((q.shape[0] + 2 * pad, 3)), axis=0)[pad:-pad]
        q = q + np.deg2rad(KINECT_BIAS_DEG) * rng.standard_normal(3) \
            + np.deg2rad(KINECT_JITTER_DEG) * jitter / max(float(np.std(jitter)), 1e-12)
        meta = {"source": "simulated Kinect teaching", "units": {"q": "rad"},
                "intended": {"height_error_m": float(height), "sweep_m": float(sweep)}}
        demos.append(Demonstration(t=t, q=q, name=f"push{i}", columns={"q": list(JOINTS)}, meta=meta))
    return DemoSet(demos)


def on_one_clock(demos: DemoSet, scores: list[float] | None = None) -> DemoSet:
    """Every demonstration resampled to ``N_STEPS`` samples on the clock 0..``CLOCK_S`` s, with its score."""
    clock = np.linspace(0.0, CLOCK_S, N_STEPS)
    out = []
    for i, d in enumerate(demos):
        r = d.resample(n_steps=N_STEPS)
        out.append(Demonstration(t=clock, q=r.q, name=d.name, columns={"q": list(JOINTS)}, meta=d.meta,
                                 score=None if scores is None else scores[i]))
    return DemoSet(out)


# ---- execution in MuJoCo ------------------------------------------------------------------------------------
class JointReference:
    """``t -> Reference`` for the 7 joints from S0, S1, E1 samples (T, 3) on a uniform clock ``times``
    (held after the end); the other joints at the start posture."""

    def __init__(self, scene: PushOffScene, times: np.ndarray, q3: np.ndarray, qd3: np.ndarray | None = None):
        self.q = np.tile(scene.start_q, (times.size, 1))
        self.q[:, JOINT_INDEX] = q3
        self.qd = np.zeros_like(self.q)
        self.qd[:, JOINT_INDEX] = np.gradient(q3, times, axis=0) if qd3 is None else qd3
        self.dt = float(times[1] - times[0])

    @classmethod
    def of(cls, scene: PushOffScene, demo: Demonstration) -> JointReference:
        """A recording (any clock) interpolated at the simulation's 1 kHz."""
        times = np.arange(0.0, float(demo.t[-1]) + 0.0005, 0.001)
        return cls(scene, times, interpolate_rows(times, demo.t - demo.t[0], demo.q))

    def __call__(self, t: float) -> Reference:
        k = int(round(t / self.dt))
        if k >= self.q.shape[0] - 1:
            return Reference(q=self.q[-1], qd=np.zeros(7))
        return Reference(q=self.q[k], qd=self.qd[k])


def execute(scene: PushOffScene, reference: JointReference, duration: float, start_q3=None, goal=None) -> dict[str, Any]:
    """Run a joint reference on the arm; the scene's verdict, when the target board left the table and (with
    ``goal``, S0/S1/E1 rad) when the arm itself reached it."""
    arm = scene.arms[scene.primary]
    sim = Simulation(scene)
    q0 = scene.start_q.copy()
    if start_q3 is not None:
        q0[JOINT_INDEX] = start_q3
    sim.reset(q0)
    controller = JointImpedance(arm, stiffness=GAINS, damping="sqrt", ratio=2.0)
    controller.reset()
    off = {"t": float("nan")}

    def watch(sim_: Simulation, state) -> None:
        if np.isnan(off["t"]) and scene.off(sim_, scene.target):
            off["t"] = float(sim_.t)

    rollout = run_controller(sim, controller, reference, duration, reset=False, callback=watch)
    out = score_run(rollout, reference, off["t"], scene)
    if goal is not None:
        out.update(executed_reach(rollout, np.asarray(goal, dtype=float)))
    return out


def executed_reach(rollout: Rollout, goal: np.ndarray) -> dict[str, Any]:
    """When the arm in MuJoCo (not its reference) reached ``goal`` (S0, S1, E1, rad): the first step of the
    100-step clock (extended over the run) from which all three joints stay within ``REACH_TOLERANCE_RAD`` of
    it (None if they are not there to the end), and their largest distance from it at the end (rad)."""
    t = rollout.t - rollout.t[0]
    dt = CLOCK_S / (N_STEPS - 1)
    steps = np.arange(int(t[-1] / dt + 1e-9) + 1)
    q = rollout.q[np.minimum(np.searchsorted(t, steps * dt - 1e-9), t.size - 1)][:, JOINT_INDEX]
    outside = np.flatnonzero(np.any(np.abs(q - goal) > REACH_TOLERANCE_RAD, axis=1))
    k = 0 if outside.size == 0 else int(outside[-1]) + 1
    return {"executed_reach_step": None if k >= steps.size else k,
            "executed_goal_error_rad": float(np.abs(rollout.q[-1, JOINT_INDEX] - goal).max())}


def score_run(rollout: Rollout, reference: JointReference, off_time: float, scene: PushOffScene) -> dict[str, Any]:
    """The measured numbers of one run: the scene's verdict, board displacements (m), when the target board
    left the table (s, None if it did not), the flange's lowest height above the table (m), how long the
    flange pressed (> ``PRESS_N`` upwards) at more than ``ON_BOARD_M`` above the table, i.e. on top of the
    left (+y of the table's centre) or the right board (s), S0/S1/E1 tracking RMS (rad) and torque saturations."""
    m = rollout.metrics
    planned = np.array([reference(t - rollout.t[0]).q for t in rollout.t[::10]])
    error = rollout.q[::10] - planned
    table_z = scene.table.z
    on_board = (rollout.wrench[:, 2] > PRESS_N) & (rollout.x[:, 2] - table_z > ON_BOARD_M)
    left_side = rollout.x[:, 1] > scene.start_position[1]
    dt = float(rollout.t[1] - rollout.t[0])
    return {
        "success": bool(rollout.success),
        "left_off": bool(m["left_off"]),
        "right_off": bool(m["right_off"]),
        "left_displacement_m": float(m["left_displacement_m"]),
        "right_displacement_m": float(m["right_displacement_m"]),
        "target_off_time_s": None if np.isnan(off_time) else float(off_time),
        "lowest_flange_above_table_m": float(rollout.x[:, 2].min() - table_z),
        "pressed_on_left_board_s": float((on_board & left_side).sum() * dt),
        "pressed_on_right_board_s": float((on_board & ~left_side).sum() * dt),
        "tracking_rms_rad": float(np.sqrt(np.mean(error[:, JOINT_INDEX] ** 2))),
        "saturation_count": int(rollout.saturation_count),
    }


def judge(outcome: dict[str, Any], rng: np.random.Generator) -> float:
    """π_i (4.20): the mean of three observers' 1..10 scores of a demonstration's outcome."""
    progress = min(outcome["left_displacement_m"] / EDGE_TRAVEL_M, 1.0)
    base = 1.0 + 7.0 * progress + (2.0 if outcome["left_off"] else 0.0)
    if outcome["right_displacement_m"] > 0.01:
        base -= 4.0
    marks = np.clip(np.round(base + JUDGE_NOISE * rng.standard_normal(N_JUDGES)), 1, 10)
    return float(marks.mean())


# ---- DMPs ---------------------------------------------------------------------------------------------------
def fit_dmp(demos: DemoSet) -> DMP:
    return DMP(n_basis=N_BASIS, K=K_DMP, D=D_DMP, mixing="outputs").fit(demos, field="q")


def reach_step(dmp: DMP, start=None, goal=None, tau: float = 1.0) -> int | None:
    """First step (of the 100-step clock, extended) from which all three joints stay within
    ``REACH_TOLERANCE_RAD`` of the goal; None if not within 2 × N_STEPS."""
    clock = np.linspace(0.0, CLOCK_S, N_STEPS)
    steps = np.arange(2 * N_STEPS) * (clock[1] - clock[0])
    traj = dmp.rollout(t=steps, start=start, goal=goal, tau=tau)
    inside = np.all(np.abs(traj.x - np.asarray(traj.meta["goal"])) <= REACH_TOLERANCE_RAD, axis=1)
    outside = np.flatnonzero(~inside)
    k = 0 if outside.size == 0 else int(outside[-1]) + 1
    return None if k >= steps.size else k


def replay(scene: PushOffScene, dmp: DMP, start=None, goal=None, tau: float = 1.0, *, sim_start=None) -> dict:
    """Roll ``dmp`` out at the simulation's 1 kHz and run it; returns the scored run."""
    motion = tau * CLOCK_S
    duration = motion + SETTLE_S
    times = np.arange(0.0, duration + 0.0005, 0.001)
    traj = dmp.rollout(t=times, start=start, goal=goal, tau=tau)
    out = execute(scene, JointReference(scene, times, traj.x, traj.xd), duration, sim_start, traj.meta["goal"])
    out["final_goal_error_rad"] = float(np.abs(traj.x[-1] - np.asarray(traj.meta["goal"])).max())
    return out


def goal_of(scene: PushOffScene, side: float, reference: np.ndarray) -> np.ndarray:
    """S0, S1, E1 ending the nominal push on the ``side`` board (+1 left, −1 right), IK from ``reference``."""
    _, end = push_points(scene, side=side)
    q = scene.start_q.copy()
    q[JOINT_INDEX] = reference
    return position_ik_on_joints(scene.arms[scene.primary], end, q, JOINT_INDEX)[JOINT_INDEX]


def shape_kept(dmp: DMP, goal: np.ndarray) -> list[float]:
    """|Pearson r| per joint between the fused rollout and the one to ``goal`` (1: the same shape, scaled)."""
    a, b = dmp.rollout(n_steps=N_STEPS).x, dmp.rollout(n_steps=N_STEPS, goal=goal).x
    return [float(abs(np.corrcoef(a[:, j], b[:, j])[0, 1])) for j in range(a.shape[1])]


def teach(scene: PushOffScene, seed: int) -> tuple[DemoSet, list[dict[str, Any]], DemoSet]:
    """Record the demonstrations while the robot imitates the tutor, score them, put them on one clock.

    Returns the Kinect recordings, how each went on the robot, and the scored 100-step demonstrations.
    """
    rng = np.random.default_rng(seed)
    raw = kinect_demonstrations(scene, rng)
    taught = [execute(scene, JointReference.of(scene, d), float(d.t[-1]) + SETTLE_S) for d in raw]
    scores = [judge(o, rng) for o in taught]
    return raw, taught, on_one_clock(raw, scores)


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    scene = PushOffScene(objects="boards")
    raw, taught, demos = teach(scene, seed)
    fused = fit_dmp(demos)
    goal = fused.kappa_ @ fused.goals_
    start = fused.kappa_ @ fused.starts_
    measured: dict[str, Any] = {"fused": replay(scene, fused) | {"reach_step": reach_step(fused)}}
    singles = [fit_dmp(DemoSet([d])) for d in demos]
    single_runs = [replay(scene, dmp) for dmp in singles]
    failed = [i for i, r in enumerate(single_runs) if not r["success"]]
    # "After modulating the goal of these DMP to an appropriate position": the fused goal
    rescued = [replay(scene, singles[i], goal=goal)["success"] for i in failed]
    measured["single"] = {
        "failures": len(failed),
        "left_not_off": int(sum(not r["left_off"] for r in single_runs)),
        "both_off": int(sum(r["left_off"] and r["right_off"] for r in single_runs)),
        "successes": [bool(r["success"]) for r in single_runs],
        "left_displacement_m": [r["left_displacement_m"] for r in single_runs],
        "lowest_flange_above_table_m": [r["lowest_flange_above_table_m"] for r in single_runs],
        "failed_rescued_by_fused_goal": int(sum(rescued)),
    }
    measured["demonstrations"] = {
        "taught_successes": int(sum(o["success"] for o in taught)),
        "scores": [float(d.score) for d in demos],
        "kappa": fused.kappa_.tolist(),
        "height_error_m": [d.meta["intended"]["height_error_m"] for d in raw],
        "sweep_m": [d.meta["intended"]["sweep_m"] for d in raw],
        "durations_s": [float(d.t[-1]) for d in raw],
    }
    # start modulation (Fig. 4.10): S0's start moved; the DMP's convergence, and the replay from there
    offsets = START_OFFSETS_RAD if quick else FULL_START_OFFSETS_RAD
    arm = scene.arms[scene.primary]
    inner_edge = {"left": float(scene.positions["left"][1] - scene.object_half_size[1]),
                  "right": float(scene.positions["right"][1] + scene.object_half_size[1])}
    for offset in offsets:
        s = start + [offset, 0.0, 0.0]
        traj = fused.rollout(t=np.linspace(0.0, 2.0 * CLOCK_S, 2 * N_STEPS), start=s)
        away = np.sign(goal[0] - s[0]) * (traj.x[:, 0] - goal[0])
        q0 = scene.start_q.copy()
        q0[JOINT_INDEX] = s
        entry = {"final_goal_error_rad": float(np.abs(traj.x[-1] - goal).max()),
                 "s0_overshoot_rad": float(max(0.0, away.max())), "reach_step": reach_step(fused, start=s),
                 "start_flange_past_left_board_edge_m": float(arm.fk(q0)[1, 3] - inner_edge["left"]),
                 "start_flange_past_right_board_edge_m": float(inner_edge["right"] - arm.fk(q0)[1, 3])}
        entry.update({f"replay_{k}": v for k, v in replay(scene, fused, start=s, sim_start=s).items()})
        measured[f"start_s0_{offset:+.1f}"] = entry
    # the goal on the other board (Figs. 4.11–4.12)
    new_goal = goal_of(scene, -1.0, goal)
    entry = replay(PushOffScene(objects="boards", target="right"), fused, goal=new_goal)
    entry.update({"goal_rad": goal.tolist(), "new_goal_rad": new_goal.tolist(),
                  "goal_change_rad": (new_goal - goal).tolist(),
                  "book_goal_change_rad": (np.array(BOOK["new_goal_rad"]) - BOOK["goal_rad"]).tolist(),
                  "reach_step": reach_step(fused, goal=new_goal), "shape_correlation": shape_kept(fused, new_goal)})
    measured["new_goal"] = entry
    # temporal scaling (Figs. 4.13–4.14)
    measured["tau_0.5"] = replay(scene, fused, tau=0.5) | {"reach_step": reach_step(fused, tau=0.5)}
    m = measured
    agrees = _claims(m, offsets)
    return {"measured": measured, "agrees": agrees, "notes": _notes(m, agrees, offsets)}


STRUCTURAL = ("start_modulation_stable", "new_goal_reached_shape_kept", "tau_half_halves_the_steps")
"""Properties of the rolled-out DMP that hold for any fitted DMP (a linear, critically damped system with a
forcing term that vanishes with the phase): convergence from any start, the Ijspeert goal change scaling the
shape (|r| = 1), time scaling by τ. They are measured and reported (``notes``), not counted in ``agrees``."""


def structural(m: dict[str, Any], offsets) -> dict[str, bool]:
    """The DMP invariants of :data:`STRUCTURAL`, checked on the rollouts (the experiment's tests assert them)."""
    r1, r2 = m["fused"]["reach_step"], m["tau_0.5"]["reach_step"]
    return {
        "start_modulation_stable": all(m[f"start_s0_{o:+.1f}"]["final_goal_error_rad"] < REACH_TOLERANCE_RAD
                                       and m[f"start_s0_{o:+.1f}"]["reach_step"] is not None for o in offsets),
        "new_goal_reached_shape_kept": m["new_goal"]["reach_step"] is not None
        and min(m["new_goal"]["shape_correlation"]) > 0.95,
        "tau_half_halves_the_steps": r1 is not None and r2 is not None and abs(r2 / r1 - 0.5) <= 0.05,
    }


def _claims(m: dict[str, Any], offsets) -> dict[str, bool]:
    """The book's claims, each decided by the arm and boards in MuJoCo."""
    fused, fast, single = m["fused"], m["tau_0.5"], m["single"]
    t1, t2 = fused["target_off_time_s"], fast["target_off_time_s"]
    r2 = fast["executed_reach_step"]
    return {
        "fused_dmp_pushes_left_board_off": fused["success"],
        "most_single_dmps_fail": single["failures"] > N_DEMOS // 2,
        "single_dmp_failures_6_of_10": abs(single["failures"] - BOOK["single_failures"]) <= 1,
        "failed_single_dmps_succeed_with_a_modulated_goal": single["failed_rescued_by_fused_goal"] == single["failures"],
        "start_modulated_arm_settles_at_goal": all(m[f"start_s0_{o:+.1f}"]["replay_executed_reach_step"] is not None
                                                   for o in offsets),
        "new_goal_pushes_other_board": m["new_goal"]["success"],
        "tau_half_arm_reaches_goal_by_step_50": r2 is not None and r2 <= BOOK["tau_goal_step"],
        "tau_half_task_twice_as_fast": fast["success"] and t1 is not None and t2 is not None and abs(t2 / t1 - 0.5) <= 0.1,
    }


def pressed(run: dict[str, Any]) -> str:
    """"The flange came down on …" if a run (:func:`score_run`) pressed on top of a board for more than 0.1 s, else ""."""
    sides = [f"the {side} board for {run[f'pressed_on_{side}_board_s']:.1f} s" for side in SIDES
             if run[f"pressed_on_{side}_board_s"] > 0.1]
    return f"the flange came down on {' and '.join(sides)}, pressing on top of it" if sides else ""


def why_it_failed(run: dict[str, Any]) -> str:
    """What the measurements of a failed push (:func:`score_run`) show went wrong, in words."""
    reasons = [pressed(run)] if pressed(run) else []
    if not reasons and run["lowest_flange_above_table_m"] > ON_BOARD_M:
        reasons.append(f"the flange passed over the board (at least {100 * run['lowest_flange_above_table_m']:.1f} cm "
                       "above the table)")
    if not run["left_off"] and run["left_displacement_m"] < EDGE_TRAVEL_M:
        reasons.append(f"the left board moved {100 * run['left_displacement_m']:.1f} cm (its centre passes the edge "
                       f"after {100 * EDGE_TRAVEL_M:.0f} cm)")
    elif not run["left_off"]:
        reasons.append(f"the left board moved {100 * run['left_displacement_m']:.1f} cm but stayed on the table")
    if run["right_off"]:
        reasons.append("the right board went off too")
    return "; ".join(reasons) or (f"the scene's verdict: left off {run['left_off']}, right off {run['right_off']}")


def start_note(entry: dict[str, Any]) -> str | None:
    """What happened in a start-modulation replay (a ``start_s0_…`` entry) that failed, did not settle at the
    goal, pressed on a board or moved the right one by more than 1 cm, from its measurements; None if it
    pushed the board off cleanly and settled."""
    run = {k[len("replay_"):]: v for k, v in entry.items() if k.startswith("replay_")}
    clean = run["success"] and run["executed_reach_step"] is not None and not pressed(run) \
        and run["right_displacement_m"] <= 0.01
    if clean:
        return None
    side = max(SIDES, key=lambda k: entry[f"start_flange_past_{k}_board_edge_m"])
    edge = entry[f"start_flange_past_{side}_board_edge_m"]
    where = (f"the flange's centre starts {100 * edge:.1f} cm past the {side} board's inner edge, over the board"
             if edge > 0 else f"the flange's centre starts {100 * -edge:.1f} cm short of the {side} board's inner edge")
    if run["success"]:
        extra = [pressed(run)] if pressed(run) else []
        if run["right_displacement_m"] > 0.01:
            extra.append(f"the right board moved {100 * run['right_displacement_m']:.1f} cm")
        outcome = "the push succeeds" + (" (" + "; ".join(extra) + ")" if extra else "")
    else:
        outcome = "the push fails: " + why_it_failed(run)
    settle = (f"the arm settles at the goal from step {run['executed_reach_step']}" if run["executed_reach_step"] is not None
              else f"the arm ends {run['executed_goal_error_rad']:.3f} rad from the goal")
    return (f"the DMP's rollout converges to the goal from this start (error {entry['final_goal_error_rad']:.4f} rad); "
            f"in MuJoCo {where}; {outcome}; {settle} (the book shows the joint curves only)")


def _notes(m: dict[str, Any], agrees: dict[str, bool], offsets) -> dict[str, str]:
    single, fused, fast = m["single"], m["fused"], m["tau_0.5"]
    notes = {
        "goal_values": "the book's left-arm goal [-0.755, 0.652, 0.664] rad, mirrored to the right arm, puts the "
                       "flange about 0.26 m below this table; the goals are this scene's: "
                       f"{np.round(m['new_goal']['goal_rad'], 3).tolist()} (left board) -> "
                       f"{np.round(m['new_goal']['new_goal_rad'], 3).tolist()} (right board), a change of "
                       f"{np.round(m['new_goal']['goal_change_rad'], 3).tolist()} rad against the book's "
                       f"{np.round(m['new_goal']['book_goal_change_rad'], 3).tolist()} (mostly S0 in both)",
        "reach_steps": f"the arm in MuJoCo stays within {REACH_TOLERANCE_RAD} rad of the goal from step "
                       f"{fused['executed_reach_step']} with tau = 1 and {fast['executed_reach_step']} with tau = 0.5 "
                       f"(the DMP's rollout: {fused['reach_step']} and {fast['reach_step']}); the recordings end with "
                       f"the tutor's {HOLD_S} s hold, so the goal is reached before step 100",
    }
    holds = structural(m, offsets)
    starts = "; ".join(f"S0 start {o:+.1f} rad: goal error {m[f'start_s0_{o:+.1f}']['final_goal_error_rad']:.4f} rad, "
                       f"reached at step {m[f'start_s0_{o:+.1f}']['reach_step']}" for o in offsets)
    facts = {
        "start_modulation_stable": f"the rollout converges from every moved start ({starts})",
        "new_goal_reached_shape_kept": f"the rollout to the new goal reaches it at step {m['new_goal']['reach_step']}, "
                                       f"|r| of the shapes {np.round(m['new_goal']['shape_correlation'], 3).tolist()}",
        "tau_half_halves_the_steps": f"the rollout reaches its goal at step {fast['reach_step']} with tau 0.5, "
                                     f"{fused['reach_step']} with 1",
    }
    for name in STRUCTURAL:
        notes[name] = (f"structural: a DMP invariant, not counted as agreement ({'holds' if holds[name] else 'DOES NOT HOLD'}): "
                       + facts[name])
    if not agrees["single_dmp_failures_6_of_10"]:
        notes["single_dmp_failures_6_of_10"] = (
            f"{single['failures']} of the 10 single-demonstration DMPs fail for this seed (the book: 6); the count is a "
            "draw of the demonstrator's variability (4-8, mean 6.1, over seeds 0-9: see the module docstring), "
            "not a fixed outcome")
    if not agrees["failed_single_dmps_succeed_with_a_modulated_goal"]:
        notes["failed_single_dmps_succeed_with_a_modulated_goal"] = (
            f"{single['failed_rescued_by_fused_goal']} of {single['failures']} failed single DMPs succeed once their goal "
            "is moved to the fused one: the Ijspeert DMP scales a demonstration's path about its start, so a path that "
            "ran too high all along is lowered only in proportion to the goal's change")
    for offset in offsets:
        note = start_note(m[f"start_s0_{offset:+.1f}"])
        if note is not None:
            notes[f"start_s0_{offset:+.1f}"] = note
    if fast["saturation_count"]:
        notes["tau_0.5_saturation"] = (f"at twice the speed {fast['saturation_count']} torque samples hit Baxter's limits "
                                       f"(tracking RMS {fast['tracking_rms_rad']:.4f} rad); the push "
                                       + ("still succeeds" if fast["success"] else "fails: " + why_it_failed(fast)))
    runs = {"fused_dmp_pushes_left_board_off": fused, "new_goal_pushes_other_board": m["new_goal"],
            "tau_half_task_twice_as_fast": fast}
    for claim, run_ in runs.items():
        if not agrees[claim]:
            notes[claim] = ("differs from the book: " + (why_it_failed(run_) + "; " if not run_["success"] else "")
                            + ", ".join(f"{k} = {v}" for k, v in run_.items() if not isinstance(v, list)))
    details = {
        "most_single_dmps_fail": f"{single['failures']} of {N_DEMOS} single-demonstration DMPs fail",
        "start_modulated_arm_settles_at_goal": "from S0's start moved by "
        + ", ".join(f"{o:+.1f}" for o in offsets if m[f"start_s0_{o:+.1f}"]["replay_executed_reach_step"] is None)
        + " rad the arm in MuJoCo does not settle at the goal (see its start_s0 note); the rollout itself converges "
          "from every start (structural)",
        "tau_half_arm_reaches_goal_by_step_50": f"the arm reaches the goal at step {fast['executed_reach_step']} with "
                                                f"tau 0.5, {fused['executed_reach_step']} with 1",
    }
    for claim, holds_ in agrees.items():
        if not holds_ and claim not in notes:
            notes[claim] = "differs from the book: " + details[claim]
    return notes
