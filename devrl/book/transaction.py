"""One chapter's outputs as a transaction (:class:`Outputs`): moved into place only on success.

Its executed notebook, figures and claims are written under a scratch copy of their
folders' layout and moved into place only once the chapter succeeded, each file by an
atomic rename; a failed or stopped chapter's scratch is discarded, so the previous
complete set stays.

A process killed outright leaves its scratch folder (``.tmp-regenerate-…``,
gitignored) beside the outputs it would have replaced, and those outputs whole;
the next regeneration sweeps it (:func:`sweep`), and finishes moving one whose
commit had begun (its marker written), so that a chapter is never left half
old and half new.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from devrl.runs.files import TMP_PREFIX, atomic_write

SCRATCH = f"{TMP_PREFIX}regenerate-"
#: Written in a scratch folder before its first file moves: from then on its
#: files are the chapter's new outputs, to be moved even by another process.
COMMITTING = ".committing"


class Outputs:
    """The outputs of one chapter's execution under ``root``, written to a scratch folder inside it.

    The scratch folder is on the same file system: each output moves by a rename."""

    def __init__(self, root: Path, chapter: int):
        self.root = Path(root).resolve()
        self.root.mkdir(parents=True, exist_ok=True)
        self.scratch = Path(tempfile.mkdtemp(prefix=f"{SCRATCH}ch{chapter}-{os.getpid()}-",
                                             dir=self.root))

    def path(self, final: Path) -> Path:
        """Where ``final`` is written meanwhile.

        That is its place in the scratch copy when it lies under the root, else itself (a
        throwaway file the book does not keep)."""
        final = Path(final).resolve()
        return self.scratch / final.relative_to(self.root) if final.is_relative_to(
            self.root) else final

    def commit(self) -> list[Path]:
        """Move every file written into its place (each by an atomic rename); the paths."""
        atomic_write(self.scratch / COMMITTING, lambda handle: handle.write(b""))
        return _move_all(self.scratch, self.root)

    def discard(self) -> None:
        shutil.rmtree(self.scratch, ignore_errors=True)


def _move_all(scratch: Path, root: Path) -> list[Path]:
    moved = []
    for file in sorted(p for p in scratch.rglob("*") if p.is_file() and p.name != COMMITTING):
        target = root / file.relative_to(scratch)
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(file, target)
        moved.append(target)
    shutil.rmtree(scratch, ignore_errors=True)
    return moved


def _owner_alive(scratch: Path) -> bool:
    """Whether the process that made ``scratch`` (its pid is in the name) still runs."""
    try:
        pid = int(scratch.name.removeprefix(SCRATCH).split("-")[1])
    except (IndexError, ValueError):
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def sweep(root: Path) -> list[Path]:
    """Clear what killed regenerations left under ``root`` (and its claims' folders); the folders swept.

    A scratch folder whose process is gone is removed, or, if its commit had begun, moved
    into place."""
    root = Path(root)
    found = [*root.glob(f"{SCRATCH}*"), *root.glob(f"claims/*/{SCRATCH}*")]
    swept = []
    for scratch in (s for s in found if s.is_dir() and not _owner_alive(s)):
        if (scratch / COMMITTING).exists():
            _move_all(scratch, scratch.parent)
        else:
            shutil.rmtree(scratch, ignore_errors=True)
        swept.append(scratch)
    return swept
