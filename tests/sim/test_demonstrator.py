"""The simulated multimodal demonstrator (issue #10, item 1): lift-place and water lifting, with sEMG.

Three demonstrations of object 1 and three of object 2 (seed 3) are made once per module and
shared; each is performed in the scene (~1 s of compute for ~9–11 s of task).
"""

import dataclasses

import numpy as np
import pytest
from scipy.stats import pearsonr

from skilltransfer.emg import IncrementalStiffness, envelope
from skilltransfer.sim import demonstrator as demonstrator_module
from skilltransfer.sim.demonstrator import K_MAX, K_MIN, Demonstrator, GroundTruth
from skilltransfer.sim.demonstrator_strategy import P_REST, load_level
from skilltransfer.sim.scenes import make

SEED = 3
G = 9.81


@pytest.fixture(scope="module")
def light():
    demonstrator = Demonstrator(random_state=SEED)
    demos, truths = demonstrator.demonstrate(3, obj=1)
    return demonstrator, demos, truths


@pytest.fixture(scope="module")
def heavy():
    demonstrator = Demonstrator(random_state=SEED)
    demos, truths = demonstrator.demonstrate(3, obj=2)
    return demonstrator, demos, truths


def between(truth: GroundTruth, start: str, end: str) -> np.ndarray:
    """Mask of the samples from the end of phase ``start`` to the end of phase ``end``."""
    ends = dict(zip(truth.phases, truth.phase_ends))
    return (truth.t >= ends[start]) & (truth.t < ends[end])


def approach(truth: GroundTruth) -> np.ndarray:
    return truth.t < dict(zip(truth.phases, truth.phase_ends))["pick"]


def test_the_same_seed_gives_identical_demonstrations(light):
    _, demos, truths = light
    again, again_truth = Demonstrator(random_state=SEED).demonstrate(1, obj=1)
    for name in ("t", "q", "qd", "x", "xd", "force"):
        np.testing.assert_array_equal(getattr(again[0], name), getattr(demos[0], name))
    np.testing.assert_array_equal(again[0].emg.data, demos[0].emg.data)
    np.testing.assert_array_equal(again_truth[0].endpoint_stiffness, truths[0].endpoint_stiffness)


def test_demonstrations_vary_in_timing_and_path(light):
    _, demos, truths = light
    durations = np.array([d.t[-1] for d in demos])
    # Measured 10.69, 8.90, 9.62 s (nominal 9.9 s): speed and per-phase warps differ.
    assert np.ptp(durations) / durations.mean() > 0.05
    assert len({t.speed for t in truths}) == 3
    # Where each demonstration left the tool tip (measured 1.1–4.1 mm apart), and where its hand aimed.
    placed = np.array([d.x[-1] for d in demos])
    gaps = np.linalg.norm(placed[:, None] - placed[None], axis=-1)[np.triu_indices(3, 1)]
    assert np.all(gaps > 5e-4) and np.all(gaps < 0.02)
    aims = np.array([t.intended_x[-1] for t in truths])
    assert np.all(np.linalg.norm(aims[:, None] - aims[None], axis=-1)[np.triu_indices(3, 1)] > 5e-4)


def test_without_variability_every_demonstration_has_the_nominal_timing():
    demos, truths = Demonstrator(variability=0.0, random_state=SEED).demonstrate(2, obj=1)
    assert demos[0].t.size == demos[1].t.size
    np.testing.assert_array_equal(truths[0].intended_x, truths[1].intended_x)
    assert truths[0].speed == 1.0
    # The sEMG still differs: a new recording each time.
    assert not np.array_equal(demos[0].emg.data, demos[1].emg.data)


@pytest.mark.parametrize("which, mass", [("light", 0.83), ("heavy", 1.40)])
def test_every_demonstration_succeeds_in_the_scene(which, mass, request):
    _, demos, truths = request.getfixturevalue(which)
    for demo, truth in zip(demos, truths):
        m = truth.metrics
        assert truth.success
        assert truth.object_mass_kg == mass
        assert m["obstacle_contacts"] == 0 and m["goal_distance_m"] < 0.03
        assert m["peak_height_m"] > 0.18  # over the 18 cm obstacle
        assert demo.meta["attempts"] == truth.attempts >= 1
        assert len(truth.failed_attempts) == truth.attempts - 1


def test_force_is_the_load_on_the_flange(heavy):
    _, demos, truths = heavy
    for demo, truth in zip(demos, truths):
        before = demo.t < truth.grasp_time_s - 0.01
        assert np.all(demo.force[before] == 0.0)
        carrying = between(truth, "lift", "above_goal")
        # Held in the air: the weight pulls the flange down, m·g = 13.7 N, plus the inertia of the carry.
        assert np.median(demo.force[carrying, 2]) == pytest.approx(-1.40 * G, rel=0.1)
        assert np.all(np.abs(demo.force[carrying, :2]) < 3.0)
        assert np.all(demo.force[demo.t > truth.release_time_s + 0.05] == 0.0)


