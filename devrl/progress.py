"""How far the training loops have got. Each loop of a batch iterates its steps
through :func:`steps`: a tqdm bar in the process that runs it and, in a worker
of the process executor, a count of agent-steps (steps × runs of the batch)
shared with the executor, whose one bar shows every worker's progress live
(the workers' own bars would overwrite each other on one terminal line). A
worker whose executor died without stopping it (killed with SIGKILL, by the
out-of-memory killer) exits before its next step instead of training for hours
with nobody to store its runs."""

from __future__ import annotations

import os

from tqdm import tqdm

#: Steps between two reports to the shared count (a lock each): at ≈ 100 steps/s,
#: the executor's bar moves every few tenths of a second.
REPORT_EVERY = 25
_shared = None  # the executor's shared count, in its worker processes only
_executor = None  # the executor's process id, in its worker processes only


def share(counter) -> None:
    """In a worker process: report the agent-steps trained to ``counter`` (a
    ``multiprocessing.Value``), and show no bar of its own."""
    global _shared, _executor
    _shared, _executor = counter, os.getppid()


def _report(agent_steps: int) -> None:
    if _shared is not None and agent_steps:
        with _shared.get_lock():
            _shared.value += agent_steps


def _orphaned() -> bool:
    """Whether this is a worker whose executor has died (its parent changed)."""
    return _executor is not None and os.getppid() != _executor


def steps(start: int, total: int, runs: int, desc: str):
    """The steps ``start`` … ``total`` − 1 of a batch of ``runs`` runs, with their
    progress shown (tqdm's ``TQDM_DISABLE`` turns the bar off) and reported."""
    pending = 0
    # tqdm reads TQDM_DISABLE when it is imported, before a worker is told to share
    hidden = {"disable": True} if _shared is not None else {}
    for k in tqdm(range(start, total), initial=start, total=total, desc=desc, unit="step",
                  mininterval=5, **hidden):
        if _orphaned():  # the last checkpoint is what a rerun resumes from
            os._exit(1)
        yield k
        pending += runs
        if pending >= REPORT_EVERY * runs:
            _report(pending)
            pending = 0
    _report(pending)
