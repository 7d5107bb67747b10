"""Chapter 4 cutting (section 4.7.3): an impedance DMP of the knife's path and the sEMG stiffness.

**Scene.** :class:`~skilltransfer.sim.scenes.cutting.CuttingScene`: Baxter's follower (right arm)
holds the knife over a 6 × 12 × 3 cm object on a cutting board; the object separates only while the
blade presses harder than its hardness, so a stiffer arm cuts a harder object. Joint impedance
(:class:`~skilltransfer.control.JointImpedance`, D = 0.2 K (3.16), gravity compensation) with the
joint stiffness from the co-contraction indicator p by chapter 3's mapping
(:func:`~skilltransfer.control.indicator_to_stiffness`) between the book's soft and rigid Baxter gains
(``SOFT``, ``RIGID``, N·m/rad, as in :mod:`.plugging`).

**Demonstrations** (``N_DEMOS`` = 10, seeded; teleoperation at ``RATE`` Hz). The tutor's hand
(the leader, mapped onto the follower's knife) goes from the home posture, 5 cm above the object,
to 5 mm above the cut point ``CUT_Y_M`` (m from the object's centre along y) in ``PHASES`` approach,
presses down to ``DEPTH_M`` below the board's top (cut) and holds (minimum jerk,
:func:`~skilltransfer.sim.profiles.piecewise_minimum_jerk`, knife vertical). The tutor is relaxed while
approaching (p = ``P_RELAXED``) and co-contracts while pressing, to a terminal p_T about
``P_TERMINAL`` (the book's reference terminal value 0.65). Each demonstration has its own phase
durations (±10 %), cut point (σ 2 mm), depth (σ ``DEPTH_SPREAD_M``) and p_T (σ
``P_TERMINAL_SPREAD``); the recorded p carries the fluctuation of an sEMG envelope estimate
(:func:`~skilltransfer.sim.human.envelope_fluctuation`, from simulated raw sEMG of
:class:`~skilltransfer.emg.SimulatedSubject`). Each demonstration is performed on the follower in
the scene (it tracks the leader with the sEMG stiffness) and three observers score it 1..10 (4.20):
how far the cut went and whether the contact was steady (no torque saturation), with a judging
noise. What is learned is what the leader recorded: the knife path the tutor commanded (the
follower, held up by the object, lags it) and p.

**Learning** (4.22)–(4.25). Every demonstration is put on the mean duration (linear time
normalisation, ``N_SAMPLES`` samples) and :class:`~skilltransfer.primitives.ImpedanceDMP` (K = 150,
D = 25, 100 basis functions for the path, 50 for p, the scores' κ mixing the outputs, p fitted in
linear space as the book does) learns the knife path x (3,) m and p.

**Reproductions.** The DMP rolled out over its clock (every ``IK_STEP_S``, interpolated at 1 kHz);
x* → q* by damped least squares (knife vertical); q̇* = J⁺ ẋ*; K(t) from p(t); then the last sample
held for ``SETTLE_S`` (past its clock a DMP fitted to a p that ends with sEMG noise in it drifts).
The sEMG envelope's window is ``ENVELOPE_WINDOW`` samples at 2 kHz, 0.2 s: the book's W = 40 at the
MYO's 200 Hz. ``quick`` runs one set of the six spatial cuts, the full run two (the book performed
them twice; the second set on the object moved by a few mm); both run the five stiffness trials.

- Spatial generalisation (Fig. 4.16): goals along y at ``SPATIAL_OFFSETS_M`` from the demonstrated cut
  (No. 1 is the demonstrated one), on the demonstrated object: all should separate where aimed.
- Stiffness generalisation (Fig. 4.17): p's goal = the reference (learned, ≈ 0.65), 0.8, 0.9, on a
  harder object, ``N_TRIALS`` trials per condition; trial j of every condition meets the same draw of
  object: hardness ``HARD_HARDNESS_N`` × (1 ± ``HARDNESS_SPREAD``), cut resistance 200 N·s/m ×
  (1 ± 20 %) (a thicker skin), height 3 cm ± 2 mm and placement ± 5 mm along x and y. The object in
  the scene is fixed to the board, so its mass plays no part.

**Random streams.** Every purpose draws from its own stream, ``np.random.default_rng([seed, k])``
(:data:`STREAMS`): the tutor's variability, the harder objects, the moved object of the second spatial
set, the observers' marks; the sEMG noise of demonstration i from ``[seed, 4, i]``.

**Where ``HARD_HARDNESS_N`` = 28.7 N comes from.** The cut separates when the blade, near the board,
still presses harder than the hardness: F ≈ k_z(p_T) · (depth + 1 mm), k_z the arm's vertical
stiffness at that posture, and the last millimetres go slowly as F falls towards the hardness (much
of the cut happens while the path still descends, so the damping adds to the spring). The book says
only that the object is harder and has a thicker skin. The hardness is set on skills that are not
evaluated: :func:`calibrate_hardness` learns the skill of each of :data:`CALIBRATION_SEEDS` (100–106)
and finds by bisection (:func:`cuttable_hardness`, the nominal 3 cm object, 1 s of hold) the hardest
object it separates with each terminal p. The medians are 23.0 N (reference, p_T ≈ 0.65; range
20.1–25.3), 27.1 N (0.8; 25.1–30.6) and 30.2 N (0.9; 28.5–35.3); the harder object is halfway
between 0.8's and 0.9's, 28.65 → 28.7 N: what a median skill cuts with 0.9 but not with 0.8. The
demonstrated 10 N object is cut with a wide margin. The outcome of every trial is the simulation's.
The skill varies with the seed (the mean depth of ten demonstrations by about ±1 mm, 7 % of the
force), so an evaluated seed's counts are a draw: over seeds 0–9 the reference cut 1 of 50 trials
(0/5 for every seed but seed 8), 0.8 cut 0–5 of 5 (mean 1.5) and 0.9 0–5 (mean 3.6). Seed 2 gives
the book's 0/5, 1/5, 5/5; seed 0 gives 0/5, 1/5, 4/5 (its 0.9 misses the hardest draw, 29.1 N);
seed 8's skill (the deepest) gives 1/5, 5/5, 5/5 and seed 7's (the shallowest: one of its ten
demonstrations does not cut the 10 N object) cuts none.

**Claims.** The per-condition stiffness claims are the book's direction: the reference fails every
trial, 0.8 mostly fails, 0.9 mostly succeeds (the book: 5/5), success rises with p_T; the book's
exact 0/5, 1/5, 5/5 is ``success_counts_0_1_5_of_5``. That the learned reference p_T is about 0.65 is
the generator's constant (:data:`P_TERMINAL`), reported in ``notes`` and not counted.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..control import JointImpedance, indicator_to_stiffness
from ..control.protocol import Reference
from ..data import Demonstration, DemoSet, interpolate_rows
from ..primitives import ImpedanceDMP
from ..robots.ik import damped_pinv, track
from ..sim import Simulation
from ..sim.human import envelope_fluctuation
from ..sim.profiles import minimum_jerk, piecewise_minimum_jerk
from ..sim.rollout import run as run_controller
from ..sim.scenes.cutting import CuttingScene
from .plugging import RIGID, SOFT

BOOK = {
    "setup": "Baxter leader/follower, knife on the follower; MYO sEMG; 10 demonstrations by teleoperation, "
             "each scored 1..10 by three people (4.20)",
    "dmp": {"K": 150, "D": 25, "basis_trajectory": 100, "basis_stiffness": 50},
    "spatial": "cuts at 6 positions along y in sEMG-based variable impedance mode, all performed (twice)",
    "spatial_positions": 6,
    "stiffness_terminal_reference": 0.65,
    "stiffness_terminal_generalised": [0.8, 0.9],
    "stiffness_success": {"0.65": "0/5", "0.8": "1/5", "0.9": "5/5"},
    "stiffness_successes": {"0.65": 0, "0.8": 1, "0.9": 5},
    "stiffness_object": "a different object with a thicker skin and a larger hardness",
}

N_DEMOS, RATE, N_SAMPLES = 10, 100.0, 300
PHASES = (("approach", 1.0), ("cut", 1.5), ("hold", 0.5))
"""Phases of the nominal demonstration and their durations, s (each ±10 % per demonstration)."""
CUT_Y_M = -0.04
"""Where the tutor cuts, m along y from the object's centre (cut No. 1)."""
ABOVE_M, DEPTH_M = 0.005, 0.015
"""The approach ends 5 mm above the object's top; the tutor presses down to 15 mm below the board's top."""
DEPTH_SPREAD_M, POINT_SPREAD_M = 0.003, 0.002
P_RELAXED, P_TERMINAL, P_TERMINAL_SPREAD = 0.2, 0.65, 0.04
ENVELOPE_WINDOW = 400
"""Moving-average window of the sEMG envelope, samples at 2 kHz: 0.2 s, the book's W = 40 at the MYO's 200 Hz."""
N_JUDGES, JUDGE_NOISE = 3, 0.7
K_DMP, D_DMP, BASIS_MOTION, BASIS_STIFFNESS = 150.0, 25.0, 100, 50
SETTLE_S = 1.0
SPATIAL_OFFSETS_M = (0.0, 0.016, 0.032, 0.048, 0.064, 0.080)
"""Goals along y from the demonstrated cut, m: six cuts from −4 cm to +4 cm about the object's centre."""
CUT_TOLERANCE_M = 0.005
"""A cut is where it was aimed when its first contact is within this, m."""
STIFFNESS_GOALS = (None, 0.8, 0.9)
"""p's goal: None keeps the learned reference (≈ 0.65)."""
N_TRIALS, QUICK_TRIALS = 5, 5
DEMO_HARDNESS_N = 10.0
CALIBRATION_SEEDS = tuple(range(100, 107))
"""The seeds whose skills set the harder object's hardness (:func:`calibrate_hardness`); none is evaluated."""
CALIBRATION_MEDIANS_N = {"p_reference": 23.0, "p_0.8": 27.1, "p_0.9": 30.2}
""":func:`calibrate_hardness` over :data:`CALIBRATION_SEEDS`: the median hardness (N) each profile separates."""
HARD_HARDNESS_N = 28.7
"""The harder object's nominal hardness, N: halfway between the medians of 0.8 and 0.9 (28.65, rounded)."""
HARDNESS_SPREAD = 0.06
STREAMS = {"demonstrations": 0, "objects": 1, "spatial": 2, "judges": 3, "semg": 4}
"""Every random draw comes from its own stream ``np.random.default_rng([seed, STREAMS[purpose]])`` (the sEMG
noise of demonstration i from ``[seed, STREAMS["semg"], i]``): the tutor's variability, the harder objects, the
moved object of the second spatial set, the observers' marks and the sEMG noise."""
IK_STEP_S = 0.005
"""q* is solved every 5 ms along the rolled-out path and interpolated at 1 kHz."""


