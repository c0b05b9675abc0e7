"""Shared fixtures: tests never write into the repository's own results."""

import pytest


@pytest.fixture(autouse=True)
def _isolated_results(tmp_path, monkeypatch):
    monkeypatch.setenv("DEVRL_RESULTS", str(tmp_path / "results"))
    monkeypatch.delenv("DEVRL_PROFILE", raising=False)
