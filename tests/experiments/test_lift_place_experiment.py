"""Chapter 4 lift-place over several seeded trials of the pipeline (the single trial is tests/pipeline)."""

import pytest

from skilltransfer import experiments


@pytest.mark.slow
def test_lift_place_quick_reproduces_the_book_direction():
    result = experiments.run("lift_place", seed=0, quick=True)
    m = result["measured"]
    # measured 3/3, 0/3, 3/3 (clearance 4.6, -0.6, 2.9 mm) at seed 0 quick
    assert m["subtask1_object1_demonstrated_stiffness"]["successes"] == 3
    assert m["subtask2_object2_demonstrated_stiffness"]["successes"] <= 1
    assert m["subtask3_object2_generalised_stiffness"]["successes"] >= 2
    assert all(result["agrees"].values())
