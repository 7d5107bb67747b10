"""Chapter 3 writing (section 3.7.2, Figs. 3.22–3.26): 口 "kou" written with Baxter's pen, then replayed
with endpoint stiffness 800 N/m, 100 N/m and the demonstrator's sEMG stiffness.

**Demonstration** (:class:`~skilltransfer.sim.scenes.writing.WritingScene` on Baxter; the pen on the
right arm, which is in gravity compensation holding the pen vertical, :class:`~skilltransfer.control.TaskImpedance`
with zero translational stiffness). The demonstrator's hand, coupled to the pen, is an impedance
around the intended path (the equilibrium-point account of human motor control):
``F_h = K_h(t) (x_v − x) + D_h (ẋ_v − ẋ)``, ``D_h = 1.2 √K_h`` (N·s/m). 口 is three strokes in a
5 cm box (丨, 𠃍, 一), minimum-jerk along each segment, the pen lifted 1 cm between strokes. While
writing, x_v runs ``d(t) = F*(t) / K_hz(t)`` below the paper, so the hand presses with the intended
force F*(t): about 2 N, more at a stroke's start (ton), at the corner of 𠃍 and at its end (dun).
The hand's stiffness rises with that force and with the precision wanted at starts, ends and the
corner (co-contraction): from 230 N/m (relaxed) to about 680 N/m. Amplitudes, positions and
durations are seeded; ``quick`` writes 口 in 6.9 s, the full run 1.4 × slower (:data:`PACE`).

**Recorded**: the pen path, the contact force (the *reference writing force*, Fig. 3.22 (I)) and
the demonstrator's sEMG: a :class:`~skilltransfer.emg.SimulatedSubject` produces the hand's force
and stiffness profiles (8 channels, 2 kHz); after the book's calibration (54 trials, ±X, ±Y, ±Z at
5, 10, 15 N, (3.1)) the incremental model (3.3) tracks the endpoint stiffness from the envelopes
(3.6), zero-phase (the replay is offline), starting from the relaxed stiffness at the start.

**Replays** by :class:`~skilltransfer.control.TaskImpedance` (σ = 2, orientation 20 N·m/rad):
``high`` [800, 800, 800] N/m, ``low`` [100, 100, 100] N/m, ``semg`` the estimated diagonal (clipped to
[50, 1500] N/m). **Deviation**: the replays track the demonstrator's intended path x_v, the book's
"reference position recorded" being the endpoint path. On a rigid sheet the recorded path lies on
the paper (the simulated contact yields micrometres), so replaying it presses only through the arm's
own tracking errors: condition ``recorded_path`` (800 N/m along the recorded path) measures it, and
``notes["replay_reference"]`` says how it compares with the demonstration.

Measured per condition (forces low-passed at 20 Hz, zero phase; "writing" = the samples where the
demonstrator's pen was on the paper): Pearson correlation of the normal contact force with the
reference force, mean/peak/RMS force, RMS force difference from the reference, the pen's in-plane
distance from the demonstrated pen at the same instant (RMS, peak), the trace's RMS distance from
the demonstrated trace, strokes drawn, the scene's force-band verdict.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import signal as sps

from ..control import TaskImpedance
from ..control.protocol import Reference
from ..emg import IncrementalStiffness, SimulatedSubject, envelope
from ..sim import Simulation
from ..sim.profiles import minimum_jerk
from ..sim.rollout import Rollout
from ..sim.rollout import run as run_controller
from ..sim.scenes.writing import WritingScene
from ..teleop.strokes import to_paper

BOOK = {
    "setup": "Baxter, one subject's wrist coupled to the endpoint, 8 sEMG channels (2 kHz), A4 paper on a desk; "
             "the subject writes 口 'kou'; 3D incremental stiffness calibrated with 54 trials (±X, ±Y, ±Z at 5, 10, 15 N)",
    "tests": "replays of the recorded position with endpoint stiffness [800, 800, 800] N/m, [100, 100, 100] N/m, "
             "and the human's endpoint stiffness from sEMG",
    "figures": "Fig. 3.22 contact force (reference, high, sEMG, low stiffness); Fig. 3.23 position error; "
               "Fig. 3.24 correlation in Z among the reference, sEMG, high and low stiffness forces; "
               "Fig. 3.26 the written characters. The book gives no numbers.",
    "claims": "the sEMG stiffness reproduces the human's writing force best (closest to and best correlated with "
              "the reference force) with a small position error; 800 N/m presses harder than the human; "
              "100 N/m is compliant: little force, poor tracking",
}

STIFFNESS = {"high": 800.0, "low": 100.0}
"""The book's constant endpoint stiffnesses, N/m."""
SEMG_RANGE = (50.0, 1500.0)
"""Bounds on the sEMG stiffness sent to the robot, N/m."""
HALF = 0.025
"""Half the side of the character's box, m."""
STROKES = (((-HALF, HALF), (-HALF, -HALF)),
           ((-HALF, HALF), (HALF, HALF), (HALF, -HALF)),
           ((-HALF, -HALF), (HALF, -HALF)))
