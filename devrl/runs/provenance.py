"""Where a result came from: commit, packages and machine.

A run's record names the commit that computed it and whether the code then
differed from that commit (``dirty``): the code is the library ``devrl/`` and
the files that pin what it runs on (``requirements.txt``, ``pyproject.toml``).
Changes elsewhere (notebooks, the book, results, tests) compute no number.
The code a process runs is the tree as it was when the process first planned
a computation (:func:`code_at_start`, moments after it imported the code): an
edit made while a long batch runs changes neither its numbers nor its records.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import json
import platform
import subprocess
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("numpy", "scipy", "torch", "gymnasium", "mujoco", "pandas", "matplotlib")
#: What computes the numbers: a change here, committed or not, is a change of code.
CODE_PATHS = ("devrl", "requirements.txt", "pyproject.toml")


def stable_hash(obj) -> str:
    """A short hash of a JSON-serialisable object, independent of key order."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def git(root: Path, *args: str) -> str:
    """``git args`` run in the checkout at ``root``: its output (CalledProcessError if it fails)."""
    return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                          check=True).stdout


def _git(*args) -> str:
    return git(REPO_ROOT, *args).strip()


def uncommitted_code() -> list[str]:
    """The code files (:data:`CODE_PATHS`) that differ from the commit, new ones included."""
    lines = _git("status", "--porcelain", "--untracked-files=all", "--", *CODE_PATHS)
    return [line[3:] for line in lines.splitlines()]


def git_state() -> dict:
    """The repository's commit and whether the code differed from it."""
    try:
        return {"commit": _git("rev-parse", "HEAD"), "dirty": bool(uncommitted_code())}
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "dirty": None}


def commit_exists(commit: str) -> bool:
    """Whether ``commit`` is a commit of this repository's history."""
    try:
        return _git("cat-file", "-t", commit) == "commit"
    except (OSError, subprocess.CalledProcessError):
        return False


def package_versions() -> dict[str, str | None]:
    """Versions of Python and of the numerical packages results depend on."""
    versions: dict[str, str | None] = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def cpu_model(cpuinfo: Path = Path("/proc/cpuinfo")) -> str | None:
    """The CPU's model name (Linux's ``cpuinfo``, else what ``platform`` knows)."""
    try:
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def torch_cpu_capability() -> str:
    """The instruction set torch's CPU kernels dispatch to (AVX2, AVX512, …).

    With the CPU, it decides a run's rounding, so it is what another machine must
    match to give a stored run's numbers bit for bit."""
    import torch

    return torch.backends.cpu.get_cpu_capability()


def machine() -> dict:
    """The host a run computed on."""
    return {"platform": platform.platform(), "processor": platform.machine(),
            "node": platform.node(), "cpu": cpu_model(),
            "torch_cpu_capability": torch_cpu_capability()}


@functools.cache
def code_at_start() -> dict:
    """:func:`git_state` when this process first asked, with the uncommitted code files then (``changed``).

    ``devrl.runs.store`` asks when it first plans a computation."""
    state = git_state()
    try:
        changed = uncommitted_code()
    except (OSError, subprocess.CalledProcessError):
        changed = []
    return {**state, "changed": changed}
