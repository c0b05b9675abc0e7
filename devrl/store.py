"""The result store: every run's curves and provenance, computed once.

A run is identified by (experiment, profile, config, run index). Its files live
in ``<root>/<experiment>/<profile>/<config hash>-<code version>/``:
``run_<i>.npz`` holds the logged curves, ``run_<i>.json`` the provenance record
(full config, seed, profile, git commit and dirty flag, package versions,
device, wall time). Because the directory name hashes both the config and the
code, a changed config or a changed algorithm never finds a stale result.

Both files are written to a temporary name and renamed into place, curves
first, record last: a run counts as finished exactly when its record exists, so
a process killed at any instant leaves either a finished run or nothing (a
stray temporary file at most, which is ignored and swept on the next compute).

A batch that takes long can keep a checkpoint while it computes, in
``<root>/<experiment>/<profile>/.checkpoints/<batch hash>-<code version>.pt``,
removed once its runs are stored: a killed batch then resumes from its last
checkpoint instead of from the start.
"""

from __future__ import annotations

import json
import os
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from devrl import provenance
from devrl.profiles import get_profile
from devrl.validation import check_int, check_str

#: Environment variable overriding where results are stored.
RESULTS_ENV = "DEVRL_RESULTS"
DEFAULT_ROOT = provenance.REPO_ROOT / "results"
TMP_PREFIX = ".tmp-"
CHECKPOINTS = ".checkpoints"

#: ``compute(config, runs, device) -> one dict of curves per run``.
ComputeFn = Callable[[dict, list[int], object], list[dict[str, np.ndarray]]]
#: ``compute([(config, run), ...], device) -> one dict of curves per pair``, with
#: ``checkpoint=<path>`` as well when the store is asked for checkpoints.
ManyComputeFn = Callable[[list[tuple[dict, int]], object], list[dict[str, np.ndarray]]]


@dataclass(frozen=True)
class RunResult:
    """One finished run: its logged curves and its provenance record."""

    curves: dict[str, np.ndarray]
    record: dict


