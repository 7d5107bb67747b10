"""Stage 8, ``evaluate``: the run measured against the simulator's ground truth and the book's outcome.

The only stage that reads ``truth.npz``. It reports

* **stiffness**: Pearson r of the sEMG estimate K̂ with the true endpoint stiffness, per axis and
  demonstration (the issue asks > 0.9), and of the indicator p̂ with the true co-contraction, with
  the mean absolute error of p̂;
* **segmentation**: the largest error of the grasp and release moments found in the data;
* **outcome**: the book's lift-place claims on the reproductions — the light object (object 1) to the
  new goal with the demonstrated stiffness succeeds (subtask 1), the heavy one (object 2) with the
  demonstrated stiffness fails or clears the obstacle by clearly less (subtask 2), with the
  generalised stiffness it succeeds (subtask 3); constant soft gains fail.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .config import PipelineConfig

__all__ = ["evaluate", "outcome_claims"]


def _pearson(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a - a.mean(), b - b.mean()
    return float(a @ b / np.sqrt((a @ a) * (b @ b)))


def outcome_claims(reproduction: dict[str, dict[str, Any]]) -> dict[str, bool]:
    """The book's lift-place claims that the conditions present can check."""
    claims: dict[str, bool] = {}
    r = reproduction
    if "demonstrated_light" in r:
        claims["light_object_new_goal_succeeds"] = bool(r["demonstrated_light"]["success"])
    if "generalised" in r:
        claims["heavy_object_generalised_stiffness_succeeds"] = bool(r["generalised"]["success"])
    if "demonstrated" in r and "generalised" in r:
        d, g = r["demonstrated"], r["generalised"]
        claims["heavy_object_demonstrated_stiffness_fails_or_clearly_worse"] = bool(
            not d["success"] or d["obstacle_clearance_m"] < g["obstacle_clearance_m"] - 0.002)
    if "soft" in r:
        claims["soft_gains_fail"] = not bool(r["soft"]["success"])
    return claims


def evaluate(state: dict[str, Any], config: PipelineConfig) -> dict[str, Any]:
    """The evaluation dict (module docstring) from a run's state (see :class:`~.runner.Pipeline`)."""
    truth = state["truth"]
    rho, rho_p, error_p = [], [], []
    for demo in state["stiffness_demos"]:
        true = truth[demo.name]
        estimate = state["endpoint_stiffness"][demo.name]
        rho.append([_pearson(estimate[:, j], true["endpoint_stiffness"][:, j]) for j in range(3)])
        rho_p.append(_pearson(demo.stiffness[:, 0], true["co_contraction"]))
        error_p.append(float(np.mean(np.abs(demo.stiffness[:, 0] - true["co_contraction"]))))
    grasp_error, release_error = [], []
    for demo, seg in zip(state["stiffness_demos"], state["segmentation"]):
        true = truth[demo.name]
        grasp_error.append(abs(float(demo.t[seg.grasp]) - float(true["grasp_time_s"])))
        release_error.append(abs(float(demo.t[seg.release]) - float(true["release_time_s"])))
    claims = outcome_claims(state["reproduction"])
    return {"stiffness_r_per_axis": rho, "stiffness_r_min": float(np.min(rho)), "stiffness_r_mean": float(np.mean(rho)),
            "indicator_r": rho_p, "indicator_mean_abs_error": float(np.mean(error_p)),
            "grasp_error_max_s": float(max(grasp_error)), "release_error_max_s": float(max(release_error)),
            "claims": claims, "agrees": bool(claims) and all(claims.values())}
