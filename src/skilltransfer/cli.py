"""The ``skilltransfer`` command: a thin face over the library.

A user error (bad path, unreadable file, wrong option) prints one line ``error: ...`` on stderr and
exits with code 2; anything else is a bug and shows its traceback.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table
from typer.exceptions import TyperException

from . import __version__
from .data import Demonstration, DemoSet, Trajectory
from .io import FORMATS, FileFormatError, detect_format, load, save
from .io.results import write_json
from .report import format_value
from .validation import choice

app = typer.Typer(
    name="skilltransfer",
    help="Robots learn human skills - motion, sEMG stiffness and contact force - from demonstrations.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode="markdown",
)
USER_ERROR = 2


def _console(stderr: bool = False) -> Console:
    # Made per call, so the width follows the terminal (or COLUMNS) at the time of printing.
    return Console(stderr=stderr, soft_wrap=True)


@contextmanager
def _user_errors() -> Iterator[None]:
    """Turn the errors a user can cause into one line on stderr and exit code 2."""
    try:
        yield
    except (FileFormatError, ValueError, TypeError, OSError, ModuleNotFoundError) as exc:
        _fail(str(exc))


def _fail(message: str) -> None:
    _console(stderr=True).print(f"error: {' '.join(message.split())}", markup=False, highlight=False)
    raise typer.Exit(USER_ERROR)


def _version(value: bool) -> None:
    if value:
        _console().print(f"skilltransfer {__version__}", highlight=False)
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """Robots learn human skills - motion, sEMG stiffness and contact force - from demonstrations."""


def _shape(values) -> str:
    return "x".join(str(n) for n in values.shape)


def _demonstration_row(demo: Demonstration) -> list[str]:
    rate = (demo.n_samples - 1) / demo.duration_s
    fields = ", ".join(f"{k} {_shape(getattr(demo, k))}" for k in demo.fields)
    signals = ", ".join(
        f"{k} {_shape(s.data)} @ {s.rate_hz:g} Hz" for k in demo.signals for s in [getattr(demo, k)]
    )
    score = "" if demo.score is None else f"{demo.score:g}"
    return [escape(str(demo.name)), str(demo.n_samples), f"{demo.duration_s:.3f}", f"{rate:.4g}", fields, signals or "-", score]


@app.command()
def info(path: Annotated[str, typer.Argument(help="A file, a directory, or lasa:NAME.")]) -> None:
    """Show what a demonstration or trajectory file holds: demonstrations, samples, duration, fields.

    Example: `skilltransfer info angle.h5`
    """
    with _user_errors():
        obj = load(path)
        fmt = detect_format(path)
    if isinstance(obj, Trajectory):
        table = Table(title=escape(f"{path} ({fmt}): trajectory"))
        for column in ("samples", "duration (s)", "fields"):
            table.add_column(column, overflow="fold")
        table.add_row(str(obj.n_steps), f"{obj.duration_s:.3f}", ", ".join(f"{k} {_shape(getattr(obj, k))}" for k in obj.fields))
        _console().print(table)
        return
    table = Table(title=escape(f"{path} ({fmt}): {len(obj)} demonstration{'s' if len(obj) != 1 else ''}"))
    for column in ("name", "samples", "duration (s)", "rate (Hz)", "fields", "signals", "score"):
        table.add_column(column, overflow="fold")
    for demo in obj:
        table.add_row(*_demonstration_row(demo))
    _console().print(table)
    if obj.meta:
        _console().print("meta: " + ", ".join(f"{k}={v}" for k, v in obj.meta.items()), highlight=False, markup=False)


def _parse_topics(pairs: list[str], option: str) -> dict[str, str]:
    topics = {}
    for pair in pairs:
        key, sep, topic = pair.partition("=")
        if not sep:
            raise ValueError(f"{option}: expected FIELD=/topic, got {pair!r}")
        topics[key] = topic
    return topics


@app.command("import")
def import_(
    src: Annotated[str, typer.Argument(help="What to read: a .h5/.npz file, a CSV directory, a ROS 2 bag, or lasa:NAME.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Where to write; the format follows the suffix.")],
    format: Annotated[
        Optional[str], typer.Option("--format", "-f", help="Output format: hdf5, npz, csv, rosbag2, robomimic (.hdf5) or lerobot (a directory); needed for a new directory.")
    ] = None,
    rate_hz: Annotated[
        Optional[float], typer.Option("--rate-hz", help="Reading a robomimic file without env_args control_freq: its control rate, Hz.")
    ] = None,
    storage: Annotated[str, typer.Option(help="ROS 2 bag storage when writing one: sqlite3 or mcap.")] = "sqlite3",
    topic: Annotated[
        Optional[list[str]], typer.Option("--topic", help="FIELD=/topic of the ROS 2 bag being read (repeatable).")
    ] = None,
    out_topic: Annotated[
        Optional[list[str]], typer.Option("--out-topic", help="FIELD=/topic of the ROS 2 bag being written (repeatable).")
    ] = None,
    resample: Annotated[
        Optional[str], typer.Option(help="Reading a ROS 2 bag: 'linear' interpolates topics stamped off the clock onto it.")
    ] = None,
) -> None:
    """Convert demonstrations between formats (HDF5, npz, CSV directory, ROS 2 bag, LASA, robomimic, LeRobot).

    Examples:

    * `skilltransfer import lasa:Angle -o angle.h5`
    * `skilltransfer import angle.h5 -o angle_csv --format csv`
    * `skilltransfer import run1_bag -o run1.h5 --topic emg=/myo/emg --resample linear`
    * `skilltransfer import angle.h5 -o angle_bags --format rosbag2 --storage mcap --out-topic x=/pen/pose`
    * `skilltransfer import low_dim.hdf5 -o demos.h5 --rate-hz 20` (robomimic) ;
      `skilltransfer import demos.h5 -o lerobot_set --format lerobot`
    """
    with _user_errors():
        read_options = {}
        source_format = detect_format(src)
        if source_format == "rosbag2":
            read_options = {"topics": _parse_topics(topic or [], "--topic"), "resample": resample}
        elif resample is not None or topic:
            raise ValueError(f"{'--resample' if resample is not None else '--topic'}: applies to reading ROS 2 bags only")
        if rate_hz is not None:
            if source_format != "robomimic":
                raise ValueError(f"--rate-hz: applies to reading robomimic files only; {src} is {source_format}")
            read_options["rate_hz"] = rate_hz
        obj = load(src, **read_options)
        out_format = _output_format(output, format)
        write_options = {}
        if out_format == "rosbag2":
            write_options = {"storage": storage, "topics": _parse_topics(out_topic or [], "--out-topic")}
        elif out_topic:
            raise ValueError("--out-topic: applies to writing ROS 2 bags only")
        save(obj, output, format=out_format, **write_options)
    count = len(obj) if isinstance(obj, DemoSet) else 1
    what = "trajectory" if isinstance(obj, Trajectory) else f"{count} demonstration{'s' if count != 1 else ''}"
    _console().print(f"wrote {output} ({out_format}, {what})", highlight=False, markup=False)


def _cell(value) -> str:
    """A table cell for Rich: :func:`skilltransfer.report.format_value`, markup escaped."""
    return escape(format_value(value))


WIDE_CONDITIONS = 4
"""Up to this many conditions the measured table has one column per condition; beyond, one row per value."""


def _print_experiment(result: dict) -> int:
    """The claims (with the note on each that disagrees), the measured numbers and the other notes.

    Returns how many claims disagree.
    """
    notes = dict(result.get("notes", {}))
    claims = Table(title=escape(f"{result['name']}: the book's claims"))
    claims.add_column("claim", overflow="fold")
    claims.add_column("agrees")
    claims.add_column("why not", overflow="fold")
    for claim, ok in result["agrees"].items():
        why = "" if ok else escape(notes.pop(claim, ""))
        claims.add_row(escape(claim.replace("_", " ")), "yes" if ok else "[bold red]NO[/]", why)
    conditions = list(result["measured"])
    measured = Table(title=escape(f"{result['name']}: measured (seed {result['seed']}{', quick' if result['quick'] else ''})"))
    metrics = list(dict.fromkeys(k for c in conditions for k in result["measured"][c]))
    if len(conditions) <= WIDE_CONDITIONS:
        measured.add_column("metric", overflow="fold")
        for condition in conditions:
            measured.add_column(escape(condition), overflow="fold")
        for metric in metrics:
            measured.add_row(escape(metric), *[_cell(result["measured"][c].get(metric, "")) for c in conditions])
    else:
        for column in ("condition", "metric", "value"):
            measured.add_column(column, overflow="fold")
        for condition in conditions:
            for i, (metric, value) in enumerate(result["measured"][condition].items()):
                measured.add_row(escape(condition) if i == 0 else "", escape(metric), _cell(value),
                                 end_section=i == len(result["measured"][condition]) - 1)
    console = _console()
    console.print(claims)
    console.print(measured)
    for key, note in notes.items():
        console.print(f"{key}: {note}", markup=False, highlight=False)
    return sum(not ok for ok in result["agrees"].values())


@app.command()
def experiments(
    name: Annotated[Optional[str], typer.Argument(help="The experiment to run; every one if omitted.")] = None,
    quick: Annotated[bool, typer.Option("--quick", help="Shorter runs (seconds each); the claims are checked either way.")] = False,
    seed: Annotated[int, typer.Option(help="Seed of every random choice (demonstrations, sEMG noise).")] = 0,
    json_path: Annotated[Optional[Path], typer.Option("--json", help="Also write the results to this JSON file.")] = None,
    list_only: Annotated[bool, typer.Option("--list", help="List the experiments and exit.")] = False,
) -> None:
    """Run the book's experiments in simulation and check the book's claims on the measured numbers.

    Exits with code 1 if a claim disagrees. Examples: `skilltransfer experiments --list`,
    `skilltransfer experiments plugging --quick`, `skilltransfer experiments --json results.json`
    """
    from . import experiments as catalogue

    if list_only:
        for entry in catalogue.names():
            _console().print(entry, highlight=False, markup=False)
        return
    with _user_errors():
        chosen = catalogue.names() if name is None else [choice(name, "NAME", catalogue.names())]
    results, disagreements = [], 0
    for entry in chosen:
        with _console(stderr=True).status(f"running {entry}{' (quick)' if quick else ''} ..."):
            result = catalogue.run(entry, seed=seed, quick=quick)
        results.append(result)
        disagreements += _print_experiment(result)
    if json_path is not None:
        with _user_errors():
            write_json(json_path, results if name is None else results[0])
        _console().print(f"wrote {json_path}", highlight=False, markup=False)
    if disagreements:
        _console(stderr=True).print(f"{disagreements} claim(s) disagree with the book", markup=False, highlight=False)
        raise typer.Exit(1)


@app.command()
def segment(
    demos: Annotated[str, typer.Argument(help="Demonstrations: a file, a directory or lasa:NAME.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="JSON file of the segments.")],
    method: Annotated[str, typer.Option(help="bparhmm: sub-skills shared across demonstrations (4.4)-(4.10); "
                                              "difference: writing strokes at pen lifts (4.1)-(4.3).")] = "bparhmm",
    fields: Annotated[Optional[str], typer.Option(help="bparhmm: comma-separated fields stacked per sample, "
                                                       "e.g. q,stiffness (default: x or q, plus stiffness).")] = None,
    chains: Annotated[int, typer.Option(help="bparhmm: MCMC chains (the best is kept).")] = 10,
    iterations: Annotated[int, typer.Option(help="bparhmm: sweeps per chain.")] = 1200,
    subsample: Annotated[int, typer.Option(help="bparhmm: keep every k-th sample (the book: to 20 Hz).")] = 1,
    smooth: Annotated[int, typer.Option(help="bparhmm: moving-average window (samples) before subsampling, as the book smooths.")] = 1,
    seed: Annotated[int, typer.Option(help="Seed of the sampler.")] = 0,
    theta: Annotated[float, typer.Option(help="difference: the threshold θ of (4.2), height units per second.")] = 0.5,
    axis: Annotated[int, typer.Option(help="difference: the column of x holding the pen height.")] = 2,
    figure: Annotated[Optional[Path], typer.Option(help="Also draw the segments over each dimension to this PNG.")] = None,
) -> None:
    """Split demonstrations into segments and write them as JSON (per demonstration: start, end, label).

    Examples: `skilltransfer segment water.h5 -o segments.json --fields q,stiffness --subsample 5`,
    `skilltransfer segment strokes.h5 -o strokes.json --method difference --figure strokes.png`
    """
    from .segmentation import BPARHMM, difference_segments

    with _user_errors():
        method = choice(method, "--method", ["bparhmm", "difference"])
        demoset = load(demos)
        if isinstance(demoset, Trajectory):
            raise ValueError(f"DEMOS: {demos} holds a trajectory, not demonstrations")
        result: dict = {"method": method, "source": str(demos)}
        if method == "difference":
            pieces = [[(a, b, k) for k, (a, b) in enumerate(difference_segments(d, theta=theta, axis=axis))]
                      for d in demoset]
            result["parameters"] = {"theta": theta, "axis": axis}
            series = [d.x for d in demoset]
        else:
            model = BPARHMM(n_chains=chains, n_iter=iterations, subsample=subsample, smooth=smooth, random_state=seed,
                            fields=None if fields is None else tuple(f.strip() for f in fields.split(",")))
            progress = Progress(SpinnerColumn(), TextColumn("BP-AR-HMM chains"), BarColumn(), MofNCompleteColumn(),
                                TimeElapsedColumn(), console=_console(stderr=True), transient=True)
            with progress:
                task = progress.add_task("chains", total=chains)
                model.fit(demoset, progress=lambda done, total: progress.update(task, completed=done))
            pieces = model.segments_
            result["parameters"] = {"chains": chains, "iterations": iterations, "subsample": subsample, "smooth": smooth,
                                    "seed": seed,
                                    "fields": list(model._fields_of(demoset[0]))}
            result["features"] = model.features_.astype(int).tolist()
            result["log_likelihood"] = float(model.log_likelihood_[model.best_chain_, -1])
            series = [np.hstack([getattr(d, f) for f in model._fields_of(d)]) for d in demoset]
        result["demonstrations"] = [{"name": d.name, "segments": [list(map(int, p)) for p in demo]}
                                    for d, demo in zip(demoset, pieces)]
        write_json(output, result)
        if figure is not None:
            from .segmentation.plot import plot_segments

            plot_segments(series, pieces, figure, times=[d.t for d in demoset], names=[str(d.name) for d in demoset])
    counts = ", ".join(f"{d['name']}: {len(d['segments'])}" for d in result["demonstrations"])
    _console().print(f"segments per demonstration: {counts}", highlight=False, markup=False)
    _console().print(f"wrote {output}" + (f" and {figure}" if figure is not None else ""), highlight=False, markup=False)


@app.command()
def align(
    demos: Annotated[str, typer.Argument(help="Demonstrations to align: a .h5/.npz file or a CSV directory.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Where to write the aligned set; the format follows the suffix.")],
    method: Annotated[str, typer.Option(help="dtw (to one reference, on its clock) or gtw (all jointly).")] = "dtw",
    reference: Annotated[str, typer.Option(help="DTW: the reference demonstration, by name or index.")] = "0",
    band: Annotated[Optional[float], typer.Option(help="DTW: Sakoe-Chiba band, a fraction k in (0, 1] (r = ceil(k*T)).")] = None,
    field: Annotated[Optional[list[str]], typer.Option("--field", help="Features to align on (repeatable); default q, else x.")] = None,
    length: Annotated[Optional[int], typer.Option(help="GTW: samples of the common timeline; default the mean length.")] = None,
) -> None:
    """Align demonstrations in time; every field and signal goes through the same warp.

    Examples: `skilltransfer align demos.h5 -o aligned.h5`,
    `skilltransfer align demos.h5 -o aligned.h5 --method gtw --length 200`,
    `skilltransfer align demos.h5 -o aligned.h5 --reference demo2 --band 0.1 --field q --field stiffness`
    """
    from .alignment import GTW, align_to_reference

    with _user_errors():
        method = choice(method, "--method", ("dtw", "gtw"))
        data = load(demos)
        if not isinstance(data, DemoSet):
            raise ValueError(f"DEMOS: expected a set of demonstrations, got a {type(data).__name__}")
        fields = tuple(field) if field else None
        with _console(stderr=True).status(f"aligning {len(data)} demonstrations with {method.upper()} ..."):
            if method == "dtw":
                ref = int(reference) if reference.lstrip("-").isdigit() else reference
                aligned = align_to_reference(data, reference=ref, band=band, fields=fields)
            else:
                aligned = GTW(fields=fields).fit_transform(data, length=length)
        out_format = _output_format(output, None)
        save(aligned, output, format=out_format)
    _console().print(f"wrote {output} ({out_format}, {len(aligned)} demonstrations, {aligned[0].n_samples} samples each)",
                     highlight=False, markup=False)


def _output_format(output: Path, format: str | None) -> str:
    """The format to write: ``--format``, which must not contradict the output's suffix, or the suffix's."""
    if format is None:
        return detect_format(output, for_writing=True)
    writable = [f for f in FORMATS if f != "lasa"]
    if format not in writable:
        raise ValueError(f"--format: expected one of {writable}, got {format!r}")
    try:
        implied = detect_format(output, for_writing=True)
    except ValueError:
        implied = None
    if implied is not None and implied != format and not (implied == "hdf5" and format == "robomimic"):
        raise ValueError(f"--format: {format} contradicts the output {output}, which names a {implied} file")
    return format


SHELL_ROBOTS = ("baxter_left", "baxter_right", "nao_arm")


def _shell_mapping(robot: str):
    from .teleop import ArmMapping

    robot = choice(robot, "--robot", SHELL_ROBOTS)
    return ArmMapping.nao() if robot == "nao_arm" else ArmMapping.baxter(robot.removeprefix("baxter_"))


def _shell_lines(commands: list[str] | None, interactive: bool) -> Iterator[str]:
    if commands:
        yield from commands
        return
    if not interactive:
        yield from (line.rstrip("\n") for line in sys.stdin)
        return
    while True:
        try:
            yield input("> ")
        except EOFError:
            return


@app.command()
def shell(
    store: Annotated[Path, typer.Option("--store", help="Directory of the recordings and skills (created if missing).")] = Path("."),
    command: Annotated[
        Optional[list[str]], typer.Option("--command", "-c", help="A command to run (repeatable); stdin is not read then.")
    ] = None,
    robot: Annotated[str, typer.Option(help="The teleoperated arm: baxter_left, baxter_right or nao_arm.")] = "baxter_left",
    rate: Annotated[float, typer.Option(help="Input rate of the recordings, Hz.")] = 30.0,
    seconds: Annotated[float, typer.Option(help="Length of a recording whose `record` gives no seconds=, s.")] = 4.0,
    seed: Annotated[int, typer.Option(help="Seed of the synthetic operator and of the stroke learning.")] = 0,
) -> None:
    """Text commands to a simulated teleoperated arm: record, stop, play, generalize, write, list, help, quit.

    One command per line from stdin (or the `-c` commands), one reply line per command; the files
    written are named at the end. A recording comes from a seeded synthetic operator and is stored
    as STORE/NAME.h5. Exit code 1 if any command failed or input ended during a recording, except in
    an interactive session (stdin a terminal), which always ends with 0.

    Examples: `printf 'record a\\nstop\\nplay a\\ngeneralize a goal=0.6,0.3,0.35\\n' | skilltransfer shell --store demos`,
    `skilltransfer shell --store out -c 'write bu' -c list`
    """
    from .teleop import CommandShell

    with _user_errors():
        interactive = not command and sys.stdin.isatty()
        commander = CommandShell(_shell_mapping(robot), store_dir=store, rate_hz=rate, record_s=seconds, random_state=seed)
    failures = 0
    console = _console()
    for line in _shell_lines(command, interactive):
        reply = commander.execute(line)
        if reply:
            console.print(reply, markup=False, highlight=False)
        failures += not commander.last_ok
        if commander.finished:
            break
    if commander.recording is not None and not commander.finished:
        console.print(f"error: input ended while recording {commander.recording!r}; nothing stored", markup=False,
                      highlight=False)
        failures += 1
    for path in commander.stored:
        console.print(f"wrote {path}", markup=False, highlight=False)
    if failures and not interactive:
        raise typer.Exit(1)


from . import cli_demo, cli_library, cli_skills  # noqa: E402,F401 - register demo, library, learn, generalize, reproduce on app


def main() -> None:
    """Console-script entry point: usage errors, too, are one line and exit code 2."""
    try:
        code = app(standalone_mode=False)
    except typer.Abort:
        raise SystemExit(130) from None
    except TyperException as exc:  # usage errors: missing option, unknown command, bad value
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        _console(stderr=True).print(f"error: {' '.join(message.split())}", markup=False, highlight=False)
        raise SystemExit(USER_ERROR) from None
    raise SystemExit(code if isinstance(code, int) else 0)
