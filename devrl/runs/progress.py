"""How far the training loops have got, and how long work takes (:func:`duration`).

Each loop of a batch iterates its steps through :func:`steps`: a tqdm bar in the
process that runs it and, in a worker of the process executor, a count of
agent-steps (steps × runs of the batch) shared with the executor, whose one bar
shows every worker's progress live (the workers' own bars would overwrite each
other on one terminal line). A worker whose executor died without stopping it
(killed with SIGKILL, by the out-of-memory killer) exits within a second,
whatever it is doing, instead of training for hours with nobody to store its
runs. :func:`duration` writes how long work takes, as the status and the
estimates print it."""

from __future__ import annotations

import os
import threading
import time

from tqdm import tqdm

#: Steps between two reports to the shared count (a lock each): at ≈ 100 steps/s,
#: the executor's bar moves every few tenths of a second.
REPORT_EVERY = 25
#: Seconds between two looks of a worker at whether its executor still runs.
WATCH_EVERY = 1.0
_shared = None  # the executor's shared count, in its worker processes only


def share(counter) -> None:
    """In a worker process: report progress to ``counter`` and exit once the executor is gone.

    It reports the agent-steps trained to ``counter`` (a ``multiprocessing.Value``),
    shows no bar of its own, and exits once the executor (this process's parent)
    is gone."""
    global _shared
    _shared = counter
    watch_parent()


def watch_parent(parent: int | None = None, before_exit=None) -> None:
    """In a worker process: exit within :data:`WATCH_EVERY` seconds of its ``parent`` ending.

    ``parent`` is the process that started it (this one's parent by default); the
    worker exits whatever it is doing, after ``before_exit()`` if given."""
    parent = os.getppid() if parent is None else parent
    threading.Thread(target=_exit_when_orphaned, args=(parent, before_exit), daemon=True).start()


def _exit_when_orphaned(parent: int, before_exit) -> None:
    # an orphan is adopted by another process: its parent changes; a pool worker
    # waiting for a task would not notice, it holds both ends of the task pipe
    while os.getppid() == parent:
        time.sleep(WATCH_EVERY)
    try:
        if before_exit is not None:
            before_exit()
    finally:
        os._exit(1)  # the last checkpoint is what a rerun resumes from


def _report(agent_steps: int) -> None:
    if _shared is not None and agent_steps:
        with _shared.get_lock():
            _shared.value += agent_steps


def steps(start: int, total: int, runs: int, desc: str):
    """The steps ``start`` … ``total`` − 1 of a batch of ``runs`` runs, their progress shown and reported.

    tqdm's ``TQDM_DISABLE`` turns the bar off."""
    pending = 0
    # tqdm reads TQDM_DISABLE when it is imported, before a worker is told to share
    hidden = {"disable": True} if _shared is not None else {}
    for k in tqdm(range(start, total), initial=start, total=total, desc=desc, unit="step",
                  mininterval=5, **hidden):
        yield k
        pending += runs
        if pending >= REPORT_EVERY * runs:
            _report(pending)
            pending = 0
    _report(pending)


def duration(seconds: float, minute_digits: int = 1) -> str:
    """Seconds, minutes (with ``minute_digits`` decimals) or hours, whichever reads best."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 2 * 3600:
        return f"{seconds / 60:.{minute_digits}f} min"
    return f"{seconds / 3600:.1f} h"
