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
x_v, K_h and F* are the simulated demonstrator's hidden state: nothing the robot does reads them;
only the scoring compares the robot's estimates with them.

**Recorded** (what an experimenter has): the pen path, the arm's joint angles, velocities and torques,
the contact force (the *reference writing force*, Fig. 3.22 (I)) and the demonstrator's sEMG
(:class:`SemgSession`) — a :class:`~skilltransfer.emg.SimulatedSubject` produces the hand's force and
stiffness (8 channels, 2 kHz) — with, before the writing, the calibration: the book's 54 push trials
(±X, ±Y, ±Z at 5, 10, 15 N, (3.1)), a relaxed and a fully co-contracted trial, each of these two with
a perturbation measurement (3.9) of the endpoint stiffness (``f = G Δx`` fitted to small
displacements of the still hand, with force and position noise, :data:`PERTURBATION`), and the
electrode map (which muscle each electrode sits on: agonist or antagonist of each axis).

**Estimated stiffness** (:func:`estimate_stiffness`, from the session only). The incremental model
(3.3), calibrated on the pushes (3.1), measures co-contraction from the relaxed trial's envelopes;
divided by the co-contracted trial's, it is an indicator p̂_j(t) per axis (0 relaxed, 1 fully
co-contracted, as in :mod:`skilltransfer.pipeline.stiffness`). The perturbation measurements put
it on the N/m scale: ``K̂_j(t) = K_rest,j + p̂_j(t) (K_cc,j − K_rest,j)``. Envelopes (3.6) of the
writing are zero phase (the replay is offline). The subject's gain and its force coefficients are
not used.

**Replays** by :class:`~skilltransfer.control.TaskImpedance` (σ = 2, orientation 20 N·m/rad), from
the recorded start posture: ``high`` [800, 800, 800] N/m, ``low`` [100, 100, 100] N/m, ``semg`` the
estimated diagonal K̂ (clipped to [50, 1500] N/m).