def _phase_ends(rng: np.random.Generator) -> np.ndarray:
    return np.cumsum([d * (1.0 + 0.1 * float(np.clip(rng.standard_normal(), -2, 2))) for _, d in PHASES])


def knife_path(scene: CuttingScene, t: np.ndarray, ends: np.ndarray, cut_point: np.ndarray, depth: float) -> np.ndarray:
    """The commanded knife edge (T, 3), m: home → 5 mm above ``cut_point`` (top of the object) → ``depth``
    below the board top → held."""
    arm = scene.arms[scene.primary]
    home = arm.fk(arm.home)[:3, 3]
    above = cut_point + [0.0, 0.0, ABOVE_M]
    bottom = cut_point - [0.0, 0.0, scene.size[2] + depth]
    return piecewise_minimum_jerk([home, above, bottom], [ends[0], ends[1] - ends[0]], t)


def indicator_profile(t: np.ndarray, ends: np.ndarray, terminal: float) -> np.ndarray:
    """The tutor's co-contraction p(t) (T,): relaxed while approaching, rising to ``terminal`` in the
    first half of the cut, then held."""
    s = (t - ends[0]) / (0.5 * (ends[1] - ends[0]))
    return P_RELAXED + (terminal - P_RELAXED) * minimum_jerk(s)


