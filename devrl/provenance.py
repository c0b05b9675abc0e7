"""Where a result came from: code, packages and machine.

``code_version`` hashes the syntax trees of the modules an experiment runs,
with docstrings removed, so editing prose never invalidates a result but any
change to what the code computes does.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib
import importlib.metadata
import json
import platform
import subprocess
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("numpy", "scipy", "torch", "gymnasium", "mujoco", "pandas", "matplotlib")


def stable_hash(obj) -> str:
    """A short hash of a JSON-serialisable object, independent of key order."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return tree


def _module_files(module_name: str) -> list[Path]:
    module = importlib.import_module(module_name)
    path = Path(module.__file__)
    if path.name == "__init__.py":
        return sorted(path.parent.rglob("*.py"))
    return [path]


@functools.cache
def code_version(*module_names: str) -> str:
    """Hash of the code (not the docstrings or comments) of the given modules or packages."""
    digest = hashlib.sha256()
    for name in sorted(module_names):
        for file in _module_files(name):
            tree = _strip_docstrings(ast.parse(file.read_text(), filename=str(file)))
            digest.update(file.name.encode())
            digest.update(ast.dump(tree).encode())
    return digest.hexdigest()[:12]


def git_state() -> dict:
    """The repository's commit and whether the work tree had uncommitted changes."""
    def git(*args):
        return subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    try:
        return {"commit": git("rev-parse", "HEAD"),
                "dirty": bool(git("status", "--porcelain", "--untracked-files=no"))}
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "dirty": None}


def package_versions() -> dict:
    """Versions of Python and of the numerical packages results depend on."""
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def machine() -> dict:
    """The host a run computed on."""
    return {"platform": platform.platform(), "processor": platform.machine(),
            "node": platform.node()}
