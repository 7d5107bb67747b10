"""Live input through Lab Streaming Layer (optional extra ``[stream]``: ``pylsl``).

Inlets for sEMG, IMU, skeleton and force streams (:mod:`.inlets`); the online chain envelope (3.6)
→ activation (3.7) → stiffness (3.1)–(3.3) → mapping (3.13)–(3.14) → controller reference at the
stream's rate (:mod:`.chain`); the dropout watchdog (:mod:`.watchdog`); recording to HDF5
(:mod:`.recorder`); a session tying them together (:mod:`.session`); and a playback outlet, a
real LSL stream of recorded samples (:mod:`.playback`). See ``docs/streaming.md``.

The chain and the watchdog are plain numpy and import without ``pylsl``; inlets, outlets and
sessions need it at use.
"""

from .chain import ChainOutput, StiffnessChain
from .inlets import (
    Chunk,
    EMGInlet,
    ForceInlet,
    IMUInlet,
    Inlet,
    SkeletonInlet,
    StreamNotFoundError,
    resolve,
)
from .lsl import local_clock
from .playback import PlaybackOutlet
from .recorder import StreamRecorder
from .session import LiveSession, Tick
from .watchdog import Dropout, DropoutWatchdog

__all__ = [
    "ChainOutput", "Chunk", "Dropout", "DropoutWatchdog", "EMGInlet", "ForceInlet", "IMUInlet", "Inlet",
    "LiveSession", "PlaybackOutlet", "SkeletonInlet", "StiffnessChain", "StreamNotFoundError", "StreamRecorder",
    "Tick", "local_clock", "resolve",
]
