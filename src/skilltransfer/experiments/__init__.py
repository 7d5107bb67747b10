"""The book's experiments as runnable, scored scenarios.

``run(name, seed=0, quick=False)`` returns a JSON-able dict::

    {"name": ..., "book": {reported outcomes}, "measured": {condition: {metric: value}},
     "agrees": {claim: bool}, "seed": ..., "quick": ...}

``book`` quotes what the book reports, ``measured`` what the simulation gives per condition
(RMS/peak tracking error in rad or m, peak and RMS contact force in N, RMS human force in N, success),
and ``agrees`` checks each of the book's claims on the measured numbers. ``quick=True`` shortens the
runs for tests and previews; the claims must hold either way.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from ..validation import choice

__all__ = ["EXPERIMENTS", "names", "run"]

EXPERIMENTS: dict[str, str] = {
    "lifting": "lifting",
    "writing": "writing",
    "hrh_writing": "hrh_writing",
    "plugging": "plugging",
    "pushing_boards": "pushing_boards",
    "cutting": "cutting",
    "push_pull_admittance": "push_pull_admittance",
    "nn_payload": "nn_payload",
    "button_pressing": "button_pressing",
    "box_pushing": "box_pushing",
    "pushing_two_objects": "pushing_two_objects",
    "kinect_imu_fusion": "kinect_imu_fusion",
    "block_pushing_elm": "block_pushing_elm",
    "vr_circle_points": "vr_circle_points",
    "writing_mu": "writing_mu",
    "lift_place": "lift_place",
    "water_lifting": "water_lifting",
    "pouring": "pouring",
}
"""Experiment name → module in this package; each module has ``BOOK`` (dict) and ``run(seed, quick)``."""


def names() -> list[str]:
    """Names accepted by :func:`run`."""
    return list(EXPERIMENTS)


def run(name: str, seed: int = 0, quick: bool = False) -> dict[str, Any]:
    """Run the experiment ``name``; see the module docstring for the result's layout."""
    name = choice(name, "name", names())
    module = import_module(f"{__name__}.{EXPERIMENTS[name]}")
    result = module.run(seed=seed, quick=quick)
    return {"name": name, "book": module.BOOK, **result, "seed": seed, "quick": bool(quick)}