def joint_stiffness(p: np.ndarray) -> np.ndarray:
    """Joint stiffness (T, 7), N·m/rad, of p (T,): chapter 3's indicator mapping between SOFT and RIGID."""
    return indicator_to_stiffness(np.clip(p, 0.0, 1.0), SOFT, RIGID).stiffness


class JointPlan:
    """A knife path x*(t) (T, 3) and stiffness K(t) (T, 7) as a joint reference at any t (held at the end)."""

    def __init__(self, scene: CuttingScene, times: np.ndarray, x: np.ndarray, xd: np.ndarray, K: np.ndarray,
                 terminal_p: float | None = None):
        self.terminal_p = terminal_p
        arm = scene.arms[scene.primary]
        every = max(1, int(round(IK_STEP_S / float(times[1] - times[0]))))
        pick = np.r_[np.arange(0, times.size, every), times.size - 1] if (times.size - 1) % every else \
            np.arange(0, times.size, every)
        pose = np.eye(4)
        pose[:3, :3] = scene.work_orientation
        pose[:3, 3] = x[0]
        q = arm.ik(pose, arm.home, restarts=0).q
        qs, qds = [], []
        for k in pick:
            pose[:3, 3] = x[k]
            q = track(arm, pose, q, iterations=3)
            _, J = arm.fk_jacobian(q)
            qs.append(q)
            qds.append(damped_pinv(J[:3], 1e-3) @ xd[k])
        self.q = interpolate_rows(times, times[pick], np.array(qs))
        self.qd = interpolate_rows(times, times[pick], np.array(qds))
        self.K = K
        self.dt = float(times[1] - times[0])
        self.n = times.size

    def __call__(self, t: float) -> Reference:
        k = min(int(round(t / self.dt)), self.n - 1)
        qd = self.qd[k] if k < self.n - 1 else np.zeros(self.q.shape[1])
        return Reference(q=self.q[k], qd=qd, stiffness=self.K[k])


