"""Chapter 7 pouring (section 7.6.3): five guided pours, the book's modified DMP (d1 25, d2 10, α 8) with GMR
forcing, reproduced into the first cup; the goal moved to the second cup — converges there, but (unlike
the book) pours only part of the water into it, because the soft spring lags the moved goal."""

import json

import numpy as np
import pytest

from skilltransfer.experiments import pouring as po
from skilltransfer.sim import Simulation

EXPECTED = {
    "demonstrations_pour_into_the_first_cup": True,
    "reproduction_pours_into_the_first_cup": True,
    "reproduction_tracks_the_demonstrations_mean": True,
    "generalised_motion_pours_into_the_second_cup": False,  # the book's claim that this simulation does not show
}


@pytest.fixture(scope="module")
def result():
    return po.run(seed=0, quick=True)


@pytest.fixture(scope="module")
def setup():
    """The geometry, the seed-0 demonstrations and the book's DMP learned on them."""
    geometry = po.PourGeometry(po.make_scene(po.start_posture()))
    pours = po.demonstrations(geometry, seed=0)
    return geometry, pours, po.learn(pours, seed=0)


def test_claims_and_notes(result):
    assert result["agrees"] == EXPECTED
    assert set(result["measured"]) == {"demonstrations", "learning", "reproduction", "generalised"}
    note = result["notes"]["generalised_motion_pours_into_the_second_cup"]
    assert "d1 = 25" in note and "spilled" in note
    json.dumps(result, allow_nan=False)  # strict JSON


def test_dmp_invariants_are_measured_not_counted(result):
    """Convergence to a moved goal and a monotone, overshoot-free shift hold for any (7.1) DMP (a critically damped
    linear system): asserted here and reported as structural in ``notes``, not counted among the book's claims."""
    gen = result["measured"]["generalised"]
    assert po.structural(gen) == dict.fromkeys(po.STRUCTURAL, True)
    assert not set(po.STRUCTURAL) & set(result["agrees"])
    for name in po.STRUCTURAL:
        assert result["notes"][name].startswith("structural: a DMP invariant")


def test_reproduction_pours_everything_into_the_first_cup(result):
    rep = result["measured"]["reproduction"]
    assert rep["poured_fraction"] == 1.0 and rep["spilled_fraction"] == 0.0 and rep["wrong_cup_fraction"] == 0.0
    assert rep["remaining_fraction"] == 0.0 and rep["success"]
    # The lip stays within a few mm of the cup's axis while the particles leave (the cup's radius is 4 cm).
    assert rep["lip_offset_pouring_max_m"] < 0.01
    # The first particle leaves at 51° (the scene's geometry), the cup ends past 85° (empty).
    assert rep["first_pour_tilt_rad"] == pytest.approx(np.deg2rad(50.9), abs=0.01)
    assert np.deg2rad(86.0) < rep["max_tilt_rad"] < np.deg2rad(92.0)
    # Rigid gains on this posture: millirad tracking, no torque clipped, no joint too fast.
    assert rep["tracking_rms_rad"] < 0.005 and rep["saturation_count"] == 0 and rep["velocity_exceeded_count"] == 0


def test_reproduction_lies_closer_to_the_mean_than_the_demonstrations(result):
    learned, demos = result["measured"]["learning"], result["measured"]["demonstrations"]
    assert learned["rms_to_mean_rad"] < 0.7 * learned["demo_spread_rms_rad"]
    assert 0.01 < learned["demo_spread_rms_rad"] < 0.05  # human variability of a few hundredths of a rad
    assert learned["max_to_mean_rad"] < 0.1 and learned["end_to_mean_goal_rad"] < 0.01
    assert demos["duration_min_s"] < learned["duration_s"] < demos["duration_max_s"]
    assert demos["all_succeed"] and demos["poured_fraction_min"] == 1.0 and demos["tracking_rms_rad_max"] < 0.005


def test_moved_goal_converges_without_overshoot_but_lags_while_pouring(result):
    gen = result["measured"]["generalised"]
    # The second cup is 12 cm further along y: mostly s0 turns (0.21 rad), the other joints by < 0.03 rad.
    assert gen["goal_shift_max_rad"] == pytest.approx(gen["goal_shift_rad_s0"]) and 0.15 < gen["goal_shift_rad_s0"] < 0.3
    assert max(abs(gen[f"goal_shift_rad_{j}"]) for j in ("e1", "w0", "w1")) < 0.03
    assert gen["overshoot_fraction"] == 0.0 and gen["shift_monotone"]
    assert gen["converged_at_u"] is not None and 1.0 < gen["converged_at_u"] < 3.0
    assert gen["residual_at_end_rad"] < gen["residual_at_duration_rad"] < 0.15 * gen["goal_shift_max_rad"]
    # While the cup pours s0 has made well under all of its shift: the lip is centimetres off the axis...
    assert gen["shift_made_at_pour_start"] < gen["shift_made_at_pour_end"] < 0.9
    assert 0.02 < gen["lip_offset_pouring_mean_m"] < 0.06
    # ... so part of the water misses the second cup; none goes to the first, none stays in the held cup.
    assert 0.2 <= gen["poured_fraction"] < 0.8 and not gen["success"]
    assert gen["poured_fraction"] + gen["spilled_fraction"] == pytest.approx(1.0) and gen["wrong_cup_fraction"] == 0.0
    assert gen["saturation_count"] == 0


