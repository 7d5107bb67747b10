"""The online chain (no LSL needed): blocks of any size give the offline numbers, in every mode."""

import numpy as np
import pytest

from skilltransfer.control import indicator_to_stiffness, map_stiffness
from skilltransfer.emg import activation, envelope
from skilltransfer.streams import ChainOutput, StiffnessChain

RATE_HZ = 2000.0


@pytest.fixture(scope="module")
def raw(calibrated, task_emg):
    return task_emg(calibrated[0], 3.0, seed=5)


def _online(chain, raw, rng, jacobians=None):
    chain.reset()
    cuts = np.sort(rng.choice(np.arange(1, raw.shape[0]), 60, replace=False))
    outputs, start = [], 0
    for i, stop in enumerate([*cuts, raw.shape[0]]):
        J = None if jacobians is None else jacobians[i % len(jacobians)]
        outputs.append(chain.process(raw[start:stop], np.arange(start, stop) / RATE_HZ, J))
        start = stop
    outputs.append(chain.process(raw[:0], np.empty(0)))  # an empty poll changes nothing
    return ChainOutput.concatenate(outputs)


def test_indicator_mode_equals_the_offline_functions(raw, rng):
    mvc = envelope(raw, RATE_HZ).max(axis=0)
    chain = StiffnessChain(RATE_HZ, 8, mvc=mvc, K_min=[50.0] * 7, K_max=[300.0] * 7, p_range=(0.0, 4.0),
                           envelope_options={"lowpass_hz": 5.0, "window": 40})
    assert chain.kind == "joint" and chain.n_outputs == 7
    out = _online(chain, raw, rng)
    env = envelope(raw, RATE_HZ, lowpass_hz=5.0, window=40)
    np.testing.assert_array_equal(out.envelope, env)
    np.testing.assert_array_equal(out.activation, activation(env, mvc))
    expected = indicator_to_stiffness(activation(env, mvc), 50.0 * np.ones(7), 300.0 * np.ones(7), 0.0, 4.0)
    np.testing.assert_array_equal(out.stiffness, expected.stiffness)
    assert 50.0 < out.stiffness[2000:].mean() < 300.0


def test_without_bounds_the_reference_carries_p(raw, rng):
    chain = StiffnessChain(RATE_HZ, 8)
    out = _online(chain, raw, rng)
    assert chain.kind == "indicator" and out.stiffness.shape == (raw.shape[0], 1)
    np.testing.assert_array_equal(out.stiffness[:, 0], activation(envelope(raw, RATE_HZ)))
    ref = out.reference(100)
    assert ref.stamp == pytest.approx(100 / RATE_HZ) and ref.stiffness.shape == (1,)
    assert len(out.references()) == raw.shape[0]


def test_cartesian_mode_is_the_incremental_stiffness(calibrated, raw, rng):
    _, model = calibrated
    relaxed = envelope(raw, RATE_HZ)[200]
    chain = StiffnessChain(RATE_HZ, 8, model=model, envelope0=relaxed)
    out = _online(chain, raw, rng)
    assert chain.kind == "cartesian" and chain.unit == "N/m"
    expected = model.predict(np.vstack([relaxed, envelope(raw, RATE_HZ)]))[1:]
    np.testing.assert_allclose(out.stiffness, expected, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(chain.offline(raw).stiffness, out.stiffness, rtol=1e-12, atol=1e-9)
    assert not hasattr(model, "_online")  # the chain works on its own copy


def test_joint_mode_maps_by_the_current_jacobian(calibrated, raw, rng):
    _, model = calibrated
    J0 = rng.normal(0, 0.3, (3, 7))
    J1 = J0 + 0.05
    chain = StiffnessChain(RATE_HZ, 8, model=model, jacobian=J0, K_min=5.0, K_max=200.0)
    chain.reset()
    first = chain.process(raw[:3000], np.arange(3000) / RATE_HZ)
    second = chain.process(raw[3000:], np.arange(3000, raw.shape[0]) / RATE_HZ, J1)
    endpoint = model.predict(envelope(raw, RATE_HZ))
    K = np.zeros((raw.shape[0], 3, 3))
    K[:, [0, 1, 2], [0, 1, 2]] = endpoint
    for out, J, rows in ((first, J0, slice(0, 3000)), (second, J1, slice(3000, None))):
        n = K[rows].shape[0]
        expected = map_stiffness(K[rows], np.broadcast_to(J, (n, 3, 7)), 5.0, 200.0)
        np.testing.assert_allclose(out.stiffness, expected.stiffness, rtol=1e-12, atol=1e-9)
        np.testing.assert_array_equal(out.saturated, expected.saturated)
    assert np.all((first.stiffness >= 5.0) & (first.stiffness <= 200.0))


def test_bad_settings_are_named(calibrated):
    _, model = calibrated
    with pytest.raises(ValueError, match="model"):
        StiffnessChain(RATE_HZ, 6, model=model)
    with pytest.raises(ValueError, match="jacobian"):
        StiffnessChain(RATE_HZ, 8, jacobian=np.zeros((3, 7)), K_min=1.0, K_max=2.0)
    with pytest.raises(ValueError, match="K_min, K_max"):
        StiffnessChain(RATE_HZ, 8, K_min=1.0)
    chain = StiffnessChain(RATE_HZ, 8)
    with pytest.raises(ValueError, match=r"block, stamps"):
        chain.process(np.zeros((4, 8)), np.zeros(3))
    with pytest.raises(ValueError, match="8 channels"):
        chain.process(np.zeros((4, 7)), np.zeros(4))
