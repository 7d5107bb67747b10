"""Chapter 3 human–robot–human writing (section 3.7.3, Table 3.3, Figs. 3.27–3.30): a tutor teaches 水 "shui"
to a tutee through Baxter's two arms, in four modes.

**Setup** (:class:`~skilltransfer.sim.scenes.writing.WritingScene` on Baxter). The tutor's hand (a
:class:`~skilltransfer.sim.human.SimulatedHand`: 600 N/m, 40 N·s/m, slow visual correction) moves the
left (leader) arm along the character; the right (follower) arm tracks it in joint space (3.10)
carrying the pen on the paper, and the tutee's hand holds the follower's pen. Four strokes in a 6 cm
box (亅, ㇇, 丿, ㇏), minimum-jerk segments, the pen lifted 1 cm between strokes, the leader's path
3 mm below the mirrored paper so that the follower's pen presses. **Smallest faithful scale**: only
S0, S1 and E1 move (three joints for the pen's three coordinates, the others of both arms locked by
stiff joint impedances, as in the lifting experiment), so the pen tilts by a few degrees while
writing; and the tutor's pen is in free air (the leader carries no paper). The dual-arm loop runs at
1 kHz, about three times faster than real time: ``quick`` writes 水 in 9.4 s, the full run at a
teaching pace in 13.4 s (:data:`PACE`).

**The tutee** does not know the character: an impedance in the paper plane (150 N/m, 12 N·s/m) on the
follower's pen, pulling towards the tutee's own version of each stroke — the vertices displaced by
up to about 1 cm and the stroke followed 0.1–0.2 s late; how badly depends on a seeded skill per
stroke. The *driving force* is what the follower applies to the tutee's hand.

**Modes** (Table 3.3; the book gives no gains, so the chapter's plugging gains are used):

- ``soft``: fixed soft gains [50, 50, 50, 40, 40, 40, 20] N·m/rad, no feedback (the tutor only sees);
- ``rigid``: fixed rigid gains [400, 400, 300, 300, 200, 200, 50] N·m/rad, no feedback;
- ``semg``: the follower's gains from the tutor's co-contraction (:class:`~skilltransfer.sim.human.ReactiveCoContraction`,
  cue: the tutee's error as seen, 0.25 s visual delay; sEMG envelope noise), mapped between the soft
  and the rigid gains (:func:`~skilltransfer.control.indicator_to_stiffness`); the gains are
  :data:`skilltransfer.experiments.plugging.SOFT` and ``RIGID``;
- ``semg_haptic``: as ``semg`` plus the haptic feedback (3.11)–(3.12) on the leader, K_f = 200 N/m:
  the tutor feels the tutee's error (0.1 s haptic delay) and is pulled by it.

Measured per mode (in the paper plane, "writing" = the follower's pen on the paper): the tutee's
tracking error (distance between the tutor's and the tutee's pen, through the leader's kinematics)
— mean, variance, RMS, peak; the follower's pen's mean distance from the pen path the tutor means;
the RMS distance of what the tutee wrote (the pen's trace) from 水;
the driving force (RMS, mean) and the tutor's hand force (RMS); the Pearson correlation between the
magnitudes of the force on the tutor's hand (the leader arm's force, Fig. 3.30) and of the driving
force, and between the tracking error and the driving force (and, to read the feedback, between the
force on the tutor's hand and the tracking error); the follower's mean S1 stiffness.

**Claims**, with every threshold fixed by a convention stated here, not by the run's numbers: the
tracking claims compare the modes (soft worst, rigid best, sEMG + haptic better than sEMG in error
and variance; sEMG "greatly improved" over soft = below the midpoint of the soft and the rigid modes'
errors); "large driving force" = rigid's RMS driving force above both sEMG modes'; the force
correlations use Cohen's (1988) effect sizes: "significant" (sEMG) r ≥ 0.3 (medium), "obvious"
(sEMG + haptic) r ≥ 0.5 (large), and rigid's "low" r is comparative, below both sEMG modes' by
Cohen's q ≥ 0.3 (:data:`MEDIUM_R`, :data:`LARGE_R`, :data:`LOWER_Q`). ``notes`` give the numbers
behind every claim that does not hold, and any explanation in them is conditional on those numbers.

Seeds: the teaching (the tutee's skill and lag) and the tutor's sEMG envelope noise are independent
streams, ``np.random.default_rng([seed, 0])`` and ``[seed, 1]``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..control import LeaderFollower, indicator_to_stiffness
from ..sim import Simulation
from ..sim.human import ReactiveCoContraction, SimulatedHand, envelope_fluctuation
from ..sim.profiles import piecewise_minimum_jerk
from ..sim.scenes.writing import WritingScene, polyline_distance
from ..sim.teleoperation import TeleoperationRollout, teleoperate
from ..teleop.strokes import to_paper
from .plugging import RIGID, SOFT

BOOK = {
    "setup": "Baxter: the tutor's hand holds a pen on the left (leader) arm, the right (follower) arm physically "
             "guides the tutee writing 水 'shui'; two MYO armbands on the tutor measure the muscle activation "
             "indicator alpha(p) and the arm posture",
    "modes": "Table 3.3: I soft (no sEMG, no feedback), II rigid (no sEMG, no feedback), III sEMG (no feedback), "
             "IV sEMG with sEMG stiffness-force feedback",
    "soft": "low gains, visual feedback only: the worst tracking error and tracking error variance",
    "rigid": "high gains: the best tracking and tracking variance, but a low correlation between the leader arm's "
             "(feedback) force and the follower arm's (driving) force; the tutee receives a large force constantly",
    "semg": "tracking greatly improved over the soft mode; a significant correlation between the feedback force "
            "to the tutor and the force driving the tutee",
    "semg_haptic": "the force correlation is obvious; tracking and tracking variance better than in the sEMG mode",
    "numbers": "none: Figs. 3.28–3.30 show the results",
}

MOVE = np.array([0, 1, 3])
"""S0, S1, E1: the joints that write."""
LOCK = np.ones(7, dtype=bool)
LOCK[MOVE] = False
HALF = 0.03
STROKES = (((0.0, 1.0), (0.0, -0.87), (-0.27, -0.63)),
           ((-0.87, 0.33), (-0.27, 0.33), (-0.93, -0.73)),
           ((0.73, 0.53), (0.2, 0.0)),
           ((0.2, 0.07), (0.93, -0.8)))
"""水 in character coordinates (u right, v up, in units of HALF): 亅 vertical hook, ㇇ horizontal–left-falling,
丿 short left-falling, ㇏ right-falling."""
HOVER, DEPTH = 0.01, 0.003
"""Pen height between strokes and the depth of the tutor's path below the paper, m."""
TIMING = {"segment": 0.55, "land": 0.2, "lift": 0.2, "transit": 0.4, "settle": 0.3, "end": 0.4}
"""Durations at pace 1, s."""
PACE = {"quick": 1.4, "full": 2.0}
"""Durations × pace: 水 in 9.4 s (quick) or 13.4 s (full, a teaching pace: about 4 cm/s along a stroke)."""
HAND = (600.0, 40.0, 1500.0)
"""The tutor's hand: stiffness N/m, damping N·s/m, visual correction N/(m·s)."""
TUTEE = (150.0, 12.0)
"""The tutee's hand in the paper plane: stiffness N/m, damping N·s/m."""
TUTEE_ERROR = 0.009
"""Scale of the tutee's misplacement of a stroke's vertices, m (for the least skilled stroke)."""
TUTEE_LAG = (0.1, 0.2)
"""The tutee follows each stroke this late, s (uniform)."""
FEEDBACK = 200.0
"""K_f of the haptic feedback (mode IV), N/m."""
REACTION = {"visual": 0.25, "haptic": 0.1}
"""Reaction delays of the tutor's co-contraction, s."""
BASE, GAIN = 0.15, 90.0
"""The tutor's co-contraction: relaxed level p0 and rise per metre of perceived tutee error."""
MODES = ("soft", "rigid", "semg", "semg_haptic")
MEDIUM_R, LARGE_R = 0.3, 0.5
"""Cohen's (1988) conventional effect sizes of a Pearson r, fixed before any run: the book's "significant" force
correlation (sEMG mode) is read as at least medium (r ≥ 0.3), "obvious" (sEMG + haptic) as large (r ≥ 0.5)."""
LOWER_Q = 0.3
"""The book's "low" correlation of the rigid mode is read comparatively: below both sEMG modes' by at least a
medium difference of correlations, Cohen's q = artanh r₁ − artanh r₂ ≥ 0.3 (the same convention)."""