def test_a_stiffer_spring_makes_the_moved_goal_before_the_pour(setup):
    """The lag is the book's d1 = 25: the same learning with K = 150 has made almost all the shift in time."""
    geometry, pours, dmp = setup
    goal = po.goal_posture(geometry, pours, geometry.scene.cups["second"], dmp.goals_[0])
    window = po.pour_window(geometry, pours)
    soft = po.generalisation_scores(dmp, goal, window)
    stiff = po.generalisation_scores(po.learn(pours, 0, **po.STIFF_SPRING), goal, window)
    assert soft["shift_made_at_pour_start"] < 0.7 < 0.9 < stiff["shift_made_at_pour_start"]  # measured 0.60, 0.92
    assert stiff["converged_at_u"] < soft["converged_at_u"]


def test_the_run_is_deterministic_and_the_seed_matters(result):
    assert po.run(seed=0, quick=True) == result
    other = po.demonstrations(po.PourGeometry(po.make_scene(po.start_posture())), seed=1)
    assert not np.allclose(other[0].q4[:50], po.demonstrations(po.PourGeometry(po.make_scene(po.start_posture())),
                                                                  seed=0)[0].q4[:50])


def test_demonstrations_vary_like_a_person_and_pour_over_the_cup(setup):
    geometry, pours, _ = setup
    assert len(pours) == po.N_DEMOS
    durations = [p.t[-1] for p in pours]
    assert np.ptp(durations) > 0.1  # timing varies
    assert np.ptp([p.params["end_tilt_deg"] for p in pours]) > 1.0  # amplitude varies
    cup = geometry.scene.cups["first"]
    for p in pours:
        assert np.allclose(p.q4[0], geometry.start[geometry.moved])  # from the start posture
        assert np.allclose(np.diff(p.t), 1.0 / po.RATE_HZ)
        centre, _, lip, tilt = geometry.cup(geometry.full(p.q4[-1]))
        assert np.linalg.norm(lip[:2] - cup) < 0.015  # the aim's scatter is 3 mm
        assert tilt == pytest.approx(np.deg2rad(p.params["end_tilt_deg"]), abs=1e-3)
        assert centre[2] - geometry.start_height == pytest.approx(p.params["height_m"], abs=1e-3)
        # Nothing leaves the cup before the pour: below 51° while the lip is far from the cup.
        tilts = np.array([geometry.cup(q)[3] for q in geometry.full(p.q4[::10])])
        lips = np.array([geometry.cup(q)[2][:2] for q in geometry.full(p.q4[::10])])
        assert np.all(np.linalg.norm(lips[tilts > np.deg2rad(50.0)] - cup, axis=1) < 0.015)
    # Only s0, e1, w0, w1 move; the full posture keeps s1, e0, w2 where they started.
    q = geometry.full(pours[0].q4)
    held = [i for i in range(7) if i not in geometry.moved]
    assert np.array_equal(q[:, held], np.broadcast_to(geometry.start[held], (q.shape[0], 3)))


def test_geometry_lip_is_the_scenes_lip(setup):
    geometry, _, _ = setup
    tilts, family = geometry.nominal_family(geometry.scene.cups["first"])
    sim = Simulation(geometry.scene)
    for k in (0, 70, tilts.size - 1):
        q = geometry.full(family[k])
        sim.reset({geometry.scene.primary: q})
        _, _, lip, tilt = geometry.cup(q)
        assert geometry.scene.lip(sim) == pytest.approx(lip, abs=1e-6)
        assert tilt == pytest.approx(tilts[k], abs=1e-3)
        assert np.hypot(*(lip[:2] - geometry.scene.cups["first"])) < 1e-3


def test_start_posture_holds_the_cup_where_the_scene_does_with_light_gravity_loads(setup):
    geometry, pours, _ = setup
    default = po.PouringScene()
    assert geometry.scene.start_pose == pytest.approx(default.start_pose, abs=1e-4)
    arm = geometry.arm
    worst = max(np.abs(arm.with_payload(0.15).gravity(geometry.full(q)) / arm.torque_limits).max()
                for p in pours for q in p.q4[::20])
    assert worst < 0.5  # every joint below half its torque limit with the full cup


def test_unreachable_pour_posture_is_named(setup):
    geometry, _, _ = setup
    with pytest.raises(RuntimeError, match="no four-joint posture"):
        geometry.posture(np.array([1.5, 0.5]), np.deg2rad(60.0), 0.05, geometry.start[geometry.moved])


@pytest.mark.slow
def test_full_run_extras_show_the_lag_grows_with_the_goal_shift(result):
    full = po.run(seed=0, quick=False)
    m = full["measured"]
    assert full["agrees"] == result["agrees"]
    assert all(m[k] == result["measured"][k] for k in result["measured"])  # the book's conditions as in quick
    assert m["unmoved_goal"]["wrong_cup_fraction"] == 1.0  # a goal left in place pours into the first cup
    sweep = sorted((m[k]["cup_distance_m"], m[k]["poured_fraction"]) for k in m if k.startswith("goal_sweep"))
    sweep.append((0.12, m["generalised"]["poured_fraction"]))
    sweep.sort()
    poured = [p for _, p in sweep]
    assert poured[0] == 1.0 and poured[-1] == 0.0 and poured == sorted(poured, reverse=True)
    stiff = m["generalised_stiff_spring"]
    assert stiff["success"] and stiff["spilled_fraction"] == 0.0 and stiff["lip_offset_pouring_max_m"] < 0.02