"""口 in character coordinates (u right, v up, m): 丨 left side, 𠃍 top and right side, 一 bottom."""
HOVER = 0.01
"""Pen height above the paper between strokes, m."""
TIMING = {"segment": 0.75, "land": 0.25, "press": 0.12, "lift": 0.2, "transit": 0.6, "settle": 0.3, "end": 0.3}
"""Durations of the writing's phases at pace 1, s (a 5 cm segment in 0.75 s: 0.12 m/s at most)."""
PACE = {"quick": 1.0, "full": 1.4}
"""Durations × pace: 口 in 6.9 s (quick) or 9.6 s (full)."""
PRESS_N = 2.0
"""The demonstrator's mid-stroke pressing force, N."""
K_REST = np.array([260.0, 260.0, 230.0])
"""The demonstrator's relaxed endpoint stiffness while moving between strokes, N/m (x, y, z)."""
K_WRITE = 80.0
"""Co-contraction added while the pen is down, N/m."""
K_PER_N = 60.0
"""Stiffness rise with the pressing force, N/m per N (stiffness grows with the force a limb applies)."""
K_PRECISION = 140.0
"""Co-contraction at a stroke's start, end and corner, N/m."""
HAND_DAMPING = 1.2
"""D_h = HAND_DAMPING · √K_h, N·s/m."""
FORCE_LOWPASS_HZ = 20.0
SEMG_RATE = 2000.0


@dataclass(frozen=True)
class Plan:
    """The demonstrator's writing at 1 kHz (T samples): intended path, stiffness and force.

    ``x`` (T, 3) m and ``xd`` (T, 3) m/s the intended (equilibrium) pen path; ``stiffness`` (T, 3) N/m
    the hand's endpoint stiffness K_h; ``force`` (T,) N the intended pressing force F*.
    """

    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    stiffness: np.ndarray
    force: np.ndarray

    @property
    def duration(self) -> float:
        return self.t.size / 1000.0

    def index(self, t: float) -> int:
        return min(int(round(t * 1000.0)), self.t.size - 1)


def _bump(s: np.ndarray, centre: float, width: float) -> np.ndarray:
    return np.exp(-(((s - centre) / width) ** 2))


