"""Chapter 4 pushing boards and cutting (quick runs, seed 0): the book's claims and the measured numbers.

Measured in development (quick, seed 0). Pushing: 2 of the 10 demonstrations pushed the board off
while the robot imitated the tutor; 8 of the 10 single-demonstration DMPs fail (the book: 6; over
seeds 0–9: 4–8, mean 6.1) — 5 pass over the board, 3 stop short, none pushes both — and all 8 succeed
with their goal moved to the fused one; the fused DMP pushes the left board off (27 cm, off at
2.02 s); the arm in MuJoCo reaches its goal at step 88 of 100 (τ = 1) and 41 (τ = 0.5, off at
1.00 s), the rollout at 83 and 42 (structural, not counted); the right board's goal (S0 −0.79 rad,
S1 −0.02, E1 +0.17 from the left one) pushes that board off with the left one still on (1.6 cm).
Cutting: all 10 demonstrations cut the 10 N object; the fused terminal p is 0.660 (the generator's
0.65: not counted); the six spatial cuts separate within 1.3 mm of their aim; on the 28.7 N ± 6 %
objects (calibrated on seeds 100–106) the reference cuts 0/5 (83–92 % deep), 0.8 1/5, 0.9 4/5
(the book 5/5; it misses the hardest draw, 29.1 N).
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


def test_start_goal_and_tau_modulation_in_mujoco(pushing):
    """The book's claims on the arm and boards: from moved starts the arm settles at the goal and pushes the
    board off; the new goal pushes the other board; τ = 0.5 gets the arm to its goal by step 50, twice as fast."""
    m = pushing["measured"]
    for offset in pb.START_OFFSETS_RAD:
        entry = m[f"start_s0_{offset:+.1f}"]
        assert entry["replay_success"] and entry["replay_executed_reach_step"] is not None
        assert entry["replay_executed_goal_error_rad"] < pb.REACH_TOLERANCE_RAD
        assert entry["start_flange_past_left_board_edge_m"] < 0  # ±0.1 rad: the flange starts beside the board
        assert pb.start_note(entry) is None
    new = m["new_goal"]
    assert new["success"] and new["right_off"] and not new["left_off"] and new["left_displacement_m"] < 0.03
    change = np.array(new["goal_change_rad"])
    assert abs(change[0]) > 3 * np.abs(change[1:]).max()  # mostly S0, as the book's [-0.232, -0.088, -0.029]
    assert change[0] < 0 and new["book_goal_change_rad"][0] < 0  # towards −y in both
    fused, fast = m["fused"], m["tau_0.5"]
    assert fused["executed_reach_step"] == 88 and fast["executed_reach_step"] == 41  # the arm, not the rollout
    ratio = fast["target_off_time_s"] / fused["target_off_time_s"]
    assert 0.45 < ratio < 0.55  # 1.00 s against 2.02 s


def test_dmp_invariants_are_measured_not_counted(pushing):
    """Convergence from a moved start, |r| = 1 under an Ijspeert goal change and τ halving the reach step are
    properties of any fitted DMP: asserted here, reported in ``notes``, and not among the book's claims."""
    m = pushing["measured"]
    assert pb.structural(m, pb.START_OFFSETS_RAD) == dict.fromkeys(pb.STRUCTURAL, True)
    assert not set(pb.STRUCTURAL) & set(pushing["agrees"])
    for name in pb.STRUCTURAL:
        assert pushing["notes"][name].startswith("structural: a DMP invariant")
    for offset in pb.START_OFFSETS_RAD:
        entry = m[f"start_s0_{offset:+.1f}"]
        assert entry["final_goal_error_rad"] < 1e-3 and entry["s0_overshoot_rad"] < 0.01
        assert 80 <= entry["reach_step"] <= 86
    assert min(m["new_goal"]["shape_correlation"]) > 0.99
    assert m["fused"]["reach_step"] == 83 and m["tau_0.5"]["reach_step"] == 42


def test_dmp_invariants_hold_for_any_single_push():
    """The invariants on DMPs of single recordings (no simulation): whatever the demonstration, the rollout
    converges from a moved start, keeps its shape exactly under a goal change, and τ = 0.5 halves the step."""
    scene = PushOffScene()
    demos = pb.on_one_clock(pb.kinect_demonstrations(scene, np.random.default_rng(5), n=3))
    for demo in demos:
        dmp = pb.fit_dmp(DemoSet([demo]))
        start, goal = dmp.starts_[0], dmp.goals_[0]
        slow, fast = pb.reach_step(dmp), pb.reach_step(dmp, tau=0.5)
        assert slow is not None and abs(fast / slow - 0.5) <= 0.05
        for offset in (-0.2, 0.2):
            assert pb.reach_step(dmp, start=start + [offset, 0.0, 0.0]) is not None
        assert min(pb.shape_kept(dmp, goal + [-0.3, 0.05, 0.1])) > 1 - 1e-9


