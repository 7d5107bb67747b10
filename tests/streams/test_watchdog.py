"""The dropout watchdog on explicit times (no LSL needed): trip, report, recover."""

import numpy as np
import pytest

from skilltransfer.streams import DropoutWatchdog


def test_a_silence_longer_than_the_timeout_is_one_reported_dropout():
    seen = []
    dog = DropoutWatchdog(0.05, safe_stiffness=[10.0, 20.0], stream="emg", on_event=lambda e: seen.append(
        (e.detected_s, e.recovered_s)))
    dog.reset(now=100.0)
    for k in range(1, 11):  # chunks every 10 ms
        now = 100.0 + k / 100
        dog.arrived(now, first_stamp=now - 0.0095, last_stamp=now - 0.0005)
        assert not dog.check(now)
    last = 100.0 + 10 / 100
    assert not dog.check(last + 0.05)  # exactly the timeout: still fresh
    assert dog.check(last + 0.0501)
    assert dog.check(last + 0.5) and len(dog.events) == 1  # one event per silence
    event = dog.events[0]
    assert event.last_arrival_s == last and event.last_stamp_s == pytest.approx(last - 0.0005)
    assert event.latency_s == pytest.approx(0.0506) and event.recovered_s is None and event.gap_s is None
    closed = dog.arrived(101.1, first_stamp=101.09, last_stamp=101.099)
    assert closed is event and not dog.stale and not dog.check(101.11)
    assert event.gap_s == pytest.approx(101.09 - (last - 0.0005))
    assert seen == [(last + 0.0501, None), (last + 0.0501, 101.1)]  # the same event, opened then closed
    np.testing.assert_array_equal(dog.safe(2), [10.0, 20.0])
    assert set(event.as_dict()) >= {"latency_s", "gap_s", "detected_s", "recovered_s"}


def test_a_stream_that_never_starts_trips_too():
    dog = DropoutWatchdog(0.1, safe_stiffness=5.0)
    dog.reset(now=0.0)
    assert dog.check(0.2) and dog.events[0].last_stamp_s is None and dog.events[0].latency_s == pytest.approx(0.2)
    np.testing.assert_array_equal(dog.safe(7), np.full(7, 5.0))


def test_bad_settings_are_named():
    with pytest.raises(ValueError, match="safe_stiffness"):
        DropoutWatchdog(0.05, safe_stiffness=-1.0)
    with pytest.raises(ValueError, match="timeout_s"):
        DropoutWatchdog(0.0, safe_stiffness=1.0)
    with pytest.raises(ValueError, match="1 or 3"):
        DropoutWatchdog(0.05, safe_stiffness=[1.0, 2.0]).safe(3)
    with pytest.raises(TypeError, match="safe_stiffness"):
        DropoutWatchdog(0.05)  # no default: what is safe depends on the robot and the task
    with pytest.raises(RuntimeError, match="reset"):
        DropoutWatchdog(safe_stiffness=1.0).check(1.0)
