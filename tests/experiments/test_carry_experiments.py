"""Chapter 4 lift-place and water lifting over the pipeline (the single lift-place run is tests/pipeline)."""

import pytest

from skilltransfer import experiments


@pytest.mark.slow
def test_lift_place_quick_reproduces_the_book_direction():
    result = experiments.run("lift_place", seed=0, quick=True)
    m = result["measured"]
    # measured 3/3, 0/3, 3/3 (clearance 4.6, -0.4, 3.0 mm) at seed 0 quick; full: 7/7, 1/7, 7/7 (book 7/7, 1/7, 6/7)
    assert m["subtask1_object1_demonstrated_stiffness"]["successes"] == 3
    assert m["subtask2_object2_demonstrated_stiffness"]["successes"] <= 1
    assert m["subtask3_object2_generalised_stiffness"]["successes"] >= 2
    assert all(result["agrees"].values())


@pytest.fixture(scope="module")
def water():
    return experiments.run("water_lifting", seed=0, quick=True)


def test_water_lifting_segments_are_shared_and_the_full_bottle_is_placed(water):
    seg, full = water["measured"]["segmentation"], water["measured"]["full_bottle"]
    # every demonstration gets the same sub-skill sequence, with repeated steps sharing labels (quick and full: 0-1-2-1-0-3-4-3)
    assert seg["demonstrations_with_modal_sequence"] == seg["demonstrations"] == 3
    assert seg["repeated_subskills"] >= 1
    assert full["success"] and full["mass_kg"] == pytest.approx(0.55)
    # the carry's stiffness goal is raised by the load ratio: 0.55 kg / the ~0.30 kg the demonstrations carried
    assert full["stiffness_goal"] == pytest.approx(full["demonstrated_stiffness_goal"] * 0.55 / 0.30, rel=0.05)


def test_water_lifting_force_stays_low_until_the_lift_then_carries_the_weight(water):
    full = water["measured"]["full_bottle"]
    # gripper closed, bottle still on the table: 0.87 N measured (the weld takes a little of it), then 5.41 N
    assert full["load_before_lift_median_N"] < 0.2 * full["weight_N"]
    assert full["load_carrying_median_N"] > 5 * full["load_before_lift_median_N"]
    assert full["load_carrying_median_N"] == pytest.approx(full["weight_N"], rel=0.1)  # 5.41 vs 5.40 N measured
    assert full["reach_indicator_max"] < 0.3


def test_water_lifting_claims_and_the_one_explained_disagreement(water):
    bad = [claim for claim, ok in water["agrees"].items() if not ok]
    assert bad == ["four_subskills"] and "8 segments" in water["notes"]["four_subskills"]
