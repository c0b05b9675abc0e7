"""Fingerprints: what each experiment's code computes, reduced to a few numbers.

They are numbers that any change of its numerics must move.

A stored run is keyed by its experiment's numerics version (``NUMERICS`` in
``devrl/<experiment>/experiments.py``), not by a hash of the code, so a
refactor costs no recompute. What keeps the version honest is the
fingerprint: ``devrl/<experiment>/fingerprint.py`` computes a short canonical
run of the experiment (a few configurations covering every code path of the
book's runs, two seeds, a few hundred steps, one thread), reduced to its
full-precision curves and checksums of its parameters and optimiser states,
in two blocks: ``early`` (the first updates) and ``full`` (the whole short
run). The committed ``devrl/<experiment>/fingerprint.json`` holds the numbers
the current version gives, with the platform that recorded them.

The test (``tests/test_fingerprints.py``) recomputes them:

- on the recording platform (same CPU features, libraries and versions: the
  developers' machines and CI), both blocks must be identical, bit for bit;
- on another platform, rounding differs for no fault of the code and grows
  over hundreds of steps, so only the ``early`` block is compared, within
  :data:`RTOL`/:data:`ATOL` (rounding stays far inside them after a few
  updates; a real change moves them by orders of magnitude more), and the
  ``full`` block's test is skipped with the reason.

When the numbers move on purpose, bump ``NUMERICS`` (every stored result of
that experiment becomes stale) and re-record: ``python -m devrl fingerprint
--record EXPERIMENT``, which refuses to overwrite moved numbers under an
unchanged version.
"""

from __future__ import annotations

import importlib
import json
import os
import platform
import re
from dataclasses import dataclass

import numpy as np

from devrl.chapters import experiments
from devrl.runs.provenance import REPO_ROOT, package_versions, torch_cpu_capability

EXPERIMENTS = experiments()
BLOCKS = ("early", "full")
#: Tolerances of the ``early`` block on a platform other than the recording one.
RTOL, ATOL = 1e-4, 1e-6


def path(experiment: str):
    return REPO_ROOT / "devrl" / experiment / "fingerprint.json"


def experiments_module(experiment: str):
    return importlib.import_module(f"devrl.{experiment}.experiments")


def platform_tag() -> dict:
    """What decides the rounding of a computation on this machine."""
    from numpy._core._multiarray_umath import __cpu_features__

    packages = package_versions()
    return {"machine": platform.machine(),
            "cpu_features": sorted(name for name, on in __cpu_features__.items() if on),
            "torch_cpu_capability": torch_cpu_capability(),
            "openblas_coretype": os.environ.get("OPENBLAS_CORETYPE"),
            "packages": {name: packages[name] for name in ("python", "numpy", "scipy", "torch",
                                                         "mujoco")}}


def checksums(tree, runs: int, prefix: str = "") -> dict[str, np.ndarray]:
    """Per-run checksums of every floating-point leaf of a nested state.

    The state is a ``state_dict`` of networks, optimisers, simulators; for each
    run, the sum, the sum of magnitudes and a position-weighted sum of its values
    (which a permutation moves too)."""
    import torch

    out = {}
    if isinstance(tree, dict):
        for key, value in tree.items():
            out.update(checksums(value, runs, f"{prefix}{key}/"))
        return out
    if isinstance(tree, (list, tuple)):
        for i, value in enumerate(tree):
            out.update(checksums(value, runs, f"{prefix}{i}/"))
        return out
    if isinstance(tree, torch.Tensor):
        tree = tree.detach().cpu().numpy()
    if isinstance(tree, np.ndarray) and tree.dtype.kind == "f" and tree.size:
        rows = tree.reshape(runs, -1) if tree.ndim and tree.shape[0] == runs else tree.reshape(1, -1)
        rows = rows.astype(np.float64)
        weights = np.arange(1, rows.shape[1] + 1) / rows.shape[1]
        # Element-wise then numpy's own sum: a BLAS product (rows @ weights)
        # splits its sum by the BLAS thread count (OMP_NUM_THREADS).
        out[prefix.rstrip("/")] = np.stack([rows.sum(1), np.abs(rows).sum(1),
                                            (rows * weights).sum(1)], 1)
    return out


def batch_numbers(batch, prefix: str = "") -> dict[str, np.ndarray]:
    """Train a batched trainer (:class:`devrl.runs.runner.Batch`) to its end and return its numbers.

    Its curves, stacked over runs, and the checksums of its
    :meth:`~devrl.runs.runner.Batch.parts`."""
    curves = batch.run()
    out = {f"{prefix}curves/{name}": np.stack([c[name] for c in curves]) for name in curves[0]}
    parts = {name: part.state_dict() for name, part in batch.parts().items()}
    out.update(checksums(parts, batch.R, f"{prefix}state/"))
    return out


def compute(experiment: str) -> dict[str, dict[str, np.ndarray]]:
    """The experiment's fingerprint, computed now on the CPU with one thread."""
    from devrl.runs.device import one_thread

    module = importlib.import_module(f"devrl.{experiment}.fingerprint")
    with one_thread():
        blocks = module.compute()
    return {block: {name: np.asarray(value, dtype=np.float64)
                    for name, value in sorted(blocks[block].items())} for block in BLOCKS}


def load(experiment: str) -> dict:
    """The committed fingerprint: numerics version, platform and blocks."""
    saved = json.loads(path(experiment).read_text())
    saved["blocks"] = {block: {name: np.array(q["values"], dtype=np.float64).reshape(q["shape"])
                               for name, q in quantities.items()}
                       for block, quantities in saved["blocks"].items()}
    return saved