**Reference: rebuilt from the recording** (a deviation from the book's "reference position
recorded"). On a rigid sheet the recorded pen path lies on the paper (the simulated contact yields
micrometres), so a replay of it presses only through the arm's own tracking errors; condition
``recorded_path`` (800 N/m along the recorded path, the book's literal replay) measures that. The
replays instead track the equilibrium path rebuilt from recorded data only: ``x̂_v = x_recorded + e``,
where e solves ``K̂ e + σ √K̂ ė = F̂_h`` per axis (:func:`reference_from_recording`) — the reference
on which the replay's own impedance, moving as the pen was recorded moving, applies the hand's
force. ``F̂_h`` is the hand's force as the robot measures it (:func:`hand_force`): the external
wrench from its recorded joint torques and its dynamic model, minus the contact wrench of the pen's
force sensor. (``x − n F_contact / K̂`` along the paper normal, from the contact force alone, was
not used: the contact force holds the arm's own touchdown transients, up to 14 N, which that formula
turns into centimetre-deep dips; ``measured["demonstration"]`` reports how far each reference lies from
the hidden one.) The same reference, built with K̂, serves all three replays. **The sEMG replay
therefore reproduces the recorded force largely by construction** (K̂ e ≈ F̂_h, up to the replay's
deviations from the recorded motion); what the comparison tests is how a constant stiffness on that
reference differs, and how the replays land (touchdowns are not reproduced exactly).

Measured per condition (forces low-passed at 20 Hz, zero phase; "writing" = the samples where the
demonstrator's pen was on the paper, split into the demonstration's strokes): Pearson correlation of
the normal contact force with the reference force, mean/peak/RMS force, RMS force difference from
the reference, the same two after the touchdowns (the first :data:`TOUCHDOWN_S` of each stroke left
out; reported, not deciding any claim), the touchdown's delay from the demonstration's, the
smallest and largest per-stroke ratio of the mean force to the human's, the pen's in-plane distance
from the demonstrated pen at the same instant (RMS, peak), the trace's RMS distance from the
demonstrated trace, strokes drawn, the scene's force-band verdict.

**Claims** are comparisons between the measured conditions, with no tuned thresholds: the sEMG force
best correlated with and closest to the reference (of the three replays); 800 N/m presses harder
and 100 N/m less than the human on *every* stroke; 100 N/m tracks worst; the sEMG replay's position
error is "small": closer to the 800 N/m replay's than to the 100 N/m replay's (below their midpoint).
``notes`` give the numbers behind every claim that does not hold.

Seeds: the plan, the simulated subject and the perturbation sensors' noise are independent streams,
``np.random.default_rng([seed, 0])``, ``[seed, 1]`` and ``[seed, 2]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import signal as sps

from ..control import TaskImpedance
from ..control.protocol import Reference
from ..data import Signal
from ..emg import IncrementalStiffness, SimulatedSubject, envelope
from ..emg.perturbation import endpoint_stiffness_from_perturbations
from ..sim import Simulation
from ..sim.profiles import minimum_jerk, piecewise_minimum_jerk
from ..sim.rollout import Rollout
from ..sim.rollout import run as run_controller
from ..sim.scenes.writing import LIFT_GAP_S, WritingScene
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
CONTACT_N = 0.2
"""The demonstrator's pen counts as on the paper while the filtered contact force exceeds this, N."""
TOUCHDOWN_S = 0.2
"""The first part of each stroke left out of the ``steady_*`` numbers (reported beside the claims, not deciding
them): the pen's touchdown on the paper, s."""
SIGMA = 2.0
"""σ of the replays' damping σ √K (5.19)."""
SEMG_RATE = 2000.0
CALIBRATION_S = 5.0
"""Duration of each calibration trial (push, relaxed, co-contracted), s."""
SETTLE_S = 0.5
"""The start of a calibration trial left out of its mean (the envelope filter settling), s."""
CO_CONTRACTED = 800.0
"""In the co-contraction trial the simulated subject is asked for this much stiffness above its relaxed level,
N/m per axis (the pipeline's demonstrator's span); what it reaches is measured by the perturbations."""
PERTURBATION = {"amplitude_m": 0.005, "repeats": 3, "force_noise_N": 0.2, "position_noise_m": 0.0002}
"""Perturbation trials (3.9): the handle displaces the still hand by ``amplitude_m`` along ±x, ±y, ±z and the
eight diagonals, ``repeats`` times, and reads the restoring force with the given sensor noises (standard
deviations)."""


@dataclass(frozen=True)
class Plan:
    """The demonstrator's writing at 1 kHz (T samples): intended path, stiffness and force (hidden state).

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
        n_seg = len(points) - 1
        durations = np.array([timing["segment"] * rng.uniform(0.9, 1.1) for _ in range(n_seg)])
        tt = np.arange(int(round(durations.sum() * 1000))) / 1000.0
        path = piecewise_minimum_jerk(points, durations, tt)
        s = piecewise_minimum_jerk(np.linspace(0.0, 1.0, n_seg + 1)[:, None], durations, tt)[:, 0]  # progress 0..1
        force = press + ton * _bump(s, 0.0, 0.08) + dun * _bump(s, 1.0, 0.08)
        precise = _bump(s, 0.0, 0.12) + _bump(s, 1.0, 0.12)
        for c in range(1, n_seg):
            force = force + corner * _bump(s, c / n_seg, 0.06)
            precise = precise + _bump(s, c / n_seg, 0.1)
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


def demonstrate(scene: WritingScene, plan: Plan) -> tuple[Rollout, np.ndarray]:
    """The demonstrator writes with the arm, which only compensates its own dynamics and holds the pen vertical;
    returns the rollout and the hand force (T, 3) N (hidden: it drives the simulated subject's muscles)."""
    arm = scene.arms[scene.primary]
    robot = TaskImpedance(arm, stiffness=[0.0, 0.0, 0.0])  # transparent, the pen held vertical
    sim = Simulation(scene)
    sim.reset(arm.ik(_pose(scene, plan.x[0]), arm.home).q)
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


# ---------------------------------------------------------------- the sEMG session (what is recorded)
@dataclass(frozen=True)
class SemgSession:
    """What the experimenter records of the demonstrator's arm: raw sEMG, forces, perturbations.

    ``pushes`` the calibration trials (3.1), each ``(emg Signal, force (N, 3) N)``; ``relaxed`` and
    ``contracted`` the raw sEMG of the relaxed and the fully co-contracted trial; ``relaxed_perturbation`` and
    ``contracted_perturbation`` the perturbation measurements (3.9) during them, ``(forces (n, 3) N,
    displacements (n, 3) m)``; ``signs`` (3, C) the electrode map (+1 on an agonist of axis j, −1 on an
    antagonist); ``writing`` the raw sEMG while writing (at :data:`SEMG_RATE`).
    """

    pushes: tuple[tuple[Signal, np.ndarray], ...]
    relaxed: Signal
    contracted: Signal
    relaxed_perturbation: tuple[np.ndarray, np.ndarray]
    contracted_perturbation: tuple[np.ndarray, np.ndarray]
    signs: np.ndarray
    writing: Signal


def perturbation_trial(stiffness: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Simulated perturbation measurement (3.9) of a still hand of endpoint stiffness diag(``stiffness``) N/m:
    the measured (forces (n, 3) N, displacements (n, 3) m), with the sensors' noise (:data:`PERTURBATION`)."""
    axes = np.vstack([np.eye(3), -np.eye(3)])
    corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) / np.sqrt(3.0)
    directions = np.tile(np.vstack([axes, corners]), (PERTURBATION["repeats"], 1))
    dx = PERTURBATION["amplitude_m"] * directions
    force = dx * np.asarray(stiffness) + PERTURBATION["force_noise_N"] * rng.standard_normal(dx.shape)
    return force, dx + PERTURBATION["position_noise_m"] * rng.standard_normal(dx.shape)


def record_session(hand: np.ndarray, stiffness: np.ndarray, subject_rng: np.random.Generator,
                   sensor_rng: np.random.Generator) -> tuple[SemgSession, np.ndarray]:
    """The simulated demonstrator's sEMG session: the calibration, then the writing with hand force ``hand``
    (T, 3) N and stiffness ``stiffness`` (T, 3) N/m at 1 kHz. Returns the session and, for scoring only, the
    stiffness the subject's muscles realise while writing (T, 3) N/m."""
    subject = SimulatedSubject(rate_hz=SEMG_RATE, random_state=subject_rng)
    pushes = tuple((rec.emg, rec.force) for *_, rec in subject.calibration_trials(duration_s=CALIBRATION_S))
    n = int(round(CALIBRATION_S * SEMG_RATE))
    still = np.zeros((n, 3))
    relaxed = subject.record(still, np.tile(subject.K0_, (n, 1)))
    contracted = subject.record(still, np.tile(subject.K0_ + CO_CONTRACTED, (n, 1)))
    step = int(round(SEMG_RATE / 1000.0))
    up = np.repeat(np.arange(hand.shape[0]), step)  # 1 kHz → 2 kHz
    writing = subject.record(hand[up], stiffness[: hand.shape[0]][up])
    session = SemgSession(
        pushes, relaxed.emg, contracted.emg,
        perturbation_trial(subject.stiffness_of(relaxed.activations).mean(axis=0), sensor_rng),
        perturbation_trial(subject.stiffness_of(contracted.activations).mean(axis=0), sensor_rng),
        np.asarray(subject.signs_, dtype=float), writing.emg)
    return session, writing.stiffness[::step]


def _steady_mean(emg: Signal) -> np.ndarray:
    return envelope(emg, lowpass_hz=10.0)[int(round(SETTLE_S * emg.rate_hz)):].mean(axis=0)


def estimate_stiffness(session: SemgSession) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The endpoint stiffness estimate K̂ (T, 3) N/m at 1 kHz (clipped to :data:`SEMG_RANGE`) from the session
    alone, and the calibration: ``rest`` and ``contracted`` (3,) N/m from the perturbations, ``indicator``
    p̂ (T, 3)."""
    E = np.array([_steady_mean(emg) for emg, _ in session.pushes])
    F = np.array([force[int(round(SETTLE_S * emg.rate_hz)):].mean(axis=0) for emg, force in session.pushes])
    model = IncrementalStiffness(signs=session.signs).fit(E, F)
    relaxed, contracted = _steady_mean(session.relaxed), _steady_mean(session.contracted)
    span = model.predict(np.vstack([relaxed, contracted]))[1]
    if np.any(span <= 0):
        raise ValueError(f"calibration: the co-contracted trial shows no more stiffness than the relaxed one "
                         f"(span {span.tolist()}); record it again")
    rest = np.diag(endpoint_stiffness_from_perturbations(*session.relaxed_perturbation))
    full = np.diag(endpoint_stiffness_from_perturbations(*session.contracted_perturbation))
    env = envelope(session.writing, lowpass_hz=5.0, zero_phase=True)
    step = int(round(session.writing.rate_hz / 1000.0))
    indicator = model.predict(np.vstack([relaxed, env]))[1:][::step] / span
    estimate = rest + indicator * (full - rest)
    return np.clip(estimate, *SEMG_RANGE), {"rest": rest, "contracted": full, "indicator": indicator}


# ---------------------------------------------------------------- the replays
def _normal_force(rollout: Rollout) -> np.ndarray:
    sos = sps.butter(2, FORCE_LOWPASS_HZ, fs=1000.0, output="sos")
    return np.maximum(sps.sosfiltfilt(sos, np.maximum(rollout.wrench[:, 2], 0.0)), 0.0)


def hand_force(arm: Any, rollout: Rollout) -> np.ndarray:
    """The force (T, 3) N the demonstrator's hand applied to the endpoint, as the robot measures it: the external
    wrench from its recorded joint torques and its own dynamic model, ``J^{+T} (M(q) q̈ + C(q, q̇) q̇ + G(q) − τ)``
    (q̈ differentiated from the recorded q̇), minus the contact wrench the pen's force sensor read; low-passed at
    :data:`FORCE_LOWPASS_HZ`, zero phase. The model leaves out the joints' passive damping, so the estimate
    carries that error."""
    qdd = np.gradient(rollout.qd, rollout.t, axis=0)
    external = np.empty((rollout.t.size, 6))
    for k in range(rollout.t.size):
        tau = arm.inverse_dynamics(rollout.q[k], rollout.qd[k], qdd[k]) - rollout.tau_applied[k]
        external[k] = np.linalg.lstsq(arm.jacobian(rollout.q[k]).T, tau, rcond=None)[0]
    sos = sps.butter(2, FORCE_LOWPASS_HZ, fs=1000.0, output="sos")
    return sps.sosfiltfilt(sos, external[:, :3] - rollout.wrench[:, :3], axis=0)


def reference_from_recording(x: np.ndarray, force: np.ndarray, stiffness: np.ndarray, sigma: float = SIGMA) -> np.ndarray:
    """The equilibrium path (T, 3) m rebuilt from the recording: ``x̂_v = x + e`` with the recorded pen path ``x``
    (T, 3) m, where the offset e solves ``K̂ e + σ √K̂ ė = F_h`` per axis (backward Euler at 1 kHz): the reference
    on which the replay's impedance (stiffness K̂ (T, 3) N/m, damping σ √K̂) applies the hand's measured force
    ``F_h`` (T, 3) N while the pen moves as recorded."""
    x, force, stiffness = (np.asarray(a, dtype=float) for a in (x, force, stiffness))
    damping_dt = sigma * np.sqrt(stiffness) * 1000.0
    offset = np.empty_like(force)
    offset[0] = force[0] / stiffness[0]
    for k in range(1, force.shape[0]):
        offset[k] = (force[k] + damping_dt[k] * offset[k - 1]) / (stiffness[k] + damping_dt[k])
    return x + offset


def replay(scene: WritingScene, q0: np.ndarray, path: np.ndarray, stiffness: np.ndarray | float) -> Rollout:
    """Baxter writes along ``path`` (T, 3) m at 1 kHz from the posture ``q0`` with endpoint ``stiffness``
    (N/m: a constant, or (T, 3) per step)."""
    arm = scene.arms[scene.primary]
    t = np.arange(path.shape[0]) / 1000.0
    velocity = np.gradient(path, t, axis=0)
    varying = np.ndim(stiffness) == 2
    robot = TaskImpedance(arm, stiffness=np.full(3, float(stiffness)) if not varying else stiffness[0], sigma=SIGMA)
    sim = Simulation(scene)
    sim.reset(q0)
    last = path.shape[0] - 1

    def reference(time: float) -> Reference:
        k = min(int(round(time * 1000.0)), last)
        k_task = None if not varying else np.r_[stiffness[min(k, stiffness.shape[0] - 1)], robot.orientation_stiffness]
        return Reference(x=_pose(scene, path[k]), xd=velocity[k], stiffness=k_task)

    return run_controller(sim, robot, reference, path.shape[0] / 1000.0, reset=False)


def _strokes(on: np.ndarray) -> list[slice]:
    """The runs of ``on`` (T,) bool, gaps shorter than the scene's :data:`LIFT_GAP_S` bridged."""
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    runs = [[a, b] for a, b in zip(edges[::2], edges[1::2])]
    merged: list[list[int]] = []
    for a, b in runs:
        if merged and a - merged[-1][1] < LIFT_GAP_S * 1000.0:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    return [slice(a, b) for a, b in merged]


def score(rollout: Rollout, demo: Rollout, reference_force: np.ndarray, writing: np.ndarray) -> dict[str, Any]:
    """The measured numbers of one replay against the demonstration (same clock, T samples)."""
    n = min(rollout.t.size, demo.t.size)
    force, ref, on = _normal_force(rollout)[:n], reference_force[:n], writing[:n]
    strokes = _strokes(on)
    steady = on.copy()
    for s in strokes:
        steady[s.start:s.start + int(round(TOUCHDOWN_S * 1000.0))] = False
    error = np.linalg.norm(rollout.x[:n, :2] - demo.x[:n, :2], axis=1)[on]
    ratios = [force[s].mean() / ref[s].mean() for s in strokes]
    own = np.array([s.start for s in _strokes(force > CONTACT_N)])
    delays = [(own[np.argmin(np.abs(own - s.start))] - s.start) / 1000.0 for s in strokes] if own.size else [np.nan]
    m = rollout.metrics
    return {
        "force_correlation": _corr(force[on], ref[on]),
        "mean_force_N": float(force[on].mean()),
        "peak_force_N": float(force.max()),
        "rms_force_N": float(np.sqrt(np.mean(force[on] ** 2))),
        "rms_force_difference_N": float(np.sqrt(np.mean((force[on] - ref[on]) ** 2))),
        "steady_force_correlation": _corr(force[steady], ref[steady]),
        "steady_rms_force_difference_N": float(np.sqrt(np.mean((force[steady] - ref[steady]) ** 2))),
        "mean_touchdown_delay_s": float(np.mean(delays)),
        "min_stroke_force_ratio": float(min(ratios)),
        "max_stroke_force_ratio": float(max(ratios)),
        "rms_position_error_m": float(np.sqrt(np.mean(error**2))),
        "peak_position_error_m": float(error.max()),
        "rms_path_error_m": float(m.get("rms_path_error_m", float("nan"))),
        "stroke_count": float(m["stroke_count"]),
        "in_band_fraction": float(m["in_band_fraction"]),
        "saturation_count": int(rollout.saturation_count),
        "success": bool(rollout.success),
    }


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.corrcoef(a, b)[0, 1]) if np.std(a) > 1e-9 and np.std(b) > 1e-9 else 0.0


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    plan_rng, subject_rng, sensor_rng = (np.random.default_rng([seed, k]) for k in range(3))
    scene = WritingScene("baxter")
    plan = writing_plan(scene, plan_rng, pace=PACE["quick" if quick else "full"])
    demo, hand = demonstrate(scene, plan)
    session, realised = record_session(hand, plan.stiffness, subject_rng, sensor_rng)
    # The robot's side: only the recording (pen path, joints and torques, contact force, the sEMG session).
    reference_force = _normal_force(demo)
    writing = reference_force > CONTACT_N
    human_trace = scene.trace[:, :2] - scene.paper_center[:2]
    estimate, calibration = estimate_stiffness(session)
    measured_hand = hand_force(scene.arms[scene.primary], demo)
    reference = reference_from_recording(demo.x, measured_hand, estimate)
    judged = WritingScene("baxter", reference_path=human_trace[::5])
    q0 = demo.q[0]
    rollouts = {"high": replay(judged, q0, reference, STIFFNESS["high"]),
                "low": replay(judged, q0, reference, STIFFNESS["low"]),
                "semg": replay(judged, q0, reference, estimate),
                "recorded_path": replay(judged, q0, demo.x, STIFFNESS["high"])}
    # Scoring: here, and only here, the hidden state is compared with what was estimated from the recording.
    n = reference.shape[0]
    truth, hidden = plan.stiffness[:n], plan.x[:n]
    top = float(scene.paper_center[2])
    contact_only = demo.x[:, 2] - reference_force / estimate[:, 2]  # x − F_contact / K̂, the alternative reference
    rms = lambda e: float(np.sqrt(np.mean(np.square(e))))  # noqa: E731
    measured: dict[str, dict[str, Any]] = {}
    measured["demonstration"] = {
        "mean_force_N": float(reference_force[writing].mean()),
        "peak_force_N": float(reference_force.max()),
        "stroke_count": float(demo.metrics["stroke_count"]),
        "mean_stiffness_z_N_per_m": float(truth[writing, 2].mean()),
        "min_stiffness_z_N_per_m": float(truth[:, 2].min()),
        "max_stiffness_z_N_per_m": float(truth[:, 2].max()),
        "semg_mean_stiffness_z_N_per_m": float(estimate[writing, 2].mean()),
        "semg_stiffness_correlation_z": _corr(estimate[:, 2], truth[:, 2]),
        "semg_stiffness_rms_error_N_per_m": rms(estimate - truth),
        "subject_realisation_rms_error_N_per_m": rms(realised - truth),
        "perturbation_rest_z_N_per_m": float(calibration["rest"][2]),
        "perturbation_contracted_z_N_per_m": float(calibration["contracted"][2]),
        "hand_force_mean_z_N": float(-measured_hand[writing, 2].mean()),
        "hand_force_rms_error_N": rms(measured_hand[writing] - hand[writing]),
        "mean_depth_m": float(np.mean(top - hidden[writing, 2])),
        "reference_depth_rms_error_m": rms(reference[writing, 2] - hidden[writing, 2]),
        "reference_plane_rms_error_m": rms(np.linalg.norm(reference[writing, :2] - hidden[writing, :2], axis=1)),
        "contact_force_reference_depth_rms_error_m": rms(contact_only[writing] - hidden[writing, 2]),
    }
    for name, rollout in rollouts.items():
        measured[name] = score(rollout, demo, reference_force, writing)
    m = measured
    mid = 0.5 * (m["high"]["rms_position_error_m"] + m["low"]["rms_position_error_m"])
    agrees = {
        "semg_force_best_correlated": m["semg"]["force_correlation"] > max(m["high"]["force_correlation"],
                                                                         m["low"]["force_correlation"]),
        "semg_force_closest_to_human": m["semg"]["rms_force_difference_N"] < min(m["high"]["rms_force_difference_N"],
                                                                                 m["low"]["rms_force_difference_N"]),
        "high_stiffness_presses_harder_than_human": m["high"]["min_stroke_force_ratio"] > 1.0,
        "low_stiffness_presses_less_than_human": m["low"]["max_stroke_force_ratio"] < 1.0,
        "low_stiffness_worst_tracking": m["low"]["rms_position_error_m"] > max(m["high"]["rms_position_error_m"],
                                                                             m["semg"]["rms_position_error_m"]),
        "semg_small_position_error": m["semg"]["rms_position_error_m"] < mid,
    }
    return {"measured": measured, "agrees": agrees, "notes": _notes(m, agrees)}


def _notes(m: dict[str, dict[str, Any]], agrees: dict[str, bool]) -> dict[str, str]:
    demo, rec, semg = m["demonstration"], m["recorded_path"], m["semg"]
    literal = ("far less than" if rec["mean_force_N"] < 0.5 * demo["mean_force_N"] else
               "less than" if rec["mean_force_N"] < demo["mean_force_N"] else "not less than")
    notes = {
        "replay_reference": (
            "the replays track x̂_v = x_recorded + e, K̂ e + 2 √K̂ ė = F_h, rebuilt from the recorded pen path and the "
            "hand's force as the robot measures it (joint torques and its dynamic model, minus the pen's contact "
            f"wrench; {demo['hand_force_mean_z_N']:.2f} N downwards on average while writing, "
            f"{demo['hand_force_rms_error_N']:.2f} N RMS from the hand's true force) with the sEMG estimate K̂; the "
            "demonstrator's hidden equilibrium path is not used. The rebuilt path lies "
            f"{1000 * demo['reference_depth_rms_error_m']:.2f} mm (normal) and "
            f"{1000 * demo['reference_plane_rms_error_m']:.2f} mm (in plane) RMS from the hidden one while writing, of a "
            f"mean depth of {1000 * demo['mean_depth_m']:.2f} mm; x − F_contact / K̂ would lie "
            f"{1000 * demo['contact_force_reference_depth_rms_error_m']:.2f} mm from it (the contact force holds the "
            "arm's own touchdown transients). The sEMG replay therefore reproduces the recorded force largely by "
            f"construction (r = {semg['force_correlation']:.2f}, {semg['steady_force_correlation']:.2f} after the "
            f"touchdowns; mean {semg['mean_force_N']:.2f} N against {demo['mean_force_N']:.2f} N), and the "
            "constant-stiffness replays use the same reference. The recorded path itself (the book's literal replay) "
            f"at 800 N/m presses {rec['mean_force_N']:.2f} N on average while writing, {literal} the demonstrator "
            f"({100 * rec['in_band_fraction']:.0f} % of its contact samples in the 0.5–15 N band, "
            f"{rec['stroke_count']:.0f} strokes drawn)"),
        "semg_estimate": (
            "the sEMG estimate (incremental model on the push calibration, on the N/m scale of the perturbation "
            f"measurements: relaxed {demo['perturbation_rest_z_N_per_m']:.0f} N/m, co-contracted "
            f"{demo['perturbation_contracted_z_N_per_m']:.0f} N/m in z) follows the demonstrator's vertical stiffness "
            f"K_h with r = {demo['semg_stiffness_correlation_z']:.3f} (RMS error "
            f"{demo['semg_stiffness_rms_error_N_per_m']:.0f} N/m over x, y, z; while writing "
            f"{demo['semg_mean_stiffness_z_N_per_m']:.0f} N/m on average against K_h's "
            f"{demo['mean_stiffness_z_N_per_m']:.0f} N/m); the simulated subject's muscles realise K_h within "
            f"{demo['subject_realisation_rms_error_N_per_m']:.0f} N/m RMS"),
    }
    summary = "; ".join(
        f"{c}: r = {m[c]['force_correlation']:.2f} ({m[c]['steady_force_correlation']:.2f} after the touchdowns), "
        f"mean force {m[c]['mean_force_N']:.2f} N (per stroke {m[c]['min_stroke_force_ratio']:.2f}–"
        f"{m[c]['max_stroke_force_ratio']:.2f} × the human's), RMS force difference {m[c]['rms_force_difference_N']:.2f} N "
        f"({m[c]['steady_rms_force_difference_N']:.2f} N after the touchdowns), peak {m[c]['peak_force_N']:.1f} N, "
        f"touchdown {1000 * m[c]['mean_touchdown_delay_s']:+.0f} ms from the demonstration's on average, "
        f"RMS position error {1000 * m[c]['rms_position_error_m']:.2f} mm" for c in ("high", "low", "semg"))
    touchdown = (f"; \"after the touchdowns\" leaves out the first {TOUCHDOWN_S:.1f} s of each stroke, where the "
                 f"demonstration's contact force peaks at up to {demo['peak_force_N']:.1f} N")
    for claim, ok in agrees.items():
        if not ok:
            notes[claim] = f"differs from the book (human {demo['mean_force_N']:.2f} N): {summary}{touchdown}"
    return notes