def perform(scene: CuttingScene, plan: JointPlan, duration: float) -> dict[str, Any]:
    """Run a plan on the follower from the home posture; the scene's verdict and measurements."""
    arm = scene.arms[scene.primary]
    sim = Simulation(scene)
    sim.reset(plan.q[0])
    controller = JointImpedance(arm, stiffness=SOFT)
    controller.reset()
    rollout = run_controller(sim, controller, plan, duration, reset=False)
    m = rollout.metrics
    board = scene.object_center[2] - scene.size[2]
    return {
        "success": bool(rollout.success),
        "cut_fraction": float(m["cut_fraction"]),
        "peak_force_N": float(m["peak_force_N"]),
        "resting_force_N": float(m["force_N"]),
        "time_to_separate_s": None if np.isnan(m["time_to_separate_s"]) else float(m["time_to_separate_s"]),
        "cut_position_m": None if np.isnan(m["cut_position_m"]) else float(m["cut_position_m"]),
        "final_height_above_board_m": float(rollout.x[-1, 2] - board),
        "saturation_count": int(rollout.saturation_count),
    }


def judge(outcome: dict[str, Any], rng: np.random.Generator) -> float:
    """π_i (4.20): the mean of three observers' 1..10 marks of a demonstration's cut."""
    base = 2.0 + 8.0 * outcome["cut_fraction"] - (3.0 if outcome["saturation_count"] else 0.0)
    return float(np.clip(np.round(base + JUDGE_NOISE * rng.standard_normal(N_JUDGES)), 1, 10).mean())


