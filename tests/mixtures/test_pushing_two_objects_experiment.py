"""Chapter 5 pushing two objects (Table 5.3): sEMG stiffness + force presses the stapler and pushes the
bottle; stiffness alone cannot press; force with a constant stiffness tracks better (but, unlike the
book, does not make the bottle contact less stable in this scene)."""

import json

import numpy as np
import pytest

from skilltransfer import experiments
from skilltransfer.experiments import pushing_two_objects as po
from skilltransfer.sim.scenes.two_objects import TwoObjectsScene

EXPECTED = {
    "demonstrations_succeed": True,
    "semg_force_succeeds": True,
    "semg_only_fails_to_press": True,
    "semg_only_too_little_force": True,
    "force_only_succeeds": True,
    "force_only_tracks_position_better": True,
    "force_only_large_force_variance": False,  # the book's claim that this scene does not show (see notes)
}


@pytest.fixture(scope="module")
def outcome():
    out = po.experiment(seed=0, quick=True)
    return out, po.summarise(out)


def test_table_5_3_conditions(outcome):
    _, result = outcome
    assert result["agrees"] == EXPECTED
    m = result["measured"]
    scene = TwoObjectsScene()
    both, semg, force, literal, demos = (m[k] for k in (*po.CONDITIONS, "demonstrations"))
    assert demos["n"] == po.N_DEMOS_QUICK and demos["stapler_depth_m"] > scene.press_depth
    # Condition 1: pressed past the 5 mm registration, bottle pushed ≥ 5 cm and upright.
    assert scene.press_depth <= both["stapler_depth_m"] <= scene.stapler_travel
    assert both["bottle_displacement_m"] >= scene.push_distance and both["bottle_max_tilt_rad"] < 0.1
    # Condition 2: the stiffness alone balances the stapler spring at about 3 mm (measured 2.9 mm, 5.9 N).
    assert semg["stapler_depth_m"] < 0.8 * scene.press_depth and semg["stapler_peak_force_N"] < 0.8 * scene.press_force
    assert semg["bottle_displacement_m"] >= scene.push_distance  # the bottle part alone works
    # Condition 3 succeeds and follows x* closer; every condition stays near the demonstrations.
    assert force["tracking_rmse_m"] < both["tracking_rmse_m"] < semg["tracking_rmse_m"]
    assert max(m[k]["rmse_position_m"] for k in po.CONDITIONS) < 0.015
    # The reproduced force is close to the demonstrated one (measured 1.19 N RMS); retrieved at the
    # reference instead of the measured endpoint, farther (1.89 N).
    assert both["rmse_force_N"] < 2.0 and literal["rmse_force_N"] > 1.2 * both["rmse_force_N"]
    assert semg["rmse_force_N"] > 2 * both["rmse_force_N"]
    for name in po.CONDITIONS:
        assert m[name]["saturation_count"] == 0 and m[name]["bottle_max_tilt_rad"] < scene.tilt_limit
    # Push-force spread on the bottle: the same order in every condition and in the demonstrations.
    spreads = [m[k]["push_force_std_N"] for k in (*po.CONDITIONS, "demonstrations")]
    assert max(spreads) < 2 * min(spreads)


def test_recorded_and_commanded_signals_are_consistent(outcome):
    out, _ = outcome
    skill = out["skill"]
    assert (skill.velocity_model_.n_states, skill.stiffness_model_.n_states, skill.force_model_.n_states) == po.STATES
    for demo, record in zip(out["demos"], out["records"]):
        n = demo.n_samples
        assert demo.x.shape == (n, 3) and demo.stiffness.shape == (n, 1) and demo.force.shape == (n, 3)
        assert record["force_200hz"].shape[0] == 2 * n  # 200 Hz force against 100 Hz positions
        assert np.allclose(demo.force, 0.5 * (record["force_200hz"][0::2] + record["force_200hz"][1::2]))
        assert np.all((demo.stiffness >= po.K_MIN) & (demo.stiffness <= po.K_MAX))
    n = int(round(np.mean([d.n_samples for d in out["demos"]])))
    for name, run in out["runs"].items():
        assert run["x"].shape == (n, 3) and run["force"].shape == (n, 3) and run["stiffness"].shape == (n, 1)
        if name != "force_only":
            assert np.all(run["stiffness"] >= skill.stiffness_floor_ - 1e-9)
    assert np.all(out["runs"]["force_only"]["stiffness"] == po.K_MAX)
    # Every condition follows the same learned reference x*, started at the scene's start.
    refs = [run["reference"] for run in out["runs"].values()]
    assert all(np.array_equal(refs[0], r) for r in refs) and np.allclose(refs[0][0], TwoObjectsScene().start_position)


def test_registry_result_is_json(outcome, monkeypatch):
    out, _ = outcome
    monkeypatch.setattr(po, "experiment", lambda seed, quick: out)
    result = experiments.run("pushing_two_objects", seed=0, quick=True)
    loaded = json.loads(json.dumps(result, allow_nan=False))
    assert loaded["agrees"] == EXPECTED and "force_only_large_force_variance" in loaded["notes"]


def test_push_force_statistics():
    f = np.zeros((400, 3))
    f[200:, 1] = np.tile([1.0, 1.0, 0.0, 0.0], 50)  # second half: touching half the time, 50 breaks
    stats = po.push_force_stats(f)
    assert stats["bottle_contact_breaks"] == 50
    assert stats["push_force_std_N"] == 0.0 and stats["push_force_change_N"] == pytest.approx(99 / 199)
    f[:200, 1] = 5.0  # the first half (the stapler) does not count
    assert po.push_force_stats(f) == stats
