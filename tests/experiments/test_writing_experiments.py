"""Chapter 3 writing experiments, quick runs at seed 0: 口 replayed at three stiffnesses, 水 taught in four modes.

Measured in development (quick, seed 0). ``writing``: the demonstrator presses 3.10 N on average (K_h 230–680 N/m;
the sEMG estimate r = 0.978 with K_h, 476 against 544 N/m while writing); the reference rebuilt from the recording
lies 0.91 mm RMS from the hidden one (depth 4.47 mm). Replays: 800 N/m 4.84 N, r = 0.59, 1.4 mm; 100 N/m 1.00 N,
r = −0.08, 10.4 mm; sEMG 3.18 N, r = 0.31 (0.93 after the touchdowns), 1.5 mm; the recorded path at 800 N/m 0.93 N.
``hrh_writing``: mean tracking error soft 16.3, rigid 8.1, sEMG 8.8, sEMG + haptic 8.2 mm; RMS driving force 1.13,
1.54, 1.46, 1.49 N; force correlation 0.60, 0.19, 0.22, 0.30.
"""

import json
import math

import numpy as np
import pytest

from skilltransfer.emg import SimulatedSubject
from skilltransfer.experiments import hrh_writing, writing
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
    for claim, ok in result["agrees"].items():  # docs/experiments_page.py needs a note under every failing claim
        assert ok or claim in result["notes"], claim


def test_writing_replays_order_as_the_physics_says(kou):
    _finite_json(kou)
    m = kou["measured"]
    assert set(m) == {"demonstration", "high", "low", "semg", "recorded_path"}
    human = m["demonstration"]["mean_force_N"]
    assert 2.0 < human < 4.5
    assert m["demonstration"]["stroke_count"] == 3.0  # 口: 丨, 𠃍, 一
    # On the same reference a constant stiffness K presses about K / K̂ times what the sEMG replay presses.
    k_hat = m["demonstration"]["semg_mean_stiffness_z_N_per_m"]
    ratio = m["high"]["mean_force_N"] / m["semg"]["mean_force_N"]
    assert 0.8 * 800.0 / k_hat < ratio < 1.2 * 800.0 / k_hat
    assert m["low"]["mean_force_N"] < 0.5 * human
    # Away from the touchdowns the sEMG replay reproduces the recorded force (largely by construction).
    assert m["semg"]["steady_force_correlation"] > 0.85
    assert m["semg"]["steady_rms_force_difference_N"] < 0.2 * human
    assert m["semg"]["steady_force_correlation"] > m["high"]["steady_force_correlation"] > m["low"]["steady_force_correlation"]
    assert abs(m["semg"]["mean_force_N"] - human) < 0.15 * human
    # tracking: the compliant replay lags by centimetres, the others by a millimetre or two
    assert m["low"]["rms_position_error_m"] > 0.005
    assert m["semg"]["rms_position_error_m"] < 0.0025 and m["high"]["rms_position_error_m"] < 0.0025
    for condition in ("high", "low", "semg"):
        assert m[condition]["saturation_count"] == 0
        assert m[condition]["stroke_count"] == 3.0


def test_writing_claims_follow_from_the_measured_numbers(kou):
    m, agrees = kou["measured"], kou["agrees"]
    assert agrees["high_stiffness_presses_harder_than_human"] == (m["high"]["min_stroke_force_ratio"] > 1.0)
    assert agrees["low_stiffness_presses_less_than_human"] == (m["low"]["max_stroke_force_ratio"] < 1.0)
    assert agrees["semg_force_best_correlated"] == (
        m["semg"]["force_correlation"] > max(m["high"]["force_correlation"], m["low"]["force_correlation"]))
    for claim in ("high_stiffness_presses_harder_than_human", "low_stiffness_presses_less_than_human",
                  "low_stiffness_worst_tracking", "semg_small_position_error"):
        assert agrees[claim], claim
    for claim, ok in agrees.items():
        if not ok:  # the note gives the numbers the claim was decided on
            assert f"{m['semg']['force_correlation']:.2f}" in kou["notes"][claim]


def test_writing_estimates_only_from_the_recording(kou):
    demo = kou["measured"]["demonstration"]
    # The sEMG stiffness (perturbation-scaled indicator) against the hand's hidden K_h.
    assert demo["semg_stiffness_correlation_z"] > 0.95
    assert demo["semg_stiffness_rms_error_N_per_m"] < 80.0
    assert abs(demo["semg_mean_stiffness_z_N_per_m"] / demo["mean_stiffness_z_N_per_m"] - 1.0) < 0.2
    # The equilibrium path rebuilt from the recording against the hidden one.
    assert demo["hand_force_rms_error_N"] < 0.6
    assert demo["reference_depth_rms_error_m"] < 0.3 * demo["mean_depth_m"]
    assert demo["reference_plane_rms_error_m"] < 0.002
    assert demo["reference_depth_rms_error_m"] < 0.5 * demo["contact_force_reference_depth_rms_error_m"]
    # The recorded path lies on the paper: replayed at 800 N/m it presses far less than the human did.
    rec = kou["measured"]["recorded_path"]
    assert rec["mean_force_N"] < 0.5 * demo["mean_force_N"]
    assert not rec["success"]
    assert "replay_reference" in kou["notes"] and "semg_estimate" in kou["notes"]


