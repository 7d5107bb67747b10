"""Shared pieces of the live-stream tests: a calibrated simulated subject and unique stream names.

Streams are real LSL outlets on this machine; their names carry the process id so that test runs
side by side on one machine never resolve each other's streams.
"""

import itertools
import os

import numpy as np
import pytest

from skilltransfer.emg import IncrementalStiffness, SimulatedSubject, envelope

RATE_HZ = 2000.0
_COUNTER = itertools.count()


@pytest.fixture
def stream_name(request):
    """``stream_name(kind)``: a name no other process or test uses."""
    return lambda kind: f"st-{kind}-{os.getpid()}-{request.node.name[:40]}-{next(_COUNTER)}"


@pytest.fixture(scope="session")
def calibrated():
    """The subject and its (3.1) calibration from 18 one-second pushes (±X, ±Y, ±Z at 5, 10, 15 N)."""
    subject = SimulatedSubject(random_state=11)
    trials = subject.calibration_trials(repeats=1, duration_s=1.0)
    steady = slice(1000, None)
    E = np.array([envelope(rec.emg)[steady].mean(axis=0) for _, _, rec in trials])
    F = np.array([rec.force[steady].mean(axis=0) for _, _, rec in trials])
    model = IncrementalStiffness(signs=subject.signs_, gain=subject.gain_, K0=subject.K0_).fit(E, F)
    return subject, model


@pytest.fixture(scope="session")
def task_emg():
    """``task_emg(subject, duration_s, seed)``: raw 8-channel sEMG (N, 8) of a task with varying force and co-contraction."""
    return _task_emg


def _task_emg(subject, duration_s, seed=0):
    n = round(duration_s * RATE_HZ)
    t = np.arange(n) / RATE_HZ
    phase = np.random.default_rng(seed).uniform(0, 2 * np.pi, 2)
    K = subject.K0_ + 40 + 30 * np.sin(2 * np.pi * 0.4 * t + phase[0])[:, None] * np.array([1.0, 0.7, 0.5])
    F = np.column_stack([5 * np.sin(2 * np.pi * 0.25 * t + phase[1]), np.zeros(n), np.full(n, 2.0)])
    return subject.record(F, K).emg.data
