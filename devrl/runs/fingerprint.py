"""Fingerprints: what each experiment's code computes, reduced to a few numbers.

They are numbers that any change of its numerics must move.

A stored run is keyed by its experiment's numerics version (``NUMERICS`` in
``devrl/<experiment>/experiments.py``), not by a hash of the code, so a
refactor costs no recompute. What keeps the version honest is the
fingerprint: ``devrl/<experiment>/fingerprint.py`` computes a short canonical
run of the experiment (a few configurations covering every code path of the
book's runs, two seeds, a few hundred steps, one thread), reduced to its
full-precision curves and checksums of its parameters and optimiser states,
in up to three blocks: ``early`` (the first updates), ``full`` (the whole short
run) and ``probes`` (code paths that so short a run cannot reach, evaluated on
fixed inputs with comparisons and element-wise arithmetic only, so that their
bits are the same on every platform).

Rounding depends on the platform (CPU instruction set, library versions), so
the committed ``devrl/<experiment>/fingerprint.json`` holds one *record* per
platform the fingerprint was recorded on, each naming its platform and the
commit it was recorded from. The test (``tests/test_fingerprints.py``)
recomputes the blocks and compares each quantity

- with this platform's record, bit for bit, where it holds the quantity;
- otherwise with another platform's record: ``early`` within :data:`RTOL`/
  :data:`ATOL` (rounding stays far inside them after a few updates; a real
  change moves them by orders of magnitude more), ``probes`` bit for bit, and
  ``full`` not at all (rounding grows over hundreds of steps): the test says
  that this platform has no record and how to make one.

When the numbers move on purpose, bump ``NUMERICS`` (every stored result of
that experiment becomes stale) and re-record: ``python -m devrl fingerprint
--record EXPERIMENT``, which then keeps only this platform's record. Under an
unchanged version it refuses to overwrite a moved number, and adds this
platform's record (or quantities new to it) only from a clean commit whose
numbers agree with every other record as the test compares them.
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
from devrl.runs.provenance import REPO_ROOT, cpu_model, package_versions, torch_cpu_capability

EXPERIMENTS = experiments()
BLOCKS = ("early", "full", "probes")
#: How a block's quantity is compared with another platform's record where this
#: platform's holds none: within tolerance, bit for bit, or not at all.
ELSEWHERE = {"early": "tolerance", "probes": "exact", "full": None}
#: Tolerances of the ``early`` block against another platform's record.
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
                    for name, value in sorted(blocks[block].items())}
            for block in BLOCKS if block in blocks}


@dataclass
class Record:
    """One platform's numbers of an experiment's fingerprint, and the commit they came from."""

    platform: dict
    git: dict | None  # {"commit", "dirty"}; None for a record older than this field
    blocks: dict[str, dict[str, np.ndarray]]
    cpu: str | None = None  # the CPU's model name, for a reader: the platform tag decides

    def describe(self) -> str:
        """The platform in a few words: the CPU, its kernels' instruction set, its top features."""
        features = [f for f in self.platform.get("cpu_features", []) if f.startswith("AVX512")]
        top = ", ".join(f for f in features if f in ("AVX512FP16", "AVX512BF16", "AVX512VNNI")) or "none"
        return (f"{self.cpu or 'CPU not named'} ({self.platform.get('machine')}, "
                f"{self.platform.get('torch_cpu_capability')} kernels, {len(features)} AVX-512 "
                f"features, of them {top})")


@dataclass
class Saved:
    """A committed fingerprint: its numerics version and its records, one per platform."""

    numerics: int
    records: list[Record]

    def own(self, platform: dict) -> Record | None:
        return next((r for r in self.records if r.platform == platform), None)


def _arrays(quantities: dict) -> dict[str, np.ndarray]:
    return {name: np.array(q["values"], dtype=np.float64).reshape(q["shape"])
            for name, q in quantities.items()}


