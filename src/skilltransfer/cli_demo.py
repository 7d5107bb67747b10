"""``skilltransfer demo``: the whole pipeline on embedded defaults, with a report. Registered on :data:`skilltransfer.cli.app`."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table

from .cli import _cell, _console, _fail, _user_errors, app
from .pipeline import STAGES, Pipeline, PipelineConfig
from .pipeline.runner import CONFIG_FILE


@contextmanager
def _task_errors() -> Iterator[None]:
    """A task that cannot be performed as configured (out of reach, every demonstration draw failing) is a user error."""
    from .sim.demonstrator import DemonstrationFailed
    from .sim.demonstrator_performance import Unreachable

    try:
        yield
    except (Unreachable, DemonstrationFailed) as error:
        _fail(str(error))


CONSOLE_COLUMNS = {"condition": "condition", "book": "book", "stiffness goal": "p goal", "success": "success",
                   "clearance mm": "clearance mm", "goal distance mm": "to goal mm", "tracking RMS mm": "track mm",
                   "peak flange force N": "peak N"}
"""The report table's columns shown on the console, with short headers (the report has them all)."""


@app.command()
def demo(
    quick: Annotated[bool, typer.Option("--quick", help="The small setting for CI: 3 demonstrations, fewer basis functions.")] = False,
    seed: Annotated[Optional[int], typer.Option("--seed", min=0, help="Seeds the demonstrator and every random choice [default: 0, or the --config file's].")] = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Run directory: every stage's output and report/.")] = Path("skilltransfer-demo"),
    config: Annotated[Optional[Path], typer.Option("--config", help="A TOML file of PipelineConfig fields, over the defaults (or --quick's); e.g. task = \"water_lifting\".")] = None,
    start: Annotated[str, typer.Option("--from", help=f"Redo the stages from this one on, reading the earlier ones from --out: {', '.join(STAGES)}.")] = "demonstrate",
) -> None:
    """Learn the lift-place skill from simulated sEMG demonstrations, generalise it, reproduce it in MuJoCo.

    The tutor demonstrates lifting object 1 (0.83 kg) over an 18 cm obstacle; the stiffness comes from
    the raw sEMG; the demonstrations are cut at grasp and release, aligned, and learned as one
    impedance DMP per segment; the skill goes to a goal 5 cm away and to object 2 (1.40 kg) with a
    raised stiffness goal, and is reproduced beside the demonstrated stiffness and constant soft and
    rigid gains. Prints the results table; writes OUT/report/index.html and every stage's files.

    Examples:

        skilltransfer demo

        skilltransfer demo --quick --seed 3 --out run3

        skilltransfer demo --out run3 --from learn      # new DMP settings, same demonstrations
    """
    with _user_errors(), _task_errors():
        if config is not None:
            chosen = PipelineConfig.from_toml(config, base=PipelineConfig.quick() if quick else None)
        elif start != "demonstrate" and (out / CONFIG_FILE).is_file():
            chosen = PipelineConfig.from_toml(out / CONFIG_FILE)  # the run's own settings for the stages kept
        else:
            chosen = PipelineConfig.quick() if quick else PipelineConfig()
        if seed is not None:
            chosen = chosen.replace(seed=seed)
        pipeline = Pipeline(chosen, out)
        console = _console()
        with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(), console=console,
                      transient=True) as bar:
            task = bar.add_task("starting", total=None)

            def progress(stage: str, detail: str) -> None:
                bar.update(task, description=f"{stage} {detail}".strip())

            results = pipeline.run(start=start, progress=progress)
            bar.update(task, description="report")
            from .pipeline.demo_report import condition_rows, write_demo_report

            page = write_demo_report(pipeline, results)
    table = Table(title=f"{chosen.task} to the new goal (seed {chosen.seed}, {chosen.n_demonstrations} demonstrations)")
    for column in CONSOLE_COLUMNS.values():
        table.add_column(column, overflow="fold")
    for row in condition_rows(results["reproduction"]):
        table.add_row(*(_cell(row[key]) for key in CONSOLE_COLUMNS))
    console.print(table)
    ev = results["evaluation"]
    console.print(f"sEMG stiffness vs truth: r >= {ev['stiffness_r_min']:.3f}; grasp/release found within "
                  f"{1000 * max(ev['grasp_error_max_s'], ev['release_error_max_s']):.0f} ms", markup=False)
    for claim, ok in ev["claims"].items():
        console.print(f"{'agrees' if ok else 'DISAGREES'}: {claim}", markup=False)
    console.print(f"{sum(results['timings_s'].values()):.0f} s; run directory {out}", markup=False)
    console.print(f"report: {page}", markup=False, highlight=False)
    console.print(f"results: {page.parent / 'results.json'}", markup=False, highlight=False)
