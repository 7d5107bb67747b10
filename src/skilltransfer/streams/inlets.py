"""LSL inlets for sEMG, IMU, skeleton and force streams: resolve by name/type, pull stamped chunks.

A stream is found by its name and/or type within ``timeout_s`` (:func:`resolve`); not finding it
raises :class:`StreamNotFoundError`, which lists the streams that are visible. ``pull()`` returns
every sample waiting, without blocking, as a :class:`Chunk`: ``data`` (n, C) float64 and
``stamps`` (n,) s on this machine's LSL clock (the sender's stamps plus LSL's clock offset, unless
``clock_sync=False``). Each inlet kind names the :class:`~skilltransfer.data.Demonstration` field
its samples are recorded in (``field``): sEMG → ``emg`` and IMU → ``imu`` (signals at their own
rates), skeleton → ``x`` (joint positions, m), force → ``force`` (N); a plain :class:`Inlet` takes
any field (``q`` for a joint-angle stream).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..data import SIGNAL_FIELDS
from ..validation import choice, positive_finite
from .lsl import dtype_of, pylsl

__all__ = ["Chunk", "EMGInlet", "ForceInlet", "IMUInlet", "Inlet", "SkeletonInlet", "StreamNotFoundError",
           "resolve"]


RECORDED_FIELDS = ("emg", "imu", "q", "qd", "x", "xd", "force")
"""The Demonstration fields an inlet's samples may be recorded in (``stiffness`` is the chain's)."""


class StreamNotFoundError(LookupError):
    """No LSL stream matched within the timeout."""


@dataclass(frozen=True)
class Chunk:
    """Samples pulled from a stream: ``data`` (n, C) float64 and their LSL ``stamps`` (n,) s."""

    data: np.ndarray
    stamps: np.ndarray

    def __len__(self) -> int:
        return int(self.stamps.shape[0])


def _quote(value: str) -> str:
    if "'" in value:
        raise ValueError(f"name/type: a quote (') cannot be matched by LSL's resolver, got {value!r}")
    return f"'{value}'"


def resolve(name: str | None = None, type: str | None = None, timeout_s: float = 5.0, *,
            source_id: str | None = None):
    """The ``pylsl.StreamInfo`` of the one stream named ``name`` and/or of type ``type``.

    Raises :class:`StreamNotFoundError` after ``timeout_s`` seconds when none matches, naming the
    streams that are visible, and ValueError when several do (give ``source_id`` to choose).
    """
    lsl = pylsl()
    terms = [f"{key}={_quote(value)}" for key, value in (("name", name), ("type", type), ("source_id", source_id))
             if value is not None]
    if not terms:
        raise ValueError("resolve: give a stream name, a type or a source_id")
    wanted = " and ".join(terms)
    found = lsl.resolve_bypred(wanted, 1, positive_finite(timeout_s, "timeout_s"))
    if not found:
        visible = [f"{s.name()!r} ({s.type()}, {s.channel_count()} ch @ {s.nominal_srate():g} Hz)"
                   for s in lsl.resolve_streams(0.5)]
        raise StreamNotFoundError(f"no LSL stream with {wanted} within {timeout_s:g} s; visible: "
                                  f"{', '.join(visible) if visible else 'none'}")
    # Several outlets answer a broad query; wait briefly for the others before calling it unique.
    found = lsl.resolve_bypred(wanted, 2, 0.2) or found
    if len({s.uid() for s in found}) > 1:
        ids = sorted({s.source_id() or s.uid() for s in found})
        raise ValueError(f"resolve: {len(found)} streams match {wanted} (source ids {ids}); give source_id")
    return found[0]


class Inlet:
    """An inlet on one numeric LSL stream, pulled in stamped chunks.

    Parameters
    ----------
    name, type : str, optional
        Stream name and/or type to resolve (at least one, or ``source_id``).
    timeout_s : float
        How long to look for the stream and to wait for it to open, s.
    field : str
        The Demonstration field its samples are recorded in (``emg``, ``imu``, ``x``, ``q``, ``force``).
    rate_hz : float, optional
        Overrides the stream's nominal rate (needed for an irregular-rate stream that is a signal).
    source_id : str, optional
        Chooses one of several streams with the same name/type.
    max_buffer_s : float
        LSL buffers this much of the stream while nobody pulls, s.
    clock_sync : bool
        Add LSL's estimate of the sender's clock offset to the stamps (needed across machines).
    """

    default_type: str | None = None
    default_field = "x"
    min_channels = 1

    def __init__(self, name: str | None = None, type: str | None = None, timeout_s: float = 5.0, *,
                 field: str | None = None, rate_hz: float | None = None, source_id: str | None = None,
                 max_buffer_s: float = 60.0, clock_sync: bool = True):
        lsl = pylsl()
        if name is None and type is None and source_id is None:
            type = self.default_type
        self.field = choice(field or self.default_field, "field", RECORDED_FIELDS)
        info = resolve(name, type, timeout_s, source_id=source_id)
        flags = lsl.proc_clocksync if clock_sync else lsl.proc_none
        self._inlet = lsl.StreamInlet(info, max_buflen=max(1, int(np.ceil(max_buffer_s))), processing_flags=flags)
        try:
            self._inlet.open_stream(timeout=positive_finite(timeout_s, "timeout_s"))
            if clock_sync:
                # The first offset estimate takes several round trips; until it exists, liblsl holds the
                # samples back (about a second). Waiting for it here keeps it out of the first pulls.
                self._inlet.time_correction(timeout=timeout_s)
            full = self._inlet.info(timeout=timeout_s)  # carries the channel descriptions
        except RuntimeError as exc:  # pylsl's TimeoutError and LostError are RuntimeErrors
            raise StreamNotFoundError(f"the LSL stream {info.name()!r} was found but did not answer within "
                                      f"{timeout_s:g} s ({exc.__class__.__name__}: {exc})") from None
        try:
            self._describe(full, rate_hz)
        except (TypeError, ValueError):
            self.close()
            raise
        self._buffer = np.empty((self._chunk_rows(), self.n_channels), dtype=self._dtype)

    def _describe(self, full, rate_hz: float | None) -> None:
        self.name, self.type, self.source_id = full.name(), full.type(), full.source_id()
        count = full.channel_count()
        if count < self.min_channels:
            raise ValueError(f"{self.name!r}: expected at least {self.min_channels} channels, got {count}")
        self.n_channels = int(count)
        self.nominal_rate_hz = float(full.nominal_srate())
        self.rate_hz = positive_finite(rate_hz, "rate_hz") if rate_hz is not None else self.nominal_rate_hz
        self.channels = self._labels(full)
        if self.field in SIGNAL_FIELDS and not self.rate_hz > 0:
            raise ValueError(f"{self.name!r}: a stream recorded as the signal {self.field!r} needs a regular rate; "
                             f"this one declares {self.nominal_rate_hz:g} Hz (irregular): give rate_hz")
        self._dtype = dtype_of(full.channel_format())

    def _chunk_rows(self) -> int:
        return max(1024, int(0.5 * self.rate_hz))  # up to half a second a pull, at any rate

    def _labels(self, info) -> tuple[str, ...]:
        labels = info.get_channel_labels() if hasattr(info, "get_channel_labels") else None
        if labels and len(labels) == self.n_channels and all(labels) and len(set(labels)) == len(labels):
            return tuple(labels)
        return tuple(f"ch{i}" for i in range(self.n_channels))

    def describe(self) -> dict:
        """JSON-able facts about the stream (what a recording keeps of it)."""
        return {"name": self.name, "type": self.type, "source_id": self.source_id, "field": self.field,
                "n_channels": self.n_channels, "rate_hz": self.rate_hz, "nominal_rate_hz": self.nominal_rate_hz,
                "channels": list(self.channels)}

    def pull(self) -> Chunk:
        """Every sample waiting (possibly none), without blocking."""
        if self._inlet is None:
            raise RuntimeError(f"pull: the inlet on {self.name!r} is closed")
        parts, stamps = [], []
        while True:
            _, got = self._inlet.pull_chunk(timeout=0.0, max_samples=self._buffer.shape[0], dest_obj=self._buffer)
            n = len(got)
            if n == 0:
                break
            parts.append(self._buffer[:n].astype(np.float64))
            stamps.append(np.asarray(got, dtype=np.float64))
            if n < self._buffer.shape[0]:
                break
        if not parts:
            return Chunk(np.empty((0, self.n_channels)), np.empty(0))
        return Chunk(np.concatenate(parts), np.concatenate(stamps))

    def close(self) -> None:
        """Close the stream (idempotent)."""
        inlet, self._inlet = getattr(self, "_inlet", None), None
        if inlet is not None:
            inlet.close_stream()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.name!r}, type={self.type!r}, {self.n_channels} ch @ "
                f"{self.rate_hz:g} Hz → {self.field})")


class EMGInlet(Inlet):
    """Raw sEMG, any channel count, at a regular rate (the chain's clock); recorded as ``emg``."""

    default_type = "EMG"
    default_field = "emg"


class IMUInlet(Inlet):
    """IMU samples (gyroscope, accelerometer, orientation... as the sender lays them out); recorded as ``imu``."""

    default_type = "IMU"
    default_field = "imu"


class SkeletonInlet(Inlet):
    """Skeleton joint positions, 3 channels per joint (m); recorded as ``x`` (flattened, (n, 3 J)).

    Channel labels ``<joint>_x, <joint>_y, <joint>_z`` give :attr:`joint_names`; otherwise
    ``j0, j1, ...``.
    """

    default_type = "MoCap"
    default_field = "x"
    min_channels = 3

    def __init__(self, name: str | None = None, type: str | None = None, timeout_s: float = 5.0, **options):
        super().__init__(name, type, timeout_s, **options)
        if self.n_channels % 3:
            self.close()
            raise ValueError(f"{self.name!r}: a skeleton stream has 3 channels per joint, got {self.n_channels}")
        heads = [label.rsplit("_", 1) for label in self.channels]
        named = all(len(h) == 2 for h in heads) and [h[1].lower() for h in heads] == ["x", "y", "z"] * (self.n_channels // 3)
        self.joint_names = (tuple(h[0] for h in heads[::3]) if named
                            else tuple(f"j{i}" for i in range(self.n_channels // 3)))

    @staticmethod
    def positions(chunk: Chunk) -> np.ndarray:
        """A chunk's joint positions as (n, J, 3), m."""
        return chunk.data.reshape(len(chunk), -1, 3)


class ForceInlet(Inlet):
    """Force (3 channels, N) or wrench (6: force then torque) from a force sensor; recorded as ``force``."""

    default_type = "Force"
    default_field = "force"
    min_channels = 3

    def __init__(self, name: str | None = None, type: str | None = None, timeout_s: float = 5.0, **options):
        super().__init__(name, type, timeout_s, **options)
        if self.n_channels not in (3, 6):
            self.close()
            raise ValueError(f"{self.name!r}: a force stream has 3 (force) or 6 (wrench) channels, got {self.n_channels}")
