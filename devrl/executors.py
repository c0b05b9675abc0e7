"""Where the store's missing batches are computed: in this process, one after
another (``local``, the default), or as the tasks of a Ray cluster (``ray``).

The store hands an executor :class:`BatchTask` objects and writes each
:class:`Finished` one as soon as it comes back, so the workers need no access
to the result store, and a stopped regeneration keeps every batch that came
back. Runs draw from their own generators, so a batch gives the same numbers
however it is split: each task runs on one thread, as the fingerprints and
every committed run do (:func:`devrl.device.one_thread`).
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from tqdm import tqdm

from devrl.validation import ParameterError, check_choice, check_int

#: Environment variables choosing the executor and, for Ray, the cluster.
EXECUTOR_ENV, ADDRESS_ENV = "DEVRL_EXECUTOR", "RAY_ADDRESS"
EXECUTORS = ("local", "ray")
INSTALL_RAY = ".venv/bin/pip install -r requirements-cluster.txt"


class BatchFailed(RuntimeError):
    """A batch that failed on every try: names it, its configurations and the traceback."""


@dataclass(frozen=True)
class BatchTask:
    """One batch of (config, run) pairs to train as one program.

    ``keys`` are the caller's names of the pairs (returned with them);
    ``checkpoint_for(pairs)``, when given, is where such a batch keeps its progress.
    """

    experiment: str
    profile: str
    numerics: int
    compute: Callable
    pairs: tuple
    keys: tuple
    device: object
    checkpoint_for: Callable | None = None

    @property
    def checkpoint(self) -> Path | None:
        return None if self.checkpoint_for is None else self.checkpoint_for(list(self.pairs))

    def split(self, parts: int) -> list[BatchTask]:
        """The batch as ``parts`` consecutive batches of near-equal size."""
        size, extra = divmod(len(self.pairs), parts)
        out, start = [], 0
        for part in range(parts):
            end = start + size + (part < extra)
            out.append(replace(self, pairs=self.pairs[start:end], keys=self.keys[start:end]))
            start = end
        return out

    def describe(self) -> str:
        names = sorted({str(c.get("name", c.get("strategy", "?"))) for c, _ in self.pairs})
        runs = sorted({r for _, r in self.pairs})
        shown = ", ".join(names[:8]) + (f" and {len(names) - 8} more" if len(names) > 8 else "")
        count = f"{len(self.pairs)} run{'s' if len(self.pairs) != 1 else ''}"
        return f"{self.experiment} batch of {count} (configurations {shown}; runs {runs})"


@dataclass(frozen=True)
class Finished:
    """A batch's curves (one dict per pair, in order) and where and how long it ran."""

    task: BatchTask
    curves: list
    context: dict  # wall (s, this process), compute (s, every process), resumed, device, machine


def execute(compute, pairs, device, checkpoint):
    """Train one batch where this runs, on one torch thread; returns (curves, context)."""
    from devrl import provenance
    from devrl.checkpoint import elapsed_before
    from devrl.device import describe_device, one_thread

    began = time.perf_counter()
    extra = {} if checkpoint is None else {"checkpoint": Path(checkpoint)}
    resumed = checkpoint is not None and Path(checkpoint).exists()
    before = elapsed_before(None if checkpoint is None else Path(checkpoint))
    with one_thread():
        curves = compute(list(pairs), device, **extra)
        described = (describe_device(device) if device is not None else
                     {"type": "cpu", "backend": "numpy"})
    if len(curves) != len(pairs):
        raise RuntimeError(f"compute returned {len(curves)} runs for {len(pairs)} requested")
    wall = time.perf_counter() - began
    return curves, {"wall": wall, "compute": before + wall, "resumed": resumed,
                    "device": described, "machine": provenance.machine()}


def _progress(tasks: list[BatchTask], name: str):
    return tqdm(total=sum(len(t.pairs) for t in tasks), desc=f"batches ({name})", unit="run")


class LocalExecutor:
    """Every batch in this process, one after another, as given."""

    name = "local"

    def run(self, tasks: Iterable[BatchTask]) -> Iterator[Finished]:
        tasks = list(tasks)
        with _progress(tasks, self.name) as bar:
            for task in tasks:
                curves, context = execute(task.compute, task.pairs, task.device, task.checkpoint)
                bar.update(len(task.pairs))
                yield Finished(task, curves, context)


def _ray():
    try:
        import ray
    except ImportError:
        raise ParameterError(f"executor 'ray' needs Ray, which is not installed: {INSTALL_RAY}"
                             ) from None
    return ray


#: Seconds a cluster's address has to answer before it is refused.
ADDRESS_TIMEOUT = 3.0


