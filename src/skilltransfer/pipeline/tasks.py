"""The carry tasks the pipeline runs: what is demonstrated, and which object each reproduction carries.

| task | demonstrated | light reproduction | heavy reproduction (default mass, kg: ``heavy_mass_kg``) | tutor's clearance |
|---|---|---|---|---|
| ``lift_place`` | object 1 (0.83 kg), every demonstration | object 1 | object 2 (1.40) | 1.7 cm ("as low as possible") |
| ``water_lifting`` | ⅔ with half a bottle of water, ⅓ with a third (the book: 4 and 2 of 6) | half a bottle | a full bottle (0.55 with the bottle) | 5 cm |

The goal of every reproduction is the demonstrated mark moved by the configuration's ``goal_offset_m``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..sim.scenes._placing import Course
from ..sim.scenes.lift_place import MASSES
from ..sim.scenes.water_lifting import WaterLiftingScene

__all__ = ["TASKS", "CarryTask"]


@dataclass(frozen=True)
class CarryTask:
    """One task's scene options and defaults (see the module table)."""

    name: str
    heavy_mass_kg: float
    clearance_m: float

    def demonstration_options(self, n: int) -> list[dict[str, Any]]:
        """The scene options of each of ``n`` demonstrations."""
        if self.name == "lift_place":
            return [{"obj": 1}] * n
        half = int(round(2 * n / 3))
        return [{"water_mass": 0.25}] * half + [{"water_mass": 0.5 / 3}] * (n - half)

    def check_heavy_mass(self, mass: float) -> None:
        """Refuse a heavy-object mass the task's scene cannot make (a bottle holds at most 0.5 kg of water)."""
        if self.name == "water_lifting" and not WaterLiftingScene.empty_mass < mass <= WaterLiftingScene.empty_mass + WaterLiftingScene.capacity:
            raise ValueError(f"heavy_mass_kg: a water bottle weighs {WaterLiftingScene.empty_mass} kg empty and holds up to "
                             f"{WaterLiftingScene.capacity} kg of water; expected more than the empty bottle and at most "
                             f"{WaterLiftingScene.empty_mass + WaterLiftingScene.capacity} kg, got {mass!r}")

    def reproduction_options(self, heavy: bool, goal_offset: tuple[float, float, float], heavy_mass_kg: float) -> dict[str, Any]:
        """The scene options of a reproduction with the light or the heavy object (of ``heavy_mass_kg``), to the moved goal."""
        if self.name == "lift_place":
            return {"obj": 2 if heavy else 1, "masses": (MASSES[0], heavy_mass_kg), "goal_offset": goal_offset}
        water = heavy_mass_kg - WaterLiftingScene.empty_mass if heavy else 0.25
        return {"water_mass": water, "goal": tuple(np.asarray(Course.goal) + np.asarray(goal_offset[:2]))}


TASKS = {"lift_place": CarryTask("lift_place", heavy_mass_kg=1.40, clearance_m=0.017),
         "water_lifting": CarryTask("water_lifting", heavy_mass_kg=0.55, clearance_m=0.05)}