def writing_plan(scene: WritingScene, rng: np.random.Generator, pace: float = 1.0) -> Plan:
    """The seeded demonstration plan of 口 on the scene's sheet (durations × ``pace``).

    Per stroke: the pen descends to the paper (minimum jerk, arriving at rest), the press builds up,
    the stroke is drawn (minimum jerk per segment: the pen stops at the corner of 𠃍), the press is
    released and the pen rises; between strokes it moves 1 cm above the sheet.
    """
    centre, top = scene.paper_center, float(scene.paper_center[2])
    timing = {k: v * pace for k, v in TIMING.items()}
    offset = 0.001 * rng.standard_normal(2)
    phases: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []  # xy, z (nan: pressing), F*, extra K

    def steps(name: str) -> np.ndarray:
        n = int(round(timing[name] * 1000))
        return minimum_jerk(np.arange(1, n + 1) / n)

    def add(xy: np.ndarray, z: Any, force: Any, extra: Any) -> None:
        n = xy.shape[0]
        phases.append((xy, np.broadcast_to(z, (n,)), np.broadcast_to(force, (n,)), np.broadcast_to(extra, (n,))))

    strokes = [to_paper(np.asarray(s) + offset, centre) for s in STROKES]
    add(np.repeat(strokes[0][:1], int(round(timing["settle"] * 1000)), axis=0), top + HOVER, 0.0, 0.0)
    for k, points in enumerate(strokes):
        press = PRESS_N * rng.uniform(0.85, 1.15)
        ton, dun, corner = (press * rng.uniform(0.4, 0.8) for _ in range(3))
        durations = np.array([timing["segment"] * rng.uniform(0.9, 1.1) for _ in range(len(points) - 1)])
        ends = np.cumsum(durations)
        tt = np.arange(int(round(ends[-1] * 1000))) / 1000.0
        seg = np.minimum(np.searchsorted(ends, tt, side="right"), len(durations) - 1)
        blend = minimum_jerk((tt - np.r_[0.0, ends[:-1]][seg]) / durations[seg])
        path = points[seg] + blend[:, None] * (points[seg + 1] - points[seg])
        s = (seg + blend) / len(durations)  # progress along the stroke, 0..1
        force = press + ton * _bump(s, 0.0, 0.08) + dun * _bump(s, 1.0, 0.08)
        precise = _bump(s, 0.0, 0.12) + _bump(s, 1.0, 0.12)
        for c in range(1, len(durations)):
            force = force + corner * _bump(s, c / len(durations), 0.06)
            precise = precise + _bump(s, c / len(durations), 0.1)
        extra = K_WRITE + K_PER_N * force + K_PRECISION * precise
        down, up = steps("land"), steps("press")
        first, last = path[:1], path[-1:]
        add(np.repeat(first, down.size, axis=0), top + HOVER * (1.0 - down), 0.0, down * (extra[0] - K_PER_N * force[0]))
        add(np.repeat(first, up.size, axis=0), np.nan, up * force[0], extra[0] + K_PER_N * (up - 1.0) * force[0])
        add(path, np.nan, force, extra)
        release, rise = 1.0 - steps("press"), steps("lift")
        add(np.repeat(last, release.size, axis=0), np.nan, release * force[-1],
            extra[-1] + K_PER_N * (release - 1.0) * force[-1])
        add(np.repeat(last, rise.size, axis=0), top + HOVER * rise, 0.0, (1.0 - rise) * (extra[-1] - K_PER_N * force[-1]))
        if k + 1 < len(strokes):
            move = steps("transit")[:, None]
            add(points[-1] + move * (strokes[k + 1][0] - points[-1]), top + HOVER, 0.0, 0.0)
    add(np.repeat(strokes[-1][-1:], int(round(timing["end"] * 1000)), axis=0), top + HOVER, 0.0, 0.0)
    xy, z, force, extra = (np.concatenate([p[i] for p in phases]) for i in range(4))
    stiffness = K_REST + extra[:, None]
    z = np.where(np.isnan(z), top - force / stiffness[:, 2], z)  # pressing: d = F*/K_z below the paper
    x = np.column_stack([xy, z])
    t = np.arange(x.shape[0]) / 1000.0
    return Plan(t, x, np.gradient(x, t, axis=0), stiffness, force)


