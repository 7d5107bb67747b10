"""Chapter 6 block pushing (section 6.6.2, Table 6.3): Kinect-taught pushes learned by an ELM and replayed.

The book teleoperates Baxter in V-REP with a Kinect to push a building block off a desk, many times,
records the joint angles, interpolates every run to 142 samples of S0, S1, E1, trains an ELM from
time to joint angles and replays its output. Here the scene is
:class:`~skilltransfer.sim.scenes.push_off.PushOffScene` with its 5 cm blocks (the right arm sweeps
the left block off the table's +y edge) and the demonstrations are simulated:

- the nominal push moves S0, S1 and E1 only (the other four joints stay at the scene's start
  posture): IK on those three joints through the flange 1 cm above the table, a 0.22 m sweep along
  +y, 9 cm up, and back to the start; minimum-jerk segments of 1.0, 1.5, 0.5 and 1.0 s;
- each of ``N_DEMOS`` "Kinect" runs has its own duration (±10 %) and a smooth random time warp,
  is recorded at the Kinect's 30 Hz, and carries Kinect-like angle noise: white jitter of 3° plus a
  slow drift of 3° RMS (three random sinusoids of 0.1–0.6 Hz per joint);
- as in the book, every run is interpolated to 142 samples and put on one clock (0..4 s).

The ELMs map time (s) to the three angles (rad), pooled over the runs, with n_hidden = 50 … 300
(``weight_scale`` 10 on the standardised time, so the hidden units' transitions spread over the run),
averaged over several seeds. Two solutions are scored: the book's ``β = H⁺ O`` (pinv, Table 6.3's
method) and a ridge of 1e-2. The pinv MSE falls until the nodes outnumber the 142 distinct time
stamps and then sits at the floor: the runs' variance about their pointwise mean, which no function
of time can go below. There it interpolates that mean, noise included, with output weights of order
1e10 (H has numerical rank ~85 of 300); tracked stiffly, its jitter saturates the shoulder torques
(``replay_pinv_300``). The trajectory replayed is therefore the ridge ELM's with 300 nodes, evaluated
at the 1 kHz control rate and tracked by a :class:`~skilltransfer.control.JointImpedance`
(10 × K_rmax of chapter 5, σ √K damping, σ = 2).

Measured: MSE (rad²) per joint and size against the pooled demonstrations (Table 6.3's quantity), the
floor, and per replay the scene's verdict (left block off the table, right one still on it), block
displacements, tracking error, torque saturations, the largest deviation from the nominal path
between the time stamps and the largest output weight.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..control import JointImpedance
from ..control.protocol import Reference
from ..data import Demonstration, DemoSet
from ..networks import ELM
from ..robots import position_ik_on_joints
from ..sim import Rollout, Simulation
from ..sim import run as simulate
from ..sim.profiles import piecewise_minimum_jerk
from ..sim.scenes import make

BOOK = {
    "setup": "Baxter in V-REP pushes a building block off a desk, taught many times by Kinect teleoperation; "
             "each run interpolated to 142 samples of S0, S1, E1; ELM from time t_i to joint angles q_i",
    "table_6_3_mse": {"neurons": [50, 100, 150, 200, 250, 300],
                      "S0": [0.0122, 0.0088, 0.0081, 0.0079, 0.0079, 0.0079],
                      "S1": [0.0391, 0.0183, 0.0117, 0.0107, 0.0106, 0.0106],
                      "E1": [0.0073, 0.0072, 0.0071, 0.0070, 0.0070, 0.0070]},
    "table_note": "Table 6.3 labels the third joint S2; Fig. 6.18 shows it is E1",
    "replay": "the ELM output sent to the simulated Baxter completes the push autonomously (Fig. 6.19)",
}

JOINTS = ("s0", "s1", "e1")
JOINT_INDEX = [0, 1, 3]
"""Columns of S0, S1, E1 in Baxter's 7 joints."""
SEGMENTS_S = (1.0, 1.5, 0.5, 1.0)
"""Down to the table, sweep along +y, lift, back to the start (s)."""
SWEEP_M, CLEARANCE_M, LIFT_M = 0.22, 0.01, 0.09
N_SAMPLES, N_DEMOS, KINECT_HZ = 142, 10, 30.0
JITTER_DEG, DRIFT_DEG, DURATION_SPREAD = 3.0, 3.0, 0.10
SIZES, QUICK_SIZES = (50, 100, 150, 200, 250, 300), (50, 200, 300)
N_SEEDS, QUICK_SEEDS = 3, 1
WEIGHT_SCALE, RIDGE = 10.0, 1e-2
K_RMAX = np.array([100.0, 90.0, 80.0, 60.0, 30.0, 20.0, 10.0])
"""Chapter 5's K_rmax, N·m/rad; the replay uses 10 × K_rmax."""
PINV_FLOOR = 1.02
"""With 300 nodes the book's (pinv) MSE is within 2 % of the floor."""
LEVEL_FRACTION = 0.25
"""'Levels off from 200': the gain from 200 to 300 nodes is below this fraction of the gain from 50 to 200."""


