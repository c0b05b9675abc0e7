"""Shared fixtures: tests never write into the repository's own results, and what
one test's in-process command sets in the environment never reaches the next."""

import os

import pytest


@pytest.fixture(autouse=True)
def _isolated_results(tmp_path, monkeypatch):
    # a command run in-process sets variables its notebooks inherit (the executor,
    # strict mode): a later test's subprocesses in the same worker process must not
    before = {k: v for k, v in os.environ.items() if k.startswith("DEVRL_")}
    monkeypatch.setenv("DEVRL_RESULTS", str(tmp_path / "results"))
    monkeypatch.delenv("DEVRL_PROFILE", raising=False)
    yield
    monkeypatch.undo()
    for name in [k for k in os.environ if k.startswith("DEVRL_") and k not in before]:
        del os.environ[name]
    os.environ.update(before)
