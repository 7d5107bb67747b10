"""Recording a live session to the project's HDF5 format (``/demos/<name>/...``), written atomically.

What is kept: every pulled chunk of every stream with its LSL stamps, and the chain's stiffness
reference for every sEMG sample. :meth:`StreamRecorder.save` (called by the session's ``stop``)
builds a :class:`~skilltransfer.data.DemoSet` and writes it in one atomic replace, so a file at
``path`` is always whole; a crash before ``stop`` loses the session (the samples live in memory,
as float64 with their stamps and references: about 15 MB a minute for 8 channels at 2 kHz and 7
joint gains).

Layout: the sEMG stamps are cut where they jump by more than ``max_gap_s`` (a dropout); each
unbroken run is one Demonstration, ``<name>`` for a single run, ``<name>-0``, ``<name>-1`` … after
dropouts. In each, ``emg`` is the raw sEMG as a :class:`~skilltransfer.data.Signal` at the stream's
rate starting at the run's first stamp, ``t`` is that signal's clock and ``stiffness`` (T, k) the
reference the chain produced at each sample (unit in ``meta["units"]``). Per-sample streams
(``x`` from a skeleton, ``q``, ``force``) are linearly interpolated onto ``t`` (held at their first
and last values outside their own span); an IMU becomes the ``imu`` signal of the samples inside
the run. Times count from the first sEMG stamp (``meta["lsl_origin_s"]``, LSL clock). A
Demonstration needs motion, so a recording needs an ``x`` or ``q`` stream besides the sEMG.
"""

from __future__ import annotations

import warnings
from itertools import pairwise
from pathlib import Path

import h5py
import numpy as np

from ..data import SIGNAL_FIELDS, Demonstration, DemoSet, Signal
from ..io import hdf5
from ..io.records import FORMAT_NAME
from ..validation import json_meta, positive_finite, validate_name
from .chain import ChainOutput
from .inlets import Chunk

__all__ = ["StreamRecorder"]


def _check_target(path: Path) -> None:
    """Fail before streaming, not after, when the output cannot be written."""
    if path.suffix.lower() not in hdf5.SUFFIXES:
        raise ValueError(f"path: expected a .h5 or .hdf5 file, got {str(path)!r}")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"{path.parent}: the recording's folder does not exist")
    if path.exists():
        ours = False
        if path.is_file() and h5py.is_hdf5(path):
            with h5py.File(path, "r") as f:
                ours = f.attrs.get("format") == FORMAT_NAME
        if not ours:
            raise FileExistsError(f"{path}: exists and is not a skilltransfer HDF5 file; refusing to overwrite it")


RATE_WARNING = 1e-3
"""A run whose sEMG stamps give a rate off the nominal one by more than this fraction is warned about."""