def test_stiffness_is_higher_while_carrying_and_for_the_heavier_object(light, heavy):
    carried = {}
    for which, (_, _, truths) in (("light", light), ("heavy", heavy)):
        levels = []
        for truth in truths:
            carrying = between(truth, "lift", "pre_place")
            reaching = approach(truth)
            assert np.all(truth.co_contraction[reaching] == pytest.approx(P_REST))
            k_carry = truth.endpoint_stiffness[carrying].mean(axis=0)
            k_reach = truth.endpoint_stiffness[reaching].mean(axis=0)
            assert np.all(k_carry > 1.8 * k_reach)  # measured 2.3–2.7× (object 1), 3.3–3.9× (object 2)
            np.testing.assert_allclose(truth.joint_stiffness[reaching], np.tile(K_MIN + (K_MAX - K_MIN) * P_REST, (reaching.sum(), 1)))
            assert np.all(truth.joint_stiffness[carrying].mean(axis=0) > truth.joint_stiffness[reaching].mean(axis=0))
            after = truth.t > truth.phase_ends[-1]
            assert truth.co_contraction[after] == pytest.approx(P_REST)  # relaxed after the release
            levels.append(truth.co_contraction[carrying].max())
        carried[which] = np.array(levels)
    # The carrying level is P_REST + 0.5 / kg (±8 % per demonstration): 0.52 and 0.80 nominal.
    assert carried["light"] == pytest.approx(load_level(0.83), rel=0.09)
    assert carried["heavy"] == pytest.approx(load_level(1.40), rel=0.09)
    assert carried["heavy"].min() > carried["light"].max()


def test_raw_semg_has_the_rate_shape_and_follows_the_effort(heavy):
    _, demos, truths = heavy
    for demo, truth in zip(demos, truths):
        emg = demo.emg
        assert emg.rate_hz == 2000.0 and emg.t0 == 0.0 and emg.n_channels == 8
        assert emg.n_samples == int(np.floor(demo.t[-1] * 2000)) + 1
        step = 20
        power = (emg.data**2).mean(axis=1)[::step][: demo.t.size]
        assert power[between(truth, "lift", "pre_place")].mean() > 2 * power[approach(truth)].mean()


def calibrated(subject):
    """The book's calibration protocol (3.1), shortened: ±X, ±Y, ±Z at 5/10/15 N, one 2 s trial each."""
    trials = subject.calibration_trials(repeats=1, duration_s=2.0)
    E = np.array([envelope(r.emg, lowpass_hz=10.0)[1000:].mean(axis=0) for _, _, r in trials])
    F = np.array([r.force[1000:].mean(axis=0) for _, _, r in trials])
    return IncrementalStiffness(signs=subject.signs_, gain=subject.gain_).fit(E, F)


def test_semg_stiffness_estimate_correlates_with_the_ground_truth(heavy, light):
    rho = {True: [], False: []}
    for demonstrator, demos, truths in (light, heavy):
        estimator = calibrated(demonstrator.subject)
        for demo, truth in zip(demos, truths):
            for zero_phase in rho:
                env = envelope(demo.emg, zero_phase=zero_phase)[::20][: demo.t.size]  # on the 100 Hz grid
                estimate = estimator.predict(env)
                rho[zero_phase] += [pearsonr(estimate[:, j], truth.endpoint_stiffness[:, j]).statistic for j in range(3)]
    # Per axis and demonstration, measured 0.972–0.985 (zero-phase envelope) and 0.970–0.981 (causal).
    assert min(rho[True]) > 0.9 and min(rho[False]) > 0.9


# What a real recording's log knows. Anything else (the object's mass, which with the public stiffness
# strategy gives the true co-contraction; the scene's verdict and measurements; the failed draws) is
# evaluation data and belongs in the GroundTruth. A new key must be added here on purpose.
ALLOWED_META = {"task", "robot", "arm", "object", "rate_hz", "emg_rate_hz", "attempts", "x", "force",
                "orientation_wxyz", "orientation_error_max_rad", "units"}


def test_ground_truth_is_not_in_the_demonstration(light):
    _, demos, truths = light
    for demo in demos:
        assert demo.stiffness is None
        assert set(demo.meta) <= ALLOWED_META
        assert set(demo.meta["units"]) == {"x", "xd", "force", "emg"}
        assert demo.meta["units"]["emg"] == "sEMG (raw, a.u.)"
    assert demonstrator_module.META_KEYS == ALLOWED_META
    for truth in truths:
        assert truth.object_mass_kg == 0.83 and truth.success and truth.metrics["obstacle_contacts"] == 0
        assert truth.failed_attempts == []
    assert truths[0].endpoint_stiffness.shape == (demos[0].t.size, 3)
    assert truths[0].activations.shape == (demos[0].t.size, 8)
    assert demos.meta["task"] == "lift_place"