def demonstrations(scene: CuttingScene, seed: int) -> tuple[DemoSet, list[dict[str, Any]]]:
    """The ten scored demonstrations (commanded knife path x (T, 3) m, sEMG indicator p (T, 1)) and how
    each went on the follower."""
    rng = np.random.default_rng([seed, STREAMS["demonstrations"]])
    judges = np.random.default_rng([seed, STREAMS["judges"]])
    raw, outcomes = [], []
    for i in range(N_DEMOS):
        ends = _phase_ends(rng)
        t = np.arange(0.0, ends[-1] + 1e-9, 1.0 / RATE)
        point = scene.object_center + [POINT_SPREAD_M * rng.standard_normal(), CUT_Y_M + POINT_SPREAD_M
                                       * rng.standard_normal(), 0.0]
        depth = DEPTH_M + DEPTH_SPREAD_M * rng.standard_normal()
        terminal = P_TERMINAL + P_TERMINAL_SPREAD * rng.standard_normal()
        x = knife_path(scene, t, ends, point, depth)
        noise = envelope_fluctuation(t.size, rate_hz=RATE, window=ENVELOPE_WINDOW, random_state=[seed, STREAMS["semg"], i])
        p = np.clip(indicator_profile(t, ends, terminal) * (1.0 + noise), 0.01, 1.0)
        fine = np.arange(0.0, t[-1] + 1e-9, 0.001)
        xf = interpolate_rows(fine, t, x)
        plan = JointPlan(scene, fine, xf, np.gradient(xf, fine, axis=0), joint_stiffness(interpolate_rows(fine, t, p[:, None])[:, 0]))
        outcome = perform(scene, plan, float(t[-1]))
        outcomes.append(outcome | {"terminal_p": float(terminal), "depth_m": float(depth)})
        raw.append((t, x, p, judge(outcome, judges)))
    duration = float(np.mean([r[0][-1] for r in raw]))
    clock = np.linspace(0.0, duration, N_SAMPLES)
    demos = [Demonstration(t=clock, x=interpolate_rows(clock * t[-1] / duration, t, x),
                           stiffness=interpolate_rows(clock * t[-1] / duration, t, p[:, None]), score=score,
                           name=f"cut{i}", meta={"units": {"x": "m", "stiffness": "indicator p"}})
             for i, (t, x, p, score) in enumerate(raw)]
    return DemoSet(demos), outcomes


def fit(demos: DemoSet) -> ImpedanceDMP:
    return ImpedanceDMP(n_basis_motion=BASIS_MOTION, n_basis_stiffness=BASIS_STIFFNESS, K=K_DMP, D=D_DMP,
                        mixing="outputs", space="linear").fit(demos, field="x")


def plan(scene: CuttingScene, dmp: ImpedanceDMP, goal=None, stiffness_goal: float | None = None) -> tuple[JointPlan, float]:
    """The rolled-out skill (new goal and/or terminal p) as a joint plan, and how long to run it (s).

    The generated profile is played for the DMP's clock and its last sample held for ``SETTLE_S``:
    beyond its clock a forcing term fitted to a recording that ends in motion (the sEMG noise of p)
    has no data and drifts. Rolled out every ``IK_STEP_S`` and interpolated at 1 kHz.
    """
    clock = float(dmp.motion_.durations_.max())
    duration = clock + SETTLE_S
    coarse = np.linspace(0.0, clock, int(round(clock / IK_STEP_S)) + 1)
    traj = dmp.rollout(t=coarse, goal=goal, stiffness_goal=None if stiffness_goal is None else [stiffness_goal])
    times = np.arange(0.0, duration + 0.0005, 0.001)
    inside = times <= clock
    x = np.vstack([interpolate_rows(times[inside], coarse, traj.x), np.repeat(traj.x[-1:], (~inside).sum(), axis=0)])
    xd = np.vstack([interpolate_rows(times[inside], coarse, traj.xd), np.zeros(((~inside).sum(), 3))])
    p = np.r_[np.interp(times[inside], coarse, traj.stiffness[:, 0]), np.repeat(traj.stiffness[-1, 0], (~inside).sum())]
    return JointPlan(scene, times, x, xd, joint_stiffness(p), terminal_p=float(p[-1])), duration


