"""Local and Ray backends give identical results for the same seeds (a real local Ray cluster)."""

import numpy as np
import pytest

from skilltransfer import load
from skilltransfer.distributed import learn_many, run_jobs, sweep
from skilltransfer.segmentation import BPARHMM
from skilltransfer.segmentation.synthetic import ar_hmm_sequences


def _square(x):
    return x * x


def _noisy_mean(n, seed):
    return float(np.random.default_rng(seed).normal(size=n).mean())


@pytest.fixture(scope="module")
def ray_cluster():
    ray = pytest.importorskip("ray")
    import sys

    # The workers cannot import this test module (tests/ is not a package on their path): ship its
    # functions by value, as a user's notebook or script would need too.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def test_run_jobs_keeps_the_order_on_every_backend(ray_cluster):
    items = list(range(7))
    expected = [i * i for i in items]
    assert run_jobs(_square, items, "local", n_jobs=1) == expected
    assert run_jobs(_square, items, "local", n_jobs=2) == expected
    assert run_jobs(_square, items, "ray") == expected


def test_bparhmm_chains_on_ray_equal_the_local_ones(ray_cluster):
    rng = np.random.default_rng(0)
    seqs, *_ = ar_hmm_sequences(rng, [[0, 1], [1, 0], [0, 1, 0]], n_dims=2, n_samples=120)
    local = BPARHMM(n_iter=25, n_chains=3, n_jobs=2, random_state=7).fit(seqs)
    remote = BPARHMM(n_iter=25, n_chains=3, backend="ray", random_state=7).fit(seqs)
    np.testing.assert_array_equal(local.log_likelihood_, remote.log_likelihood_)
    for a, b in zip(local.labels_, remote.labels_):
        np.testing.assert_array_equal(a, b)


def test_sweeps_and_batch_learning_agree_across_backends(ray_cluster):
    grid = {"n": [10, 1000], "seed": [0, 1, 2]}
    local, remote = sweep(_noisy_mean, grid, "local"), sweep(_noisy_mean, grid, "ray")
    assert local == remote and [p for p, _ in local][:2] == [{"n": 10, "seed": 0}, {"n": 10, "seed": 1}]
    demos = load("lasa:Angle")
    sets = {"first": demos[:3], "last": demos[4:]}
    a = learn_many(sets, "gmr-dmp", "local", n_components=4, random_state=0)
    b = learn_many(sets, "gmr-dmp", "ray", n_components=4, random_state=0)
    assert list(a) == ["first", "last"] and a["first"].name == "first"
    for name in sets:
        np.testing.assert_array_equal(a[name].model.weights_, b[name].model.weights_)


def test_bad_backends_and_grids_are_named():
    with pytest.raises(ValueError, match="backend"):
        run_jobs(_square, [1], "spark")
    with pytest.raises(ValueError, match="backend"):
        BPARHMM(n_iter=2, n_chains=1, backend="spark").fit([np.zeros((10, 1)) + np.arange(10)[:, None]])
    with pytest.raises(ValueError, match="grid"):
        sweep(_noisy_mean, {})
    with pytest.raises(ValueError, match="demosets"):
        learn_many({}, "dmp")


def test_progress_is_reported_as_each_chain_finishes_not_at_the_end():
    import time

    rng = np.random.default_rng(1)
    seqs, *_ = ar_hmm_sequences(rng, [[0, 1], [1, 0]], n_dims=2, n_samples=100)
    calls = []
    BPARHMM(n_iter=30, n_chains=3, n_jobs=1, random_state=0).fit(seqs, progress=lambda d, n: calls.append((d, n, time.perf_counter())))
    assert [(d, n) for d, n, _ in calls] == [(1, 3), (2, 3), (3, 3)]
    gaps = np.diff([stamp for *_, stamp in calls])
    assert np.all(gaps > 1e-3)  # one call per finished chain (each takes tens of ms), not all at the end
