"""The HTML report of a pipeline run: the results tables and one figure per stage (matplotlib PNGs).

:func:`write_demo_report` writes ``report/index.html``, ``report/figures/*.png`` and
``report/results.json`` into the run directory (:class:`~skilltransfer.report.Report`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..report import Report
from ..sim.scenes import make
from .config import CONDITIONS
from .runner import Pipeline
from .segments import SEGMENTS

__all__ = ["condition_rows", "write_demo_report"]

LABELS = {"demonstrated_light": "light object, demonstrated stiffness", "demonstrated": "heavy object, demonstrated stiffness",
          "generalised": "heavy object, generalised stiffness", "soft": "heavy object, constant soft gains",
          "rigid": "heavy object, constant rigid gains"}
BOOK = {"demonstrated_light": "7/7 (subtask 1)", "demonstrated": "1/7 (subtask 2)",
        "generalised": "6/7 (subtask 3)", "soft": "—", "rigid": "—"}
COLOURS = dict(zip(CONDITIONS, ("tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple")))


def condition_rows(reproduction: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """One results-table row per reproduced condition (success, clearance, tracking, peak force)."""
    rows = []
    for condition, m in reproduction.items():
        rows.append({"condition": condition, "setting": LABELS[condition], "book": BOOK[condition],
                     "stiffness goal": m["stiffness_goal"], "success": m["success"],
                     "clearance mm": 1000 * m["obstacle_clearance_m"], "goal distance mm": 1000 * m["goal_distance_m"],
                     "tracking RMS mm": 1000 * m["tracking_rms_m"], "peak flange force N": m["peak_flange_force_N"]})
    return rows


def _obstacle(ax, config) -> None:
    """The obstacle's side view (y–z, m) on ``ax``."""
    from matplotlib.patches import Rectangle

    scene = make(config.task, robot="baxter")
    top = scene.obstacle_position
    width = scene.course.obstacle_size[1]
    ax.add_patch(Rectangle((top[1] - width / 2, top[2] - scene.obstacle_height), width, scene.obstacle_height,
                           color="0.6", label="obstacle"))


def _semg_figure(state):
    import matplotlib.pyplot as plt

    demo, seg = state["demos"][0], state["segmentation"][0]
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    emg = demo.emg
    spread = 4 * float(np.std(emg.data))
    for c in range(emg.n_channels):
        axes[0].plot(emg.t, emg.data[:, c] + c * spread, lw=0.3)
    axes[0].set_ylabel("raw sEMG (offset per channel)")
    axes[1].plot(demo.t, state["stiffness_demos"][0].stiffness[:, 0], label="indicator p̂ from sEMG")
    axes[1].plot(demo.t, state["truth"][demo.name]["co_contraction"], "k--", lw=1, label="true co-contraction")
    for ax in axes:
        for k in (seg.grasp, seg.release):
            ax.axvline(demo.t[k], color="0.5", lw=0.8)
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("stiffness indicator")
    axes[1].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"{demo.name}: raw sEMG ({emg.rate_hz:g} Hz, {emg.n_channels} channels) and the stiffness indicator; "
                 "grey lines: grasp and release found")
    fig.tight_layout()
    return fig


def _stiffness_figure(state):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for demo in state["stiffness_demos"]:
        k = state["endpoint_stiffness"][demo.name]
        true = state["truth"][demo.name]["endpoint_stiffness"]
        axes[0].plot(true[:, 2] - true[:, 2].min(), k[:, 2], ".", ms=1)
        axes[1].plot(demo.t, demo.stiffness[:, 0], lw=1, label=demo.name)
    axes[0].set_xlabel("true endpoint stiffness z above its minimum (N/m)")
    axes[0].set_ylabel("sEMG estimate K̂z above relaxed (N/m)")
    axes[0].set_title(f"r ≥ {state['evaluation']['stiffness_r_min']:.3f} on every axis and demonstration", fontsize=9)
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("indicator p̂")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _segments_figure(state):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(9, 4.5), sharex=True)
    for demo, seg in zip(state["stiffness_demos"], state["segmentation"]):
        line, = axes[0].plot(demo.t, np.linalg.norm(demo.force, axis=1), lw=1, label=demo.name)
        axes[1].plot(demo.t, np.linalg.norm(demo.xd, axis=1), lw=1, color=line.get_color())
        for k in (seg.grasp, seg.release):
            for ax in axes:
                ax.axvline(demo.t[k], color=line.get_color(), lw=0.6, ls=":")
    axes[0].set_ylabel("flange load ‖F‖ (N)")
    axes[1].set_ylabel("hand speed (m/s)")
    axes[1].set_xlabel("t (s)")
    axes[0].legend(fontsize=7, ncol=3)
    fig.suptitle("Segmentation: grasp and release (dotted) from the load's rise/fall (4.1)–(4.3) and the pauses")
    fig.tight_layout()
    return fig


def _aligned_figure(state):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(SEGMENTS), figsize=(11, 4.8))
    for j, name in enumerate(SEGMENTS):
        rollout = state["skills"][name].model.rollout(n_steps=int(state["skills"][name].demonstrated["n_samples"]))
        for demo in state["aligned"][name]:
            axes[0, j].plot(demo.t, demo.x[:, 2], color="0.6", lw=0.8)
            axes[1, j].plot(demo.t, demo.stiffness[:, 0], color="0.6", lw=0.8)
        axes[0, j].plot(rollout.t, rollout.x[:, 2], "r", lw=1.5)
        axes[1, j].plot(rollout.t, rollout.stiffness[:, 0], "r", lw=1.5)
        axes[0, j].set_title(f"{name}: aligned (grey), impedance DMP (red)", fontsize=9)
        axes[1, j].set_xlabel("t (s)")
    axes[0, 0].set_ylabel("tool tip z (m)")
    axes[1, 0].set_ylabel("indicator")
    fig.tight_layout()
    return fig


