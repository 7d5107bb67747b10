"""Chapter 5 pushing two objects (section 5.5.3, Table 5.3): sEMG stiffness and force, together and apart.

Demonstrations (simulated, seeded; 15 as in the book, 5 in quick mode), kinesthetic as in the book's
Fig. 5.11: the demonstrator's hand holds the robot's endpoint (:class:`~skilltransfer.sim.human.SimulatedHand`,
an impedance ``K_h (x_h − x) + 2√K_h (ẋ_h − ẋ)`` applied as a wrench) while the robot only holds the
tool down ([π, 0, 0] at 20 N·m/rad, the book's orientation stiffness; translation free) in
:class:`~skilltransfer.sim.scenes.two_objects.TwoObjectsScene`. The hand presses the fixed stapler
(aiming 2.5 cm below its top; the spring stops the tool after 7–8 mm), lifts, moves across and down
behind the free bottle and pushes it 8 cm along +y, 1.5 cm above the table (minimum-jerk segments,
:data:`PHASES`). Human variability: each phase ×U(0.9, 1.1), waypoints jittered by 1 mm,
co-contraction levels ×U(0.9, 1.1). The hand's stiffness is its co-contraction (0.8 pressing, 0.2 in
transit, 0.3 pushing) mapped to [100, 1000] N/m; the robot learns its sEMG estimate
(:func:`~skilltransfer.sim.human.envelope_fluctuation`, 100 Hz): the human–robot stiffness transfer.
Measured in the scene: the endpoint (100 Hz) and the contact force the robot applies (200 Hz, each
sample the mean over its 5 ms); the skill gets the force at the common 100 Hz (pairs averaged), as
the book records all signals at one rate.

The skill: :class:`~skilltransfer.mixtures.multimodal.MultimodalSkill` over [x; ẋ], [x; k] and
[x; F] (the book gives no state counts for this task: 15, 20 and 15, as for button pressing), x the
endpoint (m), k one translational stiffness (N/m) for all three axes.

Reproduction with :class:`~skilltransfer.control.TaskImpedance` (5.14)–(5.19), σ = 2, orientation
[π, 0, 0] at 20 N·m/rad; commands updated at 100 Hz (the demonstration rate, one forward-variable step
each), torques at 1 kHz. x* is integrated as in :mod:`.box_pushing` (forward variable fed x*); k* and
F* come from the stiffness and force HSMMs fed the measured endpoint (:class:`_Retrieval`).
Conditions (Table 5.3, plus one of ours):

- ``semg_force``: k* and the feed-forward F* (condition 1);
- ``semg_only``: k* without F* (condition 2);
- ``force_only``: F* with a constant 1000 N/m, the top of the stiffness range (condition 3);
- ``semg_force_reference_input``: as condition 1 with k*, F* retrieved at x* (the book's wording).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..control import TaskImpedance, indicator_to_stiffness
from ..control.protocol import Reference
from ..data import Demonstration, DemoSet
from ..mixtures.multimodal import MultimodalSkill
from ..sim import Simulation
from ..sim import run as simulate
from ..sim.human import SimulatedHand, envelope_fluctuation
from ..sim.scenes._bodies import TOOL_DOWN
from ..sim.scenes.two_objects import TwoObjectsScene
from .box_pushing import RATE_HZ, SIGMA, PhasePlan, Sensor, ensemble_rmse, vary

BOOK = {
    "setup": "15 demonstrations; sEMG at 100 Hz, force at 200 Hz; stapler fixed, bottle free; orientation fixed "
             "at [π, 0, 0] with orientation stiffness [20, 20, 20] N·m/rad",
    "semg_force": "condition 1, variable stiffness + force feed-forward: the best performance, smooth, no obvious variance",
    "semg_only": "condition 2, variable stiffness without force: fails to push down the objects (too little force)",
    "force_only": "condition 3, force feed-forward with constant stiffness: succeeds with better position tracking, "
                  "but a large force variance and unstable contact with the free bottle",
}

N_DEMOS, N_DEMOS_QUICK = 15, 5
STATES = (15, 20, 15)
K_MIN, K_MAX = 100.0, 1000.0
"""Translational stiffness range of the hand and of the robot, N/m."""
ORIENTATION_STIFFNESS = 20.0
PHASES = (0.8, 0.3, 0.5, 0.9, 0.9, 2.0, 0.5)
"""Press down, hold, lift, move beside the bottle, lower behind it, push, stop; s."""
CO_CONTRACTION = (0.2, 0.8, 0.8, 0.2, 0.2, 0.2, 0.3, 0.3)
"""p at each waypoint (start, pressed, end of hold, lifted, over, behind, pushed, stopped)."""
PRESS_INTENT, PUSH_HEIGHT, PUSH_TRAVEL, JITTER = 0.025, 0.015, 0.08, 0.001
"""How far below the stapler's top the hand aims, the tool's height above the table while pushing, how
far it pushes the bottle, waypoint jitter; m."""
FORCE_RATE_HZ = 200.0
CONDITIONS = ("semg_force", "semg_only", "force_only", "semg_force_reference_input")
CONTACT_N = 0.2
"""Push force above which the tool counts as touching the bottle, N."""
LARGE = 1.5
"""How many times condition 1's push-force spread counts as the book's "large variance"."""


def waypoints(scene: TwoObjectsScene) -> np.ndarray:
    """The hand's nominal path (8, 3), m: press, lift, across at the start's height, down behind the bottle,
    push, stop."""
    above = scene.start_position
    pressed = above - [0.0, 0.0, 2 * 0.01 + PRESS_INTENT]  # the start leaves 2 cm to the stapler's top
    start = scene.push_start + [0.0, 0.0, PUSH_HEIGHT - 0.01]  # push_start is 1 cm above the table
    behind = start - 0.03 * scene.axis
    pushed = start + PUSH_TRAVEL * scene.axis
    over = np.array([behind[0], behind[1], above[2]])
    return np.array([above, pressed, pressed, above, over, behind, pushed, pushed])


def at_rate(force_200hz: list[np.ndarray], n: int) -> np.ndarray:
    """The 200 Hz force as ``n`` samples at 100 Hz (consecutive pairs averaged), (n, 3)."""
    f = np.array(force_200hz[: 2 * n])
    return 0.5 * (f[0::2] + f[1::2])


def demonstrate(scene: TwoObjectsScene, rng: np.random.Generator, seed: int) -> tuple[Demonstration, dict]:
    """One kinesthetic demonstration (see the module docstring).

    Parameters
    ----------
    scene : TwoObjectsScene
    rng : numpy.random.Generator
        Draws this demonstrator's timing, jitter and co-contraction levels.
    seed : int
        Seeds the sEMG envelope noise.

    Returns
    -------
    demo : Demonstration
        At 100 Hz: ``x`` (T, 3) endpoint, m; ``stiffness`` (T, 1) the sEMG estimate, N/m; ``force``
        (T, 3) applied contact force, N.
    record : dict
        ``force_200hz`` (2T, 3) N; ``success`` and ``metrics`` (the scene's).
    """
    arm = scene.arms[scene.primary]
    points = waypoints(scene)
    points[1:] += JITTER * rng.standard_normal(points[1:].shape)
    durations = vary(PHASES, rng)
    plan = PhasePlan(points, durations)
    co = PhasePlan(np.asarray(CO_CONTRACTION)[:, None] * vary(np.ones((len(CO_CONTRACTION), 1)), rng), durations)
    n = int(round(plan.duration * RATE_HZ))
    noise = envelope_fluctuation(n, rate_hz=RATE_HZ, window=40, random_state=seed)
    hand = SimulatedHand(lambda t: plan.at(t), stiffness=K_MIN, damping=SIGMA * np.sqrt(K_MIN))
    sensor, estimate = Sensor(FORCE_RATE_HZ), []

    def human(sim: Simulation, state: Any) -> None:
        p = co.at(state.t)[0][0]
        hand.stiffness = float(indicator_to_stiffness(p, K_MIN, K_MAX).stiffness[0, 0])
        hand.damping = SIGMA * np.sqrt(hand.stiffness)
        sim.apply_wrench(hand.force(state.t, state.ee_pose[:3, 3], arm.jacobian(state.q)[:3] @ state.qd))
        sensor(state)
        if len(estimate) < min(n, len(sensor.x)):  # a new 100 Hz sample: the sEMG estimate with it
            estimate.append(indicator_to_stiffness(p * (1.0 + noise[len(estimate)]), K_MIN, K_MAX).stiffness[0])

    compliant = TaskImpedance(arm, stiffness=(0.0, 0.0, 0.0), orientation_stiffness=ORIENTATION_STIFFNESS,
                              sigma=SIGMA, orientation=TOOL_DOWN)
    rollout = simulate(Simulation(scene), compliant, lambda t: Reference(x=plan.at(t)[0]), n / RATE_HZ,
                       callback=human)
    demo = Demonstration(t=np.arange(n) / RATE_HZ, x=np.array(sensor.x[:n]), stiffness=np.array(estimate),
                         force=at_rate(sensor.force, n), meta={"units": {"stiffness": "N/m"}})
    return demo, {"force_200hz": np.array(sensor.force), "success": rollout.success, "metrics": rollout.metrics}


class _Retrieval:
    """k* and F* per 100 Hz update from the stiffness and force HSMMs, fed the *measured* endpoint (5.9)–(5.13).

    They were trained on measured endpoints, so they are asked where the robot is: F* then grows as the
    tool sinks into the stapler, as in the demonstrations. The reference x* stops short of the
    demonstrated press depth (its velocity model slows in contact), so fed x* they would give about
    half the press force (condition ``semg_force_reference_input``).
    """

    def __init__(self, skill: MultimodalSkill):
        self.skill = skill
        self.x_idx = list(range(skill.n_dims_))
        for model in (skill.stiffness_model_, skill.force_model_):
            model.reset(self.x_idx)
        self.stiffness: list[np.ndarray] = []
        self.force: list[np.ndarray] = []

    def update(self, x: np.ndarray) -> None:
        for model, out, floor in ((self.skill.stiffness_model_, self.stiffness, self.skill.stiffness_floor_),
                                  (self.skill.force_model_, self.force, None)):
            value = model.conditional(x, model.update(x), self.x_idx, np.arange(len(self.x_idx), model.means_.shape[1]))
            out.append(value if floor is None else np.maximum(value, floor))


def reproduce(scene: TwoObjectsScene, skill: MultimodalSkill, n_steps: int, condition: str) -> dict[str, Any]:
    """One of Table 5.3's conditions (:data:`CONDITIONS`) in the scene, ``n_steps`` updates of 10 ms.

    Returns the reference ``reference`` (n, 3) m, the measured ``x`` (n, 3) m, ``force`` (n, 3) N and
    ``force_200hz`` (2n, 3) N, the stiffness used ``stiffness`` (n, 1) N/m, and the scene's verdict.
    """
    arm = scene.arms[scene.primary]
    traj = skill.reproduce(scene.start_position, n_steps, dt=1.0 / RATE_HZ)
    sensor, retrieval = Sensor(FORCE_RATE_HZ), _Retrieval(skill)
    from_reference = condition == "semg_force_reference_input"

    def step(sim: Simulation, state: Any) -> None:
        sensor(state)
        if len(retrieval.force) < min(len(sensor.x), n_steps):
            retrieval.update(sensor.x[-1])

    def reference(t: float) -> Reference:  # step() ran first: this update's commands exist
        k = min(int(np.floor(t * RATE_HZ + 1e-9)), n_steps - 1)
        if condition == "force_only":
            stiffness = np.full(3, K_MAX)
        else:
            stiffness = np.repeat(traj.stiffness[k] if from_reference else retrieval.stiffness[k], 3)
        force = None if condition == "semg_only" else traj.force[k] if from_reference else retrieval.force[k]
        return Reference(x=traj.x[k] + traj.xd[k] * (t - k / RATE_HZ), xd=traj.xd[k], stiffness=stiffness, force=force)

    controller = TaskImpedance(arm, orientation_stiffness=ORIENTATION_STIFFNESS, sigma=SIGMA, orientation=TOOL_DOWN)
    rollout = simulate(Simulation(scene), controller, reference, n_steps / RATE_HZ, callback=step)
    k = np.full((n_steps, 1), K_MAX) if condition == "force_only" else \
        traj.stiffness if from_reference else np.array(retrieval.stiffness)
    return {"x": np.array(sensor.x), "stiffness": k, "force": at_rate(sensor.force, n_steps), "reference": traj.x,
            "force_200hz": np.array(sensor.force), "success": rollout.success, "metrics": rollout.metrics,
            "saturations": rollout.saturation_count}


def push_force_stats(force_200hz: np.ndarray) -> dict[str, float]:
    """The bottle contact in the push phase (the second half of the run, where only the bottle is touched):
    standard deviation and mean |change| of the 200 Hz push force (y), and how often the contact broke."""
    fy = force_200hz[force_200hz.shape[0] // 2:, 1]
    touching = fy > CONTACT_N
    on = fy[touching]
    return {"push_force_std_N": float(on.std()) if on.size else 0.0,
            "push_force_change_N": float(np.abs(np.diff(fy)).mean()),
            "bottle_contact_breaks": int(np.count_nonzero(touching[:-1] & ~touching[1:]))}


def score(run_: dict[str, Any], demos: list[Demonstration]) -> dict[str, Any]:
    """The scene's verdict and measurements, RMSEs against the demonstrations, the RMS distance from x*
    (tracking), the bottle contact."""
    m = run_["metrics"]
    return {
        "success": bool(run_["success"]), "stapler_pressed": bool(m["stapler_pressed"]),
        "stapler_depth_m": float(m["stapler_depth_m"]), "stapler_peak_force_N": float(m["stapler_peak_force_N"]),
        "bottle_displacement_m": float(m["bottle_displacement_m"]), "bottle_max_tilt_rad": float(m["bottle_max_tilt_rad"]),
        "bottle_peak_force_N": float(m["bottle_peak_force_N"]),
        "rmse_position_m": ensemble_rmse(run_["x"], [d.x for d in demos]),
        "tracking_rmse_m": float(np.sqrt(np.mean(np.sum((run_["x"] - run_["reference"]) ** 2, axis=1)))),
        "rmse_stiffness_N_per_m": ensemble_rmse(run_["stiffness"], [d.stiffness for d in demos]),
        "rmse_force_N": ensemble_rmse(run_["force"], [d.force for d in demos]),
        **push_force_stats(run_["force_200hz"]),
        "saturation_count": int(run_["saturations"]),
    }


def experiment(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    """Demonstrate (15, or 5 if ``quick``), learn (EM ≤ 100 iterations, 25 if ``quick``), run every condition.

    Returns ``{"demos", "records", "skill", "runs": {condition: ...}}`` (arrays; :func:`summarise` scores them).
    """
    rng = np.random.default_rng(seed)
    scene = TwoObjectsScene()
    pairs = [demonstrate(scene, rng, seed * 1000 + i) for i in range(N_DEMOS_QUICK if quick else N_DEMOS)]
    demos, records = [p[0] for p in pairs], [p[1] for p in pairs]
    skill = MultimodalSkill(*STATES, random_state=seed, max_iter=25 if quick else 100).fit(DemoSet(demos))
    n = int(round(np.mean([d.n_samples for d in demos])))
    runs = {condition: reproduce(scene, skill, n, condition) for condition in CONDITIONS}
    return {"demos": demos, "records": records, "skill": skill, "runs": runs}


def summarise(out: dict[str, Any]) -> dict[str, Any]:
    """``{"measured", "agrees", "notes"}`` (JSON-able) of an :func:`experiment`'s output."""
    demos, records = out["demos"], out["records"]
    m = {name: score(r, demos) for name, r in out["runs"].items()}
    stats = [push_force_stats(r["force_200hz"]) for r in records]
    m["demonstrations"] = {
        "n": len(demos), "success_rate": float(np.mean([r["success"] for r in records])),
        "stapler_depth_m": float(np.mean([r["metrics"]["stapler_depth_m"] for r in records])),
        "stapler_peak_force_N": float(np.mean([r["metrics"]["stapler_peak_force_N"] for r in records])),
        **{key: float(np.mean([s_[key] for s_ in stats])) for key in stats[0]},
    }
    both, semg, force, literal = (m[c] for c in CONDITIONS)
    press = TwoObjectsScene().press_force
    agrees = {
        "demonstrations_succeed": m["demonstrations"]["success_rate"] == 1.0,
        "semg_force_succeeds": both["success"],
        "semg_only_fails_to_press": not semg["stapler_pressed"] and not semg["success"],
        "semg_only_too_little_force": semg["stapler_peak_force_N"] < press < both["stapler_peak_force_N"],
        "force_only_succeeds": force["success"],
        "force_only_tracks_position_better": force["tracking_rmse_m"] < both["tracking_rmse_m"],
        "force_only_large_force_variance": force["push_force_std_N"] > LARGE * both["push_force_std_N"],
    }
    notes = {
        "demonstrations": "simulated kinesthetic teaching: the stiffness is the sEMG estimate of a modelled "
                          "co-contraction, the force and the endpoint are measured in the scene",
        "states": "the book gives no state counts for this task; 15, 20, 15 as for button pressing",
        "retrieval": "k* and F* from the stiffness and force HSMMs fed the measured endpoint (they were trained "
                     "on measured endpoints). x* stops a few mm short of the demonstrated press depth (its "
                     "velocity model slows in contact); fed x* (semg_force_reference_input) they give less of "
                     f"the press force: force RMSE {literal['rmse_force_N']:.2f} N against {both['rmse_force_N']:.2f} N",
        "semg_only": f"presses the stapler {semg['stapler_depth_m'] * 1000:.1f} mm with "
                     f"{semg['stapler_peak_force_N']:.1f} N: without F* only the stiffness pushes, on x* − x, and x* "
                     "goes no deeper than the demonstrated positions (where the hand's force held the tool, not "
                     f"its path), so the spring balances it before the {press:.0f} N that registers",
        "force_only_large_force_variance": "differs from the book: the constant 1000 N/m tracks better and succeeds, but the bottle "
                      f"contact is no less stable (push-force std {force['push_force_std_N']:.2f} N against "
                      f"{both['push_force_std_N']:.2f} N, contact breaks {force['bottle_contact_breaks']} against "
                      f"{both['bottle_contact_breaks']}): in this scene the bottle is pushed sideways at 1.5 cm "
                      "above the table, its force set by friction and rocking, and the demonstrations' contact "
                      "breaks as often; the book's rigid arm met the free bottle from above (its Fig. 5.15 force "
                      "is along z), which this scene does not model",
        "force_rate": "force recorded at 200 Hz and averaged to the common 100 Hz for learning; the push-force "
                      "statistics use the 200 Hz samples",
    }
    return {"measured": m, "agrees": agrees, "notes": notes}


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    """Run the experiment (EM ≤ 25 iterations if ``quick``, else ≤ 100) and score it."""
    return summarise(experiment(seed, quick))
