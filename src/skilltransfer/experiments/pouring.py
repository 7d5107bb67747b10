"""Chapter 7 pouring (section 7.6.3, Figs. 7.9–7.12): five guided pours learned by the modified DMP, then a second cup.

**Scene**: :class:`~skilltransfer.sim.scenes.pouring.PouringScene` — Baxter's right arm (the follower) holds
a cup of ten particles, upright at (0.65, −0.5, 0) m; two cups stand on the table at (0.65, −0.3) and
(0.65, −0.18) m; a particle leaves over the held cup's lip once the tilt no longer keeps it (the first at
51°, the last at 85°) and lands in the cup under the lip, or is spilled. Both cups are in one world and
``target`` only says which one is scored, so the second-cup runs use a second instance with
``target="second"`` (same layout, same start). **Start posture** (:data:`START_SEED`): as in the book
only s0, e1, w0 and w1 move, so the fixed s1, e0, w2 decide what the four can do. The scene's own start
(made for a wrist-roll, W2, pour) leaves them only a pour with the arm stretched out, where s1 needs
more than its 50 N·m (tried with the cup lifted 10 cm: s1 saturated for 1.2 s and sagged 0.17 rad).
This experiment starts from another posture with the same cup pose (IK from :data:`START_SEED`,
passed as ``initial_q``): the forearm roll w0 then tips the cup towards the cups (+y), s0 carries it
across, e1 and w1 correct, and no joint needs more than 40 % of its torque limit.

**Demonstrations** (:func:`demonstrations`; the tutor's intention, seeded): from the start, *transport*
the cup ``height`` above its start height, tilting it to ``pre_tilt`` with the lip over the first cup
(a minimum-jerk joint blend), then *pour* — tilt to ``end_tilt`` by a minimum-jerk tilt profile with the
lip kept over the cup (the four-joint inverse kinematics of :class:`PourGeometry`) — starting
``overlap_s`` before the transport ends (people do not stop in between), then *hold*. Human variability
per pour (:data:`VARIABILITY`): overall speed and each phase's duration, pre- and end tilt, pour height
and the lip's aim (mm scatter). Kinesthetic recording: the joint angles at 100 Hz (encoders, no noise);
each demonstration is replayed in the scene to check that it pours.

**Learning** (:data:`DMP_PARAMS`): :class:`~skilltransfer.primitives.GMRDMP` — the targets (7.1) of the
five demonstrations pooled, GMM/GMR over (s, f*) (7.2)–(7.7), DMP weights by least squares — with the
book's τ_s = 1 (:data:`TAU`: the rollout at the demonstrations' mean pace, the phase on normalised time),
d1 = 25, d2 = 10 (critical damping, 2√25) and α1 = 8 (the canonical decay α_s). The book's α2 = 8 has no
counterpart in (7.1) or in this DMP (no second canonical system, no goal filter) and is unused. The
number of basis functions and of Gaussians is not in the book (30 and 10 here).

**Reproduction and generalisation.** The DMP's four joints (the others at the start posture) run for the
mean demonstrated duration plus :data:`SETTLE_S` through :func:`~skilltransfer.teleop.playback.replay`,
tracked by :class:`~skilltransfer.control.JointImpedance` with the book's rigid Baxter gains (``RIGID`` of
:mod:`.plugging`), D = 2√K and gravity compensation of the arm alone (the scene tests' controller; the
cup's 0.15 kg is unmodelled).
``reproduction``: the learned goal, first cup. ``generalised``: the goal moved to the four-joint pour
posture over the second cup (the demonstrations' mean end tilt and height), scored on the second cup.
The full run adds ``unmoved_goal`` (the reproduction scored on the second cup), ``goal_sweep_y…`` (the
second cup nearer and farther) and ``generalised_stiff_spring`` (the same learning with the library's
default spring K = 150, D = 2√K, to show what the book's soft d1 = 25 costs).

**Claims** (``agrees``): every replayed demonstration pours into the first cup (≥ 80 %, the scene's
success); the reproduction pours into the first cup (success, ≤ 10 % spilled); it is closer (RMS, on
the normalised clock) to the demonstrations' mean than the demonstrations are on average; the
generalised motion pours into the second cup (success, ≤ 10 % spilled). The last one does not hold
(see ``notes``): the soft spring has not followed the moved goal when the cup pours.

**Structural, not counted** (:data:`STRUCTURAL`, in ``notes``): with the goal moved every joint comes
within :data:`CONVERGED_RAD` of the new goal (rolled out to u = 3) and the difference from the
reproduction moves monotonically towards the goal shift without overshooting it by 5 %. Both follow
from (7.1) being a critically damped linear system whatever was learned, so they are measured and
asserted by the tests, not counted as the book's claims agreeing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import least_squares

from ..control import JointImpedance
from ..data import Demonstration, DemoSet
from ..primitives import GMRDMP
from ..sim.profiles import minimum_jerk
from ..sim.scenes.pouring import PouringScene
from ..teleop.playback import Playback, replay
from .plugging import RIGID

BOOK = {
    "setup": "Baxter; the tutor guides the arm to pour water into a cup on the table (Fig. 7.9), five times; "
             "joints w0, w1, s0 and e1 move, the others are fixed; the joint angles are recorded",
    "dmp": "modified DMP (7.1) learned from the demonstrations: tau_s = 1, l1 = 25, l2 = 10, alpha1 = alpha2 = 8",
    "reproduction": "the four joints' motions are reproduced from the demonstrations, synthesising their features "
                    "(Fig. 7.10), and the robot completes the pouring task (Fig. 7.12(a))",
    "generalisation": "the target is moved to the other cup: every joint converges to the new goal and the profile of "
                      "each reproduction is retained (Fig. 7.11); the robot pours into the other cup (Fig. 7.12(b))",
}

MOVED = ("s0", "e1", "w0", "w1")
"""The joints the tutor moves (the book's w0, w1, s0, e1), in the arm's order."""
START_SEED = np.array([-1.46, 0.88, 0.87, 1.75, 0.54, 0.27, -0.01])
"""IK seed (rad) of the follower's start posture for the scene's start pose of the cup (see the module docstring)."""
N_DEMOS = 5
RATE_HZ = 100.0
"""Recording rate of the demonstrations, Hz."""
DMP_PARAMS = {"formulation": "modified", "K": 25.0, "D": 10.0, "alpha_s": 8.0, "n_basis": 30, "n_components": 10}
"""The book's modified DMP: d1 = K = 25, d2 = D = 10, α1 = α_s = 8; n_basis and n_components are not in the book."""
STIFF_SPRING = {"K": 150.0, "D": None}
"""The library's default spring (critically damped), for the full run's comparison only."""
TAU = 1.0
"""The book's τ_s = 1: the rollout at the demonstrations' own (mean) pace."""
SETTLE_S = 0.5
"""Time the DMP keeps running (and the arm tracking) after the mean demonstrated duration, s."""
NOMINAL = {"transport_s": 1.4, "pour_s": 1.8, "hold_s": 0.6, "overlap_s": 0.3, "pre_tilt_deg": 30.0,
           "end_tilt_deg": 89.0, "height_m": 0.05}
"""The tutor's intended pour: phase durations (s), the tilts (deg) and the lift of the cup above its start (m)."""
VARIABILITY = {"speed": 0.08, "phase": 0.08, "pre_tilt_deg": 3.0, "end_tilt_deg": 1.5, "height_m": 0.008,
               "aim_m": 0.003}
"""Per-pour scatter (standard deviations): log-normal speed and per-phase duration factors, tilts (deg),
height (m) and the lip's aim in x and y (m)."""
END_TILT_RANGE_DEG = (86.0, 91.5)
"""End tilts are kept where the cup is surely empty (the last particle leaves at 85°) and below the
largest tilt at which the nominal posture family is solved."""
POUR_BAND_RAD = (np.deg2rad(51.0), np.deg2rad(85.0))
"""Tilts between which the particles leave the cup (the scene's fill of 0.6)."""
CONVERGED_RAD = 1e-3
"""The DMP has converged to a goal when every joint is this close to it, rad."""
SWEEP_Y = (-0.21, -0.12, -0.06)
"""Second-cup positions (y, m; x = 0.65) of the full run's goal sweep, besides the book's −0.18."""


# ----------------------------------------------------------------------------- geometry
def start_posture() -> dict[str, np.ndarray]:
    """The follower's start posture, ``{arm label: (7,) rad}``: the scene's start pose of the cup, by IK from
    :data:`START_SEED` (an ``initial_q`` for :class:`PouringScene`)."""
    scene = PouringScene()
    result = scene.arms[scene.primary].ik(scene.start_pose, START_SEED, restarts=0)
    if not result.success:
        raise RuntimeError(f"pouring: no start posture near START_SEED ({result})")
    return {scene.primary: result.q}


def make_scene(initial_q: dict[str, np.ndarray], target: str = "first", second_cup: Any = None) -> PouringScene:
    """A pouring scene starting at ``initial_q`` (:func:`start_posture`) that scores the ``target`` cup."""
    options = {} if second_cup is None else {"second_cup": second_cup}
    return PouringScene(target=target, initial_q=initial_q, **options)


class PourGeometry:
    """The held cup as the arm's kinematics see it, and the four-joint pour postures.

    The cup is welded at the tool tip with the orientation it had at the start (upright), so its pose
    follows from FK: ``R_cup = R_tip(q) R_tip(q_start)ᵀ``, centre at the tip; :meth:`cup` gives the lip
    exactly as :meth:`PouringScene.lip <skilltransfer.sim.scenes.pouring.PouringScene.lip>` does, from
    joint angles instead of the simulator.
    """

    def __init__(self, scene: PouringScene):
        self.scene = scene
        self.arm = scene.arms[scene.primary]
        self.start = np.asarray(scene.initial_q[scene.primary], dtype=float)
        names = [name.split("_", 1)[-1] for name in self.arm.joint_names]
        self.moved = np.array([names.index(j) for j in MOVED])
        lo, hi = self.arm.position_limits[self.moved].T
        self.bounds = (lo + 0.02, hi - 0.02)
        self._grip = scene.start_pose[:3, :3].T
        self.start_height = float(scene.start_pose[2, 3])

    def full(self, q4: np.ndarray) -> np.ndarray:
        """Seven joints (..., 7) rad from the moved four (..., 4), the others at the start posture."""
        q4 = np.asarray(q4, dtype=float)
        q = np.broadcast_to(self.start, q4.shape[:-1] + (self.start.size,)).copy()
        q[..., self.moved] = q4
        return q

    def cup(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """The held cup at the seven joints ``q``: centre (3,) m, axis (3,), lip (3,) m and tilt (rad)."""
        pose = self.arm.fk(q)
        rot = pose[:3, :3] @ self._grip
        axis = rot[:, 2]
        down = np.array([0.0, 0.0, -1.0]) + axis[2] * axis
        norm = np.linalg.norm(down)
        down = rot[:, 0] if norm < 1e-9 else down / norm
        centre = pose[:3, 3]
        lip = centre + self.scene.half_height * axis + self.scene.radius * down
        return centre, axis, lip, float(np.arccos(np.clip(axis[2], -1.0, 1.0)))

    def posture(self, aim: np.ndarray, tilt: float, height: float, guess: np.ndarray, check: bool = True) -> np.ndarray:
        """Four joints (4,) rad with the lip above ``aim`` (x, y) m, the cup tilted by ``tilt`` rad and its
        centre ``height`` m above its start; least squares from ``guess`` (4,), whose weak pull picks the
        nearest of the postures the four joints leave. Raises RuntimeError if a target is missed by more
        than 1 mm (or 1 mrad) unless ``check`` is False."""
        z = self.start_height + height

        def residual(x: np.ndarray) -> np.ndarray:
            centre, _, lip, angle = self.cup(self.full(x))
            return np.r_[lip[:2] - aim, angle - tilt, centre[2] - z, 0.01 * (x - guess)]

        x0 = np.clip(guess, self.bounds[0] + 1e-6, self.bounds[1] - 1e-6)
        x = least_squares(residual, x0, bounds=self.bounds, xtol=1e-12, ftol=1e-12).x
        miss = np.abs(residual(x)[:4])
        if check and miss.max() > 1e-3:
            raise RuntimeError(f"pouring: no four-joint posture with the lip over {np.round(aim, 3).tolist()} at tilt "
                               f"{np.rad2deg(tilt):.1f} deg, height {height:.3f} m (residual {miss.round(4).tolist()})")
        return x

    def family(self, aim: np.ndarray, tilts: np.ndarray, height: float, seeds: np.ndarray) -> np.ndarray:
        """Pour postures (n, 4) rad at ``tilts`` (n,) rad, each solved from ``seeds[i]`` (n, 4)."""
        return np.stack([self.posture(aim, tilt, height, seed) for tilt, seed in zip(tilts, seeds, strict=True)])

    def nominal_family(self, aim: np.ndarray, height: float = NOMINAL["height_m"]) -> tuple[np.ndarray, np.ndarray]:
        """Tilts (0.5° apart, 16° to the largest end tilt) and their pour postures (n, 4) over ``aim``.

        Continuation from the start posture: 2° steps of tilt from upright (below 16° the lip is barely
        defined; those steps only lead the solution onto the branch that pours), then 0.5° steps, each
        seeded by the previous solution.
        """
        guess = self.start[self.moved]
        for tilt in np.deg2rad(np.arange(2.0, 16.0, 2.0)):
            guess = self.posture(aim, tilt, height * tilt / np.deg2rad(16.0), guess, check=False)
        tilts = np.deg2rad(np.arange(16.0, END_TILT_RANGE_DEG[1] + 0.25, 0.5))
        postures = np.empty((tilts.size, guess.size))
        for i, tilt in enumerate(tilts):
            guess = postures[i] = self.posture(aim, tilt, height, guess)
        return tilts, postures


# ----------------------------------------------------------------------------- demonstrations
@dataclass(frozen=True)
class Pour:
    """One demonstration: times (T,) s, the moved joints (T, 4) rad and the intention it was drawn from."""

    t: np.ndarray
    q4: np.ndarray
    params: dict[str, float]


def draw(rng: np.random.Generator) -> dict[str, float]:
    """One pour's intention: :data:`NOMINAL` with the scatter of :data:`VARIABILITY`."""
    v = VARIABILITY
    speed = np.exp(rng.normal(0.0, v["speed"]))
    phases = {key: float(NOMINAL[key] * speed * np.exp(rng.normal(0.0, v["phase"])))
              for key in ("transport_s", "pour_s", "hold_s", "overlap_s")}
    return {**phases,
            "pre_tilt_deg": float(NOMINAL["pre_tilt_deg"] + rng.normal(0.0, v["pre_tilt_deg"])),
            "end_tilt_deg": float(np.clip(NOMINAL["end_tilt_deg"] + rng.normal(0.0, v["end_tilt_deg"]),
                                          *END_TILT_RANGE_DEG)),
            "height_m": float(NOMINAL["height_m"] + rng.normal(0.0, v["height_m"])),
            "aim_dx_m": float(rng.normal(0.0, v["aim_m"])), "aim_dy_m": float(rng.normal(0.0, v["aim_m"]))}


def perform(geometry: PourGeometry, params: dict[str, float], cup: np.ndarray,
            nominal: tuple[np.ndarray, np.ndarray]) -> Pour:
    """The joint motion (at :data:`RATE_HZ`) of one intended pour (:func:`draw`) into the cup at ``cup`` (x, y) m;
    ``nominal`` is :meth:`PourGeometry.nominal_family` over that cup (the seeds of this pour's postures)."""
    aim = np.asarray(cup, dtype=float) + [params["aim_dx_m"], params["aim_dy_m"]]
    pre, end = np.deg2rad(params["pre_tilt_deg"]), np.deg2rad(params["end_tilt_deg"])
    tilts = np.linspace(pre, end, int(np.ceil(np.rad2deg(end - pre))) + 1)
    seeds = np.column_stack([np.interp(tilts, nominal[0], column) for column in nominal[1].T])
    along = CubicSpline(tilts, geometry.family(aim, tilts, params["height_m"], seeds), axis=0)
    transport, pour, hold, overlap = (params[k] for k in ("transport_s", "pour_s", "hold_s", "overlap_s"))
    pour_start = transport - overlap
    t = np.arange(0.0, pour_start + pour + hold + 1e-9, 1.0 / RATE_HZ)
    q_start, q_pre = geometry.start[geometry.moved], along(pre)
    tilt = pre + (end - pre) * minimum_jerk((t - pour_start) / pour)
    q4 = q_start + minimum_jerk(t / transport)[:, None] * (q_pre - q_start) + (along(tilt) - q_pre)
    return Pour(t, q4, dict(params))


def demonstrations(geometry: PourGeometry, seed: int = 0, n: int = N_DEMOS) -> list[Pour]:
    """``n`` pours into the scene's first cup, their variability drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    cup = geometry.scene.cups["first"]
    nominal = geometry.nominal_family(cup)
    return [perform(geometry, draw(rng), cup, nominal) for _ in range(n)]


# ----------------------------------------------------------------------------- learning
def learn(pours: list[Pour], seed: int = 0, **spring: Any) -> GMRDMP:
    """The book's modified DMP with the GMR forcing term (7.1)–(7.7) on the moved joints of ``pours``;
    ``spring`` (``K``, ``D``) overrides :data:`DMP_PARAMS`."""
    demos = DemoSet([Demonstration(t=p.t, q=p.q4, name=f"pour{i}", columns={"q": list(MOVED)})
                     for i, p in enumerate(pours)])
    return GMRDMP(random_state=seed, **{**DMP_PARAMS, **spring}).fit(demos, field="q")


def normalised(pours: list[Pour], n: int) -> np.ndarray:
    """The demonstrations on one normalised clock u = linspace(0, 1, n): (n_demos, n, 4) rad."""
    u = np.linspace(0.0, 1.0, n)
    return np.stack([np.column_stack([np.interp(u * p.t[-1], p.t, column) for column in p.q4.T]) for p in pours])


def learning_scores(dmp: GMRDMP, pours: list[Pour]) -> dict[str, float]:
    """The reproduction against the demonstrations' mean on the normalised clock (rad), and their own spread
    (RMS of each demonstration about the mean, rad)."""
    stacked = normalised(pours, 201)
    mean = stacked.mean(axis=0)
    duration = float(dmp.durations_[0])
    reproduction = dmp.rollout(t=np.linspace(0.0, TAU * duration, 201), tau=TAU).x
    error = reproduction - mean
    spread = np.sqrt(np.mean((stacked - mean) ** 2, axis=(1, 2)))
    out = {"rms_to_mean_rad": float(np.sqrt(np.mean(error**2))), "max_to_mean_rad": float(np.abs(error).max()),
           "demo_spread_rms_rad": float(spread.mean()), "demo_spread_max_rad": float(spread.max()),
           "end_to_mean_goal_rad": float(np.abs(reproduction[-1] - mean[-1]).max()),
           "duration_s": duration, "n_basis": float(dmp.n_basis), "n_components": float(dmp.n_components)}
    for j, name in enumerate(MOVED):
        out[f"rms_to_mean_rad_{name}"] = float(np.sqrt(np.mean(error[:, j] ** 2)))
    return out


def dmp_motion(dmp: GMRDMP, goal: np.ndarray | None = None, settle_s: float = SETTLE_S) -> tuple[np.ndarray, np.ndarray]:
    """The DMP's four joints at :data:`RATE_HZ` over the learned duration (τ_s = 1) plus ``settle_s``:
    times (T,) s and positions (T, 4) rad, to ``goal`` (4,) rad or the learned one."""
    t = np.arange(0.0, TAU * float(dmp.durations_[0]) + settle_s + 1e-9, 1.0 / RATE_HZ)
    return t, dmp.rollout(t=t, tau=TAU, goal=goal).x


# ----------------------------------------------------------------------------- reproduction
def controller(geometry: PourGeometry) -> JointImpedance:
    """The scene tests' tracker: the rigid gains, D = 2√K, gravity compensation of the arm alone."""
    return JointImpedance(geometry.arm, stiffness=RIGID, damping="sqrt", ratio=2.0)


def execute(geometry: PourGeometry, t: np.ndarray, q4: np.ndarray, target: str) -> Playback:
    """Run the moved joints ``q4`` (T, 4) rad at times ``t`` (T,) s with ``target`` the scored cup."""
    scene = geometry.scene
    if scene.target != target:
        scene = make_scene({scene.primary: geometry.start}, target, scene.cups["second"])
    return replay((t, geometry.full(q4)), scene, geometry.arm, controller(geometry))


def pour_scores(geometry: PourGeometry, playback: Playback, cup: np.ndarray) -> dict[str, Any]:
    """The scene's fractions and tilts (rad), tracking (rad), and where the lip was while the cup poured
    (horizontal distance from the scored cup's axis, m, over the samples with the tilt in :data:`POUR_BAND_RAD`)."""
    rollout = playback.rollout
    m = rollout.metrics
    cups = [geometry.cup(q) for q in rollout.q[::10]]
    tilts = np.array([c[3] for c in cups])
    lips = np.array([c[2][:2] for c in cups])
    offsets = np.linalg.norm(lips[(tilts >= POUR_BAND_RAD[0]) & (tilts <= POUR_BAND_RAD[1])] - cup, axis=1)
    first = m["first_pour_tilt_rad"]
    return {"poured_fraction": m["poured_fraction"], "wrong_cup_fraction": m["wrong_cup_fraction"],
            "spilled_fraction": m["spilled_fraction"], "remaining_fraction": m["remaining_fraction"],
            "success": bool(rollout.success), "max_tilt_rad": m["max_tilt_rad"],
            "first_pour_tilt_rad": float(first) if np.isfinite(first) else None,
            "lip_offset_pouring_mean_m": float(offsets.mean()) if offsets.size else None,
            "lip_offset_pouring_max_m": float(offsets.max()) if offsets.size else None,
            "tracking_rms_rad": playback.tracking_rms_rad, "tracking_max_rad": playback.tracking_max_rad,
            "saturation_count": int(rollout.saturation_count),
            "velocity_exceeded_count": int(rollout.velocity_exceeded.sum())}


def goal_posture(geometry: PourGeometry, pours: list[Pour], cup: np.ndarray, guess: np.ndarray) -> np.ndarray:
    """The four-joint pour posture (4,) rad over ``cup`` (x, y) m at the demonstrations' mean end tilt and height."""
    tilt = np.deg2rad(np.mean([p.params["end_tilt_deg"] for p in pours]))
    height = float(np.mean([p.params["height_m"] for p in pours]))
    return geometry.posture(np.asarray(cup, dtype=float), tilt, height, guess)


def generalisation_scores(dmp: GMRDMP, new_goal: np.ndarray, window: tuple[float, float]) -> dict[str, float]:
    """The goal-moved rollout against the reproduction, both on the clock of :func:`dmp_motion`.

    ``residual_at_*``: largest |x − g_new| over the joints (rad) at the learned duration (u = 1) and at the
    end of the run (u = 1 + SETTLE_S / duration), also as a fraction of the largest goal shift;
    ``converged_at_u``: the normalised time after which every joint stays within :data:`CONVERGED_RAD` of
    the new goal (rolled out to u = 3); ``overshoot_fraction``: how far the difference generalised −
    reproduction leaves the interval between 0 and each joint's goal shift, relative to the largest shift;
    ``shift_monotone``: whether that difference moves only towards the shift (steps against it below 1e-6
    rad); ``velocity_correlation_min``: the smallest correlation of a joint's velocity with and without the
    moved goal; ``shift_made_at_pour_start``/``_end``: the fraction of its goal shift that the joint with the
    largest shift has made at the normalised times ``window`` (u_start, u_end) when the cup pours.
    """
    duration = TAU * float(dmp.durations_[0])
    goal = dmp.goals_[0]
    shift = new_goal - goal
    scale = float(np.abs(shift).max())
    t, reproduction = dmp_motion(dmp)
    _, generalised = dmp_motion(dmp, new_goal)
    long_t = np.linspace(0.0, 3.0 * duration, 601)
    far = np.abs(dmp.rollout(t=long_t, tau=TAU, goal=new_goal).x - new_goal).max(axis=1) > CONVERGED_RAD
    at = min(int(np.searchsorted(t, duration)), t.size - 1)
    delta = generalised - reproduction
    lo, hi = np.minimum(0.0, shift), np.maximum(0.0, shift)
    overshoot = float(np.maximum(delta - hi, lo - delta).max())
    against = float((-np.sign(shift) * np.diff(delta, axis=0)).max())
    vel_rep, vel_gen = np.gradient(reproduction, t, axis=0), np.gradient(generalised, t, axis=0)
    corr = [float(np.corrcoef(vel_rep[:, j], vel_gen[:, j])[0, 1]) for j in range(shift.size)]
    big = int(np.argmax(np.abs(shift)))
    made = [float(np.interp(u * duration, t, delta[:, big]) / shift[big]) for u in window]
    out = {"goal_shift_max_rad": scale, "shift_made_at_pour_start": made[0], "shift_made_at_pour_end": made[1],
           "residual_at_duration_rad": float(np.abs(generalised[at] - new_goal).max()),
           "residual_at_duration_fraction": float(np.abs(generalised[at] - new_goal).max() / scale),
           "residual_at_end_rad": float(np.abs(generalised[-1] - new_goal).max()),
           "residual_at_end_fraction": float(np.abs(generalised[-1] - new_goal).max() / scale),
           "converged_at_u": float(long_t[np.flatnonzero(far)[-1] + 1] / duration) if far[-1] == 0 else None,
           "overshoot_fraction": max(overshoot, 0.0) / scale,
           "shift_monotone": bool(against < 1e-6),
           "velocity_correlation_min": min(corr)}
    for j, name in enumerate(MOVED):
        out[f"goal_shift_rad_{name}"] = float(shift[j])
    return out


def pour_window(geometry: PourGeometry, pours: list[Pour]) -> tuple[float, float]:
    """When the cup pours: the first and last normalised time (u) at which the demonstrations' mean motion
    tilts the cup within :data:`POUR_BAND_RAD` (the tilts at which the particles leave)."""
    mean = normalised(pours, 201).mean(axis=0)
    tilts = np.array([geometry.cup(q)[3] for q in geometry.full(mean)])
    inside = np.flatnonzero((tilts >= POUR_BAND_RAD[0]) & (tilts <= POUR_BAND_RAD[1]))
    return float(inside[0] / 200), float(inside[-1] / 200)


def _demo_scores(geometry: PourGeometry, pours: list[Pour]) -> dict[str, Any]:
    """The demonstrations' variability, and each replayed in the scene (the tutor's pour)."""
    cup = geometry.scene.cups["first"]
    scores = [pour_scores(geometry, execute(geometry, p.t, p.q4, "first"), cup) for p in pours]
    durations = [float(p.t[-1]) for p in pours]
    ends = [p.params["end_tilt_deg"] for p in pours]
    start, stop = pour_window(geometry, pours)
    return {"count": float(len(pours)), "duration_min_s": min(durations), "duration_max_s": max(durations),
            "end_tilt_min_deg": min(ends), "end_tilt_max_deg": max(ends),
            "pour_window_start_u": start, "pour_window_end_u": stop,
            "poured_fraction_min": min(s["poured_fraction"] for s in scores),
            "poured_fraction_mean": float(np.mean([s["poured_fraction"] for s in scores])),
            "spilled_fraction_max": max(s["spilled_fraction"] for s in scores),
            "tracking_rms_rad_max": max(s["tracking_rms_rad"] for s in scores),
            "all_succeed": bool(all(s["success"] for s in scores))}


def _generalised_pour(geometry: PourGeometry, dmp: GMRDMP, goal: np.ndarray, cup: np.ndarray) -> dict[str, Any]:
    t, q4 = dmp_motion(dmp, goal)
    return pour_scores(geometry, execute(geometry, t, q4, "second"), cup)


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    """Demonstrate (seeded), learn, reproduce into the first cup, generalise to the second.

    ``quick`` leaves out the full run's extra conditions (``unmoved_goal``, ``goal_sweep_y…``,
    ``generalised_stiff_spring``); the book's conditions are the same in both.
    """
    start = start_posture()
    geometry = PourGeometry(make_scene(start, "first"))
    cups = geometry.scene.cups
    pours = demonstrations(geometry, seed)
    dmp = learn(pours, seed)
    measured: dict[str, dict[str, Any]] = {"demonstrations": _demo_scores(geometry, pours),
                                           "learning": learning_scores(dmp, pours)}
    t, reproduced = dmp_motion(dmp)
    measured["reproduction"] = pour_scores(geometry, execute(geometry, t, reproduced, "first"), cups["first"])
    new_goal = goal_posture(geometry, pours, cups["second"], dmp.goals_[0])
    measured["generalised"] = {**_generalised_pour(geometry, dmp, new_goal, cups["second"]),
                               **generalisation_scores(dmp, new_goal, pour_window(geometry, pours))}
    if not quick:
        measured["unmoved_goal"] = pour_scores(geometry, execute(geometry, t, reproduced, "second"), cups["second"])
        for y in SWEEP_Y:
            second = np.array([cups["second"][0], y])
            sweep = PourGeometry(make_scene(start, "second", second))
            goal = goal_posture(sweep, pours, second, new_goal)
            measured[f"goal_sweep_y{y:+.2f}"] = {"cup_distance_m": float(np.linalg.norm(second - cups["first"])),
                                                  **_generalised_pour(sweep, dmp, goal, second)}
        stiff = learn(pours, seed, **STIFF_SPRING)
        measured["generalised_stiff_spring"] = {"K": STIFF_SPRING["K"], "D": float(stiff.damping),
                                                **_generalised_pour(geometry, stiff, new_goal, cups["second"]),
                                                "learning_rms_to_mean_rad": learning_scores(stiff, pours)["rms_to_mean_rad"]}
    m = measured
    rep, gen, learned = m["reproduction"], m["generalised"], m["learning"]
    agrees = {
        "demonstrations_pour_into_the_first_cup": m["demonstrations"]["all_succeed"],
        "reproduction_pours_into_the_first_cup": bool(rep["success"] and rep["spilled_fraction"] <= 0.1),
        "reproduction_tracks_the_demonstrations_mean": learned["rms_to_mean_rad"] < learned["demo_spread_rms_rad"],
        "generalised_motion_pours_into_the_second_cup": bool(gen["success"] and gen["spilled_fraction"] <= 0.1),
    }
    return {"measured": measured, "agrees": agrees, "notes": _notes(measured, agrees)}


STRUCTURAL = ("generalised_joints_converge_to_the_new_goal", "generalised_profile_retained")
"""The book's Fig. 7.11 claims about the goal-moved joint curves. (7.1) is a linear, critically damped system
(d2 = 2√d1) driven by a forcing term that does not depend on the goal, so a moved goal adds to the rollout the
step response of that spring: it converges to the new goal and moves monotonically towards it without
overshoot for any learned forcing term. Measured and reported (``notes``), not counted in ``agrees``."""


def structural(generalised: dict[str, Any]) -> dict[str, bool]:
    """The DMP invariants of :data:`STRUCTURAL` on the measured ``generalised`` entry (the tests assert them)."""
    return {"generalised_joints_converge_to_the_new_goal": generalised["converged_at_u"] is not None,
            "generalised_profile_retained": bool(generalised["overshoot_fraction"] < 0.05 and generalised["shift_monotone"])}


def _notes(m: dict[str, dict[str, Any]], agrees: dict[str, bool]) -> dict[str, str]:
    """Sentences on every claim that does not hold, and on the deviations that shape the numbers."""
    gen, demos = m["generalised"], m["demonstrations"]
    notes = {
        "setup": "simulated, not the book's Baxter: demonstrations are synthetic guided pours (timing, tilt, height and "
                 "aim varied per pour), water is 10 particles leaving a tilted cylinder; the follower starts in a posture "
                 "(same cup pose as the scene's) from which s0, e1, w0, w1 alone can pour without s1 exceeding 50 N·m; "
                 "tau_s = 1 is read as the rollout at the demonstrations' pace (phase on normalised time), alpha2 is "
                 "unused, 30 basis functions and 10 Gaussians are this experiment's choice",
        "convergence": f"the moved goal is reached (every joint within {CONVERGED_RAD} rad) at u = "
                       f"{gen['converged_at_u']} of the demonstrated duration; at u = 1 the joints are still "
                       f"{gen['residual_at_duration_rad']:.3f} rad ({gen['residual_at_duration_fraction']:.0%} of the shift) "
                       "from it: d1 = 25 is a soft spring (natural frequency 5 per duration)",
    }
    if not agrees["generalised_motion_pours_into_the_second_cup"]:
        stiff = m.get("generalised_stiff_spring")
        stiff_text = "" if stiff is None else (
            f"; with the library's default spring K = {stiff['K']:g} (D = 2 sqrt(K)) the same learning pours "
            f"{stiff['poured_fraction']:.0%} into the second cup ({stiff['spilled_fraction']:.0%} spilled)")
        notes["generalised_motion_pours_into_the_second_cup"] = (
            f"the goal moves s0 by {gen['goal_shift_rad_s0']:.3f} rad, but the modified DMP with d1 = 25, d2 = 10 follows "
            f"a moved goal with the lag of a critically damped spring of natural frequency sqrt(d1) = 5 per demonstrated "
            f"duration; the cup pours at u = {demos['pour_window_start_u']:.2f}–{demos['pour_window_end_u']:.2f} of it, "
            f"when s0 has made only {gen['shift_made_at_pour_start']:.0%}–{gen['shift_made_at_pour_end']:.0%} of its "
            "shift, so the "
            f"lip is on average {gen['lip_offset_pouring_mean_m'] * 100:.1f} cm (at most "
            f"{gen['lip_offset_pouring_max_m'] * 100:.1f} cm) from the second cup's axis (its radius is 4 cm) while "
            f"pouring: {gen['poured_fraction']:.0%} lands in it and {gen['spilled_fraction']:.0%} is spilled{stiff_text}")
    holds = structural(gen)
    facts = {"generalised_joints_converge_to_the_new_goal":
             f"every joint is within {CONVERGED_RAD} rad of the moved goal from u = {gen['converged_at_u']}",
             "generalised_profile_retained":
             f"the difference from the reproduction moves towards the goal shift (monotone: {gen['shift_monotone']}) and "
             f"overshoots it by {gen['overshoot_fraction']:.1%}; the velocity profiles correlate at least "
             f"{gen['velocity_correlation_min']:.2f}"}
    for name in STRUCTURAL:
        notes[name] = (f"structural: a DMP invariant, not counted as agreement ({'holds' if holds[name] else 'DOES NOT HOLD'}): "
                       + facts[name])
    if not agrees["reproduction_pours_into_the_first_cup"]:
        rep = m["reproduction"]
        notes["reproduction_pours_into_the_first_cup"] = (
            f"{rep['poured_fraction']:.0%} poured, {rep['spilled_fraction']:.0%} spilled; the lip was on average "
            f"{rep['lip_offset_pouring_mean_m'] * 100:.1f} cm from the cup's axis while pouring")
    if not agrees["reproduction_tracks_the_demonstrations_mean"]:
        learned = m["learning"]
        notes["reproduction_tracks_the_demonstrations_mean"] = (
            f"RMS {learned['rms_to_mean_rad']:.4f} rad from the mean, more than the demonstrations' own spread "
            f"{learned['demo_spread_rms_rad']:.4f} rad")
    return notes
