"""Chapter 2's claims about Figures 2.3-2.7, tested on the regenerated trials.

Each statistic is bootstrapped over trials. "Discovery" is the step of a
trial's first rewarded placement (the run length if none); "the crossing" is
the first step after the switch where the share of correct placements since
the switch reaches 0.5 (the OPPOSITE phase's length if never).
"""

from __future__ import annotations

import numpy as np

from devrl.claims import Claim, verdict_rng
from devrl.gaze.experiments import FIGURES, parse_name
from devrl.gaze.figures import (BIN_WIDTH, accumulated_placements, accumulated_reward,
                                correct_share_after_switch, stacked, term_shares)
from devrl.gaze.planning import TERMS
from devrl.stats import bootstrap_ci, bootstrap_contrast_ci

EARLY, LATE = 0.1, 0.25


def _claim(figure, thesis, statistic, estimate, direction, profile, n, **kwargs) -> Claim:
    return Claim.from_estimate(estimate, chapter=2, figure=figure, thesis=thesis,
                               statistic=statistic, direction=direction, profile=profile, n=n,
                               **kwargs)


def _contrast(groups, weights, statistic=np.mean):
    return bootstrap_contrast_ci(groups, weights, statistic=statistic, rng=verdict_rng())


def _diff(a, b, statistic=np.mean):
    return _contrast((a, b), (1, -1), statistic)


def discovery_step(runs) -> np.ndarray:
    rewarded = stacked(runs, "reward") > 0
    return np.where(rewarded.any(1), rewarded.argmax(1) + 1, rewarded.shape[1]).astype(float)


def crossing_step(runs) -> np.ndarray:
    share = correct_share_after_switch(runs)
    reached = np.nan_to_num(share, nan=0.0) >= 0.5
    return np.where(reached.any(1), reached.argmax(1) + 1, share.shape[1]).astype(float)


def _final(values) -> np.ndarray:
    return values[:, -1].astype(float)


def _pick(names, **wanted):
    return [n for n in names if all(parse_name(n)[k] == v for k, v in wanted.items())]


def _pooled(results, names, measure) -> np.ndarray:
    return np.concatenate([measure(results[n]) for n in names])


def claims_2_3(results, profile) -> list[Claim]:
    names = FIGURES["2.3"]
    with_tutor, without = _pick(names, mu=1.0), _pick(names, mu=0.0)
    best, others = "ANY/R100/mu1/nu10", [n for n in names if n != "ANY/R100/mu1/nu10"]
    final = {n: _final(accumulated_reward(results[n])) for n in names}
    runner_up = max(others, key=lambda n: final[n].mean())
    n = len(results[best])
    return [
        _claim("2.3", "with the tutor (μ = 1) the task is discovered faster than without",
               "step of the first reward, pooled over ν: μ = 1 − μ = 0",
               _diff(_pooled(results, with_tutor, discovery_step),
                     _pooled(results, without, discovery_step)), "less", profile, n),
        _claim("2.3", "the best combination is μ = 1, ν = 10",
               f"final accumulated reward: [μ=1, ν=10] − the best other ({runner_up})",
               _diff(final[best], final[runner_up]), "greater", profile, n),
    ]


def claims_2_4(results, profile) -> list[Claim]:
    names = FIGURES["2.4"]
    final = {n: _final(accumulated_reward(results[n])) for n in names}
    up_to_10 = np.concatenate([final[n] for n in names if parse_name(n)["nu"] <= 10])
    middle = ((up_to_10 >= BIN_WIDTH) & (up_to_10 < 4 * BIN_WIDTH)).astype(float)
    best = "ANY/R100/mu1/nu10"
    runner_up = max((m for m in names if m != best), key=lambda m: final[m].mean())
    n = len(results[best])
    return [
        _claim("2.4", "outcomes are bimodal for ν ≤ 10: few trials end between 1000 and 4000",
               "share of trials (ν ≤ 10) with a final reward in [1000, 4000) (< 0.2)",
               bootstrap_ci(middle, rng=verdict_rng()), "less", profile, len(middle),
               threshold=0.2),
        _claim("2.4", "ν = 10 gives the best mean final reward",
               f"final reward: ν = 10 − the best other ν ({runner_up})",
               _diff(final[best], final[runner_up]), "greater", profile, n),
        _claim("2.4", "ν = 10 is the most consistent", "std over trials of the final reward: "
               "ν = 10 − the mean std of the other ν ≤ 10", _contrast(
                   [final[best]] + [final[m] for m in names if m != best
                                    and parse_name(m)["nu"] <= 10],
                   [1] + [-1 / 6] * 6, np.std), "less", profile, n),
        _claim("2.4", "performance drops for large ν", "final reward: ν = 20 − ν = 10",
               _diff(final["ANY/R100/mu1/nu20"], final[best]), "less", profile, n),
    ]


