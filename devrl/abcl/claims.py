"""Chapter 3's claims about Figures 3.3-3.5, tested on the regenerated runs.

Each claim is judged at the thesis' own steps (§3.3.3): "the first 150K steps",
"after about 150K steps" and "in the end" of its runs, taken as the last 50,000
of the 500,000 steps the code ran (the thesis states no run length). A claim
about steps a profile's runs do not reach is not testable at that profile.

The three strategies' runs of one index share their seed (the same initial
networks, the same first targets): strategies are compared run by run, with
paired t intervals of the differences, and variances with the Pitman–Morgan
interval of paired standard deviations (:mod:`devrl.verdicts.stats`).

Competence progress is mostly the binomial noise of 10 test episodes: a
competence that does not change still gives eq. 3.5 a positive value, larger
the closer it is to 0.5. The claims on cp subtract that noise
(:func:`noise_cp`), and the claim on which ε ACTIVE-ε samples compares with
the shares eq. 3.6 gives to that noise alone (:func:`noise_share`).
"""

from __future__ import annotations

import functools

import numpy as np

from devrl.abcl.analysis import MEASURES, episode_shares, steps_of, success
from devrl.abcl.experiments import SENSITIVITY_LABELS
from devrl.abcl.noise import NOISE_DRAWS, excess_cp, noise_window_shares
from devrl.runs.store import stack
from devrl.runs.validation import check_choice
from devrl.verdicts.claims import Claim
from devrl.verdicts.estimates import interval, verdict_rng
from devrl.verdicts.sensitivity import (
    SensitivityRow,
    reading_rows,
    setting_rows,
)

#: The thesis' time points (§3.3.3), in training steps.
EARLY_END, THESIS_STEPS, END_START = 150_000, 500_000, 450_000


#: A claim of this chapter, from keywords (:meth:`Claim.from_estimate`).
_claim = functools.partial(Claim.from_estimate, chapter=3)


def _testable(figure, thesis, statistic, steps, needs, profile) -> Claim | None:
    """The not-testable claim when the runs end before step ``needs``, else None."""
    if steps[-1] < needs:
        return Claim.untestable(chapter=3, figure=figure, thesis=thesis, statistic=statistic,
                                profile=profile, needs=needs, reached=int(steps[-1]))
    return None


def window_mean(values, steps, start: int, end: int) -> np.ndarray:
    """Per run, the mean of the logs taken in (start, end] (axis 1), NaN logs left out."""
    inside = (steps > start) & (steps <= end)
    if not inside.any():
        raise ValueError(f"no log in ({start:,}, {end:,}]")
    return np.nanmean(values[:, inside], 1)


def _paired(a, b):
    """Success rates of paired runs: their paired t interval."""
    return interval("paired_t", a, b)


#: Figure 3.3's "beats": the success averaged over the whole run (this page's
#: claims: the curves the figure shows, all of them) or in the end only.
BEATS = {"run": ("over 500K steps", (0, THESIS_STEPS)),
         "end": ("in the end (450K-500K)", (END_START, THESIS_STEPS))}


def claims_3_3(results, profile, measure: str = "test", beats: str = "run") -> list[Claim]:
    """Figure 3.3's claims on the success at ε = 0.02 by ``measure``.

    Each "beats" is read over the window ``beats`` (:data:`BEATS`)."""
    rate = {s: success(r, measure) for s, r in results.items()}
    steps = steps_of(results["baseline"])
    n = len(rate["baseline"])
    over, window = BEATS[check_choice("beats", beats, BEATS)]
    specs = [
        ("RANDOM-ε beats the baseline at ε = 0.02", f"mean success {over}: RANDOM − baseline",
         ("random", "baseline"), window, "mean", "greater"),
        ("RANDOM-ε varies less across runs than the baseline",
         "sd over runs of the success in the end (450K-500K): RANDOM / baseline",
         ("random", "baseline"), (END_START, THESIS_STEPS), "sd", "less"),
        ("ACTIVE-ε beats RANDOM-ε", f"mean success {over}: ACTIVE − RANDOM",
         ("active", "random"), window, "mean", "greater"),
        ("ACTIVE-ε progresses faster early on", "mean success over the first 150K: ACTIVE − RANDOM",
         ("active", "random"), (0, EARLY_END), "mean", "greater"),
        ("ACTIVE-ε reaches a higher final accuracy",
         "success in the end (450K-500K): ACTIVE − RANDOM",
         ("active", "random"), (END_START, THESIS_STEPS), "mean", "greater"),
        ("ACTIVE-ε varies less across runs than RANDOM-ε",
         "sd over runs of the success in the end: ACTIVE / RANDOM",
         ("active", "random"), (END_START, THESIS_STEPS), "sd", "less"),
    ]
    claims = []
    for thesis, statistic, (a, b), (start, end), kind, direction in specs:
        untestable = _testable("3.3", thesis, statistic, steps, end, profile)
        if untestable:
            claims.append(untestable)
            continue
        x, y = window_mean(rate[a], steps, start, end), window_mean(rate[b], steps, start, end)
        if kind == "mean":
            estimate, note = _paired(x, y)
            claims.append(_claim(figure="3.3", thesis=thesis, statistic=statistic, found=(estimate, note),
                                 direction=direction, profile=profile, n=n))
        else:
            estimate, note = interval("paired_sd_ratio", x, y, unit="paired seeds")
            claims.append(_claim(figure="3.3", thesis=thesis, statistic=statistic, found=(estimate, note),
                                 direction=direction, profile=profile, n=n, threshold=1.0))
    return claims


