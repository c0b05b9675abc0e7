"""Curricula over the accuracy ε (thesis §3.3.2, eqs. 3.5-3.6).

- baseline: always ε = 0.02;
- RANDOM-ε: ε uniform over E at each episode start;
- ACTIVE-ε: every 1000 steps the target actor is tested on 10 targets with each
  ε, giving competences c_i; the competence progress
  cp_i = |Σ_{last N} c_i − Σ_{previous N} c_i| / (2N), N = 3 (eq. 3.5), and
  P(ε_i) = cp_i^β / Σ_k cp_k^β, β = 4 (eq. 3.6).
"""

from __future__ import annotations

import numpy as np

STRATEGIES = ("baseline", "random", "active")
#: cp of every ε before 2N tests exist (original code): uniform sampling.
CP_BEFORE_HISTORY = 0.001


def competence_progress(competences: np.ndarray, n: int = 3) -> np.ndarray:
    """The competence progress of each ε (eq. 3.5) on a history of tests (..., tests, ε).

    It is |Σ last n − Σ previous n| / 2n, and ``CP_BEFORE_HISTORY`` for every ε while fewer than
    2n tests exist."""
    competences = np.asarray(competences, dtype=float)
    if competences.shape[-2] < 2 * n:
        return np.full(competences.shape[:-2] + competences.shape[-1:], CP_BEFORE_HISTORY)
    last = competences[..., -n:, :].sum(-2)
    previous = competences[..., -2 * n:-n, :].sum(-2)
    return np.abs(last - previous) / (2 * n)


def active_probabilities(cp: np.ndarray, beta: float = 4.0, mixing: float = 0.0) -> np.ndarray:
    """Eq. 3.6, P(ε_i) ∝ cp_i^β, mixed with the uniform distribution by ``mixing``.

    Where every cp_i^β is 0 the original code picked the first (most precise)
    ε, 0.02; that is kept here.
    """
    powered = np.asarray(cp, dtype=float) ** beta
    total = powered.sum(-1, keepdims=True)
    fallback = np.zeros_like(powered)
    fallback[..., 0] = 1.0
    proportional = np.where(total > 0, powered / np.where(total > 0, total, 1.0), fallback)
    return (1 - mixing) * proportional + mixing / powered.shape[-1]


def strategy_probabilities(strategy: str, cp: np.ndarray, n_eps: int, beta: float,
                           mixing: float) -> np.ndarray:
    """The distribution over ε a strategy draws an episode's accuracy from."""
    if strategy == "baseline":
        p = np.zeros(n_eps)
        p[0] = 1.0
        return p
    if strategy == "random":
        return np.full(n_eps, 1.0 / n_eps)
    return active_probabilities(cp, beta, mixing)