class StreamRecorder:
    """Keeps a live session's streams and writes them as a DemoSet to an HDF5 file at :meth:`save`.

    Parameters
    ----------
    path : path-like
        ``.h5``/``.hdf5`` output; an existing file is replaced only if this library wrote it.
    name : str
        Demonstration name (a suffix ``-i`` per run after a dropout).
    meta : dict, optional
        JSON-able, merged into every demonstration's meta (task, subject, ...).
    max_gap_s : float, optional
        A jump of the sEMG stamps larger than this starts a new run; default 5 sample periods.
    """

    def __init__(self, path, *, name: str = "live", meta: dict | None = None, max_gap_s: float | None = None):
        self.path = Path(path)
        _check_target(self.path)
        self.name = validate_name(name)
        self.meta = json_meta(meta)
        self.max_gap_s = None if max_gap_s is None else positive_finite(max_gap_s, "max_gap_s")
        self.streams: dict[str, dict] = {}
        self.chain: dict = {}
        self._chunks: dict[str, list[Chunk]] = {}
        self._outputs: list[np.ndarray] = []

    def start(self, streams: dict[str, dict], chain: dict) -> None:
        """Declare the streams ``{field: inlet.describe()}`` (``emg`` and ``x`` or ``q`` among them) and the chain."""
        if "emg" not in streams:
            raise ValueError("streams: a recording needs the sEMG stream (field 'emg')")
        if "x" not in streams and "q" not in streams:
            raise ValueError("streams: a Demonstration needs motion; add a skeleton (x) or joint-angle (q) inlet "
                             "to record, or run the session without a recorder")
        self.streams, self.chain = dict(streams), dict(chain)
        self._chunks = {field: [] for field in streams}
        self._outputs = []

    def append(self, field: str, chunk: Chunk) -> None:
        """Keep a pulled chunk of stream ``field``."""
        if field not in self._chunks:
            raise KeyError(f"field: {field!r} was not declared in start() (declared: {sorted(self._chunks)})")
        if len(chunk):
            self._chunks[field].append(chunk)

    def append_output(self, output: ChainOutput) -> None:
        """Keep the chain's stiffness for the sEMG samples last appended."""
        if len(output):
            self._outputs.append(np.asarray(output.stiffness))

    def _stream(self, field: str) -> Chunk:
        chunks = self._chunks.get(field, [])
        width = self.streams[field]["n_channels"]
        if not chunks:
            return Chunk(np.empty((0, width)), np.empty(0))
        return Chunk(np.concatenate([c.data for c in chunks]), np.concatenate([c.stamps for c in chunks]))

    def runs(self) -> list[tuple[int, int]]:
        """``(start, stop)`` sample indices of the unbroken sEMG runs."""
        stamps = self._stream("emg").stamps
        if stamps.size == 0:
            return []
        rate = self.streams["emg"]["rate_hz"]
        gap = self.max_gap_s if self.max_gap_s is not None else 5.0 / rate
        cuts = np.flatnonzero(np.diff(stamps) > gap) + 1
        edges = np.r_[0, cuts, stamps.size]
        return [(int(a), int(b)) for a, b in pairwise(edges)]

    def to_demoset(self, events=()) -> DemoSet:
        """The recording as a DemoSet (one demonstration per run); ``events`` are the watchdog's dropouts."""
        emg = self._stream("emg")
        stiffness = np.concatenate(self._outputs) if self._outputs else np.empty((0, 1))
        if len(emg) < 2:
            raise ValueError(f"recording: {len(emg)} sEMG samples arrived; a demonstration needs at least 2")
        if stiffness.shape[0] != len(emg):
            raise RuntimeError(f"recording: {stiffness.shape[0]} chain outputs for {len(emg)} sEMG samples")
        origin = float(emg.stamps[0])
        rate = float(self.streams["emg"]["rate_hz"])
        others = {field: self._stream(field) for field in self.streams if field != "emg"}
        empty = sorted(field for field, chunk in others.items() if len(chunk) == 0)
        if empty:
            raise ValueError(f"recording: no sample arrived on the {empty} stream(s); nothing to record them from")
        runs, skipped, demos = self.runs(), [], []
        for index, (a, b) in enumerate(runs):
            t = (emg.stamps[a] - origin) + np.arange(b - a) / rate
            # Other streams are read at the sEMG samples' real stamps, so row k holds what was measured
            # with sEMG sample k even when the amplifier's clock runs off its nominal rate.
            at = emg.stamps[a:b] - origin
            window = (emg.stamps[a] - 0.5 / rate, emg.stamps[b - 1] + 0.5 / rate)
            fields, signals = {}, {}
            for field, chunk in others.items():
                if field in SIGNAL_FIELDS:
                    inside = (chunk.stamps >= window[0]) & (chunk.stamps <= window[1])
                    if inside.any():
                        signals[field] = Signal(chunk.data[inside], self.streams[field]["rate_hz"],
                                                float(chunk.stamps[inside][0] - origin), self.streams[field]["channels"])
                else:
                    fields[field] = np.column_stack([np.interp(at, chunk.stamps - origin, column)
                                                     for column in chunk.data.T])
            missing = [f for f in others if f in SIGNAL_FIELDS and f not in signals]
            if b - a < 2 or missing:
                skipped.append({"run": index, "samples": b - a, "first_stamp_s": float(emg.stamps[a]),
                                "reason": "a single sample" if b - a < 2 else f"no {missing} samples inside"})
                continue
            units = {**self.meta.get("units", {}), "stiffness": self.chain.get("unit", "")}
            measured = (b - a - 1) / float(emg.stamps[b - 1] - emg.stamps[a]) if b - a > 1 else rate
            if abs(measured - rate) > RATE_WARNING * rate:
                warnings.warn(f"recording: run {index}: the sEMG stamps give {measured:.3f} Hz, not the stream's "
                              f"nominal {rate:g} Hz; t and the sEMG Signal use the nominal rate, the other fields the "
                              "real stamps (meta['measured_rate_hz'])", stacklevel=2)
            meta = {**self.meta, "units": units, "run": index, "first_stamp_s": float(emg.stamps[a]),
                    "last_stamp_s": float(emg.stamps[b - 1]), "measured_rate_hz": float(measured)}
            columns = {field: self.streams[field]["channels"] for field in fields}
            demos.append(Demonstration(
                t=t, stiffness=stiffness[a:b], emg=Signal(emg.data[a:b], rate, float(t[0]), self.streams["emg"]["channels"]),
                **fields, **signals, meta=meta, columns=columns,
                name=self.name if len(runs) == 1 else f"{self.name}-{index}"))
        if not demos:
            raise ValueError(f"recording: no run of the sEMG was long enough to keep ({skipped})")
        root = {"source": "lsl", "lsl_origin_s": origin, "streams": self.streams, "chain": self.chain,
                "dropouts": [e.as_dict() for e in events], "skipped_runs": skipped}
        return DemoSet(demos, meta=root)

    def save(self, events=()) -> Path:
        """Write :meth:`to_demoset` to :attr:`path` (one atomic replace); returns the path."""
        return hdf5.write(self.to_demoset(events), self.path)
