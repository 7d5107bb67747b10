"""Stage 6, ``generalise``: the segment skills chained into whole carries to the new goal, one per condition.

**Motion** (every condition): the reach DMP from the demonstrated start to the demonstrated grasp pose;
the carry DMP from there to the demonstrated place pose moved by ``goal_offset_m`` (the new goal mark,
5 cm away); the retreat DMP from there to the demonstrated retreat end moved likewise. Each segment
lasts its demonstrated (aligned) duration; the gripper closes at the end of the reach (the middle of
the grasp pause) and opens at the end of the carry.

**Stiffness**: the chained indicators of the same DMPs, with

* ``demonstrated_light`` / ``demonstrated``: the demonstrated terminal stiffness (the light / heavy
  object: lift-place object 1 / 2, half / full bottle);
* ``generalised``: the carry segment's stiffness goal raised in proportion to the load,
  ``p_goal' = min(1, p_goal · m_heavy / m_demo)`` — the book's stiffness generalisation (the terminal
  indicator raised for the heavier object) with the new goal chosen by the ratio of the heavier mass
  to the mass the demonstrations carried, ``m_demo`` read from their flange load (median ‖F‖ / g over the
  middle half of each carry, between lift-off and set-down). The DMP's amplitude scaling (4.12)
  raises the whole carry profile about its start, its wiggles too, so the raised profile may pass 1;
  it is clipped at 1 (the robot's rigid gains) and ``generalised_clipped_fraction`` says how much of it.
  The retreat starts where the carry ends;
* ``soft`` / ``rigid``: the constant indicator 0 / 1 (the robot's K_min / K_max gains).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..data import DemoSet, interpolate_rows
from ..skills import Skill
from .config import PipelineConfig
from .segments import SEGMENTS, CarrySegmentation

__all__ = ["GRAVITY", "CarryMotion", "demonstrated_mass", "generalise"]

GRAVITY = 9.81


@dataclass(frozen=True)
class CarryMotion:
    """One reproduction's reference: tool-tip path, stiffness indicator and gripper moments.

    Attributes
    ----------
    t : (T,) s ; x : (T, 3) m ; p : (T,) indicator
    grasp_time, release_time : float, s
    heavy : bool — whether it carries the task's heavy object (lift-place object 2, a full bottle)
    stiffness_goal : float — the carry segment's terminal indicator used
    """

    t: np.ndarray
    x: np.ndarray
    p: np.ndarray
    grasp_time: float
    release_time: float
    heavy: bool
    stiffness_goal: float

    def path_of(self, t: np.ndarray) -> np.ndarray:
        return interpolate_rows(np.asarray(t, dtype=float), self.t, self.x)

    def p_of(self, t: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(t, dtype=float), self.t, self.p)


def demonstrated_mass(demos: DemoSet, segmentation: list[CarrySegmentation]) -> float:
    """The carried mass the demonstrations' flange load shows, kg (module docstring)."""
    masses = []
    for demo, seg in zip(demos, segmentation):
        quarter = (seg.set_down - seg.lift) // 4
        load = np.linalg.norm(demo.force[seg.lift + quarter: seg.set_down - quarter + 1], axis=1)
        masses.append(np.median(load) / GRAVITY)
    return float(np.median(masses))


def _chain(skills: dict[str, Skill], offset: np.ndarray, stiffness_goal: float | None) -> tuple:
    """Roll the segment DMPs out one after the other; returns t, x, p, the segment end times and the
    carry segment's stiffness goal."""
    times, xs, ps, ends = [], [], [], []
    start = p_start = None
    clock = 0.0
    for name in SEGMENTS:
        skill = skills[name]
        model = skill.model
        goal = np.asarray(skill.demonstrated["goal"], dtype=float) + (offset if name != "reach" else 0.0)
        p_goal = None
        if name == "carry" and stiffness_goal is not None:
            p_goal = [stiffness_goal]
        traj = model.rollout(n_steps=int(skill.demonstrated["n_samples"]), start=start, goal=goal,
                             stiffness_start=p_start, stiffness_goal=p_goal)
        keep = slice(0 if not times else 1, None)  # a segment starts where the previous one ended
        times.append(clock + traj.t[keep] - traj.t[0])
        xs.append(traj.x[keep])
        ps.append(traj.stiffness[keep, 0])
        clock = float(times[-1][-1])
        ends.append(clock)
        start, p_start = traj.x[-1], traj.stiffness[-1]
        if name == "carry":
            # The DMP's goal g, not its last sample: a piece may end while the indicator already relaxes,
            # and a DMP rolled out to exactly τ then still moves towards g.
            carry_goal = float(traj.meta["stiffness_goal"][0])
    return np.concatenate(times), np.vstack(xs), np.concatenate(ps), ends, carry_goal


def generalise(skills: dict[str, Skill], demos: DemoSet, segmentation: list[CarrySegmentation],
               config: PipelineConfig) -> tuple[dict[str, CarryMotion], dict[str, float]]:
    """``{condition: CarryMotion}`` for ``config.conditions`` and the generalisation's numbers
    (``demonstrated_mass_kg``, ``demonstrated_stiffness_goal``, ``generalised_stiffness_goal``,
    ``heavy_mass_kg`` and, with the generalised condition, ``generalised_clipped_fraction``)."""
    offset = np.asarray(config.goal_offset_m, dtype=float)
    mass = demonstrated_mass(demos, segmentation)
    t, x, p, ends, demonstrated_goal = _chain(skills, offset, None)
    raised = float(min(1.0, demonstrated_goal * config.heavy_mass_kg / mass))
    motions = {}
    for condition in config.conditions:
        heavy = condition != "demonstrated_light"
        if condition == "generalised":
            tg, xg, pg, ends_g, _ = _chain(skills, offset, raised)
            clipped = float(np.mean(pg > 1.0))
            motions[condition] = CarryMotion(tg, xg, np.minimum(pg, 1.0), ends_g[0], ends_g[1], heavy, raised)
            continue
        level = {"soft": 0.0, "rigid": 1.0}.get(condition)
        profile = p if level is None else np.full_like(p, level)
        goal = demonstrated_goal if level is None else level
        motions[condition] = CarryMotion(t, x, profile, ends[0], ends[1], heavy, goal)
    numbers = {"demonstrated_mass_kg": mass, "demonstrated_stiffness_goal": demonstrated_goal,
               "generalised_stiffness_goal": raised, "heavy_mass_kg": config.heavy_mass_kg}
    if "generalised" in motions:
        numbers["generalised_clipped_fraction"] = clipped
    return motions, numbers
