"""Inlets on real LSL outlets (any channel count and rate, IMU, skeleton, force) and the HDF5 recording."""

import time

import numpy as np
import pytest

try:
    import pylsl
except (ImportError, RuntimeError) as exc:  # no pylsl, or pylsl < 1.18 without a system liblsl
    pytest.skip(f"live streams need pylsl >= 1.18 (pip install 'skilltransfer[stream]'): {exc}",
                allow_module_level=True)

import skilltransfer as st
from skilltransfer.streams import (
    DropoutWatchdog,
    EMGInlet,
    ForceInlet,
    IMUInlet,
    Inlet,
    LiveSession,
    PlaybackOutlet,
    SkeletonInlet,
    StiffnessChain,
    StreamNotFoundError,
    StreamRecorder,
    resolve,
)


def _drain(inlet, n, timeout_s=5.0):
    chunks, got, end = [], 0, time.monotonic() + timeout_s
    while got < n and time.monotonic() < end:
        chunk = inlet.pull()
        chunks.append(chunk)
        got += len(chunk)
        time.sleep(0.005)
    return np.vstack([c.data for c in chunks]), np.concatenate([c.stamps for c in chunks])


def test_a_missing_stream_raises_a_clear_error_after_the_timeout(stream_name):
    name = stream_name("nobody")
    start = time.monotonic()
    with pytest.raises(StreamNotFoundError, match=rf"no LSL stream with name='{name}'.*within 0.3 s; visible"):
        EMGInlet(name, timeout_s=0.3)
    assert time.monotonic() - start >= 0.29  # it did look for the whole timeout
    with pytest.raises(ValueError, match="give a stream name"):
        resolve()


def test_any_channel_count_and_rate_arrives_exactly(stream_name, rng):
    name = stream_name("emg4")
    data = rng.normal(size=(500, 4))
    labels = ["biceps", "triceps", "flexor", "extensor"]
    with PlaybackOutlet(data, 500.0, name, "EMG", chunk=7, channels=labels, channel_format="double64") as outlet:
        inlet = EMGInlet(name, clock_sync=False)
        assert (inlet.n_channels, inlet.rate_hz, inlet.channels, inlet.field) == (4, 500.0, tuple(labels), "emg")
        outlet.start()
        got, stamps = _drain(inlet, 500)
        inlet.close()
    np.testing.assert_array_equal(got, data)  # double64 on the wire: bit for bit
    np.testing.assert_array_equal(stamps, outlet.stamps())  # explicit stamps, no clock offset added


def test_ambiguous_and_malformed_streams_are_refused(stream_name):
    name = stream_name("twin")
    with PlaybackOutlet(np.zeros((10, 4)), 100.0, name, "Force", source_id="a"), \
            PlaybackOutlet(np.zeros((10, 4)), 100.0, name, "Force", source_id="b"):
        with pytest.raises(ValueError, match="give source_id"):
            Inlet(name, timeout_s=2.0)
        with pytest.raises(ValueError, match="3 \\(force\\) or 6"):
            ForceInlet(name, source_id="a")
        with pytest.raises(ValueError, match="3 channels per joint"):
            SkeletonInlet(name, source_id="b")
    irregular = stream_name("irregular")
    outlet = pylsl.StreamOutlet(pylsl.StreamInfo(irregular, "EMG", 8, pylsl.IRREGULAR_RATE, pylsl.cf_float32, "irr"))
    with pytest.raises(ValueError, match="irregular"):
        EMGInlet(irregular)
    assert EMGInlet(irregular, rate_hz=1000.0).rate_hz == 1000.0
    del outlet


