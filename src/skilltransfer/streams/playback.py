"""A real LSL outlet that plays recorded samples in real time: a stand-in sensor for tests, demos and rigs.

Sample i is stamped ``t0 + i / rate_hz`` (``t0``: the LSL clock when playing starts) and pushed
in chunks of ``chunk`` samples once its stamp has passed, so the stream looks like a sensor's.
``dropouts`` ``[(start_s, duration_s), ...]`` are windows whose samples are never sent — a
sensor that goes silent and comes back, its stamps running on in real time.
"""

from __future__ import annotations

import threading
from typing import Self

import numpy as np

from ..validation import nonnegative, positive_finite, positive_int, validate_samples
from .lsl import local_clock, pylsl

__all__ = ["PlaybackOutlet"]


class PlaybackOutlet:
    """Plays ``data`` (N, C) at ``rate_hz`` into an LSL outlet named ``name`` of type ``type``.

    Parameters
    ----------
    data : (N, C)
        Samples to send (as float32 unless ``channel_format="double64"``).
    rate_hz : float
        Nominal rate, Hz.
    name, type : str
        The stream's name and type (``"EMG"``, ``"MoCap"``, ``"Force"``, ``"IMU"``).
    chunk : int
        Samples per push.
    channels : sequence of str, optional
        Channel labels written into the stream description.
    dropouts : sequence of (start_s, duration_s)
        Windows (from the first sample) whose samples are not sent.
    source_id : str, optional
        Default ``"<name>-playback"``.
    """

    def __init__(self, data, rate_hz: float, name: str, type: str = "EMG", *, chunk: int = 20,
                 channels=None, dropouts=(), source_id: str | None = None, channel_format: str = "float32"):
        lsl = pylsl()
        formats = {"float32": (lsl.cf_float32, np.float32), "double64": (lsl.cf_double64, np.float64)}
        if channel_format not in formats:
            raise ValueError(f"channel_format: expected one of {list(formats)}, got {channel_format!r}")
        fmt, dtype = formats[channel_format]
        self.data = np.ascontiguousarray(validate_samples(data, "data", None), dtype=dtype)
        self.rate_hz = positive_finite(rate_hz, "rate_hz")
        self.chunk = positive_int(chunk, "chunk")
        self.dropouts = [(nonnegative(a, "dropouts start_s"), positive_finite(d, "dropouts duration_s"))
                         for a, d in dropouts]
        info = lsl.StreamInfo(name, type, self.data.shape[1], self.rate_hz, fmt, source_id or f"{name}-playback")
        if channels is not None:
            if len(channels) != self.data.shape[1]:
                raise ValueError(f"channels: expected {self.data.shape[1]} labels, got {len(channels)}")
            info.set_channel_labels(list(channels))
        self._outlet = lsl.StreamOutlet(info, chunk_size=0, max_buffered=60)
        self._thread: threading.Thread | None = None
        self._halt = threading.Event()
        self.t0: float | None = None
        self.sent = np.zeros(self.data.shape[0], dtype=bool)

    def stamps(self) -> np.ndarray:
        """Every sample's stamp (N,) s (known once playing started)."""
        if self.t0 is None:
            raise RuntimeError("stamps: not started")
        return self.t0 + np.arange(self.data.shape[0]) / self.rate_hz

    def _kept(self) -> np.ndarray:
        t = np.arange(self.data.shape[0]) / self.rate_hz
        kept = np.ones(t.shape, dtype=bool)
        for start, duration in self.dropouts:
            kept &= ~((t >= start) & (t < start + duration))
        return kept

    def start(self, wait_for_consumer_s: float = 5.0, lead_s: float = 0.0) -> PlaybackOutlet:
        """Wait for an inlet (up to ``wait_for_consumer_s``), then play in a background thread.

        ``lead_s``: the first sample is stamped this long after the start (time for the consumer to settle).
        """
        if self._thread is not None:
            raise RuntimeError("start: already playing")
        if not self._outlet.wait_for_consumers(positive_finite(wait_for_consumer_s, "wait_for_consumer_s")):
            raise TimeoutError(f"no inlet connected within {wait_for_consumer_s:g} s")
        self.t0 = local_clock() + nonnegative(lead_s, "lead_s")
        self._thread = threading.Thread(target=self._play, name="lsl-playback", daemon=True)
        self._thread.start()
        return self

    def _play(self) -> None:
        stamps, kept, n = self.stamps(), self._kept(), self.data.shape[0]
        for a in range(0, n, self.chunk):
            b = min(a + self.chunk, n)
            wait = stamps[b - 1] - local_clock()
            if wait > 0 and self._halt.wait(wait):
                return
            rows = np.flatnonzero(kept[a:b]) + a
            if rows.size:
                self._outlet.push_chunk(self.data[rows], stamps[rows].tolist())
                self.sent[rows] = True

    @property
    def playing(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def join(self, timeout_s: float | None = None) -> None:
        """Wait until every sample was played."""
        if self._thread is not None:
            self._thread.join(timeout_s)

    def close(self) -> None:
        """Stop playing and withdraw the stream."""
        self._halt.set()
        self.join()
        self._outlet = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
