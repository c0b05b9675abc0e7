"""A command's processes, found by a marker their environments inherit (Linux's
/proc): what the tests of stopping a command look for afterwards."""

import os
import signal
from pathlib import Path


def marked(marker: str) -> list[int]:
    """The processes whose environment holds the variable ``marker`` (a command
    and its workers, which inherit it)."""
    found = []
    for entry in os.scandir("/proc"):
        try:
            if entry.name.isdigit() and f"{marker}\0".encode() in Path(
                    f"/proc/{entry.name}/environ").read_bytes():
                found.append(int(entry.name))
        except OSError:  # ended meanwhile, or not ours to read
            pass
    return found


def outliving(marker: str, seconds: float) -> list[int]:
    """The processes holding ``marker`` still running after up to ``seconds`` (a
    stopped process's multiprocessing tracker ends a moment after it)."""
    import time

    deadline = time.monotonic() + seconds
    while marked(marker) and time.monotonic() < deadline:
        time.sleep(0.5)
    return marked(marker)


def kill(pids: list[int]) -> None:
    """SIGKILL each of ``pids`` still running (one may end meanwhile)."""
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
