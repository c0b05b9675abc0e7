"""Where the store's missing batches are computed: this process, this machine's workers, or Ray.

In this process, one after another (``local``, the library's default), on worker
processes of this machine (``processes``, the command line's default: one per
core, one thread each), or as the tasks of a Ray cluster (``ray``).

The store hands an executor :class:`BatchTask` objects and writes each
:class:`Finished` one as soon as it comes back, so the workers need no access
to the result store, and a stopped regeneration keeps every batch that came
back. Runs draw from their own generators, so a batch gives the same numbers
however it is split: each task runs on one thread, as the fingerprints and
every committed run do (:func:`devrl.runs.device.one_thread`).
"""

from __future__ import annotations

import math
import os
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from tqdm import tqdm

from devrl.runs import progress
from devrl.runs.validation import ParameterError, check_choice, check_int

#: Environment variables choosing the executor, the worker processes of
#: ``processes`` and, for Ray, the cluster.
EXECUTOR_ENV, JOBS_ENV, ADDRESS_ENV = "DEVRL_EXECUTOR", "DEVRL_JOBS", "RAY_ADDRESS"
EXECUTORS = ("local", "processes", "ray")
INSTALL_RAY = ".venv/bin/pip install -r requirements-cluster.txt"


class BatchFailed(RuntimeError):
    """A batch that failed on every try: names it, its configurations and the traceback."""


@dataclass(frozen=True)
class BatchTask:
    """One batch of (config, run) pairs to train as one program.

    ``keys`` are the caller's names of the pairs (returned with them);
    ``checkpoint_for(pairs)``, when given, is where such a batch keeps its progress;
    ``cost`` is the price of one of its agent-steps relative to the experiment's
    default runs (its ``step_cost``), which :func:`split_for` weighs it by;
    ``memory`` the bytes one of its runs holds while it trains (its experiment's
    ``run_memory``), by which a batch too large for a worker's memory is cut.
    """

    experiment: str
    profile: str
    numerics: int
    compute: Callable
    pairs: tuple
    keys: tuple
    device: object
    checkpoint_for: Callable | None = None
    cost: float = 1.0
    memory: float = 0.0

    @property
    def checkpoint(self) -> Path | None:
        return None if self.checkpoint_for is None else self.checkpoint_for(list(self.pairs))

    def cut(self, size: int) -> list[BatchTask]:
        """The batch as its first ``size`` pairs and the rest."""
        return [replace(self, pairs=self.pairs[:size], keys=self.keys[:size]),
                replace(self, pairs=self.pairs[size:], keys=self.keys[size:])]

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
    from devrl.runs import provenance
    from devrl.runs.checkpoint import elapsed_before
    from devrl.runs.device import describe_device, one_thread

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


#: The share of the machine's memory the runs of an executor may hold, and what a
#: worker holds before its batch (interpreter, numpy, torch and a batch's fixed
#: part: 0.25 GB imported, ≈ 0.3 GB with a batch of few runs).
MEMORY_SHARE, WORKER_MEMORY = 0.75, 0.4e9
#: Where Linux says the machine's memory, and a container's (cgroup v2, v1) limit.
MEMINFO = Path("/proc/meminfo")
CGROUP_LIMITS = (Path("/sys/fs/cgroup/memory.max"),
                 Path("/sys/fs/cgroup/memory/memory.limit_in_bytes"))