def atomic_write(path: Path, write: Callable) -> None:
    """Write ``path`` with ``write(handle)`` to a temporary name, then rename it into place."""
    tmp = path.with_name(f"{TMP_PREFIX}{uuid.uuid4().hex}-{path.name}")
    try:
        with open(tmp, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


class ResultStore:
    """Results of every experiment under one root directory."""

    def __init__(self, root: str | os.PathLike | None = None):
        self.root = Path(root or os.environ.get(RESULTS_ENV) or DEFAULT_ROOT)

    def config_dir(self, experiment: str, profile: str, config: dict, code: str) -> Path:
        """Directory of the runs of one (experiment, profile, config, code version)."""
        check_str("experiment", experiment)
        get_profile(profile)
        return self.root / experiment / profile / f"{provenance.stable_hash(config)}-{code}"

    def load(self, experiment: str, profile: str, config: dict, code: str, run: int):
        """The finished run ``run``, or None if it has not been computed."""
        directory = self.config_dir(experiment, profile, config, code)
        record_path = directory / f"run_{run}.json"
        if not record_path.exists():
            return None
        record = json.loads(record_path.read_text())
        with np.load(directory / f"run_{run}.npz") as data:
            curves = {name: data[name] for name in data.files}
        return RunResult(curves, record)

    def get_or_compute(self, experiment: str, profile: str, config: dict, runs: Sequence[int],
                       compute: ComputeFn, code: str, device=None,
                       batch_size: int | None = None) -> list[RunResult]:
        """Every run in ``runs`` of one config: loaded if finished, otherwise
        computed by ``compute(config, runs, device)`` and stored."""
        def compute_specs(specs, device):
            return compute(config, [run for _, run in specs], device)

        return self.get_or_compute_many(experiment, profile, [config], runs, compute_specs,
                                        code, device, batch_size)[0]

    def get_or_compute_many(self, experiment: str, profile: str, configs: Sequence[dict],
                            runs: Sequence[int], compute: ManyComputeFn, code: str,
                            device=None, batch_size: int | None = None,
                            checkpoints: bool = False) -> list[list[RunResult]]:
        """Every run in ``runs`` of every config, loaded if finished, otherwise computed.

        The missing (config, run) pairs are computed ``batch_size`` at a time
        (all at once by default) by ``compute(pairs, device)``, which trains them
        as one batched program and returns their curves in order. Each batch is
        stored as soon as it ends, so a killed computation loses only its
        unfinished batch; with ``checkpoints``, ``compute`` also receives
        ``checkpoint=`` :meth:`checkpoint_path` to keep its progress in, and loses
        only what it did since its last save.
        """
        runs = [check_int("run", r, low=0) for r in runs]
        missing = [(c, r) for c in configs for r in runs
                   if self.load(experiment, profile, c, code, r) is None]
        for config in {provenance.stable_hash(c): c for c, _ in missing}.values():
            self._sweep(self.config_dir(experiment, profile, config, code))
        size = check_int("batch_size", batch_size or max(len(missing), 1), low=1)
        for start in range(0, len(missing), size):
            batch = missing[start:start + size]
            git = provenance.git_state()  # the code as it was when the computation started
            began = time.perf_counter()
            extra = {"checkpoint": self.checkpoint_path(experiment, profile, batch, code)
                     } if checkpoints else {}
            resumed = checkpoints and extra["checkpoint"].exists()
            curves = compute(batch, device, **extra)
            wall = time.perf_counter() - began
            if len(curves) != len(batch):
                raise RuntimeError(f"{experiment}: compute returned {len(curves)} runs "
                                   f"for {len(batch)} requested")
            for (config, run), run_curves in zip(batch, curves):
                self._save(experiment, profile, config, code, run, run_curves,
                           dict(device=device, wall=wall, batch=len(batch), git=git,
                                resumed=resumed))
            if checkpoints:
                extra["checkpoint"].unlink(missing_ok=True)
        return [[self.load(experiment, profile, c, code, r) for r in runs] for c in configs]

    def checkpoint_path(self, experiment: str, profile: str, pairs, code: str) -> Path:
        """Where the batch of (config, run) ``pairs`` keeps its checkpoint."""
        key = provenance.stable_hash([[config, run] for config, run in pairs])
        return self.root / experiment / profile / CHECKPOINTS / f"{key}-{code}.pt"

    def _save(self, experiment, profile, config, code, run, curves, context):
        directory = self.config_dir(experiment, profile, config, code)
        directory.mkdir(parents=True, exist_ok=True)
        arrays = {name: np.asarray(value) for name, value in curves.items()}
        atomic_write(directory / f"run_{run}.npz", lambda f: np.savez(f, **arrays))
        record = self._record(experiment, profile, config, code, run, context)
        text = json.dumps(record, indent=1, sort_keys=True, default=str).encode()
        atomic_write(directory / f"run_{run}.json", lambda f: f.write(text))

    @staticmethod
    def _record(experiment, profile, config, code, run, context) -> dict:
        from devrl.device import describe_device

        device = context["device"]
        return {
            "experiment": experiment,
            "profile": profile,
            "run": run,
            "seed": {"root_seed": config.get("root_seed"), "spawn_key": [run]},
            "config": config,
            "config_hash": provenance.stable_hash(config),
            "code_version": code,
            "git": context["git"],
            "packages": provenance.package_versions(),
            "machine": provenance.machine(),
            "device": (describe_device(device) if device is not None
                       else {"type": "cpu", "backend": "numpy"}),
            "wall_time_s": context["wall"] / context["batch"],
            "batch_wall_time_s": context["wall"],
            # resumed from a checkpoint: the wall times count this last process only
            "resumed": context["resumed"],
            "runs_in_batch": context["batch"],
            "finished_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        }

    @staticmethod
    def _sweep(directory: Path) -> None:
        """Remove temporary files left by a killed writer."""
        if directory.is_dir():
            for stray in directory.glob(f"{TMP_PREFIX}*"):
                stray.unlink(missing_ok=True)


def stack(results: Sequence[RunResult], name: str) -> np.ndarray:
    """The curve ``name`` of every run, stacked along a leading run axis."""
    return np.stack([r.curves[name] for r in results])