def nominal_waypoints(scene: Any) -> np.ndarray:
    """(5, 7) joint waypoints of the nominal push: start, down, swept, lifted, start."""
    arm = scene.arms[scene.primary]
    low = scene.start_position + [0.0, 0.0, CLEARANCE_M - (scene.start_position[2] - scene.table.z)]
    swept = low + [0.0, SWEEP_M, 0.0]
    points = [scene.start_q]
    for target in (low, swept, swept + [0.0, 0.0, LIFT_M]):
        points.append(position_ik_on_joints(arm, target, points[-1], JOINT_INDEX))
    points.append(scene.start_q)
    return np.array(points)


def nominal_path(waypoints: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Joint angles (T, 7) at times t (s) along minimum-jerk segments of ``SEGMENTS_S`` (held after the end)."""
    return piecewise_minimum_jerk(waypoints, SEGMENTS_S, t)


def kinect_demonstrations(waypoints: np.ndarray, rng: np.random.Generator, n: int = N_DEMOS) -> DemoSet:
    """``n`` teleoperated runs as the Kinect records them: own duration and pace, 30 Hz, angle noise (rad)."""
    total = float(np.sum(SEGMENTS_S))
    demos = []
    for i in range(n):
        duration = total * (1.0 + DURATION_SPREAD * float(np.clip(rng.standard_normal(), -2.0, 2.0)))
        t = np.arange(0.0, duration, 1.0 / KINECT_HZ)
        u = t / t[-1]
        c = np.clip(rng.normal(0.0, 0.08, 4), -0.2, 0.2)  # Σ|c| < 1: the warp stays monotone
        warp = u + sum(c[j] * np.sin((j + 1) * np.pi * u) / ((j + 1) * np.pi) for j in range(4))
        q = nominal_path(waypoints, warp * total)[:, JOINT_INDEX]
        drift = _drift(rng, t)
        q = q + drift + rng.normal(0.0, np.deg2rad(JITTER_DEG), q.shape)
        demos.append(Demonstration(t=t, q=q, name=f"kinect{i}", columns={"q": list(JOINTS)},
                                   meta={"source": "simulated Kinect teleoperation", "units": {"q": "rad"}}))
    return DemoSet(demos)


def _drift(rng: np.random.Generator, t: np.ndarray) -> np.ndarray:
    """A slow Kinect drift per joint (T, 3): three sinusoids of 0.1–0.6 Hz, about DRIFT_DEG RMS in all."""
    amplitude = np.deg2rad(DRIFT_DEG) * np.sqrt(2.0 / 3.0)
    freq = rng.uniform(0.1, 0.6, (3, 3))
    phase = rng.uniform(0.0, 2 * np.pi, (3, 3))
    return amplitude * np.sin(2 * np.pi * freq[None] * t[:, None, None] + phase[None]).sum(axis=1)


def table_data(demos: DemoSet) -> tuple[np.ndarray, np.ndarray]:
    """The book's processing: every run interpolated to 142 samples on one clock; (142,) times and (n, 142, 3)."""
    clock = np.linspace(0.0, float(np.sum(SEGMENTS_S)), N_SAMPLES)
    return clock, np.stack([d.resample(n_steps=N_SAMPLES).q for d in demos])


def mse_table(clock: np.ndarray, runs: np.ndarray, sizes: tuple[int, ...], seeds: list[int],
              reg: float) -> np.ndarray:
    """MSE (rad²) per size and joint, (len(sizes), 3), of ELMs time → angles on the pooled runs, mean over seeds."""
    X = np.tile(clock, runs.shape[0])
    Y = runs.reshape(-1, runs.shape[2])
    table = np.zeros((len(sizes), Y.shape[1]))
    for i, size in enumerate(sizes):
        for seed in seeds:
            elm = ELM(size, reg=reg, random_state=seed, weight_scale=WEIGHT_SCALE).fit(X, Y)
            table[i] += np.mean((elm.predict(X) - Y) ** 2, axis=0) / len(seeds)
    return table


def replay(scene: Any, model: ELM, duration: float) -> tuple[Rollout, np.ndarray]:
    """Track the ELM's S0, S1, E1 (the other joints at the start posture) for ``duration`` s.

    Returns
    -------
    rollout : Rollout
        The simulation's record (joint states, torques, saturations, the scene's metrics and verdict).
    q_ref : ndarray, shape (T, 7)
        The joint reference tracked (rad), one row per control step of the simulation's timestep.
    """
    arm = scene.arms[scene.primary]
    sim = Simulation(scene)
    dt = sim.timestep
    t = dt * np.arange(int(round(duration / dt)) + 1)
    q = np.tile(scene.start_q, (t.size, 1))
    q[:, JOINT_INDEX] = model.predict(np.minimum(t, float(np.sum(SEGMENTS_S))))
    qd = np.gradient(q, t, axis=0)

    def reference(time: float) -> Reference:
        k = min(int(round(time / dt)), t.size - 1)
        return Reference(q=q[k], qd=qd[k])

    controller = JointImpedance(arm, stiffness=10.0 * K_RMAX, damping="sqrt", ratio=2.0)
    return simulate(sim, controller, reference, duration), q


def _shape(table: np.ndarray, sizes: tuple[int, ...]) -> dict[str, bool]:
    i50, i200, i300 = sizes.index(50), sizes.index(200), sizes.index(300)
    gain_early, gain_late = table[i50] - table[i200], table[i200] - table[i300]
    return {"decreases": bool(np.all(table[i300] < table[i50])),
            "levels_off": bool(np.all(gain_late < LEVEL_FRACTION * gain_early))}


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    """Table 6.3 on simulated Kinect runs and the replay of the 300-node ELM; measured numbers and claims."""
    sizes = QUICK_SIZES if quick else SIZES
    seeds = [seed + k for k in range(QUICK_SEEDS if quick else N_SEEDS)]
    scene = make("push_off", objects="blocks")
    waypoints = nominal_waypoints(scene)
    demos = kinect_demonstrations(waypoints, np.random.default_rng(seed))
    clock, runs = table_data(demos)
    floor = np.mean(np.var(runs, axis=0), axis=0)
    measured: dict[str, dict[str, Any]] = {}
    shapes = {}
    for name, reg in (("pinv", 0.0), ("ridge", RIDGE)):
        table = mse_table(clock, runs, sizes, seeds, reg)
        shapes[name] = _shape(table, sizes)
        measured[f"mse_{name}"] = {f"{joint}_{size}": float(table[i, j]) for i, size in enumerate(sizes)
                                   for j, joint in enumerate(JOINTS)}
        measured[f"mse_{name}"].update({f"{joint}_300_over_floor": float(table[-1, j] / floor[j])
                                        for j, joint in enumerate(JOINTS)})
    measured["floor"] = {f"{joint}_mse": float(floor[j]) for j, joint in enumerate(JOINTS)}
    X, Y = np.tile(clock, runs.shape[0]), runs.reshape(-1, 3)
    fine = np.linspace(0.0, clock[-1], 4001)
    nominal = nominal_path(waypoints, fine)[:, JOINT_INDEX]
    duration = float(np.sum(SEGMENTS_S[:3])) + 0.5 if quick else float(np.sum(SEGMENTS_S)) + 0.5
    for name, reg in (("ridge", RIDGE), ("pinv", 0.0)):
        model = ELM(300, reg=reg, random_state=seed, weight_scale=WEIGHT_SCALE).fit(X, Y)
        rollout, q_ref = replay(scene, model, duration)
        error = rollout.q[:, JOINT_INDEX] - q_ref[: rollout.q.shape[0], JOINT_INDEX]
        measured[f"replay_{name}_300"] = {
            "success": bool(rollout.success),
            "left_block_displacement_m": float(rollout.metrics["left_displacement_m"]),
            "right_block_displacement_m": float(rollout.metrics["right_displacement_m"]),
            "tracking_rms_rad": float(np.sqrt(np.mean(error**2))),
            "saturations": int(rollout.saturation_count),
            "duration_s": duration,
            "max_deviation_from_nominal_deg": float(np.rad2deg(np.abs(model.predict(fine) - nominal).max())),
            "max_output_weight": float(np.abs(model.output_weights_).max()),
        }
    ridge = measured["replay_ridge_300"]
    agrees = {
        "mse_decreases_50_to_300_every_joint": shapes["pinv"]["decreases"],
        "mse_levels_off_from_200": shapes["pinv"]["levels_off"],
        "mse_300_at_the_demonstrations_floor": bool(all(measured["mse_pinv"][f"{j}_300_over_floor"] < PINV_FLOOR
                                                        for j in JOINTS)),
        "ridge_mse_decreases_50_to_300_every_joint": shapes["ridge"]["decreases"],
        "replay_pushes_the_block_off": bool(ridge["success"] and ridge["saturations"] == 0),
    }
    notes = {
        "sizes": list(sizes), "seeds": seeds, "demonstrations": len(demos),
        "samples_pooled": int(Y.shape[0]), "weight_scale": WEIGHT_SCALE, "ridge": RIDGE,
        "reading": "MSE in rad² against the pooled 142-sample runs; the floor is their variance about the "
                   "pointwise mean, which no function of time can beat",
    }
    return {"measured": measured, "agrees": agrees, "notes": notes}
