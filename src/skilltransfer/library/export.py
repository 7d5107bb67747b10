"""Copies out of the library: one skill file, or a folder of skill files with a ``library.json`` manifest."""

from __future__ import annotations

import json
import re
import shutil
from collections.abc import Callable
from pathlib import Path

from ..io.atomic import atomic_output
from ..skills import Skill, is_skill_file, save_skill
from ..validation import describe
from .records import SkillRecord

MANIFEST = "library.json"
EXPORT_FORMAT = "skilltransfer-library-export"
EXPORT_VERSION = 1


def export_skill(skill: Skill, stored: Path, destination: str | Path) -> Path:
    """Write ``skill`` to ``destination``: the stored bytes themselves for ``.npz``, rewritten for ``.h5``.

    Atomic; an existing file there that is not a skill file is refused (``FileExistsError``).
    """
    if not isinstance(destination, (str, Path)):
        raise TypeError(f"destination: expected a file path, got {describe(destination)}")
    target = Path(destination)
    if target.suffix.lower() != ".npz":
        return save_skill(skill, target)  # refuses suffixes other than .h5/.hdf5 with the accepted list
    with atomic_output(target, is_ours=is_skill_file) as staged:
        shutil.copyfile(stored, staged)
    return target


def _is_export(path: Path) -> bool:
    try:
        manifest = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(manifest, dict) and manifest.get("format") == EXPORT_FORMAT


def file_name(record: SkillRecord, taken: set[str]) -> str:
    """``<name>-v<version>.npz`` with characters unsafe in file names replaced by ``_``; unique in ``taken``
    (compared case-insensitively, for case-insensitive file systems)."""
    stem = re.sub(r"[^A-Za-z0-9._-]", "_", record.name).strip(".") or "skill"
    name = f"{stem}-v{record.version}.npz"
    if name.lower() in taken:
        name = f"{stem}-v{record.version}-{record.file_sha256[:12]}.npz"
    taken.add(name.lower())
    return name


def export_folder(records: list[SkillRecord], load: Callable[[str, int], Skill], folder: str | Path) -> list[Path]:
    """Write every record's skill into ``folder`` with a manifest; the folder appears whole or not at all."""
    if not isinstance(folder, (str, Path)):
        raise TypeError(f"folder: expected a folder path, got {describe(folder)}")
    target = Path(folder)
    taken: set[str] = set()
    entries = []
    with atomic_output(target, is_ours=_is_export) as staged:
        staged.mkdir()
        for rec in records:
            name = file_name(rec, taken)
            export_skill(load(rec.name, rec.version), rec.path, staged / name)
            entries.append(dict(rec.to_dict(), file=name))
        manifest = {"format": EXPORT_FORMAT, "format_version": EXPORT_VERSION, "skills": entries}
        (staged / MANIFEST).write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    return [target / e["file"] for e in entries] + [target / MANIFEST]
