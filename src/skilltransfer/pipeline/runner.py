"""The pipeline's stages run in order, each result saved in a run directory, re-runnable from any stage.

| stage         | reads                                | writes (in the run directory)                |
|---------------|--------------------------------------|----------------------------------------------|
| `demonstrate` | the configuration                    | demos.h5, calibration.npz, truth.npz          |
| `stiffness`   | demos.h5, calibration.npz            | stiffness.npz                                 |
| `segment`     | demos.h5, stiffness.npz              | segments.json                                 |
| `learn`       | … , segments.json                    | aligned_<segment>.h5, skill_<segment>.npz     |
| `generalise`  | … , skill_<segment>.npz              | motions.npz, generalisation.json              |
| `reproduce`   | motions.npz                          | reproduction.json, traces.npz                 |
| `evaluate`    | truth.npz and everything above       | evaluation.json                               |

``truth.npz`` (the simulator's ground truth) is read by ``evaluate`` only. ``config.toml`` records the
configuration of the run; :meth:`Pipeline.run` with ``start="learn"`` (say) loads what the earlier
stages saved and redoes the rest, so a changed DMP setting costs no new demonstrations.
"""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..io import load, save
from ..io.results import write_json
from ..skills import load_skill, save_skill
from ..validation import choice
from .config import PipelineConfig, is_config_file
from .evaluation import evaluate
from .generalisation import CarryMotion, generalise
from .grouped import load_groups, save_groups
from .recording import Calibration, load_truth, record, save_truth
from .reproduction import reproduce_all
from .segment_skills import learn_segments
from .segments import SEGMENTS, CarrySegmentation, segment_demos
from .stiffness import estimate_stiffness, with_indicator

__all__ = ["STAGES", "Pipeline"]

STAGES = ("demonstrate", "stiffness", "segment", "learn", "generalise", "reproduce", "evaluate")
CONFIG_FILE = "config.toml"
REPORT_DIR = "report"
STAGE_FILES = {"demonstrate": ("demos.h5", "calibration.npz", "truth.npz"), "stiffness": ("stiffness.npz",),
               "segment": ("segments.json",),
               "learn": tuple(f"{kind}_{name}.{ext}" for name in SEGMENTS for kind, ext in (("aligned", "h5"), ("skill", "npz"))),
               "generalise": ("motions.npz", "generalisation.json"), "reproduce": ("reproduction.json", "traces.npz"),
               "evaluate": ("evaluation.json",)}
"""What each stage writes into the run directory."""
STAGE_SETTINGS = {"demonstrate": ("task", "seed", "n_demonstrations", "variability", "clearance_m", "calibration_repeats",
                                  "calibration_s"),
                  "stiffness": (), "segment": ("segmentation", "load_rate_threshold", "still_speed"),
                  "learn": ("alignment", "n_basis_motion", "n_basis_stiffness", "K"),
                  "generalise": ("goal_offset_m", "heavy_mass_kg", "conditions"), "reproduce": (), "evaluate": ()}
"""The configuration fields each stage's result depends on (besides the earlier stages' results)."""


