"""The one door to ``pylsl`` (Lab Streaming Layer): imported on first use, with the install hint.

``pylsl`` 1.18 and later ship ``liblsl`` inside their Linux, macOS and Windows wheels; earlier
releases need a system ``liblsl``. Every time here is LSL's clock, :func:`local_clock` (s, steady).
"""

from __future__ import annotations

from types import ModuleType

import numpy as np

__all__ = ["dtype_of", "local_clock", "pylsl"]

def pylsl() -> ModuleType:
    """The ``pylsl`` module; ModuleNotFoundError/RuntimeError with the fix when it cannot load."""
    try:
        import pylsl as module  # Python's import cache makes every call after the first cheap
    except ModuleNotFoundError:
        raise ModuleNotFoundError(
            "live streams need pylsl: pip install 'skilltransfer[stream]' (pylsl >= 1.18 bundles liblsl)"
        ) from None
    except RuntimeError as exc:  # pylsl < 1.18 on Linux without a system liblsl
        raise RuntimeError(f"pylsl could not load liblsl ({exc}); install pylsl >= 1.18, "
                           "whose wheels bundle it") from None
    return module


def local_clock() -> float:
    """LSL's clock (s): the time base of every stamp and watchdog time in this package."""
    return float(pylsl().local_clock())


def dtype_of(channel_format: int) -> np.dtype:
    """The numpy dtype of an LSL channel format (numeric formats only)."""
    lsl = pylsl()
    formats = {lsl.cf_float32: np.float32, lsl.cf_double64: np.float64, lsl.cf_int8: np.int8,
               lsl.cf_int16: np.int16, lsl.cf_int32: np.int32, lsl.cf_int64: np.int64}
    if channel_format not in formats:
        raise ValueError(f"channel_format: expected a numeric LSL stream, got format {channel_format} "
                         "(string streams carry markers, not samples)")
    return np.dtype(formats[channel_format])
