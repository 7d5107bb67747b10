"""Stages 4–5, ``learn``: each segment's demonstrations aligned in time and learned as an impedance DMP.

For every sub-skill (reach, carry, retreat) the demonstrations' pieces (:func:`~.segments.piece`) are
aligned on the motion (:data:`ALIGN_FIELDS`; with the stiffness too, its sEMG noise warped the paths) — DTW to the median-length piece
(:func:`~skilltransfer.alignment.align_to_reference`) or GTW (4.11) of all at once
(:class:`~skilltransfer.alignment.GTW`) — and one :class:`~skilltransfer.primitives.ImpedanceDMP`
(4.22)–(4.25) learns the aligned pieces' motion ``x`` (3, m) and stiffness indicator (1) on one phase
(through :func:`skilltransfer.skills.learn`, method ``"impedance-dmp"``; several demonstrations
mixed by (4.20)–(4.21), equal scores). The stiffness is learned in linear space: the indicator is
not a positive physical stiffness and may touch 0.
"""

from __future__ import annotations

import numpy as np

from ..alignment import GTW, align_to_reference
from ..data import DemoSet
from ..skills import Skill, learn
from .config import PipelineConfig
from .segments import SEGMENTS, CarrySegmentation, piece

__all__ = ["ALIGN_FIELDS", "align_segment", "learn_segments"]

ALIGN_FIELDS = ("x",)


def align_segment(pieces: DemoSet, method: str) -> DemoSet:
    """The pieces of one segment on a common clock (``method`` ``"dtw"`` or ``"gtw"``)."""
    if method == "gtw":
        return GTW(fields=ALIGN_FIELDS).fit_transform(pieces)
    lengths = [d.n_samples for d in pieces]
    reference = int(np.argsort(lengths)[len(lengths) // 2])
    return align_to_reference(pieces, reference=reference, fields=ALIGN_FIELDS)


def learn_segments(demos: DemoSet, segmentation: list[CarrySegmentation], config: PipelineConfig
                   ) -> tuple[dict[str, DemoSet], dict[str, Skill]]:
    """``{segment: aligned pieces}`` and ``{segment: Skill}`` for every segment of :data:`SEGMENTS`."""
    if [(s.name, s.n_samples) for s in segmentation] != [(d.name, d.n_samples) for d in demos]:
        raise ValueError(f"segmentation: made for demonstrations {[(s.name, s.n_samples) for s in segmentation]} "
                         f"(name, samples), not these {[(d.name, d.n_samples) for d in demos]}")
    aligned, skills = {}, {}
    for name in SEGMENTS:
        pieces = DemoSet([piece(d, *s.span(name)) for d, s in zip(demos, segmentation)], meta=demos.meta)
        aligned[name] = align_segment(pieces, config.alignment)
        skills[name] = learn(aligned[name], "impedance-dmp", field="x", name=f"{config.task}-{name}",
                             n_basis_motion=config.n_basis_motion, n_basis_stiffness=config.n_basis_stiffness,
                             K=config.K, space="linear")
    return aligned, skills