def _pen_path(strokes: list[np.ndarray], top: float, timing: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Waypoints (N + 1, 3) and durations (N,) of writing ``strokes`` (paper-plane polylines, m)."""
    points = [np.r_[strokes[0][0], top + HOVER]]
    durations = [timing["settle"]]
    points.append(points[0].copy())
    for k, stroke in enumerate(strokes):
        points.append(np.r_[stroke[0], top - DEPTH])
        durations.append(timing["land"])
        for vertex in stroke[1:]:
            points.append(np.r_[vertex, top - DEPTH])
            durations.append(timing["segment"])
        points.append(np.r_[stroke[-1], top + HOVER])
        durations.append(timing["lift"])
        if k + 1 < len(strokes):
            points.append(np.r_[strokes[k + 1][0], top + HOVER])
            durations.append(timing["transit"])
    points.append(points[-1].copy())
    durations.append(timing["end"])
    return np.array(points), np.array(durations)


def _joints_for(arm: Any, q0: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Postures (T, n) putting the pen tip at ``targets`` (T, 3) with only the joints ``MOVE`` (Newton, warm-started)."""
    q = q0.copy()
    out = np.empty((targets.shape[0], q.size))
    for i, target in enumerate(targets):
        for _ in range(50 if i == 0 else 3):
            error = target - arm.fk(q)[:3, 3]
            if np.linalg.norm(error) < 1e-7:
                break
            q[MOVE] += np.linalg.solve(arm.jacobian(q)[:3, MOVE], error)
        out[i] = q
    return out


class Teaching:
    """The character, the tutor's path on the leader and the tutee's own version, at one seed.

    Attributes: ``t`` (T,) s at 200 Hz; ``x_leader``/``xd_leader`` (T, 3) the tutor's intended hand path
    on the leader (m, m/s); ``pen`` (T, 2) the pen path the tutor means on the paper (m); ``tutee``/
    ``tutee_velocity`` (T, 2) the tutee's own version of it (m, m/s); ``strokes`` 水 on the paper, one
    (K_i, 2) polyline per stroke (m); ``q0`` the follower's start posture.
    """

    def __init__(self, scene: WritingScene, pair: LeaderFollower, rng: np.random.Generator, pace: float):
        timing = {k: v * pace for k, v in TIMING.items()}
        centre, top = scene.paper_center, float(scene.paper_center[2])
        self.strokes = [to_paper(HALF * np.asarray(s), centre) for s in STROKES]
        points, durations = _pen_path(self.strokes, top, timing)
        self.duration = float(durations.sum())
        self.t = np.arange(0.0, self.duration + 0.005, 0.005)
        pen = piecewise_minimum_jerk(points, durations, self.t)
        follower, leader = pair.follower.model, pair.leader.model
        q_s = _joints_for(follower, follower.home, pen)
        self.q0 = q_s[0]
        self.x_leader = np.array([leader.fk(pair.mirror * q)[:3, 3] for q in q_s])
        self.xd_leader = np.gradient(self.x_leader, self.t, axis=0)
        self.pen = pen[:, :2]
        # The tutee's version: each stroke's vertices misplaced (by its lack of skill), followed late.
        skill = rng.uniform(0.0, 1.0, len(self.strokes))
        own = [s + TUTEE_ERROR * (1.0 - a) * rng.uniform(-1.0, 1.0, s.shape) for s, a in zip(self.strokes, skill)]
        own_points, _ = _pen_path(own, top, timing)
        lag = rng.uniform(*TUTEE_LAG)
        self.tutee = piecewise_minimum_jerk(own_points[:, :2], durations, np.maximum(self.t - lag, 0.0))
        self.tutee_velocity = np.gradient(self.tutee, self.t, axis=0)

    def at(self, series: np.ndarray, t: float) -> np.ndarray:
        """Linear interpolation of a (T, d) series at time t (s)."""
        u = min(max(t / 0.005, 0.0), self.t.size - 1.0)
        i = min(int(u), self.t.size - 2)
        return series[i] + (u - i) * (series[i + 1] - series[i])

    def path_error(self, trace: np.ndarray) -> float:
        """RMS distance (m) of pen-trace points (K, 2) from the nearest stroke of 水 (nan without a trace)."""
        if trace.shape[0] == 0:
            return float("nan")
        nearest = np.min([polyline_distance(trace, stroke) for stroke in self.strokes], axis=0)
        return float(np.sqrt(np.mean(nearest**2)))


def simulate(mode: str, seed: int, pace: float, fluctuation: np.ndarray) -> tuple[TeleoperationRollout, dict[str, Any]]:
    """One mode; returns the rollout and what the rollout does not hold: ``driving`` (T, 3) N, the force
    on the tutee's hand; ``pen`` (T, 2) m, the follower's pen in the paper plane; ``path_error_m``, the
    trace's RMS distance from 水; ``teaching``."""
    scene = WritingScene("baxter")
    probe = LeaderFollower.baxter(scene.arms["leader"], scene.arms["follower"])
    teaching = Teaching(scene, probe, np.random.default_rng([seed, 0]), pace)
    scene = WritingScene("baxter", initial_q={"follower": teaching.q0, "leader": probe.mirror * teaching.q0})
    sim = Simulation(scene)
    pair = LeaderFollower.baxter(scene.arms["leader"], scene.arms["follower"],
                                 follower_stiffness=RIGID if mode == "rigid" else SOFT,
                                 feedback_stiffness=FEEDBACK if mode == "semg_haptic" else 0.0, lock=LOCK)
    hand = SimulatedHand(lambda t: (teaching.at(teaching.x_leader, t), teaching.at(teaching.xd_leader, t)),
                         stiffness=HAND[0], damping=HAND[1], correction=HAND[2])
    follower = scene.arms["follower"]
    steps = int(round(teaching.duration * 1000))
    driving, pen = np.zeros((steps, 3)), np.zeros((steps, 2))
    tutor = ReactiveCoContraction(base=BASE, gain=GAIN, delay=REACTION["haptic" if mode == "semg_haptic" else "visual"])
    step = {"k": 0}

    def humans(t: float, sim_: Simulation, pair_: LeaderFollower) -> np.ndarray | None:
        """Each step: the tutee's hand on the follower, and (sEMG modes) the follower's K_s from the tutor."""
        k = step["k"]
        step["k"] = k + 1
        state = sim_.state("follower")
        x, v = state.ee_pose[:3, 3], follower.jacobian(state.q)[:3] @ state.qd
        push = np.zeros(3)
        push[:2] = (TUTEE[0] * (teaching.at(teaching.tutee, t) - x[:2])
                    + TUTEE[1] * (teaching.at(teaching.tutee_velocity, t) - v[:2]))
        sim_.apply_wrench(push, arm="follower")
        if k < steps:
            driving[k], pen[k] = -push, x[:2]
        if mode in ("soft", "rigid"):
            return None
        x_s = pair_.follower_in_leader_frame(state)[0]
        seen = float(np.linalg.norm(sim_.state("leader").ee_pose[:2, 3] - x_s[:2]))
        felt = float(np.linalg.norm(pair_.leader.last_force_[:2])) / FEEDBACK
        p = tutor.update(max(seen, felt) if mode == "semg_haptic" else seen)
        K = SOFT.copy()
        K[MOVE] = indicator_to_stiffness(p * (1.0 + fluctuation[k % fluctuation.size]), SOFT[MOVE], RIGID[MOVE]).stiffness[0]
        return K

    rollout = teleoperate(sim, pair, hand, teaching.duration, stiffness=humans)
    sim.apply_wrench(np.zeros(3), arm="follower")
    n = rollout.t.size
    return rollout, {"driving": driving[:n], "pen": pen[:n], "teaching": teaching,
                     "path_error_m": teaching.path_error(scene.trace[:, :2])}


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    if np.std(a) < 1e-12 or np.std(b) < 1e-12:
        return 0.0
    return float(np.corrcoef(a, b)[0, 1])


def score(rollout: TeleoperationRollout, extra: dict[str, Any]) -> dict[str, Any]:
    """The measured numbers of one mode."""
    teaching = extra["teaching"]
    on = np.linalg.norm(rollout.follower_wrench[:, :3], axis=1) > 0.0  # the pen on the paper
    error = np.linalg.norm(rollout.x_leader[:, :2] - rollout.x_follower[:, :2], axis=1)
    intended = np.array([teaching.at(teaching.pen, t) for t in rollout.t])
    off_path = np.linalg.norm(extra["pen"] - intended, axis=1)
    drive = np.linalg.norm(extra["driving"][:, :2], axis=1)
    tutor = np.linalg.norm(rollout.hand_force[:, :2], axis=1)
    return {
        "mean_tracking_error_m": float(error[on].mean()),
        "tracking_error_variance_m2": float(error[on].var()),
        "rms_tracking_error_m": float(np.sqrt(np.mean(error[on] ** 2))),
        "peak_tracking_error_m": float(error.max()),
        "mean_error_from_tutor_path_m": float(off_path[on].mean()),
        "rms_path_error_m": extra["path_error_m"],
        "rms_driving_force_N": float(np.sqrt(np.mean(drive**2))),
        "mean_driving_force_N": float(drive.mean()),
        "rms_tutor_force_N": float(np.sqrt(np.mean(tutor**2))),
        "force_correlation": _corr(tutor, drive),
        "error_force_correlation": _corr(error, drive),
        "tutor_force_error_correlation": _corr(tutor, error),
        "mean_stiffness_S1_Nm_per_rad": float(rollout.stiffness[:, 1].mean()),
        "stroke_count": float(rollout.metrics["stroke_count"]),
        "writing_fraction": float(on.mean()),
        "saturation_count": int(rollout.saturation_count),
    }


def fluctuation_for(seed: int, pace: float) -> np.ndarray:
    """The sEMG envelope noise of the tutor's co-contraction at ``seed`` (its own stream, independent of the
    teaching's)."""
    return envelope_fluctuation(int(30000 * pace), random_state=np.random.default_rng([seed, 1]))


def _q(r1: float, r2: float) -> float:
    """Cohen's q, ``artanh r₁ − artanh r₂``."""
    return float(np.arctanh(np.clip(r1, -0.999999, 0.999999)) - np.arctanh(np.clip(r2, -0.999999, 0.999999)))


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    pace = PACE["quick" if quick else "full"]
    fluctuation = fluctuation_for(seed, pace)
    measured = {mode: score(*simulate(mode, seed, pace, fluctuation)) for mode in MODES}
    m = measured
    err = {k: m[k]["mean_tracking_error_m"] for k in MODES}
    var = {k: m[k]["tracking_error_variance_m2"] for k in MODES}
    corr = {k: m[k]["force_correlation"] for k in MODES}
    others = {k: [o for o in MODES if o != k] for k in MODES}
    agrees = {
        "soft_worst_tracking": err["soft"] > max(err[k] for k in others["soft"]),
        "soft_worst_tracking_variance": var["soft"] > max(var[k] for k in others["soft"]),
        "rigid_best_tracking": err["rigid"] < min(err[k] for k in others["rigid"]),
        "rigid_best_tracking_variance": var["rigid"] < min(var[k] for k in others["rigid"]),
        "rigid_large_driving_force": m["rigid"]["rms_driving_force_N"] > max(m["semg"]["rms_driving_force_N"],
                                                                           m["semg_haptic"]["rms_driving_force_N"]),
        "rigid_low_force_correlation": min(_q(corr["semg"], corr["rigid"]), _q(corr["semg_haptic"], corr["rigid"])) >= LOWER_Q,
        # "greatly improved": the sEMG mode closes more than half of the gap between the soft and the rigid gains' error
        "semg_improves_on_soft": err["semg"] < 0.5 * (err["soft"] + err["rigid"]),
        "semg_significant_force_correlation": corr["semg"] >= MEDIUM_R,
        "semg_haptic_obvious_force_correlation": corr["semg_haptic"] >= LARGE_R,
        "semg_haptic_better_tracking_than_semg": err["semg_haptic"] < err["semg"] and var["semg_haptic"] < var["semg"],
    }
    return {"measured": measured, "agrees": agrees, "notes": _notes(m, agrees)}


def _notes(m: dict[str, dict[str, Any]], agrees: dict[str, bool]) -> dict[str, str]:
    mm = {k: 1000 * m[k]["mean_tracking_error_m"] for k in MODES}
    var = {k: 1e6 * m[k]["tracking_error_variance_m2"] for k in MODES}
    off = {k: 1000 * m[k]["mean_error_from_tutor_path_m"] for k in MODES}
    r = {k: m[k]["force_correlation"] for k in MODES}
    names = {"soft": "soft", "rigid": "rigid", "semg": "sEMG", "semg_haptic": "sEMG + haptic"}
    listing = lambda values, fmt: ", ".join(f"{names[k]} {format(values[k], fmt)}" for k in MODES)  # noqa: E731
    notes = {"scale": "only S0, S1 and E1 write (the other joints of both arms locked), and the tutor's pen writes in "
                      "free air: the smallest setting in which the follower's pen draws the tutor's strokes"}
    for claim, values, unit in (("rigid_best_tracking", mm, "mean tracking error (mm)"),
                                ("rigid_best_tracking_variance", var, "tracking error variance (mm²)")):
        if agrees[claim]:
            continue
        better = [k for k in MODES if k != "rigid" and values[k] <= values["rigid"]]
        text = f"{unit}: {listing(values, '.2f')}; below rigid: {', '.join(names[k] for k in better)}"
        if "semg_haptic" in better:
            closer = off["semg_haptic"] < off["rigid"]
            text += (f". With the haptic feedback the follower's pen is {off['semg_haptic']:.2f} mm from the path the tutor "
                     f"means, against rigid's {off['rigid']:.2f} mm: "
                     + ("the follower is also closer to the tutor's path, so the feedback improves its tracking, not only the "
                        "leader–follower distance" if closer else
                        "the leader–follower distance is smaller although the follower is not closer to the tutor's "
                        "path, i.e. the feedback pulls the leader towards the follower"))
        no_feedback = min(("soft", "rigid", "semg"), key=lambda k: values[k])
        notes[claim] = text + f"; among the modes without feedback the smallest is {names[no_feedback]}'s"
    tutor = {k: m[k]["rms_tutor_force_N"] for k in MODES}
    same = max(tutor[k] for k in ("soft", "rigid", "semg")) - min(tutor[k] for k in ("soft", "rigid", "semg")) \
        <= 1e-6 * tutor["rigid"]
    highest = max(MODES, key=lambda k: r[k])
    laggiest = max(MODES, key=lambda k: mm[k])
    why = (f"force correlation r: {listing(r, '.2f')} (highest: {names[highest]}"
           + (", which also has the largest tracking error" if highest == laggiest else "") + "). "
           + (f"The force on the tutor's hand is the same in soft, rigid and sEMG (RMS {tutor['rigid']:.2f} N): without "
              "feedback the leader does not feel the follower, so only the tutor's own motion shapes it. " if same else
              "The force on the tutor's hand (RMS " + listing(tutor, ".2f") + " N) differs between the modes without "
              "feedback. ")
           + f"With the feedback it follows the leader–follower distance with r = "
             f"{m['semg_haptic']['tutor_force_error_correlation']:.2f}")
    if not agrees["rigid_low_force_correlation"]:
        notes["rigid_low_force_correlation"] = (
            f"rigid's r = {r['rigid']:.2f} is not below both sEMG modes' by Cohen's q ≥ {LOWER_Q}: q = "
            f"{_q(r['semg'], r['rigid']):.2f} against sEMG ({r['semg']:.2f}), {_q(r['semg_haptic'], r['rigid']):.2f} "
            f"against sEMG + haptic ({r['semg_haptic']:.2f}); " + why)
    for claim, mode, bound, word in (("semg_significant_force_correlation", "semg", MEDIUM_R, "medium"),
                                     ("semg_haptic_obvious_force_correlation", "semg_haptic", LARGE_R, "large")):
        if not agrees[claim]:
            notes[claim] = f"r = {r[mode]:.2f} < {bound} (Cohen's {word}); " + why
    for claim in ("soft_worst_tracking", "soft_worst_tracking_variance", "rigid_large_driving_force", "semg_improves_on_soft",
                  "semg_haptic_better_tracking_than_semg"):
        if not agrees[claim]:
            notes[claim] = (f"differs from the book: mean tracking error (mm) {listing(mm, '.2f')}; variance (mm²) "
                            f"{listing(var, '.1f')}; RMS driving force (N) "
                            + listing({k: m[k]['rms_driving_force_N'] for k in MODES}, ".2f"))
    return notes