def load(experiment: str) -> Saved:
    """The committed fingerprint of ``experiment``."""
    saved = json.loads(path(experiment).read_text())
    return Saved(saved["numerics"],
                 [Record(r["platform"], r["git"],
                         {block: _arrays(quantities) for block, quantities in r["blocks"].items()},
                         r.get("cpu")) for r in saved["records"]])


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


def _elsewhere(saved: Saved, own: Record | None, block: str) -> dict[str, np.ndarray]:
    """Each quantity of ``block`` as the first other platform's record holds it."""
    reference: dict[str, np.ndarray] = {}
    for record in saved.records:
        if record is not own:
            for name, value in record.blocks.get(block, {}).items():
                reference.setdefault(name, value)
    return reference


@dataclass
class Check:
    """The committed fingerprint of one experiment against the code's."""

    experiment: str
    recorded_numerics: int
    numerics: int
    own: bool  # this platform has a record
    moved: dict[str, list[str]]  # block -> differences
    compared: dict[str, int]  # block -> quantities compared
    unrecorded: dict[str, list[str]]  # block -> quantities no record could judge here
    platforms: list[str]  # the recorded platforms, described

    @property
    def ok(self) -> bool:
        return self.recorded_numerics == self.numerics and not any(self.moved.values())

    def unrecorded_message(self, block: str) -> str:
        """What was left unjudged of ``block`` on this platform, and how to judge it."""
        names = self.unrecorded[block]
        return (f"{len(names)} quantities of the {self.experiment} fingerprint's {block} block "
                f"have no record for this platform ({describe_platform()}), so they were not "
                f"compared; recorded platforms: {'; '.join(self.platforms)}. Record this "
                f"platform's from a clean commit with `python -m devrl fingerprint --record "
                f"{self.experiment}`.")

    def message(self) -> str:
        module = f"devrl/{self.experiment}/experiments.py"
        record = f"python -m devrl fingerprint --record {self.experiment}"
        if self.recorded_numerics != self.numerics:
            return (f"{path(self.experiment)} was recorded for numerics version "
                    f"{self.recorded_numerics}, but {module} declares NUMERICS = {self.numerics}: "
                    f"re-record it with `{record}`.")
        lines = [f"{block}: {line}" for block, moved in self.moved.items() for line in moved]
        shown = "\n  ".join(lines[:12]) + (f"\n  … and {len(lines) - 12} more" if len(lines) > 12 else "")
        how = ("bit for bit against this platform's record" if self.own
               else f"against another platform's record (early within rtol={RTOL}, atol={ATOL}, "
                    "probes bit for bit)")
        return (f"The {self.experiment} fingerprint moved: the code no longer computes the numbers "
                f"of numerics version {self.numerics} (compared {how}):\n  {shown}\n"
                f"If this change is meant to move {self.experiment}'s numbers, bump NUMERICS in "
                f"{module} ({self.numerics} -> {self.numerics + 1}; every stored {self.experiment} "
                f"result becomes stale and is recomputed) and re-record with `{record}`. "
                "Otherwise it is a regression: find what changed the numbers.")


def describe_platform() -> str:
    """This platform, as :meth:`Record.describe` says it."""
    return Record(platform_tag(), None, {}, cpu_model()).describe()


def check(experiment: str, computed: dict | None = None) -> Check:
    """Compare the code's fingerprint (``computed``, or computed now) with the committed one.

    Each quantity is compared with this platform's record where it holds it, else with
    another platform's as :data:`ELSEWHERE` says, else left unrecorded."""
    saved = load(experiment)
    computed = compute(experiment) if computed is None else computed
    own = saved.own(platform_tag())
    moved, compared, unrecorded = {}, {}, {}
    for block in BLOCKS:
        quantities = computed.get(block, {})
        mine = own.blocks.get(block, {}) if own else {}
        reference = _elsewhere(saved, own, block) if ELSEWHERE[block] else {}
        if not (quantities or mine):
            continue
        # a quantity of this platform's record that the code no longer computes moved too
        lines = differences(mine, {k: v for k, v in quantities.items() if k in mine}, exact=True)
        rest = {k: v for k, v in quantities.items() if k not in mine}
        judged = {k: v for k, v in rest.items() if k in reference}
        lines += differences({k: reference[k] for k in judged}, judged,
                             exact=ELSEWHERE[block] == "exact")
        moved[block], compared[block] = lines, len(mine) + len(judged)
        unrecorded[block] = sorted(set(rest) - set(judged))
    return Check(experiment, saved.numerics, experiments_module(experiment).NUMERICS, own is not None,
                 moved, compared, unrecorded, [r.describe() for r in saved.records])