def test_recorded_states_are_at_100_hz(light):
    _, demos, _ = light
    demo = demos[0]
    assert np.allclose(np.diff(demo.t), 0.01)
    assert demo.q.shape == (demo.t.size, 7) and demo.x.shape == (demo.t.size, 3)
    assert demo.meta["orientation_error_max_rad"] < 0.1  # measured 0.050–0.064 rad: held pointing down
    # x is the tool tip, the follower's forward kinematics of q.
    follower = make("lift_place").arms["follower"]
    np.testing.assert_allclose(follower.fk(demo.q[500])[:3, 3], demo.x[500], atol=1e-9)


def test_a_demonstration_that_keeps_failing_raises():
    with pytest.raises(RuntimeError, match="1 attempts"):
        Demonstrator(max_attempts=1, random_state=SEED).demonstrate(1, obj=1, tolerance=1e-4)


def out_of_reach(monkeypatch, draws: int) -> list:
    """Make the first ``draws`` plans aim 1.5 m above their via points, out of the follower's reach.

    The plan is the real draw (the random stream is consumed as usual) with its via points lifted;
    the follower's IK then really misses the path. Returns the list of plans drawn so far.
    """
    real = demonstrator_module.draw_plan
    plans = []

    def draw(via, start, variability, rng):
        plan = real(via, start, variability, rng)
        if len(plans) < draws:
            points = plan.points.copy()
            points[1:] += [0.0, 0.0, 1.5]
            plan = dataclasses.replace(plan, points=points)
        plans.append(plan)
        return plan

    monkeypatch.setattr(demonstrator_module, "draw_plan", draw)
    return plans


def test_an_unreachable_draw_is_retried(monkeypatch, light):
    plans = out_of_reach(monkeypatch, draws=1)
    demos, truths = Demonstrator(random_state=SEED).demonstrate(1, obj=1)
    assert len(plans) == 2
    truth = truths[0]
    assert truth.success and truth.attempts == 2 == demos[0].meta["attempts"]
    (failure,) = truth.failed_attempts
    assert failure["reason"] == "unreachable" and "IK misses" in failure["message"]
    # The retry is the same person's next draw: the light fixture's second demonstration.
    np.testing.assert_array_equal(demos[0].q, light[1][1].q)


def test_unreachable_draws_count_against_max_attempts(monkeypatch):
    plans = out_of_reach(monkeypatch, draws=10)
    with pytest.raises(RuntimeError, match="2 attempts.*unreachable"):
        Demonstrator(max_attempts=2, random_state=SEED).demonstrate(1, obj=1)
    assert len(plans) == 2


def test_water_lifting_full_bottle():
    demos, truths = Demonstrator("water_lifting", random_state=SEED).demonstrate(1, water_mass=0.5)
    demo, truth = demos[0], truths[0]
    assert truth.success and truth.metrics["tilt_rad"] < 0.15
    assert truth.object_mass_kg == pytest.approx(0.55) and "object_mass_kg" not in demo.meta
    assert truth.co_contraction.max() == pytest.approx(load_level(0.55), rel=0.09)


@pytest.mark.parametrize("option, value, error", [
    ("task", "pouring", ValueError), ("robot", "iiwa", ValueError), ("n_channels", 4, ValueError),
    ("emg_rate_hz", -1.0, ValueError), ("rate_hz", 300.0, ValueError), ("rate_hz", 2000.0, ValueError),
    ("variability", -0.5, ValueError), ("variability", 5.0, ValueError), ("max_attempts", 0, ValueError),
    ("emg_rate_hz", "fast", TypeError)])
def test_bad_arguments_are_named(option, value, error):
    with pytest.raises(error, match=option):
        Demonstrator(**{option: value})


@pytest.mark.parametrize("kwargs, name", [({"n": 0}, "n"), ({"obj": 3}, "obj"), ({"robot": "baxter"}, "robot")])
def test_bad_demonstrate_arguments_are_named(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Demonstrator(random_state=0).demonstrate(**kwargs)


def test_the_recorded_motion_is_the_command_and_the_follower_sags_below_it(light, heavy):
    """x is the leader's (commanded) tip; the measured follower hangs lower while carrying, more so for object 2."""
    sag = {}
    for name, (_, demos, truths) in (("light", light), ("heavy", heavy)):
        drops = []
        for demo, truth in zip(demos, truths):
            np.testing.assert_allclose(demo.x, truth.intended_x, atol=2e-3)  # the IK of the intended path
            carrying = between(truth, "lift", "above_goal")
            drops.append(np.median(demo.x[carrying, 2] - truth.follower_x[carrying, 2]))
            assert np.max(np.abs(demo.x[approach(truth)] - truth.follower_x[approach(truth)])) < 0.03
        sag[name] = np.mean(drops)
    # measured 9.8 mm (0.83 kg) and 12.3 mm (1.40 kg, stiffer strategy) for the first draw at seed 3
    assert 0.005 < sag["light"] < sag["heavy"] < 0.04