def reproduce(scene: CuttingScene, planned: tuple[JointPlan, float]) -> dict[str, Any]:
    """Cut with a planned reproduction."""
    joint_plan, duration = planned
    return perform(scene, joint_plan, duration) | {"terminal_p": joint_plan.terminal_p}


def harder_objects(rng: np.random.Generator, n: int, reference: CuttingScene) -> list[dict[str, Any]]:
    """``n`` draws of the harder object: hardness, resistance, size and placement (CuttingScene options)."""
    base = reference.object_center - [0.0, 0.0, reference.size[2]]
    draws = []
    for _ in range(n):
        height = reference.size[2] + 0.002 * float(np.clip(rng.standard_normal(), -2, 2))
        shift = 0.005 * np.clip(rng.standard_normal(2), -2, 2)
        draws.append({"hardness": HARD_HARDNESS_N * (1.0 + HARDNESS_SPREAD * float(rng.standard_normal())),
                      "cut_resistance": 200.0 * (1.0 + 0.2 * float(np.clip(rng.standard_normal(), -2, 2))),
                      "size": (float(reference.size[0]), float(reference.size[1]), float(height)),
                      "object_position": (float(base[0] + shift[0]), float(base[1] + shift[1]), float(base[2]))})
    return draws


def cuttable_hardness(dmp: ImpedanceDMP, stiffness_goal: float | None = None, low: float = DEMO_HARDNESS_N,
                      high: float = 60.0, tolerance: float = 0.25) -> float:
    """The hardest nominal object (3 cm, 200 N·s/m, the demonstrated placement) that the skill separates with
    p's goal ``stiffness_goal`` (None: the learned one), N: bisection on the hardness to ``tolerance``."""
    planned = plan(CuttingScene(), dmp, stiffness_goal=stiffness_goal)

    def cuts(hardness: float) -> bool:
        return reproduce(CuttingScene(hardness=hardness), planned)["success"]

    if not cuts(low):
        return low
    if cuts(high):
        return high
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if cuts(middle) else (low, middle)
    return 0.5 * (low + high)


