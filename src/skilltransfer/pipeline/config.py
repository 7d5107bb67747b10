"""The pipeline's declarative configuration: one dataclass, read from and written to TOML.

Every stage reads its settings from :class:`PipelineConfig`; a run directory keeps the
configuration it was made with (``config.toml``) so a later ``--from STAGE`` re-run uses the same
settings for the stages it does not redo. A TOML file holds flat ``key = value`` lines with the
field names below (unknown keys and wrong types are refused, naming the key).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

from ..io.atomic import atomic_output
from ..validation import choice, nonnegative, positive_finite, positive_int
from .tasks import TASKS

__all__ = ["ALIGNMENTS", "CONDITIONS", "SEGMENTATIONS", "PipelineConfig", "is_config_file"]

HEADER = "# skilltransfer pipeline configuration (skilltransfer.pipeline.PipelineConfig)"
MAX_GOAL_OFFSET = 0.2
"""The new goal mark may lie at most this far from the demonstrated one, m."""
TASK_DEFAULTS = ("clearance_m", "heavy_mass_kg")
"""Fields whose default depends on the task."""

SEGMENTATIONS = ("difference",)
ALIGNMENTS = ("dtw", "gtw")
CONDITIONS = ("demonstrated_light", "demonstrated", "generalised", "soft", "rigid")
"""The reproductions, all to the new goal: object 1 with the demonstrated stiffness (the book's
subtask 1), the heavier object with the demonstrated stiffness (subtask 2), with the generalised
stiffness (subtask 3), and with constant soft (indicator 0) and rigid (indicator 1) gains."""


@dataclass(frozen=True)
class PipelineConfig:
    """Settings of every stage (defaults: ``skilltransfer demo``; :meth:`quick` the CI variant).

    Attributes
    ----------
    seed : int
        Seeds the demonstrator (its muscles, every draw) and every other random choice.
    task : {"lift_place", "water_lifting"}
        The carry task of the demonstrations and reproductions (:mod:`~skilltransfer.pipeline.tasks`).
    n_demonstrations : int
        Demonstrations recorded (the issue's 6).
    variability : float
        Human variability of the demonstrator (1 = nominal; :class:`~skilltransfer.sim.demonstrator.Demonstrator`).
    clearance_m : float or None
        The gap the tutor plans over the obstacle, m; default the task's: lift-place "as low as possible"
        (the book), 1.7 cm planned, of which the follower's sag with object 1 leaves about 5 mm; water
        lifting 5 cm.
    calibration_repeats : int
        Trials per direction and force level of the sEMG calibration (3.1) (book: 3).
    calibration_s : float
        Length of each calibration trial, s.
    segmentation : {"difference"}
        The segmentation stage's method (:mod:`~skilltransfer.pipeline.segments`).
    load_rate_threshold : float
        θ of the difference method on the flange load, in held loads per second (2: a load rising by
        twice the held load per second marks the lift-off, falling as fast the set-down).
    still_speed : float
        The hand counts as still below this speed, m/s (the grasp and release pauses).
    alignment : {"dtw", "gtw"}
        How the segments of the demonstrations are aligned in time before learning.
    n_basis_motion, n_basis_stiffness : int
        Basis functions of each segment's impedance DMP (book: 100 and 50).
    K : float
        DMP spring constant (book: 150; D = 2√K ≈ 25).
    goal_offset_m : (3,) m
        Where the new goal mark is, relative to the demonstrated one (book: 5 cm away).
    heavy_mass_kg : float or None
        The heavier object's mass, simulated and told to the generalisation; default the task's
        (lift-place object 2: 1.40 kg; a full bottle: 0.55 kg). Its stiffness goal is raised by the ratio of this to the mass the demonstrations' load
        shows (:mod:`~skilltransfer.pipeline.generalisation`).
    conditions : tuple of str
        The reproductions to run (:data:`CONDITIONS`).
    """

    seed: int = 0
    task: str = "lift_place"
    n_demonstrations: int = 6
    variability: float = 1.0
    clearance_m: float | None = None
    calibration_repeats: int = 3
    calibration_s: float = 2.0
    segmentation: str = "difference"
    load_rate_threshold: float = 2.0
    still_speed: float = 0.01
    alignment: str = "dtw"
    n_basis_motion: int = 100
    n_basis_stiffness: int = 50
    K: float = 150.0
    goal_offset_m: tuple[float, float, float] = (0.0, 0.05, 0.0)
    heavy_mass_kg: float | None = None
    conditions: tuple[str, ...] = CONDITIONS

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed: expected a non-negative integer, got {self.seed!r}")
        setup = TASKS[choice(self.task, "task", list(TASKS))]
        if self.clearance_m is None:
            object.__setattr__(self, "clearance_m", setup.clearance_m)
        if self.heavy_mass_kg is None:
            object.__setattr__(self, "heavy_mass_kg", setup.heavy_mass_kg)
        positive_int(self.n_demonstrations, "n_demonstrations", 2)
        if nonnegative(self.variability, "variability") > 2.0:
            raise ValueError(f"variability: expected 0 to 2 (1 = nominal human variability), got {self.variability!r}")
        positive_finite(self.clearance_m, "clearance_m")
        positive_int(self.calibration_repeats, "calibration_repeats")
        if positive_finite(self.calibration_s, "calibration_s") < 1.0:
            raise ValueError(f"calibration_s: expected at least 1 s (the first 0.5 s are the settling), got {self.calibration_s!r}")
        choice(self.segmentation, "segmentation", SEGMENTATIONS)
        positive_finite(self.load_rate_threshold, "load_rate_threshold")
        positive_finite(self.still_speed, "still_speed")
        choice(self.alignment, "alignment", ALIGNMENTS)
        positive_int(self.n_basis_motion, "n_basis_motion", 2)
        positive_int(self.n_basis_stiffness, "n_basis_stiffness", 2)
        positive_finite(self.K, "K")
        try:
            offset = tuple(float(v) for v in self.goal_offset_m)
        except (TypeError, ValueError):
            offset = ()
        if len(offset) != 3 or offset[2] != 0.0 or not all(map(math.isfinite, offset)) or math.hypot(*offset) > MAX_GOAL_OFFSET:
            raise ValueError(f"goal_offset_m: expected (dx, dy, 0) m, finite and at most {MAX_GOAL_OFFSET} m from the "
                             f"demonstrated mark (it lies on the table, within reach), got {self.goal_offset_m!r}")
        object.__setattr__(self, "goal_offset_m", offset)
        setup.check_heavy_mass(positive_finite(self.heavy_mass_kg, "heavy_mass_kg"))
        conditions = tuple(self.conditions)
        if not conditions:
            raise ValueError(f"conditions: expected some of {list(CONDITIONS)}, got none")
        for name in conditions:
            choice(name, "conditions", CONDITIONS)
        if len(set(conditions)) != len(conditions):
            raise ValueError(f"conditions: expected each condition once, got {list(conditions)}")
        object.__setattr__(self, "conditions", conditions)

    @classmethod
    def quick(cls, **overrides: Any) -> PipelineConfig:
        """The small setting for CI and previews: 3 demonstrations, one calibration trial per level,
        half the basis functions."""
        settings = {"n_demonstrations": 3, "calibration_repeats": 1, "n_basis_motion": 50, "n_basis_stiffness": 25}
        return cls(**{**settings, **overrides})

    def replace(self, **changes: Any) -> PipelineConfig:
        """A copy with ``changes`` (validated). A new ``task`` brings its own defaults for ``clearance_m``
        and ``heavy_mass_kg`` where these are the old task's defaults and not changed too."""
        if changes.get("task", self.task) != self.task:
            old = TASKS[self.task]
            for key in TASK_DEFAULTS:
                if key not in changes and getattr(self, key) == getattr(old, key):
                    changes[key] = None
        return replace(self, **changes)

    def differences(self, other: PipelineConfig, keys: tuple[str, ...]) -> dict[str, tuple[Any, Any]]:
        """``{key: (self's, other's)}`` for the ``keys`` whose values differ."""
        return {k: (getattr(self, k), getattr(other, k)) for k in keys if getattr(self, k) != getattr(other, k)}

    @classmethod
    def from_toml(cls, path: str | Path, base: PipelineConfig | None = None) -> PipelineConfig:
        """Read a configuration; keys are the field names, missing ones are ``base``'s (default: the defaults)."""
        path = Path(path)
        try:
            table = tomllib.loads(path.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as error:
            raise ValueError(f"{path}: not valid TOML: {error}") from None
        known = {f.name: f for f in fields(cls)}
        unknown = sorted(set(table) - set(known))
        if unknown:
            raise ValueError(f"{path}: unknown keys {unknown}; expected some of {sorted(known)}")
        for key, value in table.items():
            default = getattr(cls(task=table.get("task", "lift_place")) if key != "task" else cls(), key)
            expected = (list, tuple) if isinstance(default, tuple) else (int, float) if isinstance(default, float) else type(default)
            if isinstance(value, bool) and not isinstance(default, bool) or not isinstance(value, expected):
                raise ValueError(f"{path}: {key}: expected a {type(default).__name__} like {default!r}, got {value!r}")
            if isinstance(default, tuple):
                table[key] = tuple(value)
        try:
            return (cls() if base is None else base).replace(**table)
        except (TypeError, ValueError) as error:
            raise ValueError(f"{path}: {error}") from None

    def to_toml(self) -> str:
        """The configuration as TOML text (every field)."""
        lines = [HEADER]
        for key, value in asdict(self).items():
            lines.append(f"{key} = {_toml_value(value)}")
        return "\n".join(lines) + "\n"

    def write(self, path: str | Path) -> Path:
        """Write :meth:`to_toml` atomically to ``path`` (an existing file is replaced only if it is one)."""
        with atomic_output(path, is_ours=is_config_file) as staged:
            staged.write_text(self.to_toml(), encoding="utf-8")
        return Path(path)


def is_config_file(path: Path) -> bool:
    """Whether ``path`` is a file this module wrote (its first line is the header)."""
    try:
        return path.is_file() and path.read_text(encoding="utf-8").startswith(HEADER)
    except (OSError, UnicodeDecodeError):
        return False


def _toml_value(value: Any) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)
