"""Curves derived from stored CLIC runs, as the thesis plots them (§4.5)."""

from __future__ import annotations

import numpy as np

from devrl.clic.layouts import get_layout


def log_steps(config: dict) -> np.ndarray:
    """The learner step at which each log was taken."""
    n = config["steps"] // config["log_every"]
    return config["log_every"] * np.arange(1, n + 1)


def global_competence(runs) -> np.ndarray:
    """C(k) per seed (seeds × logs): mean competence over the learner's controllable objects."""
    controllable = np.array(get_layout(runs[0].record["config"]["environment"]).controllable)
    return np.stack([r.curves["competence"][:, controllable].mean(1) for r in runs])


def per_object(runs, curve: str) -> np.ndarray:
    """A per-object curve of every seed: seeds × logs × objects."""
    return np.stack([r.curves[curve] for r in runs])
