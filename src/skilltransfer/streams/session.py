"""A live session: inlets → chain → reference, with the dropout watchdog and the recorder.

``start()``, then ``poll()`` from the control loop as often as it runs (or ``run(duration_s)``),
then ``stop()``. Each poll pulls what every inlet has, runs the sEMG through the chain (one output
per sample), checks the watchdog and returns a :class:`Tick` whose ``reference`` is what the
controller should track now: the chain's latest stiffness, or the safe stiffness while the sEMG
stream is stale (and before its first sample), stamped with the poll time (LSL clock).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Self

import numpy as np

from ..control.protocol import Reference
from ..validation import nonnegative, positive_finite
from .chain import ChainOutput, StiffnessChain
from .inlets import Chunk, EMGInlet, Inlet
from .lsl import local_clock
from .recorder import StreamRecorder
from .watchdog import DropoutWatchdog

__all__ = ["LiveSession", "Tick"]


@dataclass(frozen=True)
class Tick:
    """One poll: the chain's output for the sEMG samples that arrived, and the reference to track now.

    Attributes
    ----------
    now : float
        Poll time, LSL clock, s.
    output : ChainOutput
        One row per sEMG sample pulled (possibly none).
    reference : Reference
        Stiffness to track now (safe while ``stale``), ``stamp=now``.
    stale : bool
        The sEMG stream is in a dropout (or has not started).
    chunks : dict
        What the other inlets delivered, ``{field: Chunk}``.
    """

    now: float
    output: ChainOutput
    reference: Reference
    stale: bool
    chunks: dict[str, Chunk]


class LiveSession:
    """sEMG inlet + optional motion/force/IMU inlets → :class:`StiffnessChain` → references.

    Parameters
    ----------
    emg : EMGInlet
        The sEMG stream; its rate and channel count must be the chain's.
    chain : StiffnessChain
    watchdog : DropoutWatchdog
        Its timeout and safe stiffness (the chain's width: ``chain.n_outputs`` values, or one).
    inlets : sequence of Inlet
        Other streams (skeleton, force, IMU, joint angles), one per recorded field.
    recorder : StreamRecorder, optional
        Keeps everything and writes it at :meth:`stop`.
    clock : callable
        The time base, LSL's :func:`~skilltransfer.streams.lsl.local_clock` by default.
    """

    def __init__(self, emg: EMGInlet, chain: StiffnessChain, watchdog: DropoutWatchdog, *,
                 inlets: Sequence[Inlet] = (), recorder: StreamRecorder | None = None,
                 clock: Callable[[], float] = local_clock):
        if emg.n_channels != chain.n_channels or emg.rate_hz != chain.rate_hz:
            raise ValueError(f"chain: built for {chain.n_channels} channels at {chain.rate_hz:g} Hz, the sEMG stream "
                             f"{emg.name!r} has {emg.n_channels} at {emg.rate_hz:g} Hz")
        fields = [emg.field, *(inlet.field for inlet in inlets)]
        if len(set(fields)) != len(fields):
            raise ValueError(f"inlets: one stream per field, got fields {fields}")
        self.emg, self.chain, self.inlets = emg, chain, tuple(inlets)
        self.watchdog = watchdog
        self.safe_ = self.watchdog.safe(chain.n_outputs)
        self.recorder = recorder
        self.clock = clock
        self._latest: np.ndarray | None = None
        self._started = False

    def start(self) -> None:
        """Reset the chain and the watchdog; declare the streams to the recorder."""
        self.chain.reset()
        self._latest = None
        if self.recorder is not None:
            streams = {i.field: i.describe() for i in (self.emg, *self.inlets)}
            self.recorder.start(streams, self.chain.describe())
        self.watchdog.reset(self.clock())
        self._started = True

    def poll(self, jacobian=None) -> Tick:
        """Pull, process, check; ``jacobian`` (3, n) updates the robot posture of the (3.13) mapping."""
        if not self._started:
            raise RuntimeError("poll: call start() first")
        raw = self.emg.pull()
        chunks = {inlet.field: inlet.pull() for inlet in self.inlets}
        now = self.clock()
        output = self.chain.process(raw.data, raw.stamps, jacobian)
        if len(raw):
            self.watchdog.arrived(now, float(raw.stamps[0]), float(raw.stamps[-1]))
            self._latest = output.stiffness[-1].copy()
        stale = self.watchdog.check(now) or self._latest is None
        if self.recorder is not None:
            self.recorder.append(self.emg.field, raw)
            self.recorder.append_output(output)
            for field, chunk in chunks.items():
                self.recorder.append(field, chunk)
        stiffness = self.safe_.copy() if stale else self._latest.copy()
        return Tick(now, output, Reference(stiffness=stiffness, stamp=now), stale, chunks)

    def run(self, duration_s: float, period_s: float = 0.002, on_tick: Callable[[Tick], None] | None = None,
            until: Callable[[], bool] | None = None) -> ChainOutput:
        """Poll every ``period_s`` for ``duration_s`` (or until ``until()``); the chain's whole output.

        ``on_tick(tick)`` sees every poll (send ``tick.reference`` to the robot there).
        """
        positive_finite(duration_s, "duration_s")
        nonnegative(period_s, "period_s")
        if not self._started:
            self.start()
        outputs, end = [], self.clock() + duration_s
        while self.clock() < end and not (until is not None and until()):
            tick = self.poll()
            outputs.append(tick.output)
            if on_tick is not None:
                on_tick(tick)
            time.sleep(period_s)
        tick = self.poll()  # what arrived during the last sleep
        outputs.append(tick.output)
        if on_tick is not None:
            on_tick(tick)
        return ChainOutput.concatenate(outputs)

    def stop(self, close: bool = True) -> Path | None:
        """Write the recording (if any and started; returns its path) and close the inlets (``close=True``)."""
        started, self._started = self._started, False
        try:
            return None if self.recorder is None or not started else self.recorder.save(self.watchdog.events)
        finally:
            if close:
                for inlet in (self.emg, *self.inlets):
                    inlet.close()

    def __enter__(self) -> Self:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
