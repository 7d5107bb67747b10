"""Chapter 3 writing experiments, quick runs at seed 0: 口 replayed at three stiffnesses, 水 taught in four modes.

Measured in development (quick, seed 0). ``writing``: the demonstrator presses 3.10 N on average
(stiffness 230–680 N/m, the sEMG estimate r = 0.99); replays: 800 N/m 4.12 N, r = 0.62, 1.6 mm;
100 N/m 0.92 N, r = −0.07, 9.7 mm; sEMG 3.40 N, r = 0.84, 0.9 mm; the recorded path at 800 N/m 0.93 N.
``hrh_writing``: mean tracking error soft 16.3, rigid 8.1, sEMG 8.8, sEMG + haptic 8.2 mm; RMS driving
force 1.13, 1.54, 1.46, 1.50 N; force correlation 0.60, 0.19, 0.22, 0.29.
"""

import json
import math

import numpy as np
import pytest

from skilltransfer.experiments import hrh_writing, writing
from skilltransfer.sim.human import envelope_fluctuation
from skilltransfer.sim.scenes.writing import WritingScene


@pytest.fixture(scope="module")
def kou():
    return writing.run(seed=0, quick=True)


@pytest.fixture(scope="module")
def shui():
    return hrh_writing.run(seed=0, quick=True)


def _finite_json(result):
    json.dumps(result)
    for condition, metrics in result["measured"].items():
        for key, value in metrics.items():
            assert isinstance(value, (bool, int, float)), (condition, key)
            assert math.isfinite(float(value)), (condition, key, value)
    assert all(isinstance(v, bool) for v in result["agrees"].values())
    assert all(isinstance(v, str) for v in result.get("notes", {}).values())


def test_writing_reproduces_the_books_comparison(kou):
    _finite_json(kou)
    assert all(kou["agrees"].values()), kou["agrees"]
    m = kou["measured"]
    assert set(m) == {"demonstration", "high", "low", "semg", "recorded_path"}
    human = m["demonstration"]["mean_force_N"]
    assert 2.0 < human < 4.5
    assert m["demonstration"]["stroke_count"] == 3.0  # 口: 丨, 𠃍, 一
    # 800 N/m presses about 800 / K_h times the human's force; 100 N/m about a fifth of it
    assert 1.25 * human < m["high"]["mean_force_N"] < 2.0 * human
    assert m["low"]["mean_force_N"] < 0.4 * human
    assert abs(m["semg"]["mean_force_N"] - human) < 0.2 * human
    assert m["semg"]["force_correlation"] > 0.75 > m["high"]["force_correlation"] > m["low"]["force_correlation"]
    # tracking: the compliant replay lags by centimetres, the others by a millimetre or two
    assert m["low"]["rms_position_error_m"] > 0.005
    assert m["semg"]["rms_position_error_m"] < 0.0015 and m["high"]["rms_position_error_m"] < 0.0025
    assert m["high"]["success"] and m["semg"]["success"] and not m["low"]["success"]
    for condition in ("high", "low", "semg"):
        assert m[condition]["saturation_count"] == 0
        assert m[condition]["stroke_count"] == 3.0


def test_writing_semg_estimate_and_the_literal_replay(kou):
    demo = kou["measured"]["demonstration"]
    assert demo["semg_stiffness_correlation_z"] > 0.95
    assert 200.0 < demo["min_stiffness_z_N_per_m"] < demo["mean_stiffness_z_N_per_m"] < demo["max_stiffness_z_N_per_m"] < 800.0
    # The recorded path lies on the paper: replayed at 800 N/m it presses far less than the human did.
    rec = kou["measured"]["recorded_path"]
    assert rec["mean_force_N"] < 0.5 * demo["mean_force_N"]
    assert not rec["success"]
    assert "replay_reference" in kou["notes"] and "semg_estimate" in kou["notes"]


def test_writing_is_deterministic_per_seed(kou):
    again = writing.run(seed=0, quick=True)
    assert again["measured"] == kou["measured"]
    scene = WritingScene("baxter")
    a = writing.writing_plan(scene, np.random.default_rng(0))
    b = writing.writing_plan(scene, np.random.default_rng(1))
    assert not np.allclose(a.force[: min(a.t.size, b.t.size)], b.force[: min(a.t.size, b.t.size)])


def test_writing_plan_presses_with_the_intended_force():
    scene = WritingScene("baxter")
    plan = writing.writing_plan(scene, np.random.default_rng(3))
    down = plan.force > 0
    depth = scene.paper_center[2] - plan.x[down, 2]
    np.testing.assert_allclose(plan.stiffness[down, 2] * depth, plan.force[down], rtol=1e-9)  # F* = K_z · d
    assert np.all(plan.x[~down, 2] >= scene.paper_center[2] - 1e-12)  # above the paper between strokes
    assert 1.0 < plan.force[down].mean() < 4.0 and plan.force.max() < 6.0


def test_hrh_writing_tracking_and_driving_force(shui):
    _finite_json(shui)
    m, agrees = shui["measured"], shui["agrees"]
    assert set(m) == set(hrh_writing.MODES)
    for claim in ("soft_worst_tracking", "soft_worst_tracking_variance", "rigid_large_driving_force",
                  "semg_improves_on_soft", "semg_haptic_better_tracking_than_semg"):
        assert agrees[claim], claim
    err = {k: m[k]["mean_tracking_error_m"] for k in m}
    assert err["soft"] > 1.5 * err["rigid"]
    assert 0.002 < err["rigid"] < 0.015
    # the sEMG gains lie between the soft and the rigid ones
    assert hrh_writing.SOFT[1] < m["semg"]["mean_stiffness_S1_Nm_per_rad"] < hrh_writing.RIGID[1]
    for mode in m:
        assert m[mode]["stroke_count"] >= 4.0 and m[mode]["saturation_count"] == 0
        assert m[mode]["rms_path_error_m"] < 0.01


def test_hrh_writing_forces_and_notes(shui):
    m, agrees, notes = shui["measured"], shui["agrees"], shui["notes"]
    # Without feedback the leader does not feel the follower: the tutor's effort is the same in modes I–III.
    assert m["soft"]["rms_tutor_force_N"] == pytest.approx(m["rigid"]["rms_tutor_force_N"], rel=1e-9)
    assert m["semg"]["rms_tutor_force_N"] == pytest.approx(m["rigid"]["rms_tutor_force_N"], rel=1e-9)
    assert m["semg_haptic"]["rms_tutor_force_N"] > 1.3 * m["semg"]["rms_tutor_force_N"]
    for mode in m:
        assert -1.0 <= m[mode]["force_correlation"] <= 1.0
    # every claim that does not hold says why
    for claim, ok in agrees.items():
        if not ok:
            assert claim in notes or claim.removesuffix("_variance") in notes, claim
    assert "scale" in notes


def test_hrh_writing_is_deterministic_per_seed(shui):
    pace = hrh_writing.PACE["quick"]
    fluctuation = envelope_fluctuation(int(30000 * pace), random_state=0)
    again = hrh_writing.score(*hrh_writing.simulate("semg", 0, pace, fluctuation))
    assert again == shui["measured"]["semg"]
