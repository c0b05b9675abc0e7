"""Chapter 3's claims about Figures 3.3-3.5, tested on the regenerated runs.

The thesis speaks of "the first ~150K steps" of 500K-step runs; at a shorter
profile the same fractions of the run are used (the first 30%, the last 10%).
"""

from __future__ import annotations

import numpy as np

from devrl.abcl.figures import MEASURES, curves, episode_shares, steps_of, success
from devrl.claims import Claim, verdict_rng
from devrl.stats import area_under_curve, bootstrap_ci, bootstrap_diff_ci

EARLY, LATE = 0.3, 0.1


def _claim(figure, thesis, statistic, estimate, direction, profile, n, **kwargs) -> Claim:
    return Claim.from_estimate(estimate, chapter=3, figure=figure, thesis=thesis,
                               statistic=statistic, direction=direction, profile=profile, n=n,
                               **kwargs)


def _part(values, first: float | None = None, last: float | None = None):
    """Per run, the mean over the first or last fraction of the logs (axis 1)."""
    n = values.shape[1]
    if first is not None:
        return values[:, :max(1, int(round(n * first)))].mean(1)
    return values[:, -max(1, int(round(n * last))):].mean(1)


def _diff(a, b, statistic=np.mean):
    return bootstrap_diff_ci(a, b, statistic, rng=verdict_rng())


def claims_3_3(results, profile, measure: str = "test") -> list[Claim]:
    """Figure 3.3's claims on the success at ε = 0.02 by ``measure``."""
    success_of = {s: success(r, measure) for s, r in results.items()}
    steps = steps_of(results["baseline"])
    auc = {s: area_under_curve(v, steps) for s, v in success_of.items()}
    final = {s: _part(v, last=LATE) for s, v in success_of.items()}
    early = {s: _part(v, first=EARLY) for s, v in success_of.items()}
    n = len(auc["baseline"])
    return [
        _claim("3.3", "RANDOM-ε beats the baseline at ε = 0.02",
               "mean success over the run: RANDOM − baseline",
               _diff(auc["random"], auc["baseline"]), "greater", profile, n),
        _claim("3.3", "RANDOM-ε varies less across runs than the baseline",
               "std over runs of the final success (last 10%): RANDOM − baseline",
               _diff(final["random"], final["baseline"], np.std), "less", profile, n),
        _claim("3.3", "ACTIVE-ε beats RANDOM-ε", "mean success over the run: ACTIVE − RANDOM",
               _diff(auc["active"], auc["random"]), "greater", profile, n),
        _claim("3.3", "ACTIVE-ε progresses faster early on",
               "mean success over the first 30%: ACTIVE − RANDOM",
               _diff(early["active"], early["random"]), "greater", profile, n),
        _claim("3.3", "ACTIVE-ε reaches a higher final accuracy",
               "final success (last 10%): ACTIVE − RANDOM",
               _diff(final["active"], final["random"]), "greater", profile, n),
        _claim("3.3", "ACTIVE-ε varies less across runs than RANDOM-ε",
               "std over runs of the final success: ACTIVE − RANDOM",
               _diff(final["active"], final["random"], np.std), "less", profile, n),
    ]


def claims_3_4(results, profile) -> list[Claim]:
    runs = results["active"]
    cp, steps = curves(runs, "cp"), steps_of(runs)
    early_gap = _part(cp[..., -1] - cp[..., 0], first=EARLY)
    peak = steps[cp.argmax(1)]  # runs × ε: step of each ε's largest cp
    n = len(runs)
    return [
        _claim("3.4", "early on, low precisions progress faster than ε = 0.02",
               "mean cp over the first 30%: ε = 0.05 − ε = 0.02",
               bootstrap_ci(early_gap, rng=verdict_rng()), "greater", profile, n),
        _claim("3.4", "ε = 0.02 keeps progressing after the low precisions plateau",
               "step of the largest cp: ε = 0.02 − ε = 0.05",
               bootstrap_ci(peak[:, 0] - peak[:, -1], rng=verdict_rng()), "greater", profile, n),
    ]


def claims_3_5(results, profile) -> list[Claim]:
    runs = results["active"]
    shares = episode_shares(runs)
    n = len(runs)
    return [
        _claim("3.5", "at first, large ε are sampled most",
               "share of episodes with ε ≥ 0.04, first 30% (> 0.5)",
               bootstrap_ci(_part(shares[..., 2:].sum(-1), first=EARLY), rng=verdict_rng()),
               "greater", profile, n, threshold=0.5),
        _claim("3.5", "by the end ε = 0.02 is sampled almost exclusively",
               "share of episodes with ε = 0.02, last 10% (> 0.8)",
               bootstrap_ci(_part(shares[..., 0], last=LATE), rng=verdict_rng()), "greater",
               profile, n, threshold=0.8),
    ]


def sensitivity(results, profile):
    """The verdicts of Figure 3.3's claims under each measure of the success
    (the deviation that could move them): one row per claim."""
    verdicts = {m: claims_3_3(results, profile, m) for m in MEASURES}
    return [{"claim": claim.thesis, **{MEASURES[m]: verdicts[m][i].verdict for m in MEASURES}}
            for i, claim in enumerate(verdicts["test"])]
