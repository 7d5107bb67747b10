"""Stage 1, ``demonstrate``: the simulated tutor's demonstrations, the sEMG calibration and the ground truth.

The demonstrations come from :class:`~skilltransfer.sim.demonstrator.Demonstrator` (the task's
objects, :mod:`~.tasks`: object 1 of the lift-place scene, the tutor lifting "as low as possible"); the calibration is the book's protocol (3.1)
— pushes along ±X, ±Y, ±Z at 5, 10 and 15 N — plus two trials that normalise the stiffness estimate: a
relaxed one and one at full co-contraction (as sEMG is normalised by a maximum voluntary contraction).
The ground truth is written beside them for the evaluation stage only; no other stage reads it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..data import DemoSet
from ..sim.demonstrator import ENDPOINT_SPAN, Demonstrator, GroundTruth
from .config import PipelineConfig
from .grouped import load_groups, save_groups
from .tasks import TASKS

__all__ = ["Calibration", "TRUTH_FIELDS", "load_truth", "record", "save_truth"]

TRUTH_FIELDS = ("t", "co_contraction", "endpoint_stiffness", "follower_x", "grasp_time_s", "release_time_s",
                "object_mass_kg")
"""What the evaluation reads of each demonstration's :class:`GroundTruth`."""


@dataclass(frozen=True)
class Calibration:
    """The sEMG calibration recordings of the demonstrator.

    Attributes
    ----------
    emg : (n, N, C)
        Raw sEMG of each trial (N samples at ``rate_hz``, C electrodes).
    force : (n, N, 3) N
        The force sensor's reading during each trial (zero in the relaxed and co-contraction trials).
    labels : tuple of str
        ``"+x 5N"`` … for the pushes, ``"relaxed"`` and ``"co-contracted"`` for the normalisation trials.
    signs : (3, C)
        The electrode map: +1 where electrode i sits on an agonist of axis j, −1 on an antagonist.
    rate_hz : float
    """

    emg: np.ndarray
    force: np.ndarray
    labels: tuple[str, ...]
    signs: np.ndarray
    rate_hz: float

    def trials(self, kind: str) -> np.ndarray:
        """Indices of the push trials (``kind="push"``) or of the trial labelled ``kind``."""
        if kind == "push":
            return np.array([i for i, label in enumerate(self.labels) if label[0] in "+-"])
        return np.array([self.labels.index(kind)])

    def save(self, path: str | Path) -> Path:
        np.savez_compressed(path, emg=self.emg, force=self.force, labels=np.array(self.labels), signs=self.signs,
                            rate_hz=self.rate_hz)
        return Path(path)

    @classmethod
    def load(cls, path: str | Path) -> Calibration:
        with np.load(path, allow_pickle=False) as f:
            return cls(f["emg"], f["force"], tuple(str(v) for v in f["labels"]), f["signs"], float(f["rate_hz"]))


def record(config: PipelineConfig) -> tuple[DemoSet, Calibration, list[GroundTruth]]:
    """Demonstrate ``config.n_demonstrations`` carries (the task's objects, :mod:`~.tasks`) and calibrate
    the tutor's sEMG."""
    tutor = Demonstrator(config.task, variability=config.variability, clearance=config.clearance_m,
                         random_state=config.seed)
    recorded, truths = [], []
    for options in TASKS[config.task].demonstration_options(config.n_demonstrations):
        one, truth = tutor.demonstrate(1, **options)
        recorded.append(replace(one[0], name=f"demo{len(recorded)}"))
        truths += truth
    demos = DemoSet(recorded, meta=one.meta)
    subject = tutor.subject
    pushes = subject.calibration_trials(repeats=config.calibration_repeats, duration_s=config.calibration_s)
    n = pushes[0][2].emg.n_samples
    still = np.zeros((n, 3))
    relaxed = subject.record(still, np.tile(subject.K0_, (n, 1)))
    contracted = subject.record(still, np.tile(subject.K0_ + ENDPOINT_SPAN, (n, 1)))
    emg = np.stack([r.emg.data for *_, r in pushes] + [relaxed.emg.data, contracted.emg.data])
    force = np.stack([r.force for *_, r in pushes] + [still, still])
    labels = tuple(f"{d} {level:g}N" for d, level, _ in pushes) + ("relaxed", "co-contracted")
    return demos, Calibration(emg, force, labels, np.asarray(subject.signs_, dtype=float), subject.rate_hz), truths


def save_truth(truths: list[GroundTruth], names: tuple[str, ...], path: str | Path) -> Path:
    """The evaluation's ground truth (:data:`TRUTH_FIELDS` per demonstration) as one ``.npz``."""
    return save_groups(path, {name: {key: getattr(truth, key) for key in TRUTH_FIELDS} for name, truth in zip(names, truths)})


def load_truth(path: str | Path) -> dict[str, dict[str, np.ndarray]]:
    """``{demonstration name: {field: array}}`` as :func:`save_truth` wrote it."""
    return load_groups(path)