def differences(recorded: dict, computed: dict, exact: bool) -> list[str]:
    """One line per quantity that moved (or appeared, or vanished)."""
    lines = []
    for name in sorted(set(recorded) | set(computed)):
        if name not in computed or name not in recorded:
            lines.append(f"{name}: {'no longer computed' if name in recorded else 'new'}")
            continue
        old, new = recorded[name], computed[name]
        if old.shape != new.shape:
            lines.append(f"{name}: shape {old.shape} -> {new.shape}")
            continue
        same = (np.array_equal(old, new, equal_nan=True) if exact
                else np.allclose(new, old, rtol=RTOL, atol=ATOL, equal_nan=True))
        if not same:
            delta = np.abs(np.nan_to_num(new - old))
            at = np.unravel_index(int(delta.argmax()), delta.shape)
            moved = int((new != old).sum())
            lines.append(f"{name}: {moved} of {old.size} values moved, most at {tuple(map(int, at))}: "
                         f"{float(old[at])!r} -> {float(new[at])!r}")
    return lines


@dataclass
class Check:
    """The committed fingerprint of one experiment against the code's."""

    experiment: str
    recorded_numerics: int
    numerics: int
    same_platform: bool
    moved: dict[str, list[str]]  # block -> differences (blocks compared only)

    @property
    def ok(self) -> bool:
        return self.recorded_numerics == self.numerics and not any(self.moved.values())

    def message(self) -> str:
        module = f"devrl/{self.experiment}/experiments.py"
        record = f"python -m devrl fingerprint --record {self.experiment}"
        if self.recorded_numerics != self.numerics:
            return (f"{path(self.experiment)} was recorded for numerics version "
                    f"{self.recorded_numerics}, but {module} declares NUMERICS = {self.numerics}: "
                    f"re-record it with `{record}`.")
        lines = [f"{block}: {line}" for block, moved in self.moved.items() for line in moved]
        shown = "\n  ".join(lines[:12]) + (f"\n  … and {len(lines) - 12} more" if len(lines) > 12 else "")
        how = ("exactly (same platform)" if self.same_platform
               else f"within rtol={RTOL}, atol={ATOL} (another platform)")
        return (f"The {self.experiment} fingerprint moved: the code no longer computes the numbers "
                f"of numerics version {self.numerics} (compared {how}):\n  {shown}\n"
                f"If this change is meant to move {self.experiment}'s numbers, bump NUMERICS in "
                f"{module} ({self.numerics} -> {self.numerics + 1}; every stored {self.experiment} "
                f"result becomes stale and is recomputed) and re-record with `{record}`. "
                "Otherwise it is a regression: find what changed the numbers.")


def check(experiment: str, computed: dict | None = None) -> Check:
    """Compare the committed fingerprint with the code's (``computed``, or computed now)."""
    saved = load(experiment)
    computed = compute(experiment) if computed is None else computed
    same = saved["platform"] == platform_tag()
    blocks = BLOCKS if same else ("early",)
    moved = {block: differences(saved["blocks"][block], computed[block], exact=same)
             for block in blocks}
    return Check(experiment, saved["numerics"], experiments_module(experiment).NUMERICS, same, moved)


class FingerprintMoved(RuntimeError):
    """Re-recording would overwrite moved numbers under an unchanged numerics version."""


def record(experiment: str) -> str:
    """Compute and write the experiment's fingerprint; return what was done.

    Refuses (:class:`FingerprintMoved`) when the committed one has the same
    numerics version and platform but other numbers: bump ``NUMERICS`` first."""
    numerics = experiments_module(experiment).NUMERICS
    computed = compute(experiment)
    if path(experiment).exists():
        result = check(experiment, computed)
        if result.ok:
            return f"{experiment}: unchanged (numerics version {numerics})"
        if result.recorded_numerics == numerics and result.same_platform:
            raise FingerprintMoved(result.message())
    blocks = {block: {name: {"shape": list(v.shape), "values": v.ravel().tolist()}
                      for name, v in quantities.items()} for block, quantities in computed.items()}
    text = json.dumps({"experiment": experiment, "numerics": numerics, "platform": platform_tag(),
                       "blocks": blocks}, indent=1, allow_nan=True)
    # one line per list of numbers, so that a diff shows which quantity moved
    text = re.sub(r"\[\s*([^\[\]{}]*?)\s*\]",
                  lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text)
    path(experiment).write_text(text + "\n")
    return f"{experiment}: recorded for numerics version {numerics}"


def main(experiments: list[str], recording: bool) -> int:
    """``python -m devrl fingerprint``: check or record the fingerprints; return how many failed.

    A fingerprint fails when it did not agree (or could not be recorded)."""
    import sys

    from devrl.runs.validation import ParameterError

    failed = 0
    for experiment in experiments or EXPERIMENTS:
        if experiment not in EXPERIMENTS:
            raise ParameterError(f"experiment={experiment!r} is not allowed; allowed: "
                                 f"{', '.join(EXPERIMENTS)}")
    for experiment in experiments or EXPERIMENTS:
        if recording:
            try:
                print(record(experiment))
            except FingerprintMoved as error:
                print(f"not recorded: {error}", file=sys.stderr)
                failed += 1
            continue
        result = check(experiment)
        compared = "both blocks" if result.same_platform else "the early block (another platform)"
        print(f"{experiment}: {'agrees' if result.ok else 'MOVED'} ({compared})")
        if not result.ok:
            print(result.message(), file=sys.stderr)
            failed += 1
    return failed
