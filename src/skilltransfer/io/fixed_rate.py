"""The one control rate of a set of demonstrations, for formats that store a rate instead of time stamps.

robomimic files keep no time stamps at all (only the environment's control frequency) and LeRobot
datasets keep one ``fps`` for every episode, so before writing either, every demonstration's clock
``t`` must be uniform at one common rate. Nothing is resampled here: a clock that is not uniform
is an error that says so and how to resample.
"""

from __future__ import annotations

import numpy as np

from ..data import DemoSet
from ..validation import positive_finite


def _estimate(t: np.ndarray) -> float:
    return float((t.shape[0] - 1) / (t[-1] - t[0]))


def _worst(t: np.ndarray, rate: float) -> tuple[int, float]:
    """The sample farthest from the uniform grid ``t[0] + i / rate``, and how far (s)."""
    off = np.abs(t - (t[0] + np.arange(t.shape[0]) / rate))
    worst = int(np.argmax(off))
    return worst, float(off[worst])


def common_rate(demos: DemoSet, rate_hz: float | None, *, tolerance_s: float, fmt: str, hint: str = "") -> float:
    """The rate (Hz) every demonstration's ``t`` is sampled at, within ``tolerance_s`` of a uniform grid.

    Without ``rate_hz`` the rate is the first clock's mean rate, rounded to the fewest decimals (20 Hz
    rather than 19.9999993 Hz from float32 time stamps) that still put every clock on its grid.

    Parameters
    ----------
    demos : DemoSet
    rate_hz : float, optional
        The rate to write; default the one the clocks show.
    tolerance_s : float
        Largest allowed distance (s) of a time stamp from ``t[0] + i / rate_hz``.
    fmt : str
        The format's name, for the messages.
    hint : str
        Another way out, added to the message (e.g. an option that widens the tolerance).

    Raises
    ------
    ValueError
        When a clock is not uniform at the rate (the demonstrations run at different rates, or
        ``rate_hz`` disagrees with the clocks); the message names the demonstration and the sample.
    """
    given = None if rate_hz is None else positive_finite(rate_hz, "rate_hz")
    rate = given
    if rate is None:
        estimate = _estimate(demos[0].t)
        candidates = [round(estimate, digits) for digits in range(7)] + [estimate]
        rate = next((c for c in candidates if c > 0 and all(_worst(d.t, c)[1] <= tolerance_s for d in demos)), estimate)
    for demo in demos:
        worst, off = _worst(demo.t, rate)
        if off > tolerance_s:
            source = f"rate_hz={given:g}" if given is not None else f"{rate:.9g} Hz (the rate of {demos[0].name!r})"
            raise ValueError(
                f"t: {fmt} needs samples at one uniform rate; demonstration {demo.name!r} (mean rate "
                f"{_estimate(demo.t):.9g} Hz) has t[{worst}]={float(demo.t[worst])!r} s, {off:.3g} s off the uniform grid "
                f"of {source} (tolerance {tolerance_s:g} s); resample first (demos.resample(rate_hz=...)){hint}"
            )
    return float(rate)
