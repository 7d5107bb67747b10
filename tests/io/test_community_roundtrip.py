"""Property tests: any valid DemoSet at one uniform rate survives robomimic and LeRobot (float64) round trips."""

import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as hs
from strategies import _json, _name, layouts, matrix

import skilltransfer as st
from skilltransfer import Demonstration, DemoSet


@hs.composite
def uniform_demosets(draw):
    widths, _, columns = draw(layouts())  # signals have no place in either format
    rate = draw(hs.sampled_from([10.0, 12.5, 20.0, 30.0, 100.0, 1000.0]))
    names = draw(hs.lists(_name, min_size=1, max_size=3, unique=True))
    demos = []
    for name in names:
        n = draw(hs.integers(2, 25))
        t0 = draw(hs.integers(0, 100_000)) / 1000.0
        demos.append(Demonstration(
            t=t0 + np.arange(n) / rate, **{k: matrix(draw, n, w) for k, w in widths.items()},
            score=draw(hs.none() | hs.floats(1.0, 10.0)), name=name, columns=columns,
            meta=draw(hs.dictionaries(hs.text(max_size=6), _json, max_size=3))))
    return DemoSet(demos, meta=draw(hs.dictionaries(hs.text(max_size=6), _json, max_size=3)))


@given(uniform_demosets())
def test_robomimic_round_trip(tmp_path_factory, demos):
    path = tmp_path_factory.mktemp("rm") / "demos.hdf5"
    st.save(demos, path, format="robomimic")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = st.load(path)
    assert back.meta == demos.meta and back.names == demos.names
    for a, b in zip(demos, back):
        np.testing.assert_allclose(b.t, a.t, rtol=0, atol=1e-9)
        for key in a.fields:
            np.testing.assert_array_equal(getattr(b, key), getattr(a, key))
        assert (b.score, b.meta, b.columns) == (a.score, a.meta, a.columns)


@given(uniform_demosets())
def test_lerobot_round_trip(tmp_path_factory, demos):
    pytest.importorskip("pyarrow")
    path = tmp_path_factory.mktemp("lr") / "demos"
    st.save(demos, path, format="lerobot", dtype="float64")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert st.load(path).equals(demos)