class Pipeline:
    """The configured pipeline on one run directory.

    Parameters
    ----------
    config : PipelineConfig
    out_dir : path
        The run directory; created when missing. An existing non-empty directory must be a run
        directory (hold a ``config.toml`` this module wrote), so that a mistyped ``--out`` never mixes
        outputs into a user's folder.

    Attributes
    ----------
    state : dict
        The stages' results in memory after :meth:`run` (``demos``, ``calibration``, ``truth``,
        ``stiffness_demos``, ``endpoint_stiffness``, ``segmentation``, ``aligned``, ``skills``,
        ``motions``, ``generalisation``, ``reproduction``, ``traces``, ``evaluation``).
    timings_s : dict
        Seconds each stage took in the last :meth:`run`.
    """

    def __init__(self, config: PipelineConfig, out_dir: str | Path):
        if not isinstance(config, PipelineConfig):
            raise TypeError(f"config: expected a PipelineConfig, got {type(config).__name__}")
        self.config = config
        self.out = Path(out_dir)
        if self.out.exists() and (not self.out.is_dir() or (any(self.out.iterdir())
                                                             and not is_config_file(self.out / CONFIG_FILE))):
            raise FileExistsError(f"{self.out}: exists and is not a pipeline run directory (no {CONFIG_FILE} of "
                                  f"ours); choose another --out")
        self.state: dict[str, Any] = {}
        self.timings_s: dict[str, float] = {}

    def run(self, start: str = "demonstrate", progress: Callable[[str, str], None] | None = None) -> dict[str, Any]:
        """Run the stages from ``start`` on (loading the earlier ones' saved results); the results dict.

        ``progress(stage, detail)`` is called as each stage (and each reproduction) begins.
        """
        first = STAGES.index(choice(start, "start", STAGES))
        self.out.mkdir(parents=True, exist_ok=True)
        if first > 0:
            self._check_kept_settings(first)
        self._remove_outputs(first)  # nothing of an older run survives beside this one's new results
        if first > 0:
            self._load_before(first)
        self.config.write(self.out / CONFIG_FILE)
        self.timings_s = {}
        for stage in STAGES[first:]:
            if progress is not None:
                progress(stage, "")
            began = time.perf_counter()
            getattr(self, f"_{stage}")(progress)
            self.timings_s[stage] = time.perf_counter() - began
        return self.results()

    # ---- the stages: compute, then save -------------------------------------------------------------
    def _demonstrate(self, progress) -> None:
        demos, calibration, truths = record(self.config)
        save(demos, self.out / "demos.h5")
        calibration.save(self.out / "calibration.npz")
        save_truth(truths, demos.names, self.out / "truth.npz")
        self.state.update(demos=demos, calibration=calibration, truth=load_truth(self.out / "truth.npz"))

    def _stiffness(self, progress) -> None:
        stiffness_demos, endpoint = estimate_stiffness(self.state["demos"], self.state["calibration"])
        save_groups(self.out / "stiffness.npz",
                    {d.name: {"p": d.stiffness[:, 0], "endpoint": endpoint[d.name]} for d in stiffness_demos})
        self.state.update(stiffness_demos=stiffness_demos, endpoint_stiffness=endpoint)

    def _segment(self, progress) -> None:
        segmentation = segment_demos(self.state["stiffness_demos"], self.config)
        write_json(self.out / "segments.json", [s.to_dict() for s in segmentation])
        self.state["segmentation"] = segmentation

    def _learn(self, progress) -> None:
        aligned, skills = learn_segments(self.state["stiffness_demos"], self.state["segmentation"], self.config)
        for name in SEGMENTS:
            save(aligned[name], self.out / f"aligned_{name}.h5")
            save_skill(skills[name], self.out / f"skill_{name}.npz")
        self.state.update(aligned=aligned, skills=skills)

    def _generalise(self, progress) -> None:
        motions, numbers = generalise(self.state["skills"], self.state["stiffness_demos"],
                                      self.state["segmentation"], self.config)
        save_groups(self.out / "motions.npz",
                    {c: {"t": m.t, "x": m.x, "p": m.p,
                         "events": np.array([m.grasp_time, m.release_time, float(m.heavy), m.stiffness_goal])}
                     for c, m in motions.items()})
        write_json(self.out / "generalisation.json", numbers)
        self.state.update(motions=motions, generalisation=numbers)

    def _reproduce(self, progress) -> None:
        def each(condition: str) -> None:
            if progress is not None:
                progress("reproduce", condition)

        metrics, traces = reproduce_all(self.state["motions"], self.config, each)
        write_json(self.out / "reproduction.json", metrics)
        save_groups(self.out / "traces.npz", traces)
        self.state.update(reproduction=metrics, traces=traces)

    def _evaluate(self, progress) -> None:
        if "truth" not in self.state:
            self.state["truth"] = load_truth(self.out / "truth.npz")
        evaluation = evaluate(self.state, self.config)
        write_json(self.out / "evaluation.json", evaluation)
        self.state["evaluation"] = evaluation

    # ---- what a run directory keeps -------------------------------------------------------------
    def _check_kept_settings(self, first: int) -> None:
        """Refuse to redo stages from ``first`` on results made with settings other than this config's."""
        path = self.out / CONFIG_FILE
        if not path.is_file():
            raise FileNotFoundError(f"{self.out}: cannot start at {STAGES[first]!r}: no {CONFIG_FILE} of an earlier run; "
                                    f"run from 'demonstrate'")
        saved = PipelineConfig.from_toml(path)
        for stage in STAGES[:first]:
            changed = self.config.differences(saved, STAGE_SETTINGS[stage])
            if changed:
                what = ", ".join(f"{k} {old!r} -> {new!r}" for k, (new, old) in changed.items())
                raise ValueError(f"{self.out}: the kept stage {stage!r} was made with other settings ({what}); "
                                 f"start at {stage!r} or earlier to apply them")

    def _remove_outputs(self, first: int) -> None:
        """Delete what the stages from ``first`` on (and the report) wrote before."""
        for stage in STAGES[first:]:
            for name in STAGE_FILES[stage]:
                (self.out / name).unlink(missing_ok=True)
        report = self.out / REPORT_DIR
        if report.is_dir() and (report / "index.html").is_file():
            shutil.rmtree(report)

    # ---- loading what earlier stages saved ---------------------------------------------------------
    def _load_before(self, first: int) -> None:
        try:
            self._load_saved(first)
        except FileNotFoundError as error:
            raise FileNotFoundError(f"{self.out}: cannot start at {STAGES[first]!r}: an earlier stage's output is "
                                    f"missing ({Path(error.filename or str(error)).name}); run from an earlier stage") from None

    def _load_saved(self, first: int) -> None:
        out, state = self.out, self.state
        demos = load(out / "demos.h5")
        state.update(demos=demos, calibration=Calibration.load(out / "calibration.npz"))
        if first > STAGES.index("stiffness"):
            saved = load_groups(out / "stiffness.npz")
            state["endpoint_stiffness"] = {d.name: saved[d.name]["endpoint"] for d in demos}
            state["stiffness_demos"] = with_indicator(demos, {d.name: saved[d.name]["p"] for d in demos})
        if first > STAGES.index("segment"):
            state["segmentation"] = [CarrySegmentation(**s) for s in json.loads((out / "segments.json").read_text())]
        if first > STAGES.index("learn"):
            state["aligned"] = {name: load(out / f"aligned_{name}.h5") for name in SEGMENTS}
            state["skills"] = {name: load_skill(out / f"skill_{name}.npz") for name in SEGMENTS}
        if first > STAGES.index("generalise"):
            state["motions"] = _load_motions(out / "motions.npz")
            state["generalisation"] = json.loads((out / "generalisation.json").read_text())
        if first > STAGES.index("reproduce"):
            state["reproduction"] = json.loads((out / "reproduction.json").read_text())
            state["traces"] = load_groups(out / "traces.npz")

    def results(self) -> dict[str, Any]:
        """What the run measured (JSON-able): configuration, stiffness, segments, generalisation,
        reproduction metrics per condition, the evaluation against the ground truth and the timings."""
        s = self.state
        return {"config": self.config.__dict__ | {"goal_offset_m": list(self.config.goal_offset_m),
                                                   "conditions": list(self.config.conditions)},
                "segmentation": [seg.to_dict() for seg in s.get("segmentation", [])],
                "generalisation": s.get("generalisation"), "reproduction": s.get("reproduction"),
                "evaluation": s.get("evaluation"), "timings_s": dict(self.timings_s)}


def _load_motions(path: Path) -> dict[str, CarryMotion]:
    motions = {}
    for c, saved in load_groups(path).items():
        grasp, release, heavy, goal = saved["events"]
        motions[c] = CarryMotion(saved["t"], saved["x"], saved["p"], float(grasp), float(release), bool(heavy), float(goal))
    return motions
