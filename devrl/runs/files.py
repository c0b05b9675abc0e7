"""Files written whole or not at all, and their checksums."""

from __future__ import annotations

import hashlib
import os
import uuid
from collections.abc import Callable
from pathlib import Path

#: Prefix of the temporary names files are written to before being renamed into place.
TMP_PREFIX = ".tmp-"


def atomic_write(path: Path, write: Callable) -> None:
    """Write ``path`` with ``write(handle)`` to a temporary name, then rename it into place.

    A process killed meanwhile leaves the previous file (or none), never half a file."""
    tmp = path.with_name(f"{TMP_PREFIX}{uuid.uuid4().hex}-{path.name}")
    try:
        with open(tmp, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def sha256(data: bytes) -> str:
    """The hex SHA-256 of ``data``."""
    return hashlib.sha256(data).hexdigest()


def sweep_temporary(directory: Path) -> None:
    """Remove temporary files left in ``directory`` by a killed writer."""
    if directory.is_dir():
        for stray in directory.glob(f"{TMP_PREFIX}*"):
            stray.unlink(missing_ok=True)
