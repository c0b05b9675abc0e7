"""Curves derived from stored CLIC runs, as the thesis plots them (§4.5)."""

from __future__ import annotations

import numpy as np

from devrl.book.plotting import log_steps
from devrl.clic.layouts import get_layout
from devrl.runs.store import stack
from devrl.verdicts.stats import area_under_curve, at_least


def global_competence(runs) -> np.ndarray:
    """C(k) per seed (seeds × logs): mean competence over the learner's controllable objects."""
    mask = controllable(runs)
    return np.stack([r.curves["competence"][:, mask].mean(1) for r in runs])


def steps_of(runs) -> np.ndarray:
    """The log steps of a configuration's runs."""
    return log_steps(runs[0].record["config"])


def controllable(runs) -> np.ndarray:
    """The learner-controllable mask of a configuration's environment."""
    return np.array(get_layout(runs[0].record["config"]["environment"]).controllable)


def area(runs, values=None) -> np.ndarray:
    """Per seed, the area under C(k) divided by the run length: mean C(k) over the run."""
    values = global_competence(runs) if values is None else values
    return area_under_curve(values, steps_of(runs))


def final(values: np.ndarray, fraction: float = 0.1) -> np.ndarray:
    """Per seed, the mean of the last ``fraction`` of the logs (last axis 1)."""
    n = max(1, int(round(values.shape[1] * fraction)))
    return values[:, -n:].mean(1)


def first_reach(values: np.ndarray, threshold: float) -> np.ndarray:
    """Per seed (and object), the first log index where ``values`` reaches ``threshold``.

    ``values`` is seeds × logs [× objects]; reaching is :func:`devrl.verdicts.stats.at_least`;
    the index is the number of logs if never."""
    reached = at_least(values, threshold)
    return np.where(reached.any(1), reached.argmax(1), values.shape[1])


#: Where Figure 4.5's learning-progress bump of O1 is (§4.5.3: near 50K) and after.
START_STEPS = (25_000, 50_000, 75_000, 100_000, 200_000)


def o1_timing(settings: dict[str, list], column: str, steps=START_STEPS) -> list[dict]:
    """Rows showing which setting reproduces Figure 4.5's timing: each one's median C_k(O1) at ``steps``.

    For each setting (``{label: E1/CLIC/all runs}``, the same seeds), a row holds the median over
    seeds of C_k(O1) at each of ``steps``; ``column`` names the setting."""
    rows = []
    for label, runs in settings.items():
        competence = stack(runs, "competence")[..., 0]
        logged = steps_of(runs)
        steps = [s for s in steps if s <= logged[-1]]
        at = np.searchsorted(logged, steps)
        rows.append({column: label, "seeds": len(runs),
                     **{f"C(O1) at {s // 1000}K": f"{np.median(competence[:, i]):.2f}"
                        for s, i in zip(steps, at)}})
    return rows
