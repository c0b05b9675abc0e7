"""Shared fixtures: tests never write into the repository's own results, and what
one test's in-process command sets in the environment never reaches the next."""

import os

import pytest


@pytest.fixture(autouse=True)
def _isolated_results(tmp_path, monkeypatch):
    # a command run in-process sets variables its notebooks inherit (the executor):
    # a later test's subprocesses in the same worker process must not
    before = dict(os.environ)
    monkeypatch.setenv("DEVRL_RESULTS", str(tmp_path / "results"))
    monkeypatch.delenv("DEVRL_PROFILE", raising=False)
    yield
    os.environ.clear()
    os.environ.update(before)