class RecordRefused(RuntimeError):
    """The fingerprint was not recorded: recording would vouch for numbers it cannot."""


class FingerprintMoved(RecordRefused):
    """Re-recording would overwrite moved numbers under an unchanged numerics version."""


def _json(records: list[Record], experiment: str, numerics: int) -> str:
    blocks = [{"platform": r.platform, "cpu": r.cpu, "git": r.git,
               "blocks": {block: {name: {"shape": list(v.shape), "values": v.ravel().tolist()}
                                  for name, v in quantities.items()}
                          for block, quantities in r.blocks.items()}} for r in records]
    text = json.dumps({"experiment": experiment, "numerics": numerics, "records": blocks},
                      indent=1, allow_nan=True)
    # one line per list of numbers, so that a diff shows which quantity moved
    return re.sub(r"\[\s*([^\[\]{}]*?)\s*\]",
                  lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text)


def record(experiment: str) -> str:
    """Compute the experiment's fingerprint and write this platform's record; say what was done.

    Under a new numerics version this platform's record replaces every other. Under an
    unchanged one it refuses (:class:`FingerprintMoved`) when a number moved (as
    :func:`check` compares them), and (:class:`RecordRefused`) to add a record or
    quantities from a commit that is not clean: they would vouch for code that no
    commit holds."""
    from devrl.runs.provenance import git_state, uncommitted_code

    numerics = experiments_module(experiment).NUMERICS
    computed = compute(experiment)
    # the fingerprints themselves are not the code they vouch for: recording one
    # experiment's leaves the next one's commit clean
    code = [f for f in uncommitted_code() if not f.endswith("/fingerprint.json")]
    here, git = platform_tag(), {"commit": git_state()["commit"], "dirty": bool(code)}
    mine = Record(here, git, computed, cpu_model())
    records = [mine]
    if path(experiment).exists() and load(experiment).numerics == numerics:
        saved, result = load(experiment), check(experiment, computed)
        if not result.ok:
            raise FingerprintMoved(result.message())
        own = saved.own(here)
        if own is not None and not any(result.unrecorded.values()):
            return f"{experiment}: unchanged (numerics version {numerics}, this platform's record)"
        if git["dirty"] or git["commit"] is None:
            raise RecordRefused(
                f"{experiment}: not recorded: this platform's numbers of an unchanged numerics "
                f"version are recorded from a clean commit only (here {git}); commit, then record")
        records = [mine if r is own else r for r in saved.records] + ([mine] if own is None else [])
        path(experiment).write_text(_json(records, experiment, numerics) + "\n")
        return (f"{experiment}: {'added quantities to' if own else 'added'} this platform's record "
                f"(numerics version {numerics}, {describe_platform()})")
    path(experiment).write_text(_json(records, experiment, numerics) + "\n")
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
            except RecordRefused as error:
                print(f"not recorded: {error}", file=sys.stderr)
                failed += 1
            continue
        result = check(experiment)
        compared = ", ".join(f"{block} {n}" for block, n in result.compared.items())
        where = "this platform's record" if result.own else "no record for this platform"
        print(f"{experiment}: {'agrees' if result.ok else 'MOVED'} ({where}; quantities compared: "
              f"{compared})")
        for block, names in result.unrecorded.items():
            if names:
                print(f"  {result.unrecorded_message(block)}")
        if not result.ok:
            print(result.message(), file=sys.stderr)
            failed += 1
    return failed
