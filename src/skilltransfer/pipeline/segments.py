"""Stage 3, ``segment``: each demonstration cut into reach, carry and retreat at its grasp and release.

The cuts come from what the robot records, by the difference method (4.1)–(4.3) applied to the load
on the flange instead of the pen height: with ``L(t) = ‖F(t)‖`` and ``L' ≈ ΔL/Δt`` (4.1), the gaping
factor ``ξ = sign(L' − θ)`` (4.2)–(4.3) is +1 while the load comes on faster than θ N/s — the lift-off
— and ``sign(−L' − θ)`` is +1 while it goes off — the set-down. θ scales with the object: it is
``theta`` (default 2) times the median load while holding, per second. Runs shorter than
:data:`MIN_RUN` intervals are ignored (the grasp weld's one-sample jolt), and so is the fall with which the gripper lets go (the load never comes back above :data:`HELD` of
its peak after it): a set-down ends while the gripper still holds the object. The gripper acts during the pauses around these events, which the hand's
speed shows (below ``still_speed``): the **grasp** is the middle of the last pause that begins before
the lift-off (up to the lift-off; where the tutor closed the gripper), the **release** the end of the
first pause that ends after the set-down (where it opened). Segments: ``reach`` [0, grasp], ``carry`` [grasp, release],
``retreat`` [release, end] (sample indices, ends shared).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..data import Demonstration, DemoSet
from ..segmentation.difference import difference_quotient, gaping_factor, true_runs
from .config import PipelineConfig

__all__ = ["MIN_RUN", "SEGMENTS", "CarrySegmentation", "piece", "segment_carry", "segment_demos"]

MIN_RUN = 2
"""Intervals of ξ = 1 a lift-off or set-down needs (2 at 100 Hz: 20 ms)."""
HELD = 0.05
"""The gripper holds something while the load exceeds this fraction of its peak."""
SEGMENTS = ("reach", "carry", "retreat")


@dataclass(frozen=True)
class CarrySegmentation:
    """Where one demonstration's sub-skills begin and end (sample indices into its clock).

    ``lift``/``set_down``: first sample of the load's rise and last of its fall; ``grasp``/``release``:
    the gripper's moments; ``bounds``: ``(0, grasp, release, T − 1)``.
    """

    name: str
    lift: int
    set_down: int
    grasp: int
    release: int
    n_samples: int

    @property
    def bounds(self) -> tuple[int, int, int, int]:
        return 0, self.grasp, self.release, self.n_samples - 1

    def span(self, segment: str) -> tuple[int, int]:
        """First and last sample (inclusive) of ``segment`` (one of :data:`SEGMENTS`)."""
        k = SEGMENTS.index(segment)
        return self.bounds[k], self.bounds[k + 1]

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _long_runs(mask: np.ndarray, minimum: int) -> list[tuple[int, int]]:
    return [r for r in true_runs(mask) if r[1] - r[0] + 1 >= minimum]


def segment_carry(demo: Demonstration, theta: float = 2.0, still_speed: float = 0.01) -> CarrySegmentation:
    """Grasp and release of one carry demonstration (module docstring); needs ``force`` and ``x``.

    ``theta`` is in held loads per second: the difference method's θ (N/s) is ``theta`` times the
    median load while holding, so a 2 N bottle and an 8 N cube are cut alike.

    Raises
    ------
    ValueError
        Naming the demonstration, when its load never rises or falls faster than ``theta`` N/s, or the
        hand never pauses before the lift-off or after the set-down.
    """
    if demo.force is None or demo.x is None:
        raise ValueError(f"demos: {demo.name!r} needs force and x to be segmented at its grasp and release")
    load = np.linalg.norm(demo.force, axis=1)
    slope = difference_quotient(load, demo.t)
    held = np.flatnonzero(load > HELD * load.max())
    carried = float(np.median(load[held])) if held.size else 0.0
    rate = theta * carried
    rises = _long_runs(gaping_factor(slope, rate) == 1, MIN_RUN) if carried > 0 else []
    falls = [r for r in _long_runs(gaping_factor(-slope, rate) == 1, MIN_RUN) if r[1] + 1 < held[-1]] if carried > 0 else []
    if not rises or not falls or falls[-1][1] < rises[0][0]:
        raise ValueError(f"demos: {demo.name!r}: the flange load never comes on and goes off faster than "
                         f"theta={theta} held loads per second ({rate:.2f} N/s; peak {load.max():.2f} N); no object "
                         f"was lifted and set down")
    lift, set_down = rises[0][0], falls[-1][1] + 1
    speed = np.linalg.norm(demo.xd if demo.xd is not None else np.gradient(demo.x, demo.t, axis=0), axis=1)
    pauses = _long_runs(speed < still_speed, 2)
    # The load starts rising while the hand is still slow, and the set-down may end inside the release
    # pause: a pause counts if it starts before the lift-off (ends after the set-down).
    before = [p for p in pauses if p[0] < lift]
    after = [p for p in pauses if p[1] > set_down]
    if not before or not after:
        raise ValueError(f"demos: {demo.name!r}: the hand does not pause (speed < {still_speed} m/s) "
                         f"{'before the lift-off' if not before else 'after the set-down'}; cannot place the "
                         f"{'grasp' if not before else 'release'}")
    grasp = min((before[-1][0] + min(before[-1][1], lift)) // 2, lift - 1)
    release = after[0][1]
    return CarrySegmentation(str(demo.name), int(lift), int(set_down), int(grasp), int(release), demo.n_samples)


def segment_demos(demos: DemoSet, config: PipelineConfig) -> list[CarrySegmentation]:
    """:func:`segment_carry` of every demonstration with the configuration's θ and pause speed."""
    return [segment_carry(d, config.load_rate_threshold, config.still_speed) for d in demos]


def piece(demo: Demonstration, first: int, last: int) -> Demonstration:
    """Samples ``first..last`` (inclusive) of the per-sample fields, clock from 0; raw signals are left out."""
    rows = slice(first, last + 1)
    values = {k: getattr(demo, k)[rows] for k in demo.fields}
    return Demonstration(t=demo.t[rows] - demo.t[first], score=demo.score, name=demo.name, meta=demo.meta,
                         columns=demo.columns, **values)
