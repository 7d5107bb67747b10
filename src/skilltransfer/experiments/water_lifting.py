"""Chapter 4 water lifting: BP-AR-HMM segments, GTW, a DMP per segment, then a full bottle.

The tutor (:class:`~skilltransfer.sim.demonstrator.Demonstrator`) lifts a bottle over a 12 cm
obstacle six times, four with half a bottle of water and two with a third (the book's session), with
raw sEMG; the pipeline (:class:`skilltransfer.pipeline.Pipeline`, task ``water_lifting``, GTW
alignment) estimates the stiffness indicator, cuts and learns the demonstrations and reproduces the
skill with a **full bottle** (0.55 kg with the bottle): the reach and grasp keep the demonstrated low
stiffness (the book's "low stiffness control in the first two steps") and the carry's stiffness goal is
raised by the load ratio. Separately, the book's segmentation is run on what the book segments — the 7
joints and the stiffness indicator, subsampled to 20 Hz and smoothed, preprocessed to zero mean and
unit-variance first differences, AR order 1 — with :class:`~skilltransfer.segmentation.BPARHMM`
(the book: 10 chains × 1200 sweeps; ``quick``: 2 × 150, and 3 demonstrations).
"""

from __future__ import annotations

import tempfile
from collections import Counter
from typing import Any

import numpy as np

from ..pipeline import Pipeline, PipelineConfig
from ..segmentation import BPARHMM

BOOK = {"demonstrations": "6 (4 half bottle, 2 one third), 100 Hz",
        "segmentation": "BP-AR-HMM: 4 sub-skills shared by every demonstration; the 1st and 3rd recognised as the same",
        "alignment": "GTW aligns every dimension at once",
        "full_bottle": "low stiffness kept in the first two steps: the force stays low, then rises when lifting; "
                       "the bottle is placed"}
GRAVITY = 9.81


def _label_sequence(segments: list[tuple[int, int, int]]) -> tuple[int, ...]:
    return tuple(label for _, _, label in segments)


def run(seed: int = 0, quick: bool = False) -> dict[str, Any]:
    setting = PipelineConfig.quick if quick else PipelineConfig
    config = setting(task="water_lifting", seed=seed, alignment="gtw", conditions=("demonstrated", "generalised"))
    with tempfile.TemporaryDirectory() as scratch:
        pipeline = Pipeline(config, f"{scratch}/run")
        results = pipeline.run()
    state = pipeline.state
    model = BPARHMM(n_iter=150 if quick else 1200, n_chains=2 if quick else 10, subsample=5, smooth=5,
                    fields=("q", "stiffness"), random_state=seed).fit(state["stiffness_demos"])
    sequences = [_label_sequence(s) for s in model.segments_]
    modal, count = Counter(sequences).most_common(1)[0]
    repeated = [label for label, n in Counter(modal).items() if n > 1]
    full = results["reproduction"]["generalised"]
    trace, motion = state["traces"]["generalised"], state["motions"]["generalised"]
    load = np.linalg.norm(trace["load"], axis=1)
    weight = full["mass_kg"] * GRAVITY
    # gripper closed on the bottle, which still stands on the table (the lift starts ~0.25 s after the grasp)
    before_lift = (trace["t"] >= motion.grasp_time) & (trace["t"] <= motion.grasp_time + 0.2)
    carrying = (trace["t"] > motion.grasp_time + 1.0) & (trace["t"] < motion.release_time - 1.5)
    reach = motion.t <= motion.grasp_time
    demonstrated = state["motions"]["demonstrated"]
    measured = {
        "segmentation": {"demonstrations": len(sequences), "segments_modal": len(modal), "behaviours": int(model.n_behaviours_),
                         "demonstrations_with_modal_sequence": count, "modal_sequence": "-".join(map(str, modal)),
                         "repeated_subskills": len(repeated), "chains": model.n_chains, "sweeps": model.n_iter},
        "full_bottle": {"success": full["success"], "mass_kg": full["mass_kg"],
                        "stiffness_goal": full["stiffness_goal"],
                        "demonstrated_stiffness_goal": results["generalisation"]["demonstrated_stiffness_goal"],
                        "load_before_lift_median_N": float(np.median(load[before_lift])),
                        "load_carrying_median_N": float(np.median(load[carrying])), "weight_N": weight,
                        "reach_indicator_max": float(motion.p[reach].max()),
                        "reach_indicator_change_max": float(np.abs(motion.p[reach] - demonstrated.p[reach]).max()),
                        "obstacle_clearance_mm": 1000 * full["obstacle_clearance_m"],
                        "placement_error_mm": 1000 * full["goal_distance_m"]},
        "full_bottle_demonstrated_stiffness": {"success": results["reproduction"]["demonstrated"]["success"],
                                               "obstacle_clearance_mm": 1000 * results["reproduction"]["demonstrated"]["obstacle_clearance_m"]},
        "stiffness_estimate": {"r_min": results["evaluation"]["stiffness_r_min"]},
    }
    seg, fb = measured["segmentation"], measured["full_bottle"]
    agrees = {
        "segments_shared_by_every_demonstration": count == len(sequences),
        "a_repeated_step_is_one_subskill": len(repeated) > 0,
        "four_subskills": seg["segments_modal"] == 4,
        "full_bottle_placed": bool(fb["success"]),
        "force_low_until_lift_then_weight": fb["load_before_lift_median_N"] < 0.2 * weight
        and abs(fb["load_carrying_median_N"] - weight) < 0.2 * weight,
        "low_stiffness_kept_in_the_first_steps": fb["reach_indicator_max"] < 0.3 and fb["reach_indicator_change_max"] < 1e-9,
    }
    notes = {"four_subskills": f"the BP-AR-HMM finds the same {seg['segments_modal']} segments ({seg['behaviours']} behaviours, "
                               f"sequence {seg['modal_sequence']}) in every demonstration, not the book's 4: the simulated "
                               "tutor's carry has more distinct motions (reach, descend, grasp pause, lift, over the obstacle, "
                               "lower, set down, release, retreat), and repeated ones share a label as the book's 1st and 3rd do",
             "low_stiffness_kept_in_the_first_steps": "by construction: the generalisation changes only the carry segment's "
                                                      "stiffness goal, so the reach keeps the demonstrated profile",
             "segmentation_setting": f"{model.n_chains} chains x {model.n_iter} sweeps, 20 Hz, q (7) + indicator"}
    return {"measured": measured, "agrees": agrees, "notes": notes}