def check_address(address: str) -> str:
    """``address`` (``host:port`` or ``ray://host:port``; ``auto`` and ``local``
    name no host) if its host resolves and its port accepts a connection within
    :data:`ADDRESS_TIMEOUT` seconds; otherwise a :class:`ParameterError` naming
    it, before Ray is asked to connect (which retries a dead address for minutes)."""
    import socket

    if address in ("auto", "local"):
        return address
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise ParameterError(f"address={address!r} is not host:port (e.g. 10.0.0.5:6379)")
    try:
        socket.create_connection((host, int(port)), timeout=ADDRESS_TIMEOUT).close()
    except socket.gaierror:
        raise ParameterError(f"address={address!r}: host {host!r} does not resolve") from None
    except OSError as error:
        raise ParameterError(f"address={address!r}: nothing answers at port {port} within "
                             f"{ADDRESS_TIMEOUT:g} s ({error.strerror or error}): is the "
                             "cluster's head running?") from None
    return address


class RayExecutor:
    """Every batch as a Ray task on one CPU (and one GPU when its device
    is CUDA), batches split while workers would stay idle; a task whose worker
    dies is retried ``retries`` times, resuming from its checkpoint when the
    worker can reach it; a batch that fails stops the run with
    :class:`BatchFailed`."""

    name = "ray"

    def __init__(self, address: str | None = None, retries: int = 3):
        address = address or os.environ.get(ADDRESS_ENV)
        if address:
            check_address(address)
        self.ray = _ray()
        self.retries = check_int("retries", retries, low=0)
        if self.ray.is_initialized():
            return
        if address or os.environ.get(ADDRESS_ENV):
            self.ray.init(address=address, log_to_driver=False, include_dashboard=False)
        else:
            # A new cluster on this machine ("local": not one started by `ray start`),
            # its workers at the driver's priority: at Ray's default niceness (15)
            # any other busy process would starve them.
            self.ray.init(address="local", log_to_driver=False, include_dashboard=False,
                          _system_config={"worker_niceness": 0})

    def workers(self) -> int:
        return max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def plan(self, tasks: list[BatchTask]) -> list[BatchTask]:
        """Split the largest batch in two while there are fewer batches than workers."""
        tasks, workers = list(tasks), self.workers()
        while len(tasks) < workers and max((len(t.pairs) for t in tasks), default=1) > 1:
            largest = max(range(len(tasks)), key=lambda i: len(tasks[i].pairs))
            tasks[largest:largest + 1] = tasks[largest].split(2)
        return tasks

    def run(self, tasks: Iterable[BatchTask]) -> Iterator[Finished]:
        ray = self.ray
        tasks = self.plan(list(tasks))
        remote = ray.remote(max_retries=self.retries, retry_exceptions=True)(execute)
        pending = {}
        for task in tasks:
            gpus = 1 if getattr(task.device, "type", "cpu") == "cuda" else 0
            checkpoint = None if task.checkpoint is None else str(task.checkpoint)
            future = remote.options(num_cpus=1, num_gpus=gpus).remote(
                task.compute, task.pairs, task.device, checkpoint)
            pending[future] = task
        try:
            with _progress(tasks, self.name) as bar:
                while pending:
                    [done], _ = ray.wait(list(pending), num_returns=1)
                    task = pending.pop(done)
                    try:
                        curves, context = ray.get(done)
                    except Exception as error:  # on every try: a task error or a lost worker
                        # a task's own error is retried; a lost worker or cluster may not be
                        how = (f"failed on {self.retries + 1} tries"
                               if isinstance(error, ray.exceptions.RayTaskError) else
                               f"was lost ({type(error).__name__}: the worker or the cluster "
                               "went away)")
                        raise BatchFailed(f"{task.describe()} {how}:\n{_traceback(error)}"
                                          ) from None
                    bar.update(len(task.pairs))
                    yield Finished(task, curves, context)
        finally:  # stopped (Ctrl-C, an error): what came back is stored, the rest cancelled
            for future in pending:
                ray.cancel(future, force=True)


def _traceback(error: BaseException) -> str:
    cause = getattr(error, "cause", None)
    if cause is not None:
        return "".join(traceback.format_exception(cause))
    return str(error)


def get_executor(name: str | None = None, address: str | None = None):
    """The executor ``name`` (else ``$DEVRL_EXECUTOR``, else local)."""
    name = check_choice("executor", name or os.environ.get(EXECUTOR_ENV) or "local", EXECUTORS)
    if name == "local":
        if address:
            raise ParameterError(f"address={address!r} is for the ray executor; the local one "
                                 "computes in this process (add --executor ray)")
        return LocalExecutor()
    return RayExecutor(address or os.environ.get(ADDRESS_ENV))
