"""Chapter 4 pushing boards and cutting (quick runs, seed 0): the book's claims and the measured numbers.

Measured in development (quick, seed 0). Pushing: 2 of the 10 demonstrations pushed the board off
while the robot imitated the tutor; 8 of the 10 single-demonstration DMPs fail (the book: 6; over
seeds 0–9: 4–8, mean 6.1) — 5 pass over the board, 3 stop short, none pushes both — and all 8 succeed
with their goal moved to the fused one; the fused DMP pushes the left board off (27 cm, off at
2.02 s), reaches its goal at step 83 of 100 (τ = 1) and 42 (τ = 0.5, off at 1.00 s); the right
board's goal (S0 −0.79 rad, S1 −0.02, E1 +0.17 from the left one) pushes that board off with the
left one still on (1.6 cm). Cutting: all 10 demonstrations cut the 10 N object; the fused terminal
p is 0.662; the six spatial cuts separate within 1.3 mm of their aim; on the 28 N ± 6 % objects the
reference cuts 0/5 (87–95 % deep), 0.8 3/5 (the book 1/5), 0.9 5/5.
"""

import json
import math

import numpy as np
import pytest

from skilltransfer.data import DemoSet
from skilltransfer.experiments import cutting as cut
from skilltransfer.experiments import pushing_boards as pb
from skilltransfer.sim.scenes.cutting import CuttingScene
from skilltransfer.sim.scenes.push_off import PushOffScene


def _finite(tree, path=""):
    """Every number in a result is finite (None only where a run never got there)."""
    if isinstance(tree, dict):
        for key, value in tree.items():
            _finite(value, f"{path}.{key}")
    elif isinstance(tree, list):
        for i, value in enumerate(tree):
            _finite(value, f"{path}[{i}]")
    elif tree is not None and not isinstance(tree, str):
        assert isinstance(tree, (bool, int, float)), path
        assert math.isfinite(float(tree)), (path, tree)


# ---- pushing boards ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def pushing():
    return pb.run(seed=0, quick=True)


def test_pushing_claims(pushing):
    agrees = pushing["agrees"]
    for claim, holds in agrees.items():
        if claim == "single_dmp_failures_6_of_10":
            assert not holds and "8 of the 10" in pushing["notes"][claim]  # a draw: 8 here, the book 6
        else:
            assert holds, claim
    json.dumps(pushing, allow_nan=False)
    _finite(pushing["measured"])


def test_the_fused_dmp_pushes_the_left_board_off_and_most_single_ones_fail(pushing):
    m = pushing["measured"]
    fused, single = m["fused"], m["single"]
    assert fused["success"] and fused["left_off"] and not fused["right_off"]
    assert fused["left_displacement_m"] > pb.EDGE_TRAVEL_M and fused["right_displacement_m"] < 1e-3
    assert 0.0 < fused["lowest_flange_above_table_m"] < 0.01  # low over the table
    assert fused["saturation_count"] == 0
    assert single["failures"] == 8 and single["both_off"] == 0
    assert sum(single["successes"]) == 10 - single["failures"]
    assert single["failed_rescued_by_fused_goal"] == single["failures"]
    demos = m["demonstrations"]
    # the observers' scores follow the outcome: the successful ones score highest
    assert demos["taught_successes"] == 2
    assert sorted(demos["scores"])[-2:] == [10.0, 10.0] and min(demos["scores"]) >= 1.0
    assert np.isclose(sum(demos["kappa"]), 1.0)
    assert max(demos["kappa"]) > 5 * min(demos["kappa"])


def test_a_failed_single_push_is_too_high_or_too_short(pushing):
    m = pushing["measured"]
    single = m["single"]
    for ok, height, moved in zip(single["successes"], single["lowest_flange_above_table_m"],
                                 single["left_displacement_m"]):
        if not ok:  # passed over the 3 cm board (> 2 cm up) or moved it less than the 7 cm to the edge
            assert height > 0.02 or moved < pb.EDGE_TRAVEL_M, (height, moved)
        else:
            assert height < 0.02 and moved > pb.EDGE_TRAVEL_M


