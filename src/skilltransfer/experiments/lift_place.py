"""Chapter 4 lift-place: the pipeline's skill reproduced with the demonstrated and the generalised stiffness.

Each trial is one run of :class:`skilltransfer.pipeline.Pipeline` with its own seed — a new tutor
session (human variability in timing, path and co-contraction, new sEMG) — and a heavier object whose
mass is drawn around the book's 1.40 kg (U(1.35, 1.45) kg): the skill learned from object 1 is
reproduced to the new goal 5 cm away (subtask 1: object 1, demonstrated stiffness; subtask 2:
object 2, demonstrated stiffness; subtask 3: object 2, stiffness goal raised by the load ratio). The
book reports 7/7, 1/7 and 6/7 over seven trials; ``quick`` runs three trials of the pipeline's quick
setting. The object's placement is not randomised (the pipeline's scene has one pick spot).
"""

from __future__ import annotations

import tempfile
from typing import Any

import numpy as np

from ..pipeline import Pipeline, PipelineConfig

BOOK = {"subtask1_object1_demonstrated_stiffness": "7/7", "subtask2_object2_demonstrated_stiffness": "1/7",
        "subtask3_object2_generalised_stiffness": "6/7", "trials": 7}
SUBTASKS = {"subtask1_object1_demonstrated_stiffness": "demonstrated_light",
            "subtask2_object2_demonstrated_stiffness": "demonstrated",
            "subtask3_object2_generalised_stiffness": "generalised"}


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    trials = 3 if quick else 7
    rng = np.random.default_rng(seed)
    outcomes: dict[str, list[dict[str, Any]]] = {name: [] for name in SUBTASKS}
    for k in range(trials):
        setting = PipelineConfig.quick if quick else PipelineConfig
        config = setting(seed=1000 * seed + k, heavy_mass_kg=float(rng.uniform(1.35, 1.45)),
                         conditions=tuple(SUBTASKS.values()))
        with tempfile.TemporaryDirectory() as scratch:
            results = Pipeline(config, f"{scratch}/run").run()
        for name, condition in SUBTASKS.items():
            outcomes[name].append(results["reproduction"][condition])
    measured = {}
    for name, runs in outcomes.items():
        successes = sum(bool(r["success"]) for r in runs)
        measured[name] = {"successes": successes, "trials": trials, "success_rate": successes / trials,
                          "clearance_mean_mm": float(np.mean([1000 * r["obstacle_clearance_m"] for r in runs])),
                          "goal_distance_mean_mm": float(np.mean([1000 * r["goal_distance_m"] for r in runs]))}
    rate = {name: m["success_rate"] for name, m in measured.items()}
    s1, s2, s3 = (rate[name] for name in SUBTASKS)
    agrees = {"subtask1_mostly_succeeds": s1 >= 0.8, "subtask2_mostly_fails": s2 <= 0.35,
              "subtask3_mostly_succeeds": s3 >= 0.65, "generalised_stiffness_beats_demonstrated": s3 > s2}
    return {"measured": measured, "agrees": agrees}
