"""What the tests' noise alone gives ACTIVE-ε (thesis eqs. 3.5-3.6).

A competence test has 10 targets, so a competence that does not change still
gives eq. 3.5 a positive cp, larger the closer it is to 0.5, and eq. 3.6 turns
that noise into a curriculum of its own. These are the references the claims
and Figures 3.4-3.5 compare ACTIVE-ε with; and where every cp is 0, the
fallback to ε = 0.02.
"""

from __future__ import annotations

import numpy as np
from scipy import stats as scipy_stats

from devrl.abcl.curriculum import active_probabilities
from devrl.runs.store import stack

#: Noise draws per log for the shares eq. 3.6 gives to noise alone.
NOISE_DRAWS = 200


def noise_cp(p, n_cp: int, targets: int) -> np.ndarray:
    """E[cp] of eq. 3.5 when nothing is learned, around competences ``p``.

    Each of the 2N tests' competences is Binomial(targets, p) / targets around the same p, so
    cp = |S1 − S2| / (2N · targets) with S1, S2 independent Binomial(N · targets, p)."""
    m = n_cp * targets
    k = np.arange(m + 1)
    pmf = scipy_stats.binom.pmf(k, m, np.asarray(p, dtype=float)[..., None])
    expected = np.einsum("...k,kl,...l->...", pmf, np.abs(k[:, None] - k[None, :]), pmf)
    return expected / (2 * n_cp * targets)


def window_competence(competence, n_cp: int) -> np.ndarray:
    """Runs × logs × ε: the mean competence over the 2N tests eq. 3.5 looks at, NaN where fewer exist."""
    out = np.full(competence.shape, np.nan)
    for k in range(2 * n_cp - 1, competence.shape[1]):
        out[:, k] = competence[:, k - 2 * n_cp + 1:k + 1].mean(1)
    return out


def noise_shares(p, beta: float, n_cp: int, targets: int, rng, draws: int = NOISE_DRAWS):
    """The probabilities eq. 3.6 gives to each ε (..., ε) when cp is the tests' noise around ``p``.

    ``p`` holds competences (..., ε); the probabilities are a Monte Carlo mean over ``draws``."""
    p = np.asarray(p, dtype=float)
    m = n_cp * targets
    s1, s2 = (rng.binomial(m, p, size=(draws, *p.shape)) for _ in range(2))
    cp = np.abs(s1 - s2) / (2 * n_cp * targets)
    return active_probabilities(cp, beta).mean(0)


def noise_share(p, beta: float, n_cp: int, targets: int, rng, draws: int = NOISE_DRAWS):
    """The probability eq. 3.6 gives to ε ≥ 0.04 (the last two ε) when cp is the tests' noise.

    The noise is around competences ``p`` (..., ε); the probability is a Monte Carlo mean."""
    return noise_shares(p, beta, n_cp, targets, rng, draws)[..., 2:].sum(-1)


def noise_window_shares(runs, rng) -> np.ndarray:
    """Runs × logs × ε: the share eq. 3.6 gives each ε in each log window on the tests' noise alone.

    The noise is around the competences the runs measured (the episodes of window k are drawn
    with the cp of log k − 1; uniform before 2N tests exist, as the code's 0.001 for every ε
    gives)."""
    config = runs[0].record["config"]
    p = window_competence(stack(runs, "competence"), config["n_cp"])
    previous = np.concatenate([np.full_like(p[:, :1], np.nan), p[:, :-1]], 1)
    shares = noise_shares(np.nan_to_num(previous), config["beta"], config["n_cp"],
                          config["test_targets"], rng)
    return np.where(np.isnan(previous[..., :1]), 1.0 / p.shape[-1], shares)


def noise_cp_curves(runs) -> np.ndarray:
    """Runs × logs × ε: the cp eq. 3.5 gets from the tests' noise alone (NaN before 2N tests).

    The noise is around the competences the runs measured."""
    config = runs[0].record["config"]
    p = window_competence(stack(runs, "competence"), config["n_cp"])
    noise = noise_cp(np.nan_to_num(p), config["n_cp"], config["test_targets"])
    return np.where(np.isnan(p), np.nan, noise)


def excess_cp(runs) -> np.ndarray:
    """Runs × logs × ε: cp minus what the tests' noise alone gives it (NaN before 2N tests)."""
    return stack(runs, "cp") - noise_cp_curves(runs)


def fallback_logs(runs) -> np.ndarray:
    """Runs × logs, True where every logged cp is 0.

    Eq. 3.6 is then undefined and the sampler falls back to ε = 0.02 (the original code's choice)
    for the next window's episodes: every ε succeeded (or failed) alike in the last 2N tests."""
    return (stack(runs, "cp") == 0).all(-1)