#: Figure 3.4's quantity: cp minus what the tests' noise alone gives it (this page's
#: claims), or the logged cp as the figure plots it.
CP_QUANTITIES = {"beyond noise": "cp beyond the tests' noise", "raw": "cp as plotted"}
#: Figure 3.5's "sampled most during the first 150K": the window shares against what
#: eq. 3.6 gives the tests' noise (this page's claim), or the caption's share since
#: the start, at 150K, against one half.
EARLY_SHARES = {"beyond noise": "against eq. 3.6 on noise", "cumulative": "since the start (> 0.5)"}


def claims_3_4(results, profile, quantity: str = "beyond noise") -> list[Claim]:
    """Figure 3.4's claims on the cp of ``quantity`` (:data:`CP_QUANTITIES`)."""
    runs = results["active"]
    steps, n = steps_of(runs), len(runs)
    claims = []
    what = CP_QUANTITIES[check_choice("quantity", quantity, CP_QUANTITIES)]
    specs = [("early on, low precisions progress faster than ε = 0.02",
              f"{what}, first 150K: ε = 0.05 − ε = 0.02", (0, EARLY_END), -1, 0),
             ("after about 150K steps ε = 0.02 keeps progressing while low precisions plateau",
              f"{what}, 150K-500K: ε = 0.02 − ε = 0.05", (EARLY_END, THESIS_STEPS), 0, -1)]
    excess = excess_cp(runs) if quantity == "beyond noise" else stack(runs, "cp")
    for thesis, statistic, (start, end), high, low in specs:
        untestable = _testable("3.4", thesis, statistic, steps, end, profile)
        if untestable:
            claims.append(untestable)
            continue
        gap = window_mean(excess[..., high] - excess[..., low], steps, start, end)
        estimate, note = interval("t", gap)
        claims.append(_claim(figure="3.4", thesis=thesis, statistic=statistic,
                             found=(estimate, f"{note} of the per-run gap"), direction="greater",
                             profile=profile, n=n))
    return claims