def test_start_goal_and_tau_modulation(pushing):
    m = pushing["measured"]
    for offset in pb.START_OFFSETS_RAD:
        entry = m[f"start_s0_{offset:+.1f}"]
        assert entry["final_goal_error_rad"] < 1e-3 and entry["s0_overshoot_rad"] < 0.01
        assert 80 <= entry["reach_step"] <= 86 and entry["replay_success"]
    new = m["new_goal"]
    assert new["success"] and new["right_off"] and not new["left_off"] and new["left_displacement_m"] < 0.03
    change = np.array(new["goal_change_rad"])
    assert abs(change[0]) > 3 * np.abs(change[1:]).max()  # mostly S0, as the book's [-0.232, -0.088, -0.029]
    assert change[0] < 0 and new["book_goal_change_rad"][0] < 0  # towards −y in both
    assert min(new["shape_correlation"]) > 0.99
    assert m["fused"]["reach_step"] == 83 and m["tau_0.5"]["reach_step"] == 42
    ratio = m["tau_0.5"]["target_off_time_s"] / m["fused"]["target_off_time_s"]
    assert 0.45 < ratio < 0.55  # 1.00 s against 2.02 s


def test_the_book_goal_values_do_not_fit_this_table():
    scene = PushOffScene()
    arm = scene.arms[scene.primary]
    q = scene.start_q.copy()
    q[pb.JOINT_INDEX] = np.array(pb.BOOK["goal_rad"]) * [-1.0, 1.0, 1.0]  # left arm → right arm
    assert arm.fk(q)[2, 3] < scene.table.z - 0.2  # 0.26 m below the table top


def test_pushing_physics_too_high_or_too_short_fails():
    scene = PushOffScene()
    low, end = pb.push_points(scene)
    t = np.linspace(0.0, pb.CLOCK_S, pb.N_STEPS)
    ends = np.cumsum(pb.SEGMENTS_S)
    outcomes = {}
    for name, (dz, sweep) in {"nominal": (0.0, pb.SWEEP_M), "high": (0.03, pb.SWEEP_M), "short": (0.0, 0.10)}.items():
        x = pb.hand_path(scene, t, ends, low + [0, 0, dz], low + [0.0, sweep, dz])
        q3 = pb.three_joint_path(scene, x)
        outcomes[name] = pb.execute(scene, pb.JointReference(scene, t, q3), pb.CLOCK_S + pb.SETTLE_S)
    assert outcomes["nominal"]["success"]
    assert not outcomes["high"]["success"] and outcomes["high"]["left_displacement_m"] < 0.01
    assert not outcomes["short"]["success"] and 0.0 < outcomes["short"]["left_displacement_m"] < pb.EDGE_TRAVEL_M


def test_pushing_is_seeded():
    scene = PushOffScene()
    a = pb.kinect_demonstrations(scene, np.random.default_rng(3), n=2)
    b = pb.kinect_demonstrations(scene, np.random.default_rng(3), n=2)
    c = pb.kinect_demonstrations(scene, np.random.default_rng(4), n=2)
    assert a.equals(b) and not a.equals(c)
    demos = pb.on_one_clock(a, [5.0, 7.0])
    assert all(d.n_samples == pb.N_STEPS for d in demos) and [d.score for d in demos] == [5.0, 7.0]
    dmp = pb.fit_dmp(DemoSet([demos[0]]))
    first, second = pb.replay(scene, dmp), pb.replay(scene, dmp)
    assert first == second


# ---- cutting ------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def cutting():
    return cut.run(seed=0, quick=True)


def test_cutting_claims(cutting):
    for claim, holds in cutting["agrees"].items():
        if claim in ("p_0.8_mostly_fails", "success_counts_0_1_5_of_5"):
            assert not holds and "0, 3, 5 of 5" in cutting["notes"][claim]  # the book 0, 1, 5
        else:
            assert holds, claim
    json.dumps(cutting, allow_nan=False)
    _finite(cutting["measured"])


