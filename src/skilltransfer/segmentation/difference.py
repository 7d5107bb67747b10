"""Difference-method segmentation of writing strokes at pen lifts, (4.1)–(4.3).

The book's notation: the pen height ``y`` depends on the independent variable ``z`` (time, or the
sample index); ``y'_i ≈ (y_{i+1} − y_i) / (z_{i+1} − z_i)`` (4.1) and ``ξ_i = sign(y'_i − θ)``
(4.2)–(4.3), θ = 0.5. ``ξ_i = 1`` marks the pen lifting at the end of a stroke. The book's text
calls the pen height "the z coordinate" (the robot's Cartesian Z); in (4.1) that quantity is ``y``.

Nothing here is from a library: it is a few lines of numpy, the book's rule plus two documented
options that make it usable on noisy data (``min_run``, ``min_gap``) and one that trims the in-air
travel and the pen's descent from the start of each stroke (``theta_down``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..data import PER_SAMPLE_FIELDS, Demonstration
from ..validation import check_finite, describe, finite, float_array, positive_int, validate_time

__all__ = ["difference_quotient", "difference_segments", "gaping_factor", "true_runs"]


def difference_quotient(y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The forward difference quotient (4.1): ``(y[i+1] − y[i]) / (z[i+1] − z[i])``, shape ``(T − 1,)``."""
    return np.diff(y) / np.diff(z)


def gaping_factor(y_prime: np.ndarray, theta: float = 0.5) -> np.ndarray:
    """The gaping factor (4.2)–(4.3): ``ξ = sign(y' − θ)`` in {−1, 0, 1}, as int8."""
    return np.sign(y_prime - theta).astype(np.int8)


def true_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive (first, last) index pairs of the runs of True in a 1-D boolean mask."""
    padded = np.concatenate(([False], mask, [False])).astype(np.int8)
    edges = np.diff(padded)
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1) - 1
    return list(zip(starts.tolist(), stops.tolist()))


def _height_and_clock(y: Any, z: Any, axis: int, field: str) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(y, Demonstration):
        values = getattr(y, field) if field in PER_SAMPLE_FIELDS else None
        if values is None:
            present = [f for f in PER_SAMPLE_FIELDS if getattr(y, f) is not None]
            raise ValueError(f"field: expected a per-sample field of the demonstration among {present}, got {field!r}")
        if isinstance(axis, bool) or not isinstance(axis, (int, np.integer)) or not -values.shape[1] <= axis < values.shape[1]:
            raise ValueError(
                f"axis: expected a column index of {field} (shape {values.shape}), got {axis!r}"
            )
        height = np.asarray(values[:, axis], dtype=np.float64)
        if z is None or (isinstance(z, str) and z == "t"):
            clock = np.asarray(y.t, dtype=np.float64)
        elif isinstance(z, str) and z == "index":
            clock = np.arange(height.shape[0], dtype=np.float64)
        else:
            raise ValueError(f"z: for a Demonstration expected 't' or 'index', got {describe(z)}")
        return height, clock
    height = float_array(y, "y")
    if height.ndim == 2 and height.shape[1] == 1:
        height = height[:, 0]
    if height.ndim != 1:
        raise ValueError(f"y: expected the pen height as shape (T,) (or a Demonstration), got shape {height.shape}")
    check_finite(height, "y")
    if height.shape[0] < 2:
        raise ValueError(f"y: expected at least 2 samples, got {height.shape[0]}")
    if z is None or (isinstance(z, str) and z == "index"):
        return height, np.arange(height.shape[0], dtype=np.float64)
    clock = validate_time(z, "z", min_samples=1)
    if clock.shape != height.shape:
        raise ValueError(f"z: expected shape {height.shape} (one value per sample of y), got shape {clock.shape}")
    return height, clock


def difference_segments(
    y: Any,
    z: Any = None,
    theta: float = 0.5,
    *,
    field: str = "x",
    axis: int = 2,
    min_run: int = 1,
    min_gap: int = 1,
    min_length: int = 2,
    theta_down: float | None = None,
) -> list[tuple[int, int]]:
    """Split a writing demonstration into strokes at the pen lifts. Implements (4.1)–(4.3).

    Parameters
    ----------
    y : array_like, shape (T,), or Demonstration
        The pen height (the book's ``y``; the robot's Cartesian Z in the writing experiment). For a
        :class:`~skilltransfer.data.Demonstration` the height is ``demo.<field>[:, axis]``.
    z : array_like, shape (T,), or {"t", "index"}, optional
        The independent variable of (4.1), strictly increasing: time stamps or the sample index
        (default for arrays). For a Demonstration, ``"t"`` (default, its clock in s) or ``"index"``.
    theta : float
        The threshold θ of (4.2), in units of ``y`` per unit of ``z`` (book: 0.5, which suits heights in
        mm against the sample index of the iiwa's output; with metres against seconds it is 0.5 m/s).
    field, axis : str, int
        Which column of a Demonstration holds the pen height (default ``x[:, 2]``).
    min_run : int
        A lift must show ``ξ = 1`` on at least this many consecutive intervals; shorter runs (a single
        noisy sample) are ignored. ``1`` is the book's rule. The same holds for the descents that
        ``theta_down`` looks for.
    min_gap : int
        Lift runs separated by fewer than this many intervals are one lift (a lift whose speed dips
        below θ half-way). ``1`` (no merging) is the book's rule.
    min_length : int
        Pieces with fewer samples are dropped (default 2: a stroke needs a segment to draw).
    theta_down : float, optional
        If given, a stroke starts where the pen lands again: after the last interval of the first
        run with ``y' < −theta_down`` following the lift; a piece with no landing (the pen ends in the
        air) is dropped. ``None`` (the book): a stroke starts right after the previous lift.

    Returns
    -------
    list of (start, end)
        Half-open sample ranges ``[start, end)``, in order. A lift on intervals ``a..b`` (``ξ_a = …
        = ξ_b = 1``, the height rising from sample ``a`` to sample ``b + 1``) ends a stroke at
        ``end = a + 1`` (sample ``a`` is the last with the pen down) and starts the next piece at
        ``b + 1``.
    """
    height, clock = _height_and_clock(y, z, axis, field)
    theta = finite(theta, "theta")
    min_run = positive_int(min_run, "min_run")
    min_gap = positive_int(min_gap, "min_gap")
    min_length = positive_int(min_length, "min_length")
    if theta_down is not None:
        theta_down = finite(theta_down, "theta_down")
    slope = difference_quotient(height, clock)
    xi = gaping_factor(slope, theta)

    lifts = [r for r in true_runs(xi == 1) if r[1] - r[0] + 1 >= min_run]
    merged: list[list[int]] = []
    for first, last in lifts:
        if merged and first - merged[-1][1] - 1 < min_gap:
            merged[-1][1] = last
        else:
            merged.append([first, last])

    n = height.shape[0]
    pieces: list[tuple[int, int]] = []
    start = 0
    for first, last in merged:
        pieces.append((start, first + 1))
        start = last + 1
    pieces.append((start, n))

    if theta_down is not None:
        falling = slope < -theta_down
        landed: list[tuple[int, int]] = [pieces[0]]
        for begin, end in pieces[1:]:
            runs = [r for r in (true_runs(falling[begin:end - 1]) if end - begin > 1 else []) if r[1] - r[0] + 1 >= min_run]
            if not runs:
                continue  # the pen never came down: travel in the air, not a stroke
            landed.append((begin + runs[0][1] + 1, end))
        pieces = landed
    return [(int(a), int(b)) for a, b in pieces if b - a >= min_length]
