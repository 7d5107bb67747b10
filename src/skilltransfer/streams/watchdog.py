"""The dropout watchdog: a stream silent for ``timeout_s`` is stale → safe stiffness, reported.

Staleness is judged on arrival (this machine's LSL clock when samples were pulled), so it needs no
trust in the sender's clock: the stream is stale once ``now − last_arrival > timeout_s``, and fresh
again as soon as a sample arrives. Each stale period is one :class:`Dropout` (times on the LSL clock,
s) in :attr:`DropoutWatchdog.events`; ``on_event`` is called when one opens and when it closes.
The watchdog's own detection delay is at most ``timeout_s`` plus the caller's polling period.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from ..validation import float_array, positive_finite

__all__ = ["Dropout", "DropoutWatchdog"]


@dataclass
class Dropout:
    """One stale period of a stream (LSL clock, s).

    Attributes
    ----------
    stream : str
        The stream's name.
    last_arrival_s : float
        When the last sample before the silence was pulled (or the watchdog started, if none came).
    last_stamp_s : float or None
        That sample's stamp.
    detected_s : float
        When the watchdog declared the stream stale.
    recovered_s, resumed_stamp_s : float or None
        When samples came back and the first one's stamp; None while the stream is still stale.
    """

    stream: str
    last_arrival_s: float
    last_stamp_s: float | None
    detected_s: float
    recovered_s: float | None = None
    resumed_stamp_s: float | None = None

    @property
    def latency_s(self) -> float:
        """Detection latency from the last sample's stamp (its arrival if it has none), s."""
        start = self.last_stamp_s if self.last_stamp_s is not None else self.last_arrival_s
        return self.detected_s - start

    @property
    def gap_s(self) -> float | None:
        """The silence in the stream's own stamps, s (None while stale or when no sample came before)."""
        if self.resumed_stamp_s is None or self.last_stamp_s is None:
            return None
        return self.resumed_stamp_s - self.last_stamp_s

    def as_dict(self) -> dict:
        return {**asdict(self), "latency_s": self.latency_s, "gap_s": self.gap_s}


class DropoutWatchdog:
    """Watches one stream's arrivals and holds the safe stiffness while it is stale.

    Parameters
    ----------
    timeout_s : float
        Longest silence still fresh, s (50 ms leaves room for LSL's chunking at 2 kHz).
    safe_stiffness : float or (k,)
        The stiffness reference while stale (the chain's width and unit). Required: what is safe
        depends on the robot, its controller and the task.
    stream : str
        Name used in the events.
    on_event : callable, optional
        ``on_event(dropout)``: called when a dropout opens and when it closes.
    """

    def __init__(self, timeout_s: float = 0.05, *, safe_stiffness, stream: str = "emg",
                 on_event: Callable[[Dropout], None] | None = None):
        self.timeout_s = positive_finite(timeout_s, "timeout_s")
        safe = float_array(safe_stiffness, "safe_stiffness").reshape(-1)
        if safe.size == 0 or not np.isfinite(safe).all() or np.any(safe < 0):
            raise ValueError(f"safe_stiffness: expected finite values >= 0, got {safe.tolist()}")
        self.safe_stiffness = safe
        self.stream = stream
        self.on_event = on_event
        self.events: list[Dropout] = []
        self._last_arrival: float | None = None
        self._last_stamp: float | None = None

    def reset(self, now: float) -> None:
        """Start watching at ``now``: the first sample is due within ``timeout_s``."""
        self.events = []
        self._last_arrival, self._last_stamp = float(now), None

    @property
    def stale(self) -> bool:
        """True from detection until samples return."""
        return bool(self.events) and self.events[-1].recovered_s is None

    def safe(self, width: int) -> np.ndarray:
        """The safe stiffness as (width,) (a single value is broadcast)."""
        if self.safe_stiffness.size not in (1, width):
            raise ValueError(f"safe_stiffness: expected 1 or {width} values (the chain's width), "
                             f"got {self.safe_stiffness.size}")
        return np.broadcast_to(self.safe_stiffness, (width,)).copy()

    def arrived(self, now: float, first_stamp: float, last_stamp: float) -> Dropout | None:
        """Samples stamped ``first_stamp``..``last_stamp`` were pulled at ``now``; the dropout it closes, if any."""
        if self._last_arrival is None:
            raise RuntimeError("arrived: call reset(now) first")
        closed = None
        if self.stale:
            closed = self.events[-1]
            closed.recovered_s, closed.resumed_stamp_s = float(now), float(first_stamp)
            self._notify(closed)
        self._last_arrival, self._last_stamp = float(now), float(last_stamp)
        return closed

    def check(self, now: float) -> bool:
        """Whether the stream is stale at ``now`` (opens a dropout when it has just become so)."""
        if self._last_arrival is None:
            raise RuntimeError("check: call reset(now) first")
        if not self.stale and now - self._last_arrival > self.timeout_s:
            self.events.append(Dropout(self.stream, self._last_arrival, self._last_stamp, float(now)))
            self._notify(self.events[-1])
        return self.stale

    def _notify(self, event: Dropout) -> None:
        if self.on_event is not None:
            self.on_event(event)