def test_a_start_replay_note_says_what_happened():
    """The note on a start-modulation replay follows its measurements, not a fixed story."""
    base = {"final_goal_error_rad": 5e-4, "start_flange_past_left_board_edge_m": -0.05,
            "start_flange_past_right_board_edge_m": -0.15, "replay_success": False, "replay_left_off": False,
            "replay_right_off": False, "replay_left_displacement_m": 0.04, "replay_right_displacement_m": 0.0,
            "replay_lowest_flange_above_table_m": 0.003, "replay_pressed_on_left_board_s": 0.0,
            "replay_pressed_on_right_board_s": 0.0, "replay_executed_reach_step": 90,
            "replay_executed_goal_error_rad": 0.004}
    short = pb.start_note(base)
    assert "short of the left board" in short and "moved 4.0 cm" in short and "came down" not in short
    landed = pb.start_note(base | {"start_flange_past_left_board_edge_m": 0.018, "replay_pressed_on_left_board_s": 2.6,
                                   "replay_lowest_flange_above_table_m": 0.026, "replay_executed_reach_step": None,
                                   "replay_executed_goal_error_rad": 0.05})
    assert "past the left board's inner edge" in landed and "came down on the left board for 2.6 s" in landed
    assert "0.050 rad from the goal" in landed
    over = pb.start_note(base | {"replay_lowest_flange_above_table_m": 0.03, "replay_left_displacement_m": 0.0})
    assert "passed over" in over and "came down" not in over
    both = pb.start_note(base | {"replay_left_off": True, "replay_right_off": True, "replay_left_displacement_m": 0.3})
    assert "right board went off too" in both
    clean = base | {"replay_success": True, "replay_left_off": True, "replay_left_displacement_m": 0.3}
    assert pb.start_note(clean) is None
    brushed = pb.start_note(clean | {"start_flange_past_right_board_edge_m": 0.003, "replay_pressed_on_right_board_s": 1.1,
                                     "replay_right_displacement_m": 0.043})
    assert brushed.startswith("the DMP's rollout converges") and "the push succeeds (the flange came down on the right " \
        "board for 1.1 s, pressing on top of it; the right board moved 4.3 cm)" in brushed
    assert "past the right board's inner edge" in brushed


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
        if claim == "success_counts_0_1_5_of_5":
            assert not holds and "0, 1, 4 of 5" in cutting["notes"][claim]  # the book 0, 1, 5
        else:
            assert holds, claim
    # the learned reference p_T is the generator's 0.65 by construction: reported, not counted
    assert "reference_terminal_p_is_0.65" not in cutting["agrees"]
    assert cutting["notes"]["reference_terminal_p_is_0.65"].startswith("structural:")
    json.dumps(cutting, allow_nan=False)
    _finite(cutting["measured"])


def test_the_harder_object_is_calibrated_on_held_out_seeds():
    """The nominal hardness comes from other seeds' skills (not the evaluated 0–9), by a stated rule."""
    assert not set(cut.CALIBRATION_SEEDS) & set(range(10))
    medians = cut.CALIBRATION_MEDIANS_N
    assert medians["p_reference"] < medians["p_0.8"] < cut.HARD_HARDNESS_N < medians["p_0.9"]
    assert cut.HARD_HARDNESS_N == pytest.approx(0.5 * (medians["p_0.8"] + medians["p_0.9"]), abs=0.06)


@pytest.mark.slow
def test_calibration_reproduces_the_hardness():  # about 200 s on one core
    calibration = cut.calibrate_hardness()
    for key, median in cut.CALIBRATION_MEDIANS_N.items():
        assert calibration["medians_N"][key] == pytest.approx(median, abs=0.06)
    assert calibration["hardness_N"] == pytest.approx(cut.HARD_HARDNESS_N, abs=0.06)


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
    assert ref["terminal_p"] == pytest.approx(0.660, abs=0.005)
    assert mid["terminal_p"] == pytest.approx(0.8, abs=0.005) and high["terminal_p"] == pytest.approx(0.9, abs=0.005)
    assert (ref["successes"], mid["successes"], high["successes"]) == (0, 1, 4)
    assert all(0.8 < f < 1.0 for f in ref["cut_fraction"])  # deep into the object, short of the board
    # per trial, a stiffer arm cuts at least what a softer one cuts; 0.9 misses only the hardest draw
    for soft, stiff in ((ref, mid), (mid, high)):
        assert all(b or not a for a, b in zip(soft["success_per_trial"], stiff["success_per_trial"]))
        assert all(b >= a for a, b in zip(soft["cut_fraction"], stiff["cut_fraction"]))
    missed = [h for ok, h in zip(high["success_per_trial"], high["hardness_N"]) if not ok]
    assert missed == [max(high["hardness_N"])]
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
    assert len(set(cut.STREAMS.values())) == len(cut.STREAMS)  # one stream per purpose
