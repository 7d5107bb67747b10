"""The recorder keeps the other streams in step with the sEMG samples when the amplifier's clock is off its nominal rate."""

import warnings

import numpy as np
import pytest

from skilltransfer.streams.inlets import Chunk
from skilltransfer.streams.recorder import StreamRecorder


class _Output:
    """What the recorder reads of a chain output: its length and stiffness."""

    def __init__(self, stiffness):
        self.stiffness = stiffness

    def __len__(self):
        return len(self.stiffness)


def _stream(field, n_channels, rate_hz):
    return {"name": field, "type": field, "source_id": field, "field": field, "n_channels": n_channels,
            "rate_hz": rate_hz, "nominal_rate_hz": rate_hz, "channels": [f"{field}{i}" for i in range(n_channels)]}


def test_fields_are_read_at_the_real_semg_stamps_and_the_measured_rate_is_kept(tmp_path):
    n, real = 6000, 1998.0  # declared 2 kHz, the clock really runs 0.1 % slow: 3 ms off after 3 s
    emg_stamps = 100.0 + np.arange(n) / real
    x_stamps = 100.0 + np.arange(0, 3.01, 0.01)
    recorder = StreamRecorder(tmp_path / "live.h5")
    recorder.start({"emg": _stream("emg", 2, 2000.0), "x": _stream("x", 1, 100.0)}, chain={"unit": "indicator"})
    recorder.append("emg", Chunk(np.zeros((n, 2)), emg_stamps))
    recorder.append_output(_Output(np.zeros((n, 1))))
    recorder.append("x", Chunk((x_stamps - 100.0)[:, None], x_stamps))  # x = its own real time
    with pytest.warns(UserWarning, match="1998.000 Hz, not the stream's nominal 2000 Hz"):
        demo = recorder.to_demoset()[0]
    assert demo.meta["measured_rate_hz"] == pytest.approx(real)
    covered = emg_stamps <= x_stamps[-1]  # past the last x sample its value is held
    np.testing.assert_allclose(demo.x[covered, 0], emg_stamps[covered] - 100.0, atol=1e-9)  # row k: sEMG sample k's time
    assert demo.t[-1] == pytest.approx((n - 1) / 2000.0)  # the clock of the Signal stays nominal


def test_a_clock_on_its_nominal_rate_gives_no_warning(tmp_path):
    stamps = np.arange(400) / 2000.0
    recorder = StreamRecorder(tmp_path / "live.h5")
    recorder.start({"emg": _stream("emg", 1, 2000.0), "x": _stream("x", 1, 100.0)}, chain={})
    recorder.append("emg", Chunk(np.zeros((400, 1)), stamps))
    recorder.append_output(_Output(np.zeros((400, 1))))
    recorder.append("x", Chunk(np.zeros((21, 1)), np.arange(21) / 100.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert recorder.to_demoset()[0].meta["measured_rate_hz"] == pytest.approx(2000.0)
