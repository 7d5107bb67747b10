"""``skilltransfer library list|show|add|rm|export|check``: the skill library from the command line.

Registered on :data:`skilltransfer.cli.app` as the ``library`` group. The commands follow
:mod:`skilltransfer.cli`'s conventions: a user error is one line ``error: ...`` on stderr and exit code
2, and the files written (or the library changed) are named in the last lines printed.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from .cli import _cell, _console, _fail, _user_errors, app
from .io.results import write_json
from .library import ENV_VAR, Library, SkillNotFoundError, SkillRecord
from .library.records import iso
from .skills import load_skill

library_app = typer.Typer(
    name="library",
    help="Keep learned skills in the skill library (SQLite) and find them again.\n\n"
         f"The library is a folder: --library PATH, else ${ENV_VAR}, else the user data folder.",
    no_args_is_help=True,
    rich_markup_mode="markdown",
)
app.add_typer(library_app, name="library")

LibraryOption = Annotated[Path | None, typer.Option(
    "--library", "-L", help=f"The library folder (default ${ENV_VAR}, else the user data folder).",
    show_default=False)]
VersionOption = Annotated[int | None, typer.Option("--version", help="A version number (default the newest).",
                                                      show_default=False)]


@contextmanager
def _opened(path: Path | None) -> Iterator[Library]:
    """The library, with its errors (and a missing skill) as one-line user errors."""
    with _user_errors():
        try:
            with Library(path) as library:
                yield library
        except SkillNotFoundError as exc:
            _fail(str(exc))


def _print(lines: list[str]) -> None:
    for line in lines:
        _console().print(line, markup=False, highlight=False)


def _metrics_cell(metrics: dict[str, Any]) -> str:
    return ", ".join(f"{k}={_cell(v)}" for k, v in metrics.items() if not isinstance(v, (dict, list)))


def _when(record: SkillRecord) -> str:
    return record.created_at.strftime("%Y-%m-%d %H:%M")


@library_app.command("list")
def list_command(
    library: LibraryOption = None,
    name: Annotated[str | None, typer.Option(help="A part of the name (case-insensitive).")] = None,
    task: Annotated[str | None, typer.Option(help="Only this task.")] = None,
    robot: Annotated[str | None, typer.Option(help="Only this robot.")] = None,
    method: Annotated[str | None, typer.Option(help="Only this learning method.")] = None,
    tag: Annotated[list[str] | None, typer.Option("--tag", "-t", help="Only skills with this tag (repeatable: all of them).")] = None,
    source: Annotated[str | None, typer.Option(help="Only skills learned from this demonstration (SHA-256, name or file).")] = None,
    max_metric: Annotated[list[str] | None, typer.Option("--max", help="METRIC=VALUE: metric at most VALUE (repeatable), "
                                                                          "e.g. fit_rmse=0.5.")] = None,
    min_metric: Annotated[list[str] | None, typer.Option("--min", help="METRIC=VALUE: metric at least VALUE (repeatable).")] = None,
    since: Annotated[str | None, typer.Option(help="Learned at or after this ISO 8601 time (UTC unless it says).")] = None,
    until: Annotated[str | None, typer.Option(help="Learned at or before this ISO 8601 time.")] = None,
    all_versions: Annotated[bool, typer.Option("--all-versions", help="Every version, not only the newest of each name.")] = False,
    order: Annotated[str, typer.Option(help="newest, oldest (by the time learned) or name.")] = "newest",
    limit: Annotated[int | None, typer.Option(help="At most this many.")] = None,
    json_path: Annotated[Path | None, typer.Option("--json", help="Also write the records to this JSON file.")] = None,
) -> None:
    """List (and search) the skills in the library, newest first.

    Examples:

    * `skilltransfer library list`
    * `skilltransfer library list --task cutting --robot iiwa --tag good --max fit_rmse=0.5`
    * `skilltransfer library list --name angle --all-versions --json skills.json`
    """
    with _opened(library) as lib:
        records = lib.search(name=name, task=task, robot=robot, method=method, tags=tag, source=source,
                             metric_min=_thresholds(min_metric, "--min"), metric_max=_thresholds(max_metric, "--max"),
                             since=since, until=until, all_versions=all_versions, order=order, limit=limit)
        if json_path is not None:
            write_json(json_path, {"library": str(lib.path), "skills": [r.to_dict() for r in records]})
        where = lib.path
    table = Table(title=escape(f"skill library {where}"))
    for column in ("name", "v", "method", "task", "robot", "tags"):
        table.add_column(column, overflow="fold")
    table.add_column("created (UTC)", no_wrap=True)
    table.add_column("metrics", overflow="fold")
    for r in records:
        table.add_row(escape(r.name), str(r.version), r.method, escape(r.task or "-"), escape(r.robot or "-"),
                      escape(", ".join(r.tags) or "-"), _when(r), _metrics_cell(r.metrics))
    if records:
        _console().print(table)
    lines = [f"{len(records)} skill{'s' if len(records) != 1 else ''} in {where}"]
    if json_path is not None:
        lines.append(f"wrote {json_path}")
    _print(lines)


def _thresholds(pairs: list[str] | None, option: str) -> dict[str, float] | None:
    if not pairs:
        return None
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        try:
            if not sep or not key.strip():
                raise ValueError
            out[key.strip()] = float(value)
        except ValueError:
            raise ValueError(f"{option}: expected METRIC=NUMBER such as fit_rmse=0.5, got {pair!r}") from None
    return out


@library_app.command("show")
def show_command(
    name: Annotated[str, typer.Argument(help="The skill's name.")],
    version: VersionOption = None,
    library: LibraryOption = None,
) -> None:
    """Show one stored skill: its record, its sources, its metrics, its file and its versions.

    Examples:

    * `skilltransfer library show angle-dmp`
    * `skilltransfer library show angle-dmp --version 1`
    """
    with _opened(library) as lib:
        record = lib.record(name, version)
        skill = lib.get(record.name, record.version)
        versions = [r.version for r in lib.versions(name)]
    table = Table(title=escape(f"{record.name} v{record.version}"), show_header=False)
    table.add_column("key")
    table.add_column("value", overflow="fold")
    rows = [("method", record.method), ("field", f"{skill.field} ({skill.dims}, {skill.units or '-'})"),
            ("task", record.task or "-"), ("robot", record.robot or "-"), ("tags", ", ".join(record.tags) or "-"),
            ("created (UTC)", iso(record.created_at)), ("added (UTC)", iso(record.added_at)),
            ("versions", ", ".join(map(str, versions))), ("roles", ", ".join(skill.models))]
    rows += [(f"metric {k}", _cell(v)) for k, v in record.metrics.items()]
    rows += [(f"source {i}", f"{s['name']} ({s.get('file') or '-'}) sha256 {s['sha256'][:16]}...")
             for i, s in enumerate(record.sources)]
    rows += [("file", str(record.path)), ("sha256", record.file_sha256), ("size (bytes)", str(record.size_bytes))]
    for key, value in rows:
        table.add_row(escape(key), escape(str(value)))
    _console().print(table)


@library_app.command("add")
def add_command(
    skills: Annotated[list[Path], typer.Argument(metavar="SKILL...", help="Skill files written by `skilltransfer learn`.")],
    tag: Annotated[list[str] | None, typer.Option("--tag", "-t", help="A tag to give (repeatable).")] = None,
    name: Annotated[str | None, typer.Option(help="Store under this name instead of the skill's (one file only).")] = None,
    library: LibraryOption = None,
) -> None:
    """Store skill files in the library. A name already stored gets a new version; an identical skill is kept once.

    Examples:

    * `skilltransfer library add angle.npz`
    * `skilltransfer library add cutting_skill.h5 --tag kitchen --tag good`
    * `skilltransfer library add angle.npz --name angle-panda -L ./lab_library`
    """
    lines = []
    with _opened(library) as lib:
        if name is not None and len(skills) != 1:
            raise ValueError(f"--name: renames one skill; {len(skills)} files were given")
        loaded = [load_skill(path) for path in skills]  # every file read before the library changes
        for path, skill in zip(skills, loaded):
            if name is not None:
                skill = replace(skill, name=name)
            before = lib.versions(skill.name)
            record = lib.add(skill, tags=tag)
            kept = any(r.version == record.version for r in before)
            lines.append(f"{'already stored' if kept else 'added'} {record.name} v{record.version} from {path}: "
                         f"{record.path}")
    _print(lines)


@library_app.command("rm")
def rm_command(
    name: Annotated[str, typer.Argument(help="The skill's name.")],
    version: Annotated[int | None, typer.Option("--version", help="Only this version (default: every version).",
                                                   show_default=False)] = None,
    library: LibraryOption = None,
) -> None:
    """Remove a skill (every version, or one) from the library; its files go with it.

    Examples:

    * `skilltransfer library rm angle-dmp`
    * `skilltransfer library rm angle-dmp --version 2`
    """
    with _opened(library) as lib:
        removed = lib.remove(name, version)
        where = lib.path
    _print([f"removed {name} v{', v'.join(str(r.version) for r in removed)} from {where}"])


@library_app.command("export")
def export_command(
    name: Annotated[str | None, typer.Argument(help="The skill to export; leave out to export the whole library.")] = None,
    output: Annotated[Path, typer.Option("-o", "--output", help="A skill file (.npz/.h5) for one skill; a folder for "
                                                                 "the whole library.")] = ...,
    version: VersionOption = None,
    all_versions: Annotated[bool, typer.Option("--all-versions", help="Whole library: every version, not only the newest.")] = False,
    library: LibraryOption = None,
) -> None:
    """Write a stored skill out as a skill file, or the whole library as a folder of skill files + library.json.

    Examples:

    * `skilltransfer library export angle-dmp -o angle.npz`
    * `skilltransfer library export angle-dmp --version 1 -o angle_v1.h5`
    * `skilltransfer library export -o shared_skills --all-versions`
    """
    with _opened(library) as lib:
        if name is None:
            if version is not None:
                raise ValueError("--version: applies to exporting one skill; give its NAME")
            written = lib.export_all(output, all_versions=all_versions)
            count = len(written) - 1
            lines = [f"wrote {output} ({count} skill file{'s' if count != 1 else ''} and {written[-1].name})"]
        else:
            if all_versions:
                raise ValueError("--all-versions: applies to exporting the whole library; leave out NAME")
            record = lib.record(name, version)
            lib.export(record.name, output, record.version)
            lines = [f"{record.name} v{record.version}", f"wrote {output}"]
    _print(lines)


@library_app.command("check")
def check_command(
    repair: Annotated[bool, typer.Option("--repair", help="Also remove the leftovers of interrupted writes.")] = False,
    library: LibraryOption = None,
) -> None:
    """Check that every stored skill's file exists, matches its SHA-256 and loads; exit 1 when one does not.

    Examples:

    * `skilltransfer library check`
    * `skilltransfer library check --repair -L ./lab_library`
    """
    with _opened(library) as lib:
        report = lib.check()
        removed = lib.repair() if repair else []
        where = lib.path
    for problem in report.problems:
        _console(stderr=True).print(f"problem: {problem}", markup=False, highlight=False)
    verdict = "consistent" if report.ok else f"{len(report.problems)} problems"
    lines = [f"{report.n_skills} stored versions checked in {where}: {verdict}"]
    if repair:
        lines.append(f"removed {len(removed)} leftover{'s' if len(removed) != 1 else ''} of interrupted writes")
    elif report.leftovers:
        lines.append(f"{len(report.leftovers)} leftovers of interrupted writes (harmless; --repair removes them)")
    _print(lines)
    if not report.ok:
        raise typer.Exit(1)