def test_a_session_records_emg_imu_skeleton_and_force(tmp_path, stream_name, calibrated, task_emg):
    subject, model = calibrated
    duration = 1.5
    raw = task_emg(subject, duration, seed=9)
    joints = ["SpineBase", "ShoulderLeft", "ElbowLeft", "WristLeft"]
    labels = [f"{j}_{a}" for j in joints for a in "xyz"]
    t30, t50, t1k = (np.arange(int(duration * r)) / r for r in (30.0, 50.0, 1000.0))
    skeleton = 0.5 + 0.1 * np.sin(t30[:, None] + np.arange(12))
    imu = np.cos(3 * t50[:, None] + np.arange(9))
    force = np.column_stack([np.sin(2 * np.pi * t1k + k) for k in range(6)])
    names = {kind: stream_name(kind) for kind in ("emg", "imu", "skel", "force")}
    outlets = [PlaybackOutlet(raw, 2000.0, names["emg"], "EMG"),
               PlaybackOutlet(imu, 50.0, names["imu"], "IMU", chunk=1),
               PlaybackOutlet(skeleton, 30.0, names["skel"], "MoCap", chunk=1, channels=labels),
               PlaybackOutlet(force, 1000.0, names["force"], "Force", chunk=10)]
    emg_in = EMGInlet(names["emg"])
    others = [IMUInlet(names["imu"]), SkeletonInlet(names["skel"]), ForceInlet(names["force"])]
    assert others[1].joint_names == tuple(joints)
    chain = StiffnessChain(2000.0, 8, model=model)
    session = LiveSession(emg_in, chain, DropoutWatchdog(0.05, safe_stiffness=100.0), inlets=others,
                          recorder=StreamRecorder(tmp_path / "all.h5", name="trial", meta={"task": "hold"}))
    for outlet in outlets:
        outlet.start()
    session.start()
    frames = []
    session.run(duration + 0.3, on_tick=lambda tick: frames.append(tick.chunks["x"]) if len(tick.chunks["x"]) else None)
    path = session.stop()
    for outlet in outlets:
        outlet.close()
    assert SkeletonInlet.positions(frames[-1]).shape[1:] == (4, 3)
    (demo,) = st.load(path)
    assert demo.name == "trial" and demo.meta["task"] == "hold" and demo.meta["units"]["stiffness"] == "N/m"
    assert demo.emg.data.shape == raw.shape and demo.stiffness.shape == (raw.shape[0], 3)
    assert demo.imu.rate_hz == 50.0 and demo.imu.n_channels == 9
    np.testing.assert_array_equal(demo.imu.data, imu.astype(np.float32)[: demo.imu.n_samples])
    assert demo.imu.n_samples >= len(imu) - 1  # the last IMU sample may fall after the last sEMG one
    assert demo.x.shape == (raw.shape[0], 12) and demo.columns["x"] == tuple(labels)
    assert demo.force.shape == (raw.shape[0], 6)
    # Force on the demonstration's clock is the sensor's signal interpolated at the sEMG samples.
    expected = np.interp(demo.t, t1k + outlets[3].t0 - outlets[0].t0, force[:, 0].astype(np.float32))
    np.testing.assert_allclose(demo.force[:, 0], expected, atol=2e-3)
    meta = st.load(path).meta
    assert meta["streams"]["imu"]["name"] == names["imu"] and meta["chain"]["kind"] == "cartesian"


def test_the_recorder_fails_before_streaming(tmp_path, stream_name):
    foreign = tmp_path / "mine.h5"
    foreign.write_bytes(b"not ours")
    with pytest.raises(FileExistsError, match="refusing"):
        StreamRecorder(foreign)
    with pytest.raises(FileNotFoundError):
        StreamRecorder(tmp_path / "missing" / "x.h5")
    name = stream_name("emg")
    with PlaybackOutlet(np.zeros((10, 8)), 2000.0, name, "EMG"):
        session = LiveSession(EMGInlet(name), StiffnessChain(2000.0, 8), DropoutWatchdog(safe_stiffness=0.5),
                              recorder=StreamRecorder(tmp_path / "r.h5"))
        with pytest.raises(ValueError, match="needs motion"):
            session.start()
        session.stop()
