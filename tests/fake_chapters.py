"""A stand-in for a chapter's notebook, importable by the spawned processes that
execute the chapters side by side (a test's own functions are not)."""

import os
from pathlib import Path

#: The chapter whose notebook fails, and the one whose process dies while it
#: writes its claims (the out-of-memory killer's case).
FAILS, DIES = 3, 4


def execute(chapter: int, claims_dir: str) -> bool:
    """Write the chapter's claims, then succeed, fail, or end the process outright."""
    (Path(claims_dir) / f"ch{chapter}.json").write_text("[]")
    if chapter == DIES:
        os._exit(1)
    return chapter != FAILS
