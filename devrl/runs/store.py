"""The result store: every run's curves and provenance, computed once.

A run is identified by (experiment, profile, config, run index) and computed by
one *numerics version* of its experiment (``NUMERICS`` in the experiment's
``experiments.py``, guarded by its fingerprint, :mod:`devrl.runs.fingerprint`). Its
files live in ``<root>/<experiment>/<profile>/<config hash>-n<numerics>/``:
``run_<i>.npz`` holds the logged curves, ``run_<i>.json`` the provenance record
(full config, seed, profile, git commit and dirty flag, package versions,
device, wall time, the curves file's SHA-256). A changed config or a bumped
numerics version never finds a stale result; a refactor that changes no number
keeps every result.

Both files are written to a temporary name and renamed into place, curves
first, record last: a run counts as stored exactly when its record exists, so a
process killed at any instant leaves either a stored run or an interrupted write
(a stray temporary file, or curves without their record), which reads as absent,
never as corrupt, and is swept on the next compute. Loading verifies the
checksum: a truncated, emptied or altered curves file, an unreadable record or a
record without its curves is reported with its path and recomputed, or, in
strict mode (``DEVRL_STRICT=1``), an error naming every bad file before anything
is computed.

A batch that takes long can keep a checkpoint while it computes, in
``<root>/<experiment>/<profile>/.checkpoints/<batch hash>-n<numerics>.pt``,
removed once its runs are stored: a killed batch then resumes from its last
checkpoint instead of from the start.
"""

from __future__ import annotations

import functools
import io
import json
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from devrl.runs import leases, provenance
from devrl.runs.device import default_device
from devrl.runs.executors import BatchTask, Finished, get_executor
from devrl.runs.experiment import Computation
from devrl.runs.files import atomic_write, sha256, sweep_temporary
from devrl.runs.profiles import get_profile
from devrl.runs.validation import ParameterError, check_int, check_str

#: Environment variable overriding where results are stored.
RESULTS_ENV = "DEVRL_RESULTS"
#: Set to 1: a corrupt stored run is an error instead of being recomputed.
STRICT_ENV = "DEVRL_STRICT"
#: Set to 1: compute into the committed store from a tree with uncommitted code.
ALLOW_DIRTY_ENV = "DEVRL_ALLOW_DIRTY"
DEFAULT_ROOT = provenance.REPO_ROOT / "results"
CHECKPOINTS = ".checkpoints"
#: Seconds between two looks at runs another process is computing.
WAIT_S = 5.0
#: Profiles whose results are committed with the book (``smoke``'s are gitignored).
COMMITTED_PROFILES = ("small", "paper")

class CorruptResults(RuntimeError):
    """Stored runs that cannot be served, in strict mode."""


class UncommittedCode(RuntimeError):
    """Results for the committed store asked of code that is not committed."""


@dataclass(frozen=True)
class RunResult:
    """One finished run: its logged curves and its provenance record."""

    curves: dict[str, np.ndarray]
    record: dict


@dataclass(frozen=True)
class Corrupt:
    """A stored run that cannot be served: the bad file and what is wrong with it."""

    path: Path
    reason: str

    def __str__(self) -> str:
        return f"{self.path}: {self.reason}"


def flag_set(name: str) -> bool:
    """Whether the environment variable ``name`` is set to something other than 0."""
    return os.environ.get(name, "") not in ("", "0")


def schedule_key(schedule: Sequence[str], config: dict) -> str:
    """What the runs of one batch share of ``config``: its values of ``schedule``.

    A late setting (one a config names only when it departs from its default) may
    be absent."""
    return json.dumps([config.get(k) for k in schedule], sort_keys=True, default=str)


def version_suffix(numerics: int) -> str:
    """The directory suffix of numerics version ``numerics``."""
    return f"n{check_int('numerics', numerics, low=0)}"