def calibrate_hardness(seeds=CALIBRATION_SEEDS) -> dict[str, Any]:
    """The harder object's nominal hardness from skills learned with ``seeds`` (none of them an evaluated seed).

    For each seed's skill, :func:`cuttable_hardness` with p's goal at the reference, 0.8 and 0.9; the rule
    (:data:`HARD_HARDNESS_N`) is halfway between the median of what 0.8 cuts and the median of what 0.9 cuts.
    """
    limits: dict[str, list[float]] = {"p_reference": [], "p_0.8": [], "p_0.9": []}
    for seed in seeds:
        dmp = fit(demonstrations(CuttingScene(hardness=DEMO_HARDNESS_N), seed)[0])
        for goal_p in STIFFNESS_GOALS:
            limits["p_reference" if goal_p is None else f"p_{goal_p}"].append(cuttable_hardness(dmp, goal_p))
    medians = {k: float(np.median(v)) for k, v in limits.items()}
    return {"seeds": list(seeds), "limits_N": limits, "medians_N": medians,
            "hardness_N": 0.5 * (medians["p_0.8"] + medians["p_0.9"])}


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    scene = CuttingScene(hardness=DEMO_HARDNESS_N)
    demos, outcomes = demonstrations(scene, seed)
    dmp = fit(demos)
    measured: dict[str, Any] = {"demonstrations": {
        "separated": int(sum(o["success"] for o in outcomes)),
        "scores": [float(d.score) for d in demos],
        "kappa": dmp.motion_.kappa_.tolist(),
        "terminal_p": [o["terminal_p"] for o in outcomes],
        "depth_below_board_m": [o["depth_m"] for o in outcomes],
        "peak_force_N": [o["peak_force_N"] for o in outcomes],
    }}
    goal = dmp.motion_.kappa_ @ dmp.motion_.goals_
    measured.update(_spatial(scene, dmp, goal, 1 if quick else 2, np.random.default_rng([seed, STREAMS["spatial"]])))
    trials = QUICK_TRIALS if quick else N_TRIALS
    objects = harder_objects(np.random.default_rng([seed, STREAMS["objects"]]), trials, scene)
    for goal_p in STIFFNESS_GOALS:
        planned = plan(scene, dmp, stiffness_goal=goal_p)
        runs = [reproduce(CuttingScene(**obj), planned) for obj in objects]
        measured["p_reference" if goal_p is None else f"p_{goal_p}"] = {
            "successes": int(sum(r["success"] for r in runs)), "trials": trials,
            "terminal_p": planned[0].terminal_p,
            "success_per_trial": [r["success"] for r in runs],
            "cut_fraction": [r["cut_fraction"] for r in runs],
            "resting_force_N": [r["resting_force_N"] for r in runs],
            "hardness_N": [o["hardness"] for o in objects],
            "saturation_count": int(sum(r["saturation_count"] for r in runs)),
        }
    agrees = _claims(measured, trials)
    notes = {"trials": f"{trials} trials per stiffness condition, the same {trials} harder objects in each; "
                       f"spatial cuts: {'one set of six' if quick else 'two sets of six (the second on a moved object)'}"}
    notes.update(_notes(measured, agrees))
    return {"measured": measured, "agrees": agrees, "notes": notes}


def _spatial(scene: CuttingScene, dmp: ImpedanceDMP, goal: np.ndarray, sets: int, rng) -> dict[str, Any]:
    """Six cuts along y (Fig. 4.16) per set on the demonstrated object; later sets on a moved object."""
    out: dict[str, Any] = {}
    base = scene.object_center - [0.0, 0.0, scene.size[2]]
    plans = [plan(scene, dmp, goal=goal + [0.0, dy, 0.0]) for dy in SPATIAL_OFFSETS_M]
    for k in range(sets):
        shift = np.zeros(3) if k == 0 else np.r_[0.005 * np.clip(rng.standard_normal(2), -2, 2), 0.0]
        for j, (dy, planned) in enumerate(zip(SPATIAL_OFFSETS_M, plans)):
            cut = CuttingScene(hardness=DEMO_HARDNESS_N, object_position=base + shift)
            result = reproduce(cut, planned)
            result["aimed_at_m"] = float(goal[1] + dy - cut.object_center[1])
            result["where_aimed"] = bool(result["cut_position_m"] is not None
                                         and abs(result["cut_position_m"] - result["aimed_at_m"]) < CUT_TOLERANCE_M)
            out[f"spatial_cut_{j + 1}" + ("" if k == 0 else f"_set_{k + 1}")] = result
    return out


def _claims(m: dict[str, Any], trials: int) -> dict[str, bool]:
    """The book's claims, each decided by the cuts in MuJoCo. The per-condition stiffness claims are the book's
    direction (the reference fails, 0.8 mostly fails, 0.9 mostly succeeds); its exact counts are
    ``success_counts_0_1_5_of_5``."""
    spatial = [v for k, v in m.items() if k.startswith("spatial_cut_")]
    ref, mid, high = (m[k]["successes"] for k in ("p_reference", "p_0.8", "p_0.9"))
    book = BOOK["stiffness_successes"]
    return {
        "demonstrations_cut_the_object": m["demonstrations"]["separated"] == N_DEMOS,
        "spatial_all_cuts_separate": all(s["success"] for s in spatial),
        "spatial_cuts_where_aimed": all(s["where_aimed"] for s in spatial),
        "reference_stiffness_fails_every_trial": ref == 0,
        "p_0.8_mostly_fails": mid < trials / 2,
        "p_0.9_mostly_succeeds": high > trials / 2,
        "success_rises_with_stiffness": ref <= mid <= high and ref < high,
        "success_counts_0_1_5_of_5": trials == 5 and (ref, mid, high) == (book["0.65"], book["0.8"], book["0.9"]),
    }