def machine_memory(meminfo: Path = MEMINFO, limits=CGROUP_LIMITS) -> float | None:
    """The bytes of memory this machine has, or its container's limit where that is smaller.

    The machine's is Linux's ``MemTotal``, else the physical pages; None where
    nothing is known. The total, not what is free now: a batch is then cut the
    same way each time, so a killed computation resumes from its checkpoints."""
    total = None
    try:
        for line in meminfo.read_text().splitlines():
            if line.startswith("MemTotal:"):
                total = float(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    if total is None:
        try:
            total = float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            return None
    for limit in limits:
        try:
            total = min(total, float(limit.read_text().strip()))
        except (OSError, ValueError):  # absent, or "max": no limit
            continue
    return total


def memory_for_runs(workers: int, total: float | None) -> float | None:
    """The bytes ``workers`` workers' runs may hold together out of a machine's ``total``.

    That is :data:`MEMORY_SHARE` of it, less each worker's own
    :data:`WORKER_MEMORY`; None (no limit) where the total is unknown."""
    if total is None:
        return None
    return max(MEMORY_SHARE * total - workers * WORKER_MEMORY, 0.0)


def workers_fitting(jobs: int, total: float | None, run_memory: float) -> int:
    """How many workers fit in :data:`MEMORY_SHARE` of ``total``: at most ``jobs``, one at least.

    As many as can each hold itself and one run of ``run_memory`` bytes there."""
    if total is None:
        return jobs
    return max(1, min(jobs, int(MEMORY_SHARE * total // (WORKER_MEMORY + run_memory))))


def most_runs(task: BatchTask, memory: float | None) -> int:
    """The most runs of ``task`` a batch may hold in ``memory`` bytes (one at least).

    All of them where either is unknown or the limit is infinite. A batch's runs
    train side by side, so its memory grows with them (Chapter 2's trials ≈ 25 MB
    each)."""
    if memory is None or math.isinf(memory) or task.memory <= 0:
        return len(task.pairs)
    return max(1, min(len(task.pairs), int(memory // task.memory)))


def fitting(task: BatchTask, memory: float | None) -> list[BatchTask]:
    """``task`` as it is if its runs fit in ``memory`` bytes, else cut into pieces that fit.

    It is cut into as few pieces of near-equal size as fit (:func:`most_runs`)."""
    pieces = -(-len(task.pairs) // most_runs(task, memory))
    cut = []
    for left in range(pieces, 1, -1):
        piece, task = task.cut(-(-len(task.pairs) // left))
        cut.append(piece)
    return cut + [task]


def _say_memory(workers: int, jobs: int, memory: float | None, tasks, handed) -> None:
    """One line on stderr where memory changed the computation.

    That is fewer workers than asked, or batches cut to fit (the reader sees why
    it is slower)."""
    cut = len(handed) > len(split_for(tasks, workers))
    if (workers < jobs or cut) and memory is not None:
        fewer = f"{workers} of {jobs} workers (the memory holds no more), " if workers < jobs else ""
        tqdm.write(f"memory: {fewer}a batch's runs held to ≈ {memory / workers / 1e9:.1f} GB "
                   f"({MEMORY_SHARE:.0%} of the machine's memory, less {WORKER_MEMORY / 1e9:.1f} "
                   "GB a worker, shared among the workers)" + (": batches cut to fit" if cut else ""),
                   file=sys.stderr)


class LocalExecutor:
    """Every batch in this process, one after another, as given.

    Except that a batch whose runs would hold more than ``memory`` bytes (by
    default :func:`memory_for_runs` of one worker on this machine; ``math.inf``:
    no limit) is first cut to fit (:func:`fitting`)."""

    name = "local"

    def __init__(self, memory: float | None = None):
        self.memory = memory if memory is not None else memory_for_runs(1, machine_memory())

    def run(self, tasks: Iterable[BatchTask]) -> Iterator[Finished]:
        tasks = [piece for task in tasks for piece in fitting(task, self.memory)]
        with _progress(tasks, self.name) as bar:
            for task in tasks:
                curves, context = execute(task.compute, task.pairs, task.device, task.checkpoint)
                bar.update(len(task.pairs))
                yield Finished(task, curves, context)


def default_jobs() -> int:
    """Worker processes of ``processes``: ``$DEVRL_JOBS``, else the machine's cores."""
    jobs = os.environ.get(JOBS_ENV)
    if jobs is None:
        return os.cpu_count() or 1
    if not jobs.isdigit():
        raise ParameterError(f"{JOBS_ENV}={jobs!r} is not a number of worker processes")
    return check_int(JOBS_ENV, int(jobs), low=1)


def resolve_jobs(jobs: int | None) -> int:
    """The worker processes of ``processes``: ``jobs`` if given (checked), else :func:`default_jobs`."""
    return default_jobs() if jobs is None else check_int("jobs", jobs, low=1)


def split_for(tasks: list[BatchTask], workers: int, memory: float | None = None
              ) -> list[BatchTask]:
    """The batches cut so that ``workers`` share the work (agent-steps times their cost) evenly.

    They come in the order to hand them out. The pool's own schedule is played
    ahead: the largest batch goes to the worker with the least work so far, and
    a batch that would carry it more than one run past an even share is cut
    there, the rest going back among the batches to hand out. So no worker
    trains alone at the end while the others idle, and a batch is cut only where
    a worker's share ends (a run gives the same numbers however its batch is
    cut). With ``memory``, the bytes the workers' runs may hold together, a
    batch holding more than a worker's part of it is cut there too
    (:func:`most_runs`), so batches that fit are cut as they would be without
    it."""
    part = None if memory is None else memory / max(workers, 1)
    pending = sorted(tasks, key=_work, reverse=True)
    loads = [0.0] * max(workers, 1)
    share = sum(map(_work, pending)) / len(loads)
    handed = []
    while pending:
        task = pending.pop(0)
        worker = loads.index(min(loads))
        room, per_run = share - loads[worker], _work(task) / len(task.pairs)
        size = max(int(room // per_run), 1) if _work(task) > room + per_run else len(task.pairs)
        size = min(size, most_runs(task, part))
        if size < len(task.pairs):
            task, rest = task.cut(size)
            pending = sorted(pending + [rest], key=_work, reverse=True)
        loads[worker] += _work(task)
        handed.append(task)
    return handed


def _work(task: BatchTask) -> float:
    """A batch's agent-steps times the cost of one.

    Its runs count as its agent-steps where its configurations name no steps."""
    return task.cost * sum(config.get("steps", 1) for config, _ in task.pairs)


def _agent_steps(tasks: list[BatchTask]) -> int | None:
    """The agent-steps of ``tasks``, None where a configuration names no steps.

    None makes an open-ended bar."""
    steps = [config.get("steps") for task in tasks for config, _ in task.pairs]
    return None if None in steps else sum(steps)


def _trained_before(tasks: list[BatchTask]) -> int:
    """The agent-steps the checkpoints of ``tasks`` hold, which their batches resume from.

    Where some do, one line on stderr says how many (the estimate printed before
    counted them as still to compute)."""
    kept = [path for path in (task.checkpoint for task in tasks)
            if path is not None and path.exists()]
    if not kept:
        return 0
    from devrl.runs.checkpoint import trained_before  # torch: only where checkpoints are kept

    held, total = sum(trained_before(path) for path in kept), _agent_steps(tasks)
    share = f" of {total:,} ({held / total:.0%})" if total else ""
    count = f", which hold {held:,} agent-steps{share}" if held else ""  # older ones kept no count
    tqdm.write(f"resumed: {len(kept)} of {len(tasks)} batches from their checkpoints{count}",
               file=sys.stderr)
    return held


#: Seconds between two reads of the workers' shared count by the executor's bar.
BAR_EVERY = 1.0


def terminate_workers(pool) -> None:
    """End a process pool's workers now (``pool`` None: no pool started).

    One still busy would keep the pool's shutdown, and so its caller, waiting."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.terminate()


class ProcessExecutor:
    """Every batch on one of ``jobs`` worker processes of this machine, each on one thread.

    The workers are the standard library's process pool, spawned. Batches are
    cut so that the workers share the work and each fits its part of the
    machine's memory (:meth:`plan`); each batch keeps its own checkpoint, so a
    killed run resumes. A batch that fails stops the run with
    :class:`BatchFailed`; Ctrl-C (or SIGTERM, which the command line turns into
    it) stops the workers too, and what came back is stored; a worker whose
    executor died outright exits by itself (:func:`devrl.runs.progress.share`).
    One bar shows the agent-steps every worker has trained, live
    (:mod:`devrl.runs.progress`), from those the batches' checkpoints already
    hold (``resumed``), so that a resumed run's bar tells its remaining time;
    ``trained`` holds the workers' own count after a run."""

    name = "processes"

    def __init__(self, jobs: int | None = None, total_memory: float | None = None):
        self.jobs = resolve_jobs(jobs)
        self.total_memory = total_memory if total_memory is not None else machine_memory()
        self.trained = self.resumed = 0

    def plan(self, tasks: list[BatchTask]) -> tuple[int, list[BatchTask]]:
        """The workers and the batches to hand them.

        No more workers than the machine's memory holds with one run each
        (:func:`workers_fitting`), and the batches split for them within their
        runs' memory (:func:`split_for`)."""
        largest = max((t.memory for t in tasks), default=0.0)
        workers = workers_fitting(self.jobs, self.total_memory, largest)
        memory = memory_for_runs(workers, self.total_memory)
        handed = split_for(tasks, workers, memory)
        if memory is not None:
            _say_memory(workers, self.jobs, memory, tasks, handed)
        return workers, handed

    def run(self, tasks: Iterable[BatchTask]) -> Iterator[Finished]:
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        workers, tasks = self.plan(list(tasks))
        if not tasks:
            return
        self.resumed = _trained_before(tasks)
        context = multiprocessing.get_context("spawn")
        trained = context.Value("q", 0)
        pool = ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=context,
                                   initializer=progress.share, initargs=(trained,))
        futures = {pool.submit(execute, task.compute, task.pairs, task.device,
                               None if task.checkpoint is None else str(task.checkpoint)): task
                   for task in tasks}
        pending, finished = set(futures), False
        try:
            with tqdm(total=_agent_steps(tasks), initial=self.resumed, unit="agent-step",
                      unit_scale=True, desc=f"{self.name} ×{min(workers, len(tasks))}") as bar:
                while pending:
                    done, pending = wait(pending, timeout=BAR_EVERY, return_when=FIRST_COMPLETED)
                    bar.update(self.resumed + trained.value - bar.n)
                    for future in done:
                        yield Finished(futures[future], *self._result(future, futures[future]))
            finished = True
        finally:  # stopped (Ctrl-C, an error): what came back is stored, the rest cancelled
            if not finished:
                terminate_workers(pool)
            pool.shutdown(wait=True, cancel_futures=True)  # the dead workers joined at once
            self.trained = trained.value

    @staticmethod
    def _result(future, task):
        from concurrent.futures.process import BrokenProcessPool

        try:
            return future.result()
        except BrokenProcessPool:
            raise BatchFailed(f"{task.describe()} was lost (its worker process died)") from None
        except Exception as error:  # the batch's own error, in its worker
            raise BatchFailed(f"{task.describe()} failed:\n"
                              + "".join(traceback.format_exception(error))) from None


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
    """``address`` if its host resolves and its port accepts a connection, else a :class:`ParameterError`.

    ``address`` is ``host:port`` or ``ray://host:port`` (``auto`` and ``local``
    name no host); its port must accept within :data:`ADDRESS_TIMEOUT` seconds.
    The error names it, before Ray is asked to connect (which retries a dead
    address for minutes)."""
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
    """Every batch as a Ray task on one CPU (and one GPU when its device is CUDA).

    Batches are split while workers would stay idle; a task whose worker dies is
    retried ``retries`` times, resuming from its checkpoint when the worker can
    reach it; a batch that fails stops the run with :class:`BatchFailed`."""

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
        """The batches split for the cluster's workers (:func:`split_for`)."""
        return split_for(tasks, self.workers())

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


def get_executor(name: str | None = None, address: str | None = None, jobs: int | None = None):
    """The executor ``name`` (else ``$DEVRL_EXECUTOR``, else local).

    ``jobs``: the worker processes of ``processes`` (default :func:`default_jobs`)."""
    name = check_choice("executor", name or os.environ.get(EXECUTOR_ENV) or "local", EXECUTORS)
    if name != "ray" and address:
        raise ParameterError(f"address={address!r} is for the ray executor; the {name} one "
                             "computes on this machine (add --executor ray)")
    if name != "processes" and jobs is not None:
        raise ParameterError(f"jobs={jobs!r} is for the processes executor, not {name}")
    if name == "local":
        return LocalExecutor()
    if name == "processes":
        return ProcessExecutor(jobs)
    return RayExecutor(address or os.environ.get(ADDRESS_ENV))


def worker_processes(jobs: int | None):
    """The executor of a command that computes runs itself (``decide``, ``confirm``).

    ``$DEVRL_EXECUTOR``'s if set, else ``jobs`` worker processes."""
    name = os.environ.get(EXECUTOR_ENV) or "processes"
    return get_executor(name, None, jobs if name == "processes" else None)
