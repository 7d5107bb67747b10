"""The skill files of a library: written whole and durable before the index may point at them.

A file goes ``skills/.staging/<random>.npz`` (written by :func:`~skilltransfer.skills.save_skill`,
read back and compared, fsynced) → ``skills/<sha256 of its bytes>.npz`` (one ``os.replace``, then the
folder fsynced). Only then does the caller commit the row that names it. A kill before the rename
leaves a staging file; a kill between the rename and the commit leaves a file no row names. Both are
"leftovers": :func:`leftovers` finds them and the library removes them while it holds the database's
write lock, when no other writer can be half-way through.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import uuid
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..io.records import to_json
from ..skills import Skill, load_skill, save_skill
from .paths import STAGING

SUFFIX = ".npz"
STORED = re.compile(r"^[0-9a-f]{64}(-[0-9a-f]{32})?\.npz$")
"""The names the library gives its files (``<sha256>.npz``, ``<sha256>-<uuid>.npz`` for a second file of
the same bytes); nothing else in ``skills/`` is ever touched."""
_CHUNK = 1 << 20


def skill_digest(skill: Skill) -> str:
    """SHA-256 (hex) of a skill's content: its JSON header and every model array (key, dtype, shape, bytes).

    Equal for a skill and the same skill read back from any skill file; independent of the file's bytes
    (an npz holds write times).
    """
    parts = skill.header()
    digest = hashlib.sha256(to_json(parts["header"]).encode("utf-8"))
    for key in sorted(parts["arrays"]):
        value = np.ascontiguousarray(parts["arrays"][key])
        digest.update(f"{key} {value.dtype.str} {value.shape}".encode())
        digest.update(value.tobytes())
    return digest.hexdigest()


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        while block := stream.read(_CHUNK):
            digest.update(block)
    return digest.hexdigest()


def _fsync_file(path: Path) -> None:
    with open(path, "rb") as stream:
        os.fsync(stream.fileno())


def fsync_dir(folder: Path) -> None:
    """Make a rename in ``folder`` durable (POSIX; Windows has no directory handles to fsync)."""
    if os.name != "posix":
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def store(skill: Skill, digest: str, folder: Path) -> tuple[str, str, int]:
    """Write ``skill`` into ``folder`` (the library's ``skills/``) under its final name, durably.

    The written file is read back and its :func:`skill_digest` compared with ``digest``, so a row is
    never committed for a file that does not load as the skill it claims to be.

    Returns
    -------
    (name, sha256, size_bytes)
        The file's name inside ``folder``, the SHA-256 of its bytes and its size in bytes.
    """
    staging = folder / STAGING
    staging.mkdir(exist_ok=True)
    staged = staging / f"{uuid.uuid4().hex}{SUFFIX}"
    try:
        save_skill(skill, staged)
        if skill_digest(load_skill(staged)) != digest:
            raise RuntimeError(f"{staged}: the written skill file does not read back as the skill; nothing was stored")
        _fsync_file(staged)
        sha = file_sha256(staged)
        size = staged.stat().st_size
        final = folder / f"{sha}{SUFFIX}"
        if final.exists():
            # The same bytes are stored already: one file per row all the same, so that removing one row
            # (or an orphan of these bytes) can never take another row's file.
            final = folder / f"{sha}-{uuid.uuid4().hex}{SUFFIX}"
        os.replace(staged, final)
        fsync_dir(folder)
    finally:
        staged.unlink(missing_ok=True)
    return final.name, sha, size


def leftovers(folder: Path, referenced: Iterable[str]) -> list[Path]:
    """Everything in ``folder/.staging`` and every library-named file in ``folder`` that no row references."""
    names = set(referenced)
    found = [p for p in sorted(folder.iterdir()) if STORED.match(p.name) and p.name not in names]
    staging = folder / STAGING
    if staging.is_dir():
        found.extend(sorted(staging.iterdir()))
    return found


def remove(paths: Iterable[Path]) -> None:
    for path in paths:
        if path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
