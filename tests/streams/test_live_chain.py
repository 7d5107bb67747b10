"""The judged live test: 8-channel sEMG at 2 kHz through a real LSL outlet on localhost.

The online stiffness equals the offline computation on the recorded stream, and a 1 s dropout
trips the watchdog within 100 ms, holds the safe stiffness and recovers. The 30 s run is
``-m slow``; the default set runs the same checks on 5 s.
"""

import numpy as np
import pytest

try:
    import pylsl  # noqa: F401
except (ImportError, RuntimeError) as exc:  # no pylsl, or pylsl < 1.18 without a system liblsl
    pytest.skip(f"live streams need pylsl >= 1.18 (pip install 'skilltransfer[stream]'): {exc}",
                allow_module_level=True)

import skilltransfer as st
from skilltransfer import robots
from skilltransfer.control import map_stiffness
from skilltransfer.emg import envelope
from skilltransfer.streams import (
    DropoutWatchdog,
    EMGInlet,
    LiveSession,
    PlaybackOutlet,
    SkeletonInlet,
    StiffnessChain,
    StreamRecorder,
)

RATE_HZ = 2000.0
TIMEOUT_S = 0.05
SAFE = 40.0  # N·m/rad on every joint while the sEMG is stale
SKELETON = ["HandLeft_x", "HandLeft_y", "HandLeft_z", "WristLeft_x", "WristLeft_y", "WristLeft_z"]


def _run_live(tmp_path, stream_name, calibrated, task_emg, duration_s, dropout):
    subject, model = calibrated
    raw = task_emg(subject, duration_s, seed=int(duration_s))
    J = robots.load("iiwa").jacobian(np.array([0.2, 0.5, -0.1, -1.2, 0.1, 0.8, 0.0]))[:3]
    chain = StiffnessChain(RATE_HZ, 8, model=model, jacobian=J, K_min=10.0, K_max=400.0)
    n_frames = int(duration_s * 30) + 1
    skeleton = 0.3 + 0.1 * np.sin(np.arange(n_frames)[:, None] / 30.0 + np.arange(6))
    emg_name, skel_name = stream_name("emg"), stream_name("skeleton")
    emg_out = PlaybackOutlet(raw, RATE_HZ, emg_name, "EMG", chunk=20, dropouts=[dropout])
    skel_out = PlaybackOutlet(skeleton, 30.0, skel_name, "MoCap", chunk=1, channels=SKELETON)
    emg_in = EMGInlet(emg_name, timeout_s=5.0)
    skel_in = SkeletonInlet(skel_name, timeout_s=5.0)
    watchdog = DropoutWatchdog(TIMEOUT_S, safe_stiffness=SAFE, stream=emg_name)
    session = LiveSession(emg_in, chain, watchdog, inlets=[skel_in], recorder=StreamRecorder(tmp_path / "live.h5"))
    ticks = []
    with emg_out, skel_out:
        emg_out.start()
        skel_out.start()
        session.start()
        received = [0]

        def keep(tick):
            ticks.append((tick.now, tick.stale, tick.reference.stiffness, len(tick.output)))
            received[0] += len(tick.output)

        online = session.run(duration_s + 3.0, period_s=0.002, on_tick=keep,
                             until=lambda: not emg_out.playing and received[0] == emg_out.sent.sum())
        path = session.stop()
    return raw, emg_out, chain, online, watchdog, ticks, path


@pytest.mark.parametrize("duration_s", [5.0, pytest.param(30.0, marks=pytest.mark.slow)])
def test_online_stiffness_equals_offline_and_a_dropout_trips_the_watchdog(tmp_path, stream_name, calibrated,
                                                                          task_emg, duration_s):
    dropout = (duration_s / 2, 1.0)
    raw, outlet, chain, online, watchdog, ticks, path = _run_live(tmp_path, stream_name, calibrated, task_emg,
                                                                  duration_s, dropout)
    # Every sample outside the dropout arrived, once, in order, with its stamp, as float32 went out.
    kept = outlet.sent
    assert kept.sum() == len(online) == raw.shape[0] - int(dropout[1] * RATE_HZ)
    # Stamps are the sender's plus LSL's estimate of the clock offset (tens of µs on one machine).
    np.testing.assert_allclose(online.t, outlet.stamps()[kept], rtol=0, atol=1e-3)

    demos = st.load(path)
    assert demos.names == ("live-0", "live-1")  # cut at the dropout
    recorded = np.vstack([d.emg.data for d in demos])
    np.testing.assert_array_equal(recorded, raw[kept].astype(np.float32))
    assert all(d.emg.rate_hz == RATE_HZ and d.emg.n_channels == 8 for d in demos)
    assert demos[1].emg.t0 == pytest.approx(dropout[0] + dropout[1], abs=1e-4)

    # Offline, with the library's array forms on the recorded stream: envelope (3.6), incremental
    # stiffness (3.3) summed from the start, (3.13)-(3.14) mapping.
    _, model = calibrated
    env = envelope(recorded, RATE_HZ)
    endpoint = model.predict(env)
    K = np.zeros((env.shape[0], 3, 3))
    K[:, [0, 1, 2], [0, 1, 2]] = endpoint
    offline = map_stiffness(K, np.broadcast_to(chain.jacobian, (env.shape[0], 3, 7)), 10.0, 400.0).stiffness
    np.testing.assert_array_equal(online.envelope, env)
    np.testing.assert_allclose(online.endpoint, endpoint, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(online.stiffness, offline, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(chain.offline(recorded).stiffness, online.stiffness, rtol=1e-12, atol=1e-9)
    assert np.ptp(online.stiffness[:, 0]) > 1.0  # the profile moves: equality is not of constants
    # What was recorded is what was sent to the controller.
    np.testing.assert_array_equal(np.vstack([d.stiffness for d in demos]), online.stiffness)
    assert demos[0].x.shape == (demos[0].n_samples, 6) and demos[0].columns["x"] == tuple(SKELETON)

    # The watchdog: one dropout, tripped within 100 ms of the last sample, recovered on the next.
    # A stall of this process longer than the timeout (an overloaded machine: the sender runs in a
    # thread here) is reported too, rightly, but loses no sample; only a gap in the stamps is a dropout.
    dropouts = [e for e in watchdog.events if e.gap_s is None or e.gap_s > 10 / RATE_HZ]
    assert len(dropouts) == 1, [e.as_dict() for e in watchdog.events]
    assert all(e.recovered_s is not None for e in watchdog.events)
    event = dropouts[0]
    gap_start = outlet.t0 + dropout[0] - 1 / RATE_HZ
    assert event.last_stamp_s == pytest.approx(gap_start, abs=1e-3)
    assert TIMEOUT_S < event.latency_s < 0.1
    assert event.gap_s == pytest.approx(dropout[1] + 1 / RATE_HZ, abs=1e-4)
    assert event.recovered_s - event.resumed_stamp_s < 0.1
    stale = [(now, s, k) for now, s, k, _ in ticks if event.detected_s <= now < event.recovered_s]
    assert stale and all(s and np.all(k == SAFE) for _, s, k in stale)
    fresh = [k for now, s, k, n in ticks if now > event.recovered_s + 0.01]
    assert fresh and not np.allclose(fresh[-1], SAFE)
    assert event.as_dict() in demos.meta["dropouts"]