def _pose(scene: WritingScene, x: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = scene.work_orientation
    pose[:3, 3] = x
    return pose


def _start(scene: WritingScene, plan: Plan) -> np.ndarray:
    arm = scene.arms[scene.primary]
    return arm.ik(_pose(scene, plan.x[0]), arm.home).q


def demonstrate(scene: WritingScene, plan: Plan) -> tuple[Rollout, np.ndarray]:
    """The demonstrator writes with the arm, which only compensates its own dynamics and holds the pen vertical;
    returns the rollout and the hand force (T, 3) N."""
    arm = scene.arms[scene.primary]
    robot = TaskImpedance(arm, stiffness=[0.0, 0.0, 0.0])  # transparent, the pen held vertical
    sim = Simulation(scene)
    sim.reset(_start(scene, plan))
    hand = np.zeros((plan.t.size, 3))

    def push(sim_: Simulation, state: Any) -> None:
        k = plan.index(state.t)
        v = arm.jacobian(state.q)[:3] @ state.qd
        K = plan.stiffness[k]
        hand[k] = K * (plan.x[k] - state.ee_pose[:3, 3]) + HAND_DAMPING * np.sqrt(K) * (plan.xd[k] - v)
        sim_.apply_wrench(hand[k])

    reference = lambda t: Reference(x=_pose(scene, plan.x[plan.index(t)]))  # noqa: E731
    rollout = run_controller(sim, robot, reference, plan.duration, reset=False, callback=push)
    return rollout, hand[: rollout.t.size]


def semg_stiffness(plan: Plan, hand: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The demonstrator's sEMG stiffness estimate (T, 3) N/m and the subject's true stiffness (T, 3).

    The subject is calibrated by the book's protocol (3.1), then produces the recorded hand force and the
    plan's stiffness at 2 kHz; the incremental model (3.3) on the zero-phase envelopes (3.6) estimates it.
    """
    subject = SimulatedSubject(rate_hz=SEMG_RATE, random_state=seed)
    trials = subject.calibration_trials()
    steady = slice(1000, None)
    E = np.array([envelope(rec.emg, lowpass_hz=10.0)[steady].mean(axis=0) for _, _, rec in trials])
    F = np.array([rec.force[steady].mean(axis=0) for _, _, rec in trials])
    estimator = IncrementalStiffness(signs=subject.signs_, gain=subject.gain_).fit(E, F)
    up = np.repeat(np.arange(hand.shape[0]), 2)  # 1 kHz → 2 kHz
    recording = subject.record(hand[up], plan.stiffness[: hand.shape[0]][up])
    truth = recording.stiffness[::2]
    estimator.set_params(K0=truth[0])
    estimate = estimator.predict(envelope(recording.emg, lowpass_hz=5.0, zero_phase=True))[::2]
    return np.clip(estimate, *SEMG_RANGE), truth


def replay(scene: WritingScene, plan: Plan, stiffness: np.ndarray | float, path: np.ndarray | None = None) -> Rollout:
    """Baxter writes along the plan's intended path (or ``path`` (T, 3), m) with endpoint ``stiffness``
    (N/m: a constant, or (T, 3) per step)."""
    arm = scene.arms[scene.primary]
    target = plan.x if path is None else path
    velocity = plan.xd if path is None else np.gradient(path, plan.t[: path.shape[0]], axis=0)
    varying = np.ndim(stiffness) == 2
    robot = TaskImpedance(arm, stiffness=np.full(3, float(stiffness)) if not varying else stiffness[0])
    sim = Simulation(scene)
    sim.reset(_start(scene, plan))
    last = target.shape[0] - 1

    def reference(t: float) -> Reference:
        k = min(plan.index(t), last)
        k_task = None if not varying else np.r_[stiffness[min(k, stiffness.shape[0] - 1)], robot.orientation_stiffness]
        return Reference(x=_pose(scene, target[k]), xd=velocity[k], stiffness=k_task)

    return run_controller(sim, robot, reference, plan.duration, reset=False)


def _normal_force(rollout: Rollout) -> np.ndarray:
    sos = sps.butter(2, FORCE_LOWPASS_HZ, fs=1000.0, output="sos")
    return np.maximum(sps.sosfiltfilt(sos, np.maximum(rollout.wrench[:, 2], 0.0)), 0.0)


def score(rollout: Rollout, demo: Rollout, reference_force: np.ndarray, writing: np.ndarray) -> dict[str, Any]:
    """The measured numbers of one replay against the demonstration (same clock, T samples)."""
    force, ref, on = _normal_force(rollout), reference_force, writing
    error = np.linalg.norm(rollout.x[:, :2] - demo.x[:, :2], axis=1)[on]
    corr = float(np.corrcoef(force[on], ref[on])[0, 1]) if np.std(force[on]) > 1e-9 else 0.0
    m = rollout.metrics
    return {
        "force_correlation": corr,
        "mean_force_N": float(force[on].mean()),
        "peak_force_N": float(force.max()),
        "rms_force_N": float(np.sqrt(np.mean(force[on] ** 2))),
        "rms_force_difference_N": float(np.sqrt(np.mean((force[on] - ref[on]) ** 2))),
        "rms_position_error_m": float(np.sqrt(np.mean(error**2))),
        "peak_position_error_m": float(error.max()),
        "rms_path_error_m": float(m.get("rms_path_error_m", float("nan"))),
        "stroke_count": float(m["stroke_count"]),
        "in_band_fraction": float(m["in_band_fraction"]),
        "saturation_count": int(rollout.saturation_count),
        "success": bool(rollout.success),
    }


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    scene = WritingScene("baxter")
    plan = writing_plan(scene, rng, pace=PACE["quick" if quick else "full"])
    demo, hand = demonstrate(scene, plan)
    reference_force = _normal_force(demo)
    writing = reference_force > 0.2
    human_trace = scene.trace[:, :2] - scene.paper_center[:2]
    estimate, truth = semg_stiffness(plan, hand, seed)
    judged = WritingScene("baxter", reference_path=human_trace[::5])
    rollouts = {"high": replay(judged, plan, STIFFNESS["high"]), "low": replay(judged, plan, STIFFNESS["low"]),
                "semg": replay(judged, plan, estimate),
                "recorded_path": replay(judged, plan, STIFFNESS["high"], path=demo.x)}
    measured: dict[str, dict[str, Any]] = {}
    measured["demonstration"] = {
        "mean_force_N": float(reference_force[writing].mean()),
        "peak_force_N": float(reference_force.max()),
        "stroke_count": float(demo.metrics["stroke_count"]),
        "mean_stiffness_z_N_per_m": float(plan.stiffness[writing, 2].mean()),
        "min_stiffness_z_N_per_m": float(plan.stiffness[:, 2].min()),
        "max_stiffness_z_N_per_m": float(plan.stiffness[:, 2].max()),
        "semg_stiffness_correlation_z": float(np.corrcoef(estimate[:, 2], truth[:, 2])[0, 1]),
        "semg_stiffness_rms_error_N_per_m": float(np.sqrt(np.mean((estimate - truth) ** 2))),
    }
    for name, rollout in rollouts.items():
        measured[name] = score(rollout, demo, reference_force, writing)
    measured["semg"]["mean_stiffness_z_N_per_m"] = float(estimate[writing, 2].mean())
    m = measured
    human = m["demonstration"]["mean_force_N"]
    agrees = {
        "semg_force_best_correlated": m["semg"]["force_correlation"] > max(m["high"]["force_correlation"],
                                                                         m["low"]["force_correlation"]),
        "semg_force_closest_to_human": m["semg"]["rms_force_difference_N"] < min(m["high"]["rms_force_difference_N"],
                                                                                 m["low"]["rms_force_difference_N"]),
        "high_stiffness_presses_harder_than_human": m["high"]["mean_force_N"] > 1.25 * human,
        "low_stiffness_presses_less_than_human": m["low"]["mean_force_N"] < 0.75 * human,
        "low_stiffness_worst_tracking": m["low"]["rms_position_error_m"] > max(m["high"]["rms_position_error_m"],
                                                                             m["semg"]["rms_position_error_m"]),
        "semg_small_position_error": m["semg"]["rms_position_error_m"] < 0.5 * m["low"]["rms_position_error_m"],
    }
    return {"measured": measured, "agrees": agrees, "notes": _notes(m, agrees, truth[writing, 2].mean())}


def _notes(m: dict[str, dict[str, Any]], agrees: dict[str, bool], true_mean: float) -> dict[str, str]:
    demo, rec = m["demonstration"], m["recorded_path"]
    notes = {
        "replay_reference": (
            f"the recorded pen path replayed at 800 N/m presses {rec['mean_force_N']:.2f} N on average while writing "
            f"({100 * rec['in_band_fraction']:.0f} % of its contact samples in the 0.5–15 N band, {rec['stroke_count']:.0f} "
            f"strokes drawn) against the demonstrator's {demo['mean_force_N']:.2f} N: on a rigid sheet the recorded path "
            "lies on the paper and only the arm's own tracking errors press, so the replays track the demonstrator's "
            "intended (equilibrium) path instead"),
        "semg_estimate": (
            f"the sEMG estimate follows the demonstrator's vertical stiffness with r = {demo['semg_stiffness_correlation_z']:.3f} "
            f"(RMS error {demo['semg_stiffness_rms_error_N_per_m']:.0f} N/m over x, y, z; while writing "
            f"{m['semg']['mean_stiffness_z_N_per_m']:.0f} N/m on average against the true {true_mean:.0f} N/m)"),
        "peak_force": "peak forces are the pen's landings on the paper (filtered at 20 Hz)",
    }
    for claim, ok in agrees.items():
        if not ok:
            notes[claim] = "differs from the book: " + "; ".join(
                f"{c}: r = {m[c]['force_correlation']:.2f}, mean force {m[c]['mean_force_N']:.2f} N, "
                f"RMS position error {1000 * m[c]['rms_position_error_m']:.2f} mm" for c in ("high", "low", "semg"))
    return notes