def _notes(m: dict[str, Any], agrees: dict[str, bool]) -> dict[str, str]:
    counts = {k: m[k]["successes"] for k in ("p_reference", "p_0.8", "p_0.9")}
    hardness = np.round(m["p_0.8"]["hardness_N"], 1).tolist()
    text = (f"successes {counts['p_reference']}, {counts['p_0.8']}, {counts['p_0.9']} of {m['p_0.8']['trials']} "
            f"(the book: 0, 1, 5 of 5) on harder objects of {hardness} N (nominal {HARD_HARDNESS_N} N ± "
            f"{100 * HARDNESS_SPREAD:.0f} %, set on the held-out skills of seeds {CALIBRATION_SEEDS[0]}–"
            f"{CALIBRATION_SEEDS[-1]}); per trial, reference: {m['p_reference']['success_per_trial']}, "
            f"0.8: {m['p_0.8']['success_per_trial']}, 0.9: {m['p_0.9']['success_per_trial']}")
    notes = {
        "harder_object": (f"nominal hardness {HARD_HARDNESS_N} N: halfway between the median hardness the held-out "
                          f"skills (seeds {CALIBRATION_SEEDS[0]}–{CALIBRATION_SEEDS[-1]}, not evaluated) separate "
                          f"with p_T = 0.8 ({CALIBRATION_MEDIANS_N['p_0.8']} N) and with 0.9 "
                          f"({CALIBRATION_MEDIANS_N['p_0.9']} N); see calibrate_hardness"),
        "stiffness_claims": ("the per-condition claims are the book's direction (the reference fails every trial, 0.8 "
                             "mostly fails, 0.9 mostly succeeds, success rises with p_T); the book's exact 0/5, 1/5, 5/5 "
                             "is success_counts_0_1_5_of_5. The harder object used to be set by bisection on seed 0's own "
                             "skill, which made seed 0's counts in-sample; it is now calibrated on other seeds' skills, "
                             "and a skill's reach varies with its seed (over seeds 0-9, 0.9 cut 0-5 of 5, mean 3.6: see "
                             "the module docstring), so '0.9 succeeds every trial' is no longer a property of this "
                             "experiment and is asked as 'mostly'. This seed: " + text),
        "reference_terminal_p_is_0.65": (
            f"structural: the demonstrations' generator draws p_T about P_TERMINAL = {P_TERMINAL}, so the learned "
            f"reference is 0.65 by construction, not a finding (measured {m['p_reference']['terminal_p']:.3f})"),
    }
    for claim in ("p_0.8_mostly_fails", "p_0.9_mostly_succeeds", "success_rises_with_stiffness",
                  "success_counts_0_1_5_of_5", "reference_stiffness_fails_every_trial"):
        if not agrees[claim]:
            notes[claim] = "differs from the book: " + text + (
                "; the harder object is set between what 0.8 and 0.9 cut for a median skill, so this seed's skill "
                "and the draws of the object decide the trials near that margin"
                if claim != "success_rises_with_stiffness" else "")
    for claim in ("spatial_all_cuts_separate", "spatial_cuts_where_aimed", "demonstrations_cut_the_object"):
        if not agrees[claim]:
            spatial = {k: (v["success"], v["cut_position_m"], v["aimed_at_m"]) for k, v in m.items()
                       if k.startswith("spatial_cut_")}
            notes[claim] = (f"differs from the book: spatial cuts (separated, cut at, aimed at) {spatial}; "
                            f"demonstrations separated {m['demonstrations']['separated']}")
    return notes
