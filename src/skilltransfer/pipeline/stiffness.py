"""Stage 2, ``stiffness``: the tutor's stiffness profile from raw sEMG, (3.1)–(3.3) and (3.6).

1. Envelope (3.6) of every channel (20–450 Hz band, squared, 10 Hz low-pass, 40-sample moving
   average; causal, as online — :data:`ZERO_PHASE`), read on the demonstration's clock.
2. Incremental stiffness (3.1)–(3.3): the force model is calibrated on the push trials (mean
   envelope and force after the first 0.5 s of each), then ΔK is summed along the demonstration. It
   starts from the relaxed trial's envelope, so ``K̂(t)`` is the endpoint stiffness above the relaxed
   arm's, N/m per axis.
3. The robot's stiffness indicator ``p̂(t) = mean_j K̂_j(t) / K̂_j(co-contracted)``: 0 relaxed, 1 at
   full co-contraction (the normalisation of (3.7)'s indicator by a maximal contraction). It is what
   the impedance DMPs learn and what the reproduction maps onto the robot's joint gains
   (:func:`~skilltransfer.control.indicator_to_stiffness`). It is not clipped: values a little
   outside [0, 1] are the estimate's error, and the reproduction counts any it clips.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..data import DemoSet, interpolate_rows
from ..emg import IncrementalStiffness, envelope
from .recording import Calibration

__all__ = ["SETTLE_S", "calibrate", "estimate_stiffness", "with_indicator"]

ZERO_PHASE = False
"""The demonstrations' envelopes are causal (the online filter's): a zero-phase envelope anticipates the
release by tens of ms, so a carry segment cut at the release would end on a relaxing indicator and
its DMP's stiffness goal would understate the carrying level."""
SETTLE_S = 0.5
"""The start of a calibration trial left out of its mean (the envelope filters settling), s."""


def _trial_means(calibration: Calibration, indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    skip = int(round(SETTLE_S * calibration.rate_hz))
    env = [envelope(calibration.emg[i], calibration.rate_hz, zero_phase=True)[skip:].mean(axis=0) for i in indices]
    return np.array(env), calibration.force[indices, skip:].mean(axis=1)


def calibrate(calibration: Calibration) -> tuple[IncrementalStiffness, np.ndarray, np.ndarray]:
    """The fitted incremental model, the relaxed mean envelope (C,) and the stiffness span (3,) N/m
    from relaxed to fully co-contracted."""
    envelopes, forces = _trial_means(calibration, calibration.trials("push"))
    model = IncrementalStiffness(signs=calibration.signs).fit(envelopes, forces)
    relaxed = _trial_means(calibration, calibration.trials("relaxed"))[0][0]
    contracted = _trial_means(calibration, calibration.trials("co-contracted"))[0][0]
    span = model.predict(np.vstack([relaxed, contracted]))[1]
    if np.any(span <= 0):
        raise ValueError(f"calibration: the co-contracted trial shows no more stiffness than the relaxed one "
                         f"(span {span.tolist()} N/m); record it again")
    return model, relaxed, span


def estimate_stiffness(demos: DemoSet, calibration: Calibration) -> tuple[DemoSet, dict[str, np.ndarray]]:
    """The demonstrations with ``stiffness`` = p̂ (T, 1), and ``{name: K̂ (T, 3) N/m above relaxed}``."""
    model, relaxed, span = calibrate(calibration)
    indicator, endpoint = {}, {}
    for demo in demos:
        if demo.emg is None:
            raise ValueError(f"demos: {demo.name!r} has no sEMG to estimate its stiffness from")
        env = envelope(demo.emg, zero_phase=ZERO_PHASE)
        on_clock = interpolate_rows(demo.t, demo.emg.t, env)
        k_hat = model.predict(np.vstack([relaxed, on_clock]))[1:]
        endpoint[demo.name] = k_hat
        indicator[demo.name] = (k_hat / span).mean(axis=1)
    return with_indicator(demos, indicator), endpoint


def with_indicator(demos: DemoSet, indicator: dict[str, np.ndarray]) -> DemoSet:
    """The demonstrations with ``stiffness`` = ``indicator[name]`` (T,) as (T, 1), unit ``"indicator"``."""
    out = []
    for demo in demos:
        units = {**demo.meta.get("units", {}), "stiffness": "indicator"}
        out.append(replace(demo, stiffness=np.asarray(indicator[demo.name])[:, None], meta={**demo.meta, "units": units}))
    return DemoSet(out, meta=demos.meta)
