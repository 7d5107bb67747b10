"""BP-AR-HMM segmentation of several demonstrations into shared sub-skills (4.4)–(4.10).

The beta-process autoregressive HMM of Fox, Hughes, Sudderth & Jordan (Ann. Appl. Stat. 2014),
written by hand: no maintained Python implementation exists (the references are the MATLAB
toolboxes of Fox/Sudderth, modified by Niekum, and of Hughes). The model, per the book:
``B ~ BP(1, B0)`` gives behaviours θ_k = (A_k, Σ_k) with weights ω_k; each sequence i picks a binary
feature vector f_i by a Bernoulli process; sticky transitions ``π_j^(i) ~ Dir([γ, …, γ+κ, …, γ] ⊗ f_i)``
(4.8)–(4.9); ``z_t ~ π_{z_{t−1}}``; ``y_t = Σ_j A_{j,z_t} y_{t−j} + e_t(z_t)`` (4.10). The sampler's moves
are in :mod:`.features`, :mod:`.hmm_sampling`, :mod:`.mniw` and :mod:`.chain`; this module holds the
estimator: input handling, preprocessing, several chains in parallel, and the winning chain's output.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from functools import partial
from typing import Any

import numpy as np

from ..data import Demonstration, DemoSet
from ..distributed import run_jobs
from ..serialization import Model
from ..validation import describe, positive_finite, positive_int, validate_samples
from . import chain, mniw
from .preprocessing import lag_embed, smooth_subsample, standardise


class BPARHMM(Model):
    """Beta-process AR-HMM: joint segmentation of several time series into shared behaviours.

    Parameters
    ----------
    ar_order : int
        Autoregressive order r of (4.10), >= 1.
    n_iter : int
        MCMC sweeps per chain (the book: 1200).
    n_chains : int
        Independent chains (the book: 10); the one with the highest final log-likelihood wins.
    alpha, gamma, kappa : float
        Start values and prior means of the IBP mass α, the transition concentration γ and the
        sticky self-transition bonus κ (Niekum's defaults 1, 0.1, 100). Each has a Gamma prior of
        shape 1 with that mean.
    sample_hyperparameters : bool
        Resample α (conjugate Gamma), γ and κ (MH) every sweep; False keeps them fixed.
    ar_precision : float
        Column precision K = ar_precision · I of the matrix-normal prior of A_k (mean 0).
    preprocess : bool
        Zero mean and unit-variance first differences per dimension (pooled over sequences).
    subsample, smooth : int
        Keep every ``subsample``-th sample after a centred moving average over ``smooth`` samples
        (1 = off). Labels are returned at the original rate.
    fields : sequence of str or None
        For Demonstration input, the per-sample fields stacked as y_t (the book: ``("x", "stiffness")``).
        None: ``x`` (or ``q`` when there is no ``x``), then ``stiffness`` when present.
    n_jobs : int or None
        Local processes running chains in parallel (None: one per core, at most n_chains; 1: in this process).
    backend : {"local", "ray"}
        Where the chains run (:func:`skilltransfer.distributed.run_jobs`): this machine's processes or a
        Ray cluster (the ``[distributed]`` extra). Each chain's seed comes from ``random_state``, so both
        give the same result.
    executor : object or None
        Anything with ``map(fn, iterable)`` (a ``concurrent.futures`` executor, ``ray.util.multiprocessing.Pool``)
        to run the chains on instead of ``backend``.
    random_state : int, numpy Generator or None
        Seeds every chain (chain c gets the c-th child of one SeedSequence).

    Attributes
    ----------
    labels_ : list of (T_i,) int arrays
        Behaviour of every original sample of every sequence, 0 … n_behaviours_ − 1.
    segments_ : list of list of (start, end, label)
        Runs of equal label per sequence, ``end`` exclusive.
    features_ : (N, n_behaviours_) bool
        Sequence i uses behaviour k (it labels at least one of its samples).
    log_likelihood_ : (n_chains, n_iter)
        ``log p(y | F, η, θ)`` (states summed out, preprocessed units) after every sweep of every chain.
    best_chain_ : int
    ar_coefs_ : (n_behaviours_, d, d·r), noise_covariances_ : (n_behaviours_, d, d)
        The winning sample's (A_k, Σ_k), in preprocessed units.
    hyperparameters_ : (n_chains, n_iter, 3)
        α, γ, κ after every sweep.
    n_features_ : (n_chains, n_iter)
        Live behaviours after every sweep.
    mean_, scale_ : (d,)
        The preprocessing shift and scale (0 and 1 when ``preprocess=False``).
    """

    def __init__(self, ar_order: int = 1, n_iter: int = 1200, n_chains: int = 10, alpha: float = 1.0,
                 gamma: float = 0.1, kappa: float = 100.0, sample_hyperparameters: bool = True,
                 ar_precision: float = 10.0, preprocess: bool = True, subsample: int = 1, smooth: int = 1,
                 fields=None, n_jobs: int | None = None, backend: str = "local", executor=None, random_state=None):
        self.ar_order = ar_order
        self.n_iter = n_iter
        self.n_chains = n_chains
        self.alpha = alpha
        self.gamma = gamma
        self.kappa = kappa
        self.sample_hyperparameters = sample_hyperparameters
        self.ar_precision = ar_precision
        self.preprocess = preprocess
        self.subsample = subsample
        self.smooth = smooth
        self.fields = fields
        self.n_jobs = n_jobs
        self.backend = backend
        self.executor = executor
        self.random_state = random_state

    # ----------------------------------------------------------------- input
    def _fields_of(self, demo: Demonstration) -> tuple[str, ...]:
        if self.fields is not None:
            names = (self.fields,) if isinstance(self.fields, str) else tuple(self.fields)
        else:
            names = ("x" if demo.x is not None else "q",) + (("stiffness",) if demo.stiffness is not None else ())
        for name in names:
            if name not in ("q", "qd", "x", "xd", "stiffness", "force"):
                raise ValueError(f"fields: expected per-sample fields of a Demonstration, got {name!r}")
            if getattr(demo, name) is None:
                raise ValueError(f"fields: demonstration {demo.name!r} has no {name!r}")
        return names

    def _arrays(self, sequences) -> list[np.ndarray]:
        if isinstance(sequences, Demonstration):
            sequences = [sequences]
        if isinstance(sequences, np.ndarray) or not hasattr(sequences, "__len__") or len(sequences) == 0:
            raise TypeError(f"sequences: expected a non-empty list of (T_i, d) arrays or a DemoSet, got {describe(sequences)}")
        out = []
        for i, s in enumerate(sequences):
            if isinstance(s, Demonstration):
                s = np.hstack([getattr(s, f) for f in self._fields_of(s)])
            out.append(validate_samples(s, f"sequences[{i}]", None))
        d = out[0].shape[1]
        for i, s in enumerate(out):
            if s.shape[1] != d:
                raise ValueError(f"sequences[{i}]: expected {d} columns (as sequences[0]), got shape {s.shape}")
        return out

    def _chain_data(self, raw: list[np.ndarray]) -> tuple[chain.ChainData, np.ndarray, np.ndarray]:
        r = positive_int(self.ar_order, "ar_order")
        sub = positive_int(self.subsample, "subsample")
        smooth = positive_int(self.smooth, "smooth")
        seqs = [smooth_subsample(s, smooth, sub) for s in raw]
        for i, s in enumerate(seqs):
            if s.shape[0] < r + 2:
                raise ValueError(f"sequences[{i}]: expected at least ar_order + 2 = {r + 2} samples after "
                                 f"subsampling by {sub}, got {s.shape[0]} (of {raw[i].shape[0]})")
        if self.preprocess:
            seqs, mean, scale = standardise(seqs)
        else:
            mean, scale = np.zeros(seqs[0].shape[1]), np.ones(seqs[0].shape[1])
        pairs = [lag_embed(s, r) for s in seqs]
        X, Y = [p[0] for p in pairs], [p[1] for p in pairs]
        prior = mniw.default_prior(np.concatenate(seqs), r, positive_finite(self.ar_precision, "ar_precision"))
        return chain.ChainData(X, Y, prior), mean, scale

    # ----------------------------------------------------------------- fit
    def _seeds(self) -> list[np.random.SeedSequence]:
        seed = self.random_state
        if isinstance(seed, np.random.Generator):
            seed = int(seed.integers(2**63 - 1))
        elif isinstance(seed, np.random.RandomState):
            seed = int(seed.randint(2**31 - 1))
        return np.random.SeedSequence(seed).spawn(self.n_chains)

    def _run(self, data: chain.ChainData, progress: Callable[[int, int], None] | None) -> list[dict]:
        job = partial(chain.run_chain, data, self.n_iter, alpha=float(self.alpha), gamma=float(self.gamma),
                      kappa=float(self.kappa), sample_hyperparameters=bool(self.sample_hyperparameters))
        seeds = self._seeds()

        def collect(results) -> list[dict]:
            done = []
            for result in results:
                done.append(result)
                if progress is not None:
                    progress(len(done), len(seeds))
            return done

        if self.executor is not None:
            return collect(self.executor.map(job, seeds))

        def arrived(i: int, _result: dict) -> None:
            if progress is not None:
                progress(i + 1, len(seeds))

        return run_jobs(job, seeds, self.backend, self.n_jobs, on_result=arrived)

    def fit(self, sequences, progress: Callable[[int, int], None] | None = None) -> BPARHMM:
        """Sample the posterior of every chain on ``sequences`` and keep the best chain's last sample.

        Parameters
        ----------
        sequences : list of (T_i, d) arrays, a DemoSet or a list of Demonstration
            At least ``ar_order + 2`` samples each (after subsampling); d alike.
        progress : callable ``(chains_done, n_chains)``, optional
            Called as the chains finish (in chain order), e.g. to drive a progress bar.
        """
        positive_int(self.n_iter, "n_iter")
        positive_int(self.n_chains, "n_chains")
        for name in ("alpha", "gamma", "kappa"):
            positive_finite(getattr(self, name), name)
        raw = self._arrays(sequences)
        data, self.mean_, self.scale_ = self._chain_data(raw)
        runs = self._run(data, progress)
        self.log_likelihood_ = np.array([r["log_likelihood"] for r in runs])
        self.hyperparameters_ = np.array([r["hyper"] for r in runs])
        self.n_features_ = np.array([r["n_features"] for r in runs])
        self.best_chain_ = int(np.argmax(self.log_likelihood_[:, -1]))
        best = runs[self.best_chain_]
        self._set_result(best, [s.shape[0] for s in raw])
        return self

    def _set_result(self, run: dict, lengths: list[int]) -> None:
        r, sub = int(self.ar_order), int(self.subsample)
        z_all = np.concatenate(run["z"])
        order = []  # behaviours by first appearance
        for k in z_all:
            if k not in order:
                order.append(int(k))
        relabel = {k: j for j, k in enumerate(order)}
        pos = {int(k): j for j, k in enumerate(run["features"])}
        self.ar_coefs_ = np.array([run["A"][pos[k]] for k in order])
        self.noise_covariances_ = np.array([run["S"][pos[k]] for k in order])
        self.labels_ = []
        for zi, T in zip(run["z"], lengths):
            lab = np.array([relabel[int(k)] for k in zi])
            lab = np.concatenate([np.full(r, lab[0]), lab])  # the first r samples have no regressor
            index = np.minimum(np.arange(T) // sub, lab.size - 1)
            self.labels_.append(lab[index])
        self.n_behaviours_ = len(order)
        self.features_ = np.array([[np.any(lab == k) for k in range(self.n_behaviours_)] for lab in self.labels_])
        self.segments_ = [runs_of(lab) for lab in self.labels_]

    # ----------------------------------------------------------------- output
    def split(self, demoset) -> dict[int, DemoSet]:
        """The fitted demonstrations cut at the segment boundaries, grouped by behaviour.

        Returns ``{label: DemoSet}``; a segment becomes a Demonstration named ``<name>_seg<j>`` with
        every per-sample field sliced (raw sEMG/IMU signals dropped) and ``meta["segment"]`` =
        ``{"source", "start", "end", "label"}``. Segments of one sample are skipped.
        """
        self._check_fitted()
        demos = list(demoset)
        if len(demos) != len(self.labels_) or any(d.n_samples != lab.size for d, lab in zip(demos, self.labels_)):
            raise ValueError("demoset: expected the demonstrations this model was fitted on "
                             f"({[lab.size for lab in self.labels_]} samples), got "
                             f"{[getattr(d, 'n_samples', None) for d in demos]}")
        groups: dict[int, list[Demonstration]] = {}
        for demo, segs in zip(demos, self.segments_):
            for j, (start, end, label) in enumerate(segs):
                if end - start < 2:
                    continue
                sliced = {f: getattr(demo, f)[start:end] for f in ("q", "qd", "x", "xd", "stiffness", "force")
                          if getattr(demo, f) is not None}
                meta = dict(demo.meta or {})
                meta["segment"] = {"source": demo.name, "start": int(start), "end": int(end), "label": int(label)}
                groups.setdefault(int(label), []).append(
                    replace(demo, t=demo.t[start:end], emg=None, imu=None, name=f"{demo.name}_seg{j}", meta=meta,
                            **sliced))
        return {k: DemoSet(v) for k, v in sorted(groups.items())}

    def _params(self) -> dict[str, Any]:
        params = self.get_params(deep=False)
        params["executor"] = None  # a live executor is not part of the model file
        return params

    def _check_fitted(self) -> None:
        if not hasattr(self, "labels_"):
            raise RuntimeError("BPARHMM: not fitted yet; call fit(sequences) first")

    def _get_state(self) -> dict[str, Any]:
        return {"labels": np.concatenate(self.labels_), "lengths": np.array([lab.size for lab in self.labels_]),
                "log_likelihood": self.log_likelihood_, "hyperparameters": self.hyperparameters_,
                "n_features": self.n_features_, "best_chain": self.best_chain_, "ar_coefs": self.ar_coefs_,
                "noise_covariances": self.noise_covariances_, "mean": self.mean_, "scale": self.scale_}

    def _set_state(self, state: dict[str, Any]) -> None:
        cuts = np.cumsum(np.asarray(state["lengths"]))[:-1]
        self.labels_ = [np.asarray(x, dtype=int) for x in np.split(np.asarray(state["labels"]), cuts)]
        self.log_likelihood_ = np.asarray(state["log_likelihood"])
        self.hyperparameters_ = np.asarray(state["hyperparameters"])
        self.n_features_ = np.asarray(state["n_features"])
        self.best_chain_ = int(state["best_chain"])
        self.ar_coefs_ = np.asarray(state["ar_coefs"])
        self.noise_covariances_ = np.asarray(state["noise_covariances"])
        self.mean_, self.scale_ = np.asarray(state["mean"]), np.asarray(state["scale"])
        self.n_behaviours_ = self.ar_coefs_.shape[0]
        self.features_ = np.array([[np.any(lab == k) for k in range(self.n_behaviours_)] for lab in self.labels_])
        self.segments_ = [runs_of(lab) for lab in self.labels_]


def runs_of(labels: np.ndarray) -> list[tuple[int, int, int]]:
    """(start, end, label) for every run of equal values in ``labels``, ``end`` exclusive."""
    cuts = np.flatnonzero(np.diff(labels)) + 1
    starts = np.concatenate([[0], cuts])
    ends = np.concatenate([cuts, [labels.size]])
    return [(int(s), int(e), int(labels[s])) for s, e in zip(starts, ends)]
