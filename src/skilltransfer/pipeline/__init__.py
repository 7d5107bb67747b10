"""The learning pipeline of the book's chapter 4, stage by stage (issue #10).

``demonstrate`` (simulated tutor, raw sEMG, calibration) → ``stiffness`` (sEMG → endpoint stiffness →
indicator) → ``segment`` (grasp and release, difference method on the load) → ``learn`` (DTW/GTW
alignment, an impedance DMP per segment) → ``generalise`` (new goal, raised stiffness goal for the
heavier object) → ``reproduce`` (MuJoCo, variable joint impedance) → ``evaluate`` (against the ground
truth). :class:`PipelineConfig` declares every setting (TOML), :class:`Pipeline` runs and saves the
stages; ``skilltransfer demo`` runs it and writes the report (:func:`write_demo_report`).
"""

from .config import CONDITIONS, PipelineConfig
from .runner import STAGES, Pipeline

__all__ = ["CONDITIONS", "STAGES", "Pipeline", "PipelineConfig"]