class _OtherSubject(SimulatedSubject):
    """A subject whose relaxed stiffness and stiffness gain differ from the default's."""

    def __init__(self, **options):
        super().__init__(**options)
        self.K0_ = np.array([320.0, 280.0, 200.0])
        self.gain_ = 3.5


def test_writing_stiffness_estimate_finds_the_subjects_own_level(monkeypatch):
    """The estimate's N/m scale comes from the perturbation trials: a subject with another relaxed level and gain
    is estimated as well as the default one, with nothing of either passed to the estimator."""
    t = np.arange(3000) / 1000.0
    stiffness = np.column_stack([450.0 + 200.0 * np.sin(2 * np.pi * 0.5 * t + p) for p in (0.0, 1.0, 2.0)])
    hand = np.column_stack([np.zeros_like(t), np.zeros_like(t), -2.0 - np.sin(2 * np.pi * t)])
    for subject in (SimulatedSubject, _OtherSubject):
        monkeypatch.setattr(writing, "SimulatedSubject", subject)
        session, realised = writing.record_session(hand, stiffness, np.random.default_rng(4), np.random.default_rng(5))
        estimate, calibration = writing.estimate_stiffness(session)
        inner = slice(300, -300)  # the zero-phase envelope's edges
        for j in range(3):
            assert np.corrcoef(estimate[inner, j], realised[inner, j])[0, 1] > 0.95, (subject.__name__, j)
        assert np.sqrt(np.mean((estimate[inner] - realised[inner]) ** 2)) < 0.1 * realised.mean(), subject.__name__
        assert np.all(np.abs(calibration["rest"] / subject(random_state=0).K0_ - 1.0) < 0.15), subject.__name__


def test_writing_is_deterministic_per_seed(kou):
    again = writing.run(seed=0, quick=True)
    assert again["measured"] == kou["measured"]
    scene = WritingScene("baxter")
    a = writing.writing_plan(scene, np.random.default_rng(0))
    b = writing.writing_plan(scene, np.random.default_rng(1))
    assert not np.allclose(a.force[: min(a.t.size, b.t.size)], b.force[: min(a.t.size, b.t.size)])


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
    # With the feedback the tutor feels the tracking error: a larger force, and one that follows the error.
    assert m["semg_haptic"]["rms_tutor_force_N"] > 1.3 * m["semg"]["rms_tutor_force_N"]
    assert m["semg_haptic"]["tutor_force_error_correlation"] > m["semg"]["tutor_force_error_correlation"] + 0.1
    # The correlation claims are decided by the stated conventions, and their notes give the numbers.
    r = {k: m[k]["force_correlation"] for k in m}
    assert agrees["semg_significant_force_correlation"] == (r["semg"] >= hrh_writing.MEDIUM_R)
    assert agrees["semg_haptic_obvious_force_correlation"] == (r["semg_haptic"] >= hrh_writing.LARGE_R)
    low = min(np.arctanh(r["semg"]) - np.arctanh(r["rigid"]), np.arctanh(r["semg_haptic"]) - np.arctanh(r["rigid"]))
    assert agrees["rigid_low_force_correlation"] == (low >= hrh_writing.LOWER_Q)
    for claim, ok in agrees.items():
        if not ok and "correlation" in claim:
            assert f"{r['rigid']:.2f}" in notes[claim] and f"{r['semg_haptic']:.2f}" in notes[claim], claim
    highest = max(r, key=r.get)
    assert all(f"highest: {highest.replace('semg', 'sEMG').replace('_haptic', ' + haptic')}" in notes[c]
               for c in notes if c.endswith("force_correlation"))
    assert "scale" in notes


def test_hrh_writing_is_deterministic_per_seed(shui):
    pace = hrh_writing.PACE["quick"]
    again = hrh_writing.score(*hrh_writing.simulate("semg", 0, pace, hrh_writing.fluctuation_for(0, pace)))
    assert again == shui["measured"]["semg"]
    other = hrh_writing.fluctuation_for(1, pace)
    assert not np.allclose(other, hrh_writing.fluctuation_for(0, pace))
