"""Where a skill library lives: the folder layout and the embedded default location.

A library is one folder::

    <library>/library.db        the SQLite index (WAL mode: library.db-wal, library.db-shm beside it)
    <library>/skills/<sha256>.npz   one skill file per stored version, named by the SHA-256 of its bytes
    <library>/skills/.staging/      skill files being written (anything left here is from a killed writer)

The default folder is ``$SKILLTRANSFER_LIBRARY`` when set, else ``skilltransfer/library`` under the
platform's user data folder (``$XDG_DATA_HOME`` or ``~/.local/share`` on Linux,
``~/Library/Application Support`` on macOS, ``%LOCALAPPDATA%`` on Windows).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

from ..validation import describe

ENV_VAR = "SKILLTRANSFER_LIBRARY"
DATABASE = "library.db"
SKILLS = "skills"
STAGING = ".staging"
_OURS = {DATABASE, f"{DATABASE}-wal", f"{DATABASE}-shm", f"{DATABASE}-journal", SKILLS}


def user_data_dir() -> Path:
    """The platform's folder for this user's application data, with ``skilltransfer`` appended."""
    home = Path.home()
    if sys.platform == "win32":
        base = os.environ.get("LOCALAPPDATA") or str(home / "AppData" / "Local")
    elif sys.platform == "darwin":
        base = str(home / "Library" / "Application Support")
    else:
        base = os.environ.get("XDG_DATA_HOME") or str(home / ".local" / "share")
    return Path(base) / "skilltransfer"


def default_path() -> Path:
    """``$SKILLTRANSFER_LIBRARY`` when set and non-empty, else ``user_data_dir() / "library"``."""
    configured = os.environ.get(ENV_VAR, "").strip()
    return Path(configured).expanduser() if configured else user_data_dir() / "library"


def library_folder(path: Any) -> Path:
    """The library folder for ``path`` (None: :func:`default_path`), created if missing.

    Raises
    ------
    TypeError
        ``path`` is not a str or path-like.
    ValueError
        ``path`` is a file, or a non-empty folder that holds no library (so that a mistyped path never
        turns a user's folder into a library).
    """
    if path is None:
        folder = default_path()
    elif isinstance(path, (str, os.PathLike)):
        folder = Path(path).expanduser()
        if str(path).strip() == "":
            raise ValueError("path: expected a library folder, got an empty string")
    else:
        raise TypeError(f"path: expected a library folder (str or path-like), got {describe(path)}")
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"path: {folder} is a file; a skill library is a folder (holding {DATABASE} and {SKILLS}/)")
    if folder.is_dir() and not (folder / DATABASE).exists():
        foreign = sorted(p.name for p in folder.iterdir() if p.name not in _OURS)
        if foreign:
            raise ValueError(f"path: {folder} is a folder that is not a skill library (it holds {foreign[:3]} and no "
                             f"{DATABASE}); give a new or empty folder, or an existing library")
    (folder / SKILLS / STAGING).mkdir(parents=True, exist_ok=True)
    return folder