def claims_3_5(results, profile, early: str = "beyond noise") -> list[Claim]:
    """Figure 3.5's claims, the first read as ``early`` (:data:`EARLY_SHARES`)."""
    runs = results["active"]
    steps, n = steps_of(runs), len(runs)
    shares = episode_shares(runs)
    claims = []
    thesis = "during the first 150K steps, large ε (low accuracy) are sampled most"
    statistic = ("share of episodes with ε ≥ 0.04, first 150K: ACTIVE − eq. 3.6 on noise alone"
                 if check_choice("early", early, EARLY_SHARES) == "beyond noise" else
                 "share of episodes with ε ≥ 0.04 since the start, at 150K (> 0.5)")
    untestable = _testable("3.5", thesis, statistic, steps, EARLY_END, profile)
    if untestable:
        claims.append(untestable)
    elif early == "cumulative":
        at = np.searchsorted(steps, EARLY_END)
        since = episode_shares(runs, cumulative=True)[:, at, 2:].sum(-1)
        estimate, note = interval("t", since, support=(0.0, 1.0))
        claims.append(_claim(figure="3.5", thesis=thesis, statistic=statistic, found=(estimate, note),
                             direction="greater", profile=profile, n=n, threshold=0.5))
    else:
        null = noise_window_shares(runs, verdict_rng())[..., 2:].sum(-1)
        observed = shares[..., 2:].sum(-1)
        estimate, note = interval("t", window_mean(observed - null, steps, 0, EARLY_END),
                                  support=(-1.0, 1.0))
        claims.append(_claim(figure="3.5", thesis=thesis, statistic=statistic,
                             found=(estimate, f"{note}; the null from {NOISE_DRAWS} noise draws per log"),
                             direction="greater", profile=profile, n=n))
    thesis = "ε = 0.02, sampled in the end, is still making progress"
    statistic = "cp beyond the tests' noise of ε = 0.02 in the end (450K-500K) (> 0)"
    untestable = _testable("3.5", thesis, statistic, steps, THESIS_STEPS, profile)
    if untestable:
        claims.append(untestable)
    else:
        estimate, note = interval("t", window_mean(excess_cp(runs)[..., 0], steps, END_START,
                                                   THESIS_STEPS))
        claims.append(_claim(figure="3.5", thesis=thesis, statistic=statistic, found=(estimate, note),
                             direction="greater", profile=profile, n=n))
    thesis = "in the end ε = 0.02 is sampled almost exclusively"
    statistic = "share of episodes with ε = 0.02 in the end (450K-500K) (> 0.8)"
    untestable = _testable("3.5", thesis, statistic, steps, THESIS_STEPS, profile)
    if untestable:
        return claims + [untestable]
    estimate, note = interval("t", window_mean(shares[..., 0], steps, END_START,
                                                       THESIS_STEPS), support=(0.0, 1.0))
    claims.append(_claim(figure="3.5", thesis=thesis, statistic=statistic, found=(estimate, note),
                         direction="greater", profile=profile, n=n, threshold=0.8))
    return claims


def all_claims(results, profile, measure: str = "test") -> list[Claim]:
    """Every claim of Figures 3.3-3.5, Figure 3.3's on the success by ``measure``."""
    return (claims_3_3(results, profile, measure) + claims_3_4(results, profile)
            + claims_3_5(results, profile))


def sensitivity(results, variants, profile) -> list[SensitivityRow]:
    """The verdicts the deviations could move, under this page's default and under the other value.

    These are Figure 3.3's claims under each measure of the success (both recorded in every run, so
    on all the runs: another reading), its "beats" in the end, and the two together; Figure 3.4's
    claims on the cp as plotted and Figure 3.5's first claim on the share since the start (other
    readings too); then every claim under each of ``variants``
    (:func:`devrl.abcl.experiments.sensitivity_results`), on its runs' seeds, the book's runs of
    the same seeds standing for the default."""
    default, other = (claims_3_3(results, profile, m) for m in MEASURES)
    rows = reading_rows(f"Figure 3.3's success by the {MEASURES['test']} → "
                      f"{MEASURES['evaluation']}", zip(default, other))
    rows += reading_rows(f"Figure 3.3's “beats” {BEATS['run'][0]} → {BEATS['end'][0]}",
                       [(a, b) for a, b in zip(default, claims_3_3(results, profile, beats="end"))
                        if "beats" in a.thesis])
    both = claims_3_3(results, profile, "evaluation", beats="end")
    rows += reading_rows(f"Figure 3.3's success by the {MEASURES['evaluation']} and "
                       f"“beats” {BEATS['end'][0]}",
                       [(a, b) for a, b in zip(default, both) if "beats" in a.thesis])
    rows += reading_rows(f"Figure 3.4's {CP_QUANTITIES['beyond noise']} → "
                       f"{CP_QUANTITIES['raw']}",
                       zip(claims_3_4(results, profile), claims_3_4(results, profile, "raw")))
    rows += reading_rows(f"Figure 3.5's early share {EARLY_SHARES['beyond noise']} → "
                       f"{EARLY_SHARES['cumulative']}",
                       zip(claims_3_5(results, profile)[:1],
                           claims_3_5(results, profile, "cumulative")[:1]))
    for deviation, runs in variants.items():
        seeds = len(next(iter(runs.values())))
        book_runs = {s: r[:seeds] for s, r in results.items()}
        rows += setting_rows(SENSITIVITY_LABELS[deviation],
                           zip(all_claims(book_runs, profile), all_claims(runs, profile)))
    return rows
