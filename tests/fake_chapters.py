"""A stand-in for a chapter's notebook, importable by the spawned processes that
execute the chapters side by side (a test's own functions are not)."""

import os
from pathlib import Path

from devrl.book.transaction import Outputs

#: The chapter whose notebook fails, and the one whose process dies while it
#: writes its claims (the out-of-memory killer's case).
FAILS, DIES = 3, 4


def execute(chapter: int, root: str) -> bool:
    """Write the chapter's claims as a regeneration does (to its scratch outputs
    under ``root``), then succeed (moved into place), fail (discarded), or end the
    process outright (its scratch left behind)."""
    outputs = Outputs(Path(root), chapter)
    claims = outputs.path(Path(root) / "claims" / f"ch{chapter}.json")
    claims.parent.mkdir(parents=True, exist_ok=True)
    claims.write_text("[]")
    if chapter == DIES:
        os._exit(1)
    if chapter == FAILS:
        outputs.discard()
        return False
    outputs.commit()
    return True