class ResultStore:
    """Results of every experiment under one root directory."""

    def __init__(self, root: str | os.PathLike | None = None, strict: bool | None = None,
                 executor=None):
        """``executor``: where :meth:`runs` computes missing batches by default.

        None means :func:`devrl.runs.executors.get_executor`'s."""
        self.root = Path(root or os.environ.get(RESULTS_ENV) or DEFAULT_ROOT)
        self.strict = flag_set(STRICT_ENV) if strict is None else strict
        self.executor = executor

    def check_writable(self) -> Path:
        """The store's directory, created if missing, if a file can be written in it.

        Else a :class:`ParameterError` naming it, before anything is computed for it."""
        import tempfile

        try:
            self.root.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=self.root, prefix=".tmp-check-"):
                pass
        except OSError as error:
            raise ParameterError(f"results={str(self.root)!r}: the result store cannot be "
                                 f"written there ({error.strerror or error}); nothing was "
                                 "computed") from None
        return self.root

    def profile_dir(self, experiment: str, profile: str) -> Path:
        check_str("experiment", experiment)
        get_profile(profile)
        return self.root / experiment / profile

    def config_dir(self, experiment: str, profile: str, config: dict, numerics: int) -> Path:
        """Directory of the runs of one (experiment, profile, config, numerics version)."""
        return (self.profile_dir(experiment, profile)
                / f"{provenance.stable_hash(config)}-{version_suffix(numerics)}")

    def other_versions(self, experiment: str, profile: str, config: dict, numerics: int) -> list[Path]:
        """Directories of ``config`` computed by other numerics versions: its stale results.

        Those keyed by the code hashes used before numerics versions count too."""
        current = self.config_dir(experiment, profile, config, numerics)
        return sorted(p for p in current.parent.glob(f"{provenance.stable_hash(config)}-*")
                      if p != current)

    def read(self, experiment: str, profile: str, config: dict, numerics: int,
             run: int) -> RunResult | Corrupt | None:
        """Run ``run`` as stored: its result, why it cannot be served, or None if absent."""
        directory = self.config_dir(experiment, profile, config, numerics)
        record_path, curves_path = directory / f"run_{run}.json", directory / f"run_{run}.npz"
        if not record_path.exists():  # never stored, or a write interrupted before its record
            return None
        try:
            record = json.loads(record_path.read_text())
            expected = record["curves_sha256"]
        except (OSError, ValueError, KeyError, TypeError) as error:
            return Corrupt(record_path, f"unreadable record ({type(error).__name__}: {error})")
        try:
            data = curves_path.read_bytes()
        except OSError as error:
            return Corrupt(curves_path, f"curves file unreadable ({error.strerror})")
        if sha256(data) != expected:
            return Corrupt(curves_path, f"checksum mismatch ({len(data)} bytes: truncated, "
                                        "emptied or altered)")
        with np.load(io.BytesIO(data)) as arrays:
            return RunResult({name: arrays[name] for name in arrays.files}, record)

    def load(self, experiment: str, profile: str, config: dict, numerics: int, run: int):
        """The finished run ``run``, or None if it is absent or corrupt (reported)."""
        found = self.read(experiment, profile, config, numerics, run)
        if isinstance(found, Corrupt):
            self._report([found])
            return None
        return found

    def stored(self, experiment: Computation, profile: str, config: dict,
               run: int) -> RunResult | Corrupt | None:
        """Run ``run`` of ``experiment``'s ``config`` at ``profile``, as stored.

        The reading twin of :meth:`runs`: its result, why it cannot be served, or None."""
        return self.read(experiment.name, profile, config, experiment.numerics, run)

    def runs(self, experiment: Computation, profile: str, configs: Sequence[dict],
             runs: Sequence[int], batch_size: int | None = None,
             executor=None) -> list[list[RunResult]]:
        """Every run in ``runs`` of every config of ``experiment`` at ``profile``, loaded or computed.

        Loaded if finished, otherwise computed: this is the store's one entry point.

        The missing (config, run) pairs are grouped by the settings a batch must
        share (the experiment's ``schedule``) and computed ``batch_size`` at a time
        (a group at once by default) by the experiment's ``train(pairs, device)``
        on its device, which trains them as one batched program and returns their
        curves in order. Each batch is stored as soon as it ends, so a killed
        computation loses only its unfinished batch; a checkpointed experiment's
        ``train`` also receives ``checkpoint=`` :meth:`checkpoint_path` to keep its
        progress in, and loses only what it did since its last save. Corrupt runs
        are reported (every one, before any compute) and recomputed, or raise in
        strict mode. The batches go to ``executor`` (by default the store's, else
        :func:`devrl.runs.executors.get_executor`'s: this process unless
        ``$DEVRL_EXECUTOR`` says otherwise), weighed by the experiment's ``weights``
        (see :meth:`plan`). A run another live process is computing (its lease,
        :mod:`devrl.runs.leases`) is waited for, not computed again; one whose
        holder is gone is taken over.
        """
        runs = list(runs)
        wanted = {(i, r) for i in range(len(configs)) for r in runs}
        found: dict = {}
        waiting = ""
        while True:
            stored, tasks = self.plan(experiment, profile, configs, runs, batch_size)
            found.update(stored)
            if wanted <= found.keys():
                return [[found[i, r] for r in runs] for i in range(len(configs))]
            if tasks:
                found.update(self.compute(tasks, executor))
                continue
            others = self.computing(experiment, profile, configs, runs)
            if others != waiting:
                print(f"devrl: waiting for {others}", file=sys.stderr, flush=True)
                waiting = others
            time.sleep(WAIT_S)

    def compute(self, tasks: list[BatchTask], executor=None) -> list[tuple[tuple, RunResult]]:
        """Compute and store ``tasks``' runs, returning (key, RunResult) of each.

        Each run's lease is held while its batch computes (a run another process
        has leased meanwhile is left out); each result is keyed as its task names
        its pairs (tasks planned apart may share keys)."""
        held, mine = [], []
        for task in tasks:
            paths = [self._lease(task, config, run) for config, run in task.pairs]
            kept = [k for k, path in enumerate(paths) if leases.acquire(path)]
            held += [paths[k] for k in kept]
            if kept:
                mine.append(replace(task, pairs=tuple(task.pairs[k] for k in kept),
                                    keys=tuple(task.keys[k] for k in kept)))
        out: list[tuple[tuple, RunResult]] = []
        try:
            with leases.Heartbeat(held):
                for done in (executor or self.executor or get_executor()).run(mine):
                    out += self.store_finished(done).items()
        finally:
            for path in held:
                leases.release(path)
        return out

    def computing(self, experiment: Computation, profile: str, configs: Sequence[dict],
                  runs: Sequence[int]) -> str:
        """Which of these runs other live processes hold the leases of, in words ("" for none)."""
        holders: dict[str, int] = {}
        for config in configs:
            directory = self.config_dir(experiment.name, profile, config, experiment.numerics)
            for r in runs:
                lease = leases.holder(leases.lease_path(directory / f"run_{r}.json"))
                if lease is not None and lease.pid != os.getpid():
                    holders[lease.describe()] = holders.get(lease.describe(), 0) + 1
        return "; ".join(f"{n} runs {who} is computing" for who, n in holders.items())

    def _lease(self, task: BatchTask, config: dict, run: int) -> Path:
        directory = self.config_dir(task.experiment, task.profile, config, task.numerics)
        return leases.lease_path(directory / f"run_{run}.json")

    def plan(self, experiment: Computation, profile: str, configs: Sequence[dict],
             runs: Sequence[int], batch_size: int | None = None) -> tuple[dict, list[BatchTask]]:
        """What is stored of every run in ``runs`` of every config, and the batches computing the rest.

        What is stored is keyed by (config index, run). The batches: one per group
        of configs sharing the experiment's ``schedule``, each with its runs' mean
        cost of an agent-step, which an executor shares the work by, and the bytes
        its dearest run holds, which it cuts batches to fit by
        (:class:`devrl.runs.weights.RunWeights`); corrupt runs reported, and the
        committed store refused to uncommitted code, first. Runs another live
        process holds the leases of are neither stored nor planned here."""
        runs = [check_int("run", r, low=0) for r in runs]
        key = functools.partial(self.read, experiment.name, profile, numerics=experiment.numerics)
        found = {(i, r): key(c, run=r) for i, c in enumerate(configs) for r in runs}
        corrupt = [f for f in found.values() if isinstance(f, Corrupt)]
        if corrupt:
            self._report(corrupt)
        missing = [(i, r) for (i, r), f in found.items() if not isinstance(f, RunResult)]
        # runs another live process is computing: neither planned nor swept (their
        # folders may hold its writes in progress)
        theirs = {(i, r) for i, r in missing
                  if self._leased_elsewhere(experiment, profile, configs[i], r)}
        missing = [key for key in missing if key not in theirs]
        if missing:
            # the code this process computes with: the tree as it is when its first
            # computation is planned (a later edit must not pass for it)
            provenance.code_at_start()
            self._check_committed_code(profile)
        for i in sorted({i for i, _ in missing} - {i for i, _ in theirs}):
            self._sweep(experiment, profile, configs[i], [r for j, r in missing if j == i])
        stored = {k: f for k, f in found.items() if isinstance(f, RunResult)}
        groups: dict[str, list[tuple[int, int]]] = {}
        for i, r in missing:
            groups.setdefault(schedule_key(experiment.schedule, configs[i]), []).append((i, r))
        tasks = [task for keys in groups.values()
                 for task in self._tasks(experiment, profile, configs, keys, batch_size)]
        return stored, tasks

    def _leased_elsewhere(self, experiment: Computation, profile: str, config: dict,
                          run: int) -> bool:
        """Whether another live process holds the lease of ``config``'s run ``run``."""
        directory = self.config_dir(experiment.name, profile, config, experiment.numerics)
        lease = leases.holder(leases.lease_path(directory / f"run_{run}.json"))
        return lease is not None and lease.pid != os.getpid()

    def _sweep(self, experiment: Computation, profile: str, config: dict, runs: list[int]) -> None:
        """Remove what interrupted writes of ``config``'s missing ``runs`` left.

        That is temporary files, and curves whose record was never written."""
        directory = self.config_dir(experiment.name, profile, config, experiment.numerics)
        sweep_temporary(directory)
        for r in runs:
            if not (directory / f"run_{r}.json").exists():
                (directory / f"run_{r}.npz").unlink(missing_ok=True)

    def _tasks(self, experiment: Computation, profile: str, configs: Sequence[dict],
               keys: list[tuple[int, int]], batch_size: int | None) -> list[BatchTask]:
        """The batches of one schedule group's missing (config index, run) ``keys``."""
        size = check_int("batch_size", batch_size or max(len(keys), 1), low=1)
        checkpoint_for = (functools.partial(self.checkpoint_path, experiment.name, profile,
                                            numerics=experiment.numerics)
                          if experiment.checkpointed else None)
        device = default_device(experiment.device)
        tasks = []
        for part in (keys[s:s + size] for s in range(0, len(keys), size)):
            pairs = tuple((configs[i], r) for i, r in part)
            batch = [config for config, _ in pairs]
            weights = experiment.weights
            tasks.append(BatchTask(experiment.name, profile, experiment.numerics, experiment.train,
                                   pairs, tuple(part), device, checkpoint_for,
                                   weights.cost(batch), weights.memory(batch)))
        return tasks

    def store_finished(self, done: Finished) -> dict:
        """Store a finished batch's runs (then drop its checkpoint): {key: RunResult}."""
        task = done.task
        git = {k: v for k, v in provenance.code_at_start().items() if k != "changed"}
        context = dict(done.context, batch=len(task.pairs), git=git)
        out = {key: self._save(task, config, run, curves, context)
               for key, (config, run), curves in zip(done.task.keys, done.task.pairs,
                                                      done.curves)}
        if done.task.checkpoint is not None:
            from devrl.runs.checkpoint import elapsed_path  # torch: only where checkpoints are kept

            done.task.checkpoint.unlink(missing_ok=True)
            elapsed_path(done.task.checkpoint).unlink(missing_ok=True)
        return out

    def checkpoint_path(self, experiment: str, profile: str, pairs, numerics: int) -> Path:
        """Where the batch of (config, run) ``pairs`` keeps its checkpoint."""
        key = provenance.stable_hash([[config, run] for config, run in pairs])
        return (self.profile_dir(experiment, profile) / CHECKPOINTS
                / f"{key}-{version_suffix(numerics)}.pt")

    def commits_results(self, profile: str) -> bool:
        """Whether runs stored here at ``profile`` are the book's committed results."""
        return profile in COMMITTED_PROFILES and self.root.resolve() == DEFAULT_ROOT.resolve()

    def _check_committed_code(self, profile: str) -> None:
        """Refuse, before any compute, to add results to the committed store from uncommitted code.

        Code that differs from its commit: the record could not say what computed it."""
        if not self.commits_results(profile) or flag_set(ALLOW_DIRTY_ENV):
            return
        changed = provenance.code_at_start()["changed"]
        if changed:
            shown = ", ".join(changed[:5]) + (" …" if len(changed) > 5 else "")
            raise UncommittedCode(
                f"profile {profile!r} computes into the committed store {self.root}, but the "
                f"code has uncommitted changes ({shown}): commit them first, or set "
                f"{ALLOW_DIRTY_ENV}=1 for a local experiment (its records then say dirty)")

    def _report(self, corrupt: list[Corrupt]) -> None:
        if self.strict:
            raise CorruptResults("stored runs that cannot be served (strict mode; unset "
                                 f"{STRICT_ENV} to recompute them):\n"
                                 + "\n".join(f"  {c}" for c in corrupt))
        for c in corrupt:
            print(f"devrl: corrupt result, recomputing it: {c}", file=sys.stderr)

    def _save(self, task: BatchTask, config: dict, run: int, curves, context) -> RunResult:
        experiment, profile, numerics = task.experiment, task.profile, task.numerics
        directory = self.config_dir(experiment, profile, config, numerics)
        directory.mkdir(parents=True, exist_ok=True)
        arrays = {name: np.asarray(value) for name, value in curves.items()}
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)  # type: ignore[arg-type]  # numpy's stub takes the names for flags
        data = buffer.getvalue()
        atomic_write(directory / f"run_{run}.npz", lambda f: f.write(data))
        record = self._record(experiment, profile, config, numerics, run, context)
        record["curves_sha256"] = sha256(data)
        text = json.dumps(record, indent=1, sort_keys=True, default=str).encode()
        atomic_write(directory / f"run_{run}.json", lambda f: f.write(text))
        return RunResult(arrays, json.loads(text))

    @staticmethod
    def _record(experiment, profile, config, numerics, run, context) -> dict:
        return {
            "experiment": experiment,
            "profile": profile,
            "run": run,
            "seed": {"root_seed": config.get("root_seed"), "spawn_key": [run]},
            "config": config,
            "config_hash": provenance.stable_hash(config),
            "numerics_version": numerics,
            "git": context["git"],
            "packages": provenance.package_versions(),
            "machine": context["machine"],
            "device": context["device"],
            "wall_time_s": context["wall"] / context["batch"],
            "batch_wall_time_s": context["wall"],
            # resumed from a checkpoint: the wall times count this last process only,
            # the compute time every process up to the checkpoint it resumed from too
            "compute_time_s": context.get("compute", context["wall"]) / context["batch"],
            "resumed": context["resumed"],
            "runs_in_batch": context["batch"],
            "finished_at": datetime.now(UTC).isoformat(timespec="seconds"),
        }


def stack(results: Sequence[RunResult], name: str) -> np.ndarray:
    """The curve ``name`` of every run, stacked along a leading run axis."""
    return np.stack([r.curves[name] for r in results])