def test_the_demonstrations_are_scored_cuts(cutting):
    demos = cutting["measured"]["demonstrations"]
    assert demos["separated"] == cut.N_DEMOS
    assert all(9.0 <= s <= 10.0 for s in demos["scores"])  # clean cuts, judging noise only
    assert np.isclose(sum(demos["kappa"]), 1.0) and max(demos["kappa"]) < 0.11
    assert 0.55 < min(demos["terminal_p"]) and max(demos["terminal_p"]) < 0.75
    assert all(p > cut.DEMO_HARDNESS_N for p in demos["peak_force_N"])


def test_spatial_generalisation_cuts_where_aimed(cutting):
    m = cutting["measured"]
    aims = []
    for k in range(1, 7):
        entry = m[f"spatial_cut_{k}"]
        assert entry["success"] and entry["saturation_count"] == 0
        assert abs(entry["cut_position_m"] - entry["aimed_at_m"]) < 0.002
        aims.append(entry["aimed_at_m"])
    assert np.allclose(np.diff(aims), 0.016) and aims[0] == pytest.approx(cut.CUT_Y_M, abs=0.002)


def test_stiffness_generalisation_on_the_harder_object(cutting):
    m = cutting["measured"]
    ref, mid, high = m["p_reference"], m["p_0.8"], m["p_0.9"]
    assert ref["terminal_p"] == pytest.approx(0.662, abs=0.005)
    assert mid["terminal_p"] == pytest.approx(0.8, abs=0.005) and high["terminal_p"] == pytest.approx(0.9, abs=0.005)
    assert (ref["successes"], mid["successes"], high["successes"]) == (0, 3, 5)
    assert all(0.8 < f < 1.0 for f in ref["cut_fraction"])  # deep into the object, short of the board
    for trial, (ok, hardness) in enumerate(zip(mid["success_per_trial"], mid["hardness_N"])):
        assert ok == (hardness < 27.2), (trial, hardness)  # 0.8 cuts up to about 27 N
    assert all(20.0 < h < 35.0 for h in ref["hardness_N"])
    assert ref["hardness_N"] == mid["hardness_N"] == high["hardness_N"]  # the same objects in each condition
    assert ref["saturation_count"] == mid["saturation_count"] == high["saturation_count"] == 0


def test_stiffness_indicator_maps_monotonically():
    K = cut.joint_stiffness(np.array([0.0, 0.65, 0.8, 0.9, 1.0]))
    assert np.allclose(K[0], cut.SOFT) and np.allclose(K[-1], cut.RIGID)
    assert np.all(np.diff(K, axis=0) > 0)


def test_cutting_paths_and_profiles():
    scene = CuttingScene()
    t = np.linspace(0.0, 3.0, 301)
    ends = np.cumsum([d for _, d in cut.PHASES])
    p = cut.indicator_profile(t, ends, 0.65)
    assert p[0] == pytest.approx(cut.P_RELAXED) and p[-1] == pytest.approx(0.65)
    assert np.all(np.diff(p) >= 0) and p[t < ends[0]].max() == pytest.approx(cut.P_RELAXED)  # relaxed approach
    x = cut.knife_path(scene, t, ends, scene.object_center + [0, cut.CUT_Y_M, 0], cut.DEPTH_M)
    board = scene.object_center[2] - scene.size[2]
    assert x[-1, 2] == pytest.approx(board - cut.DEPTH_M)
    assert x[-1, 1] == pytest.approx(scene.object_center[1] + cut.CUT_Y_M)


def test_cutting_is_seeded(cutting):
    scene = CuttingScene()
    a = cut.harder_objects(np.random.default_rng([0, 1]), 3, scene)
    assert a == cut.harder_objects(np.random.default_rng([0, 1]), 3, scene)
    assert a != cut.harder_objects(np.random.default_rng([1, 1]), 3, scene)
    assert [o["hardness"] for o in a] == cutting["measured"]["p_0.8"]["hardness_N"][:3]
    demos, outcomes = cut.demonstrations(scene, 0)  # path, depth, p_T and the sEMG noise all from the seed
    again = cutting["measured"]["demonstrations"]
    assert [d.score for d in demos] == again["scores"]
    assert [o["peak_force_N"] for o in outcomes] == again["peak_force_N"]
    other, _ = cut.demonstrations(scene, 1)
    assert not np.allclose(other[0].stiffness, demos[0].stiffness)