def _share(results, name, term, first=None, last=None) -> np.ndarray:
    """Per trial, the mean share of ``term`` over the first or last fraction of steps."""
    shares = term_shares(results[name])[..., TERMS.index(term)]
    steps = shares.shape[1]
    if first is not None:
        return shares[:, :max(1, int(steps * first))].mean(1)
    if last is not None:
        return shares[:, -max(1, int(steps * last)):].mean(1)
    return shares.mean(1)


def claims_2_5(results, profile) -> list[Claim]:
    low, high = "ANY/R100/mu1/nu0.1", "ANY/R100/mu1/nu10"
    n = len(results[low])
    ci = lambda x: bootstrap_ci(x, rng=verdict_rng())  # noqa: E731
    return [
        _claim("2.5", "with ν = 0.1 the gaze term dominates throughout",
               "ν = 0.1: mean share of the gaze term over the run (> 0.5)",
               ci(_share(results, low, "gaze")), "greater", profile, n, threshold=0.5),
        _claim("2.5", "with ν = 10 novelty dominates at first",
               "ν = 10: share of novelty over the first 10% of steps (> 0.5)",
               ci(_share(results, high, "novelty", first=EARLY)), "greater", profile, n,
               threshold=0.5),
        _claim("2.5", "with ν = 10 the environment reward then takes over",
               "ν = 10, last 25% of steps: share of reward − share of novelty",
               ci(_share(results, high, "reward", last=LATE)
                  - _share(results, high, "novelty", last=LATE)), "greater", profile, n),
        _claim("2.5", "with ν = 10 the gaze term stays moderate",
               "ν = 10: mean share of the gaze term over the run (< 0.5)",
               ci(_share(results, high, "gaze")), "less", profile, n, threshold=0.5),
    ]


def claims_2_6(results, profile) -> list[Claim]:
    names = FIGURES["2.6"]
    final = {n: _final(accumulated_placements(results[n])) for n in names}
    n = len(results[names[0]])
    pooled = lambda mu: np.concatenate([final[m] for m in _pick(names, mu=mu)])  # noqa: E731
    five = "ANY/R0/mu1/nu5"
    claims = [
        _claim("2.6", "without reward the tutor makes the task happen (μ = 1 ≫ μ = 0)",
               "final placements ×100, pooled over ν: μ = 1 − μ = 0",
               _diff(pooled(1.0), pooled(0.0)), "greater", profile, n),
    ]
    for other in ("ANY/R0/mu1/nu1", "ANY/R0/mu1/nu10"):
        claims.append(_claim(
            "2.6", f"[ν = 5, μ = 1] beats [{_short(other)}]",
            f"median final placements ×100: [ν=5, μ=1] − [{_short(other)}]",
            _diff(final[five], final[other], np.median), "greater", profile, n))
    if "ANY/R100/mu1/nu5" in results:
        rewarded = _final(accumulated_placements(results["ANY/R100/mu1/nu5"]))
        claims.append(_claim("2.6", "reward-free learning places fewer blocks than with reward",
                             "final placements ×100, ν = 5, μ = 1: R = 0 − R = 100",
                             _diff(final[five], rewarded), "less", profile, n))
    return claims


def _short(name: str) -> str:
    parsed = parse_name(name)
    return f"ν={parsed['nu']:g}, μ={parsed['mu']:g}"


def claims_2_7(results, profile) -> list[Claim]:
    names = FIGURES["2.7"]
    crossing = {n: crossing_step(results[n]) for n in names}
    pooled = lambda **k: np.concatenate([crossing[m] for m in _pick(names, **k)])  # noqa: E731
    n = len(results[names[0]])
    return [
        _claim("2.7", "R = 0 reacts faster to the switch than R = 100",
               "steps after the switch to 50% correct, pooled over ν: R = 0 − R = 100",
               _diff(pooled(reward=0), pooled(reward=100)), "less", profile, n),
        _claim("2.7", "a larger ν adapts faster",
               "steps to 50% correct, pooled over R: ν = 10 − ν = 1",
               _diff(pooled(nu=10.0), pooled(nu=1.0)), "less", profile, n),
        _claim("2.7", "[R = 100, ν = 10] needs about 1000 steps to do OPPOSITE more than MATCHING",
               "mean steps to 50% correct, R = 100, ν = 10 (1000 ± 500)",
               bootstrap_ci(crossing["SWITCH/R100/mu1/nu10"], rng=verdict_rng()), "equivalent",
               profile, n, threshold=1000, margin=500),
    ]
