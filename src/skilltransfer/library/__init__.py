"""The skill library: learned skills kept, found again and shared.

An SQLite index in WAL mode (``library.db``) over one content-addressed skill file per stored version
(``skills/<sha256>.npz``), in one folder: by default ``$SKILLTRANSFER_LIBRARY`` or the platform's user
data folder. A kill at any moment of a write leaves no row without its complete file. See
``docs/library.md``.

* :class:`Library` — ``add``, ``get``, ``record``, ``versions``, ``list``, ``search``, ``remove``, ``export``,
  ``export_all``, ``check``, ``repair``;
* :class:`SkillRecord` — what the index holds about one stored version;
* :func:`default_path` — where the default library lives.
"""

from .paths import ENV_VAR, default_path
from .records import LibraryError, SkillNotFoundError, SkillRecord
from .schema import SCHEMA_VERSION
from .search import ORDERS
from .store import CheckReport, Library

__all__ = ["ENV_VAR", "ORDERS", "SCHEMA_VERSION", "CheckReport", "Library", "LibraryError", "SkillNotFoundError",
           "SkillRecord", "default_path"]