def _generalised_figure(state, config):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for demo in state["demos"]:
        axes[0].plot(demo.x[:, 1], demo.x[:, 2], color="0.6", lw=0.8)
    motion = next(iter(state["motions"].values()))
    axes[0].plot(motion.x[:, 1], motion.x[:, 2], "r", lw=1.5, label="generalised (new goal)")
    _obstacle(axes[0], config)
    axes[0].set_xlabel("y (m)")
    axes[0].set_ylabel("z (m)")
    axes[0].set_aspect("equal")
    axes[0].legend(fontsize=8)
    axes[0].set_title("demonstrated (grey) and generalised paths, side view", fontsize=9)
    for condition, m in state["motions"].items():
        axes[1].plot(m.t, m.p, color=COLOURS[condition], lw=1.2, label=condition)
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("stiffness indicator")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _reproduction_figure(state, config):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for condition, trace in state["traces"].items():
        colour = COLOURS[condition]
        axes[0].plot(trace["x"][:, 1], trace["x"][:, 2], color=colour, lw=1, label=condition)
        axes[1].plot(trace["t"], 1000 * np.linalg.norm(trace["x"] - trace["reference"], axis=1), color=colour, lw=1)
        axes[2].plot(trace["t"], np.linalg.norm(trace["load"], axis=1), color=colour, lw=1)
    _obstacle(axes[0], config)
    axes[0].set_xlabel("y (m)")
    axes[0].set_ylabel("measured tool tip z (m)")
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("tracking error (mm)")
    axes[2].set_xlabel("t (s)")
    axes[2].set_ylabel("flange load (N)")
    fig.suptitle("Reproductions in MuJoCo: path over the obstacle, tracking error, load on the flange")
    fig.tight_layout()
    return fig


def write_demo_report(pipeline: Pipeline, results: dict[str, Any]) -> Path:
    """Write the run's report into ``pipeline.out / "report"``; returns the path of ``index.html``."""
    import matplotlib

    matplotlib.use("Agg")
    state, config = pipeline.state, pipeline.config
    ev, gen = state["evaluation"], state["generalisation"]
    report = Report(f"skilltransfer demo: {config.task} with sEMG stiffness, learned, generalised, reproduced")
    report.text(f"{len(state['demos'])} simulated demonstrations of the {config.task} task (the load shows "
                f"{gen['demonstrated_mass_kg']:.2f} kg carried) with raw sEMG; seed {config.seed}. "
                f"The new goal is {np.linalg.norm(config.goal_offset_m) * 100:.0f} cm from the demonstrated one; "
                f"the heavy object weighs {config.heavy_mass_kg:.2f} kg.")
    report.heading("Reproductions (new goal)")
    report.table(condition_rows(state["reproduction"]),
                 caption="success: placed within 3 cm of the mark without touching the obstacle")
    report.text("The book's claims, checked: " + "; ".join(f"{k}: {'yes' if v else 'NO'}" for k, v in ev["claims"].items()))
    report.heading("Stiffness from sEMG")
    report.table([{"demonstration": d.name, "r x": r[0], "r y": r[1], "r z": r[2], "indicator r": rp}
                  for d, r, rp in zip(state["stiffness_demos"], ev["stiffness_r_per_axis"], ev["indicator_r"])],
                 caption="Pearson r of the sEMG estimate with the simulator's true endpoint stiffness (the issue asks > 0.9)")
    report.figure(_semg_figure(state), "semg", "raw sEMG and the stiffness indicator of the first demonstration")
    report.figure(_stiffness_figure(state), "stiffness", "the estimate against the truth, and every demonstration's indicator")
    report.heading("Segments")
    report.table([{"demonstration": s.name, "grasp s": float(d.t[s.grasp]), "release s": float(d.t[s.release]),
                   "lift-off s": float(d.t[s.lift]), "set-down s": float(d.t[s.set_down])}
                  for s, d in zip(state["segmentation"], state["stiffness_demos"])],
                 caption=f"largest error against the truth: grasp {ev['grasp_error_max_s'] * 1000:.0f} ms, "
                         f"release {ev['release_error_max_s'] * 1000:.0f} ms")
    report.figure(_segments_figure(state), "segments", "load and speed of every demonstration with the cuts")
    report.heading("Alignment and impedance DMPs")
    report.figure(_aligned_figure(state), "aligned", f"each segment's demonstrations aligned ({config.alignment}) and its DMP")
    report.heading("Generalisation")
    report.text(f"Stiffness goal of the carry: demonstrated {gen['demonstrated_stiffness_goal']:.3f}, generalised "
                f"{gen['generalised_stiffness_goal']:.3f} (× {config.heavy_mass_kg:.2f} / {gen['demonstrated_mass_kg']:.3f} kg, at most 1).")
    report.figure(_generalised_figure(state, config), "generalised", "paths and stiffness profiles to the new goal")
    report.heading("Reproduction")
    report.figure(_reproduction_figure(state, config), "reproduction", "the follower's path, tracking error and flange load")
    report.heading("Timings")
    report.table([{"stage": k, "seconds": v} for k, v in results["timings_s"].items()])
    return report.write(pipeline.out / "report", results)
