"""Leases: which process is computing a run, so that processes sharing a store compute each run once.

Two processes on one store are, for one, two regenerations, or a ``decide``
beside a ``make book``.

A run being computed has a lease file beside its future record,
``run_<i>.lease`` (:class:`Lease`: owner, host, process, batch, when it
started), created exclusively, so that one process alone holds it; its holder
touches it while the batch computes (:class:`Heartbeat`) and removes it once
the run is stored. Another process plans without the runs a live holder leases
and waits for them; a lease whose holder is gone (its process dead on this
host, or its heartbeat older than :data:`STALE_S`) is taken over, and the run
computed again, from the batch's checkpoint where the taker's batch is the
holder's.
"""

from __future__ import annotations

import getpass
import json
import os
import socket
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path

#: Seconds between a holder's touches of its leases.
HEARTBEAT_S = 20.0
#: A lease not touched for this long is its holder's no more (on another host, whose
#: processes cannot be looked up from here).
STALE_S = 120.0


@dataclass(frozen=True)
class Lease:
    """Who computes a run: the user, host and process holding it, since when."""

    owner: str
    host: str
    pid: int
    started: float

    @classmethod
    def here(cls) -> Lease:
        return cls(getpass.getuser(), socket.gethostname(), os.getpid(), time.time())

    def describe(self) -> str:
        return f"process {self.pid} of {self.owner} on {self.host}"


def lease_path(record: Path) -> Path:
    """The lease of the run whose record is ``record`` (``run_<i>.json``)."""
    return record.with_suffix(".lease")


def holder(path: Path) -> Lease | None:
    """The live holder of the lease at ``path``, None if there is none or it is gone.

    Gone: its process dead on this host, its heartbeat stale, or its file unreadable."""
    try:
        lease = Lease(**json.loads(path.read_text()))
        touched = path.stat().st_mtime
    except (OSError, ValueError, TypeError):
        return None
    if lease.host == socket.gethostname() and not _alive(lease.pid):
        return None
    return lease if time.time() - touched < STALE_S else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's
        return True
    return True


def acquire(path: Path) -> bool:
    """Take the lease at ``path`` for this process, returning whether it holds it.

    The lease is created if absent, taken over if its holder is gone; False
    while another live process holds it."""
    mine = Lease.here()
    for _ in range(2):
        try:
            handle = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            current = holder(path)
            if current is not None:
                return current.pid == mine.pid and current.host == mine.host
            path.unlink(missing_ok=True)  # its holder is gone: take it over
            continue
        except FileNotFoundError:  # the run's folder is not there yet
            path.parent.mkdir(parents=True, exist_ok=True)
            continue
        with os.fdopen(handle, "w") as file:
            json.dump(asdict(mine), file)
        return True
    return False


def release(path: Path) -> None:
    """Give the lease at ``path`` up (its run stored, or its batch failed)."""
    path.unlink(missing_ok=True)


class Heartbeat:
    """A context manager touching ``paths`` every :data:`HEARTBEAT_S` seconds while a batch computes.

    Its thread ends with it."""

    def __init__(self, paths: list[Path]):
        self.paths, self._stop = paths, threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True)

    def _beat(self) -> None:
        while not self._stop.wait(HEARTBEAT_S):
            for path in self.paths:
                try:
                    os.utime(path)
                except FileNotFoundError:  # stored and released meanwhile
                    pass

    def __enter__(self) -> Heartbeat:
        self._thread.start()
        return self

    def __exit__(self, *_) -> None:
        self._stop.set()
        self._thread.join()
