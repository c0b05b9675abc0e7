"""Chapter 2's claims about Figures 2.3-2.7, tested on the regenerated trials.

Every claim is judged at the thesis' own steps (§2.4): the 800 steps of the
ANY trials (the final reward "at step 800", "the very beginning" as their first
80 steps, "then" as their last 200) and the 2,000 OPPOSITE steps after the
switch at step 800 of Figure 2.7; a profile whose trials are shorter makes the
claim not testable.

Trial t of every configuration draws from the same generator (the root seed and
t): configurations are compared trial by trial, with paired intervals. The
values are far from normal (a trial either finds the task or not: final
rewards and discovery steps are two-valued), so the t intervals are used as
for 0/1 outcomes, verified from 10 trials on (:data:`devrl.verdicts.stats.CALIBRATED`);
shares of trials use the exact Clopper–Pearson interval, medians the exact
sign-test interval. The crossing steps are times to an event that may never
happen within the 2,000 steps after the switch: a trial that never crosses is
censored there, never a tie, and two configurations are compared by the order
of their crossings in the pairs where it is known (:func:`devrl.verdicts.claims.first_event`).

"Discovery" is the step of a trial's first rewarded placement (800 if none);
"the crossing" is the first step after the switch at which the trial places
more blocks in the OPPOSITE box than in the other over the last 200 steps
(``measure="window"``, the reading of the thesis' "evolution of the
proportion" tested here), or since the switch (``measure="cumulative"``).
"""

from __future__ import annotations

import functools

import numpy as np

from devrl.gaze.analysis import (
    BIN_WIDTH,
    SHARE_WINDOW,
    accumulated_placements,
    accumulated_reward,
    correct_share_after_switch,
    running_share,
    term_shares,
)
from devrl.gaze.experiments import FIGURES, parse_name
from devrl.gaze.planning import TERMS
from devrl.runs.store import stack
from devrl.verdicts.claims import Claim
from devrl.verdicts.estimates import Estimate, first_event, interval, named_samples, sign
from devrl.verdicts.sensitivity import SensitivityRow, reading_rows, setting_rows
from devrl.verdicts.stats import binomial_interval, median_interval_censored

#: The thesis' time points (§2.4): steps of an ANY trial, its "very beginning",
#: the start of its last 200 steps, the windows of "throughout", and the
#: OPPOSITE phase of Figure 2.7 after the switch at step 800.
THESIS_STEPS, EARLY_END, LATE_START, WINDOW, OPPOSITE_STEPS = 800, 80, 600, 100, 2_000
#: A final reward "close to zero" and one "high": the thesis' first bin and its
#: bins from 4000 on ("few values between 1000 and 4000").
LOW, HIGH = BIN_WIDTH, 4 * BIN_WIDTH
CROSSING_MEASURES = {"window": f"last {SHARE_WINDOW} steps", "cumulative": "since the switch"}


#: A claim of this chapter, from keywords (:meth:`Claim.from_estimate`).
_claim = functools.partial(Claim.from_estimate, chapter=2)


def _paired(a, b, method="paired_t"):
    """The paired interval of a − b over trials, and its note."""
    return interval(method, a, b, unit="trials paired by generator")


def _share(hits: np.ndarray):
    """The share of True in ``hits`` and its Clopper–Pearson interval, with its note.

    The estimate carries the hits as 0/1 per trial."""
    hits = np.asarray(hits, dtype=bool)
    if not len(hits):
        return (float("nan"),) * 3, "no trial to count"
    k, n = int(hits.sum()), len(hits)
    return (Estimate.of(binomial_interval(k, n), lambda c: binomial_interval(k, n, c), "binary",
                     "Clopper–Pearson", samples=named_samples(hits)),
            f"Clopper–Pearson over {n} trials")


def _untestable(figure, thesis, statistic, profile, needs, reached) -> Claim:
    return Claim.untestable(chapter=2, figure=figure, thesis=thesis, statistic=statistic,
                            profile=profile, needs=needs, reached=reached)


def _steps(results, names) -> int:
    return results[names[0]][0].record["config"]["steps"]


def discovery_step(runs) -> np.ndarray:
    """Per trial, the step of its first rewarded placement; inf if none (censored)."""
    rewarded = stack(runs, "reward") > 0
    return np.where(rewarded.any(1), rewarded.argmax(1) + 1, np.inf)


def first_placement(runs) -> np.ndarray:
    """Per trial, the step of its first block put in a box; inf if none (censored).

    That placement is the task in the unrewarded trials of Figure 2.6."""
    placed = stack(runs, "placement") != 0
    return np.where(placed.any(1), placed.argmax(1) + 1, np.inf)


def crossing_step(runs, measure: str = "window") -> np.ndarray:
    """Per trial, steps after the switch until it does OPPOSITE more often than MATCHING.

    "More often" is by ``measure`` (:data:`CROSSING_MEASURES`); the OPPOSITE phase's length if
    never. The window measure starts once its window lies wholly after the switch."""
    switch = runs[0].record["config"]["switch_step"]
    if measure == "window":
        share = running_share(runs, SHARE_WINDOW)[:, switch:]
        share[:, :SHARE_WINDOW - 1] = np.nan
    else:
        share = correct_share_after_switch(runs)
    crossed = np.nan_to_num(share, nan=0.0) > 0.5
    return np.where(crossed.any(1), crossed.argmax(1) + 1, share.shape[1]).astype(float)


def _final(values) -> np.ndarray:
    return values[:, THESIS_STEPS - 1].astype(float)


def _nu(name: str) -> str:
    return f"ν = {parse_name(name)['nu']:g}"


def claims_2_3(results, profile) -> list[Claim]:
    names = FIGURES["2.3"]
    steps = _steps(results, names)
    claims = []
    final = {n: _final(accumulated_reward(results[n])) for n in names} if steps >= THESIS_STEPS else {}
    for nu in sorted({parse_name(n)["nu"] for n in names}):
        tutor, alone = (f"ANY/R100/mu{mu}/nu{nu:g}" for mu in (1, 0))
        specs = [("the task is discovered faster with the tutor (μ = 1) than without",
                  "share of the trial pairs whose order is known where μ = 1 finds the task "
                  "first (a trial that never does is censored at step 800)", discovery_step,
                  "first"),
                 ("the tutor's gaze leads to better policies",
                  "accumulated reward at step 800", lambda r: _final(accumulated_reward(r)),
                  "greater")]
        for thesis, statistic, measure, direction in specs:
            thesis = f"{thesis} ({_nu(tutor)})"
            statistic = (f"{statistic}, {_nu(tutor)} (> 0.5)" if direction == "first" else
                         f"{statistic}: μ = 1 − μ = 0, {_nu(tutor)}")
            if steps < THESIS_STEPS:
                claims.append(_untestable("2.3", thesis, statistic, profile, THESIS_STEPS, steps))
                continue
            a, b = measure(results[tutor]), measure(results[alone])
            if direction == "first":
                estimate, note = first_event(a, b, np.inf, "pairs of trials")
                claims.append(_claim(figure="2.3", thesis=thesis, statistic=statistic,
                                     found=(estimate, note), direction="greater", profile=profile, n=len(a),
                                     threshold=0.5))
                continue
            estimate, note = _paired(a, b)
            claims.append(_claim(figure="2.3", thesis=thesis, statistic=statistic, found=(estimate, note),
                                 direction=direction, profile=profile, n=len(a)))
    best = "ANY/R100/mu1/nu10"
    thesis = "performances are best for μ = 1, ν = 10"
    if steps < THESIS_STEPS:
        return claims + [_untestable("2.3", thesis, "accumulated reward at step 800", profile,
                                     THESIS_STEPS, steps)]
    runner_up = max((n for n in names if n != best), key=lambda n: final[n].mean())
    estimate, note = _paired(final[best], final[runner_up])
    claims.append(_claim(figure="2.3", thesis=thesis,
                         statistic="accumulated reward at step 800: [μ = 1, ν = 10] − the "
                         f"best other ({runner_up})", found=(estimate, note), direction="greater",
                         profile=profile, n=len(final[best])))
    return claims


def claims_2_4(results, profile) -> list[Claim]:
    names = FIGURES["2.4"]
    steps = _steps(results, names)
    specs = [
        ("a significant proportion of the trials for ν ≤ 10 obtains few to no reward "
         "(a remaining circle close to zero)",
         "share of the trials with ν ≤ 10 whose reward at step 800 is below 1000 (> 0.1)"),
        ("the majority of the other trials reach high end results",
         "share of the trials with ν ≤ 10 and a reward ≥ 1000 at step 800 that reach 4000 (> 0.5)"),
        ("few values between 1000 and 4000 for 0.5 ≤ ν ≤ 10",
         "share of the trials with 0.5 ≤ ν ≤ 10 whose reward at step 800 is in [1000, 4000) (< 0.2)"),
        ("ν = 10 gives the most consistent results: many high reward results",
         "share of trials reaching 4000 at step 800: ν = 10 − the best other ν"),
        ("performance drops for large ν", "accumulated reward at step 800: ν = 20 − ν = 10"),
    ]
    if steps < THESIS_STEPS:
        return [_untestable("2.4", thesis, statistic, profile, THESIS_STEPS, steps)
                for thesis, statistic in specs]
    final = {n: _final(accumulated_reward(results[n])) for n in names}
    pooled = lambda low, high: np.concatenate(  # noqa: E731
        [final[n] for n in names if low <= parse_name(n)["nu"] <= high])
    up_to_10, middle_nus = pooled(0, 10), pooled(0.5, 10)
    rewarded = up_to_10[up_to_10 >= LOW]
    high = {n: (final[n] >= HIGH).astype(float) for n in names}
    best = "ANY/R100/mu1/nu10"
    runner_up = max((n for n in names if n != best), key=lambda n: high[n].mean())
    (thesis_low, stat_low), (thesis_high, stat_high), (thesis_mid, stat_mid), \
        (thesis_best, stat_best), (thesis_drop, stat_drop) = specs
    n = len(final[best])
    return [
        _claim(figure="2.4", thesis=thesis_low, statistic=stat_low, found=_share(up_to_10 < LOW),
               direction="greater", profile=profile, n=len(up_to_10), threshold=0.1),
        _claim(figure="2.4", thesis=thesis_high, statistic=stat_high, found=_share(rewarded >= HIGH),
               direction="greater", profile=profile, n=len(rewarded), threshold=0.5),
        _claim(figure="2.4", thesis=thesis_mid, statistic=stat_mid,
               found=_share((middle_nus >= LOW) & (middle_nus < HIGH)), direction="less", profile=profile,
               n=len(middle_nus), threshold=0.2),
        _claim(figure="2.4", thesis=thesis_best, statistic=f"{stat_best} ({_nu(runner_up)})",
               found=_paired(high[best], high[runner_up]), direction="greater", profile=profile, n=n),
        _claim(figure="2.4", thesis=thesis_drop, statistic=stat_drop,
               found=_paired(final["ANY/R100/mu1/nu20"], final[best]), direction="less", profile=profile,
               n=n),
    ]


def _window_shares(runs, term: str) -> np.ndarray:
    """Trials × windows: the mean share of ``term`` in each 100-step window of the 800."""
    shares = term_shares(runs)[:, :THESIS_STEPS, TERMS.index(term)]
    return shares.reshape(len(shares), -1, WINDOW).mean(-1)


def _term_share(runs, term: str, start: int, end: int) -> np.ndarray:
    return term_shares(runs)[:, start:end, TERMS.index(term)].mean(1)


#: "Continuous" guidance (Figure 2.5): the gaze term's share never falls below this in
#: a 100-step window; the reasonable ends either side of this page's 0.05.
CONTINUOUS, CONTINUOUS_RANGE = 0.05, (0.02, 0.1)


def claims_2_5(results, profile, continuous: float = CONTINUOUS) -> list[Claim]:
    low, high = "ANY/R100/mu1/nu0.1", "ANY/R100/mu1/nu10"
    specs = [
        ("with ν = 0.1 the gaze term dominates throughout",
         "ν = 0.1, per trial: the smallest share of the gaze term over the eight 100-step "
         "windows (> 0.5)"),
        ("with ν = 0.1 the interest for the task grows",
         "ν = 0.1: share of the trials whose reward term's share differs between steps 0-200 "
         "and 600-800 in which it is larger at 600-800 (> 0.5)"),
        ("with ν = 0.1 the interest for the task stays weak",
         "ν = 0.1: share of the reward term − share of the gaze term, steps 600-800"),
        ("with ν = 10 novelty plays the main role at the very beginning",
         "ν = 10: share of novelty over the first 80 steps (> 0.5)"),
        ("with ν = 10 novelty then gives way to the environment reward when it is discovered",
         "ν = 10, trials rewarded before step 600: share of reward − share of novelty over "
         "steps 600-800"),
        ("with ν = 10 the tutor's guidance has a moderate intensity",
         "ν = 10: share of the gaze term over the 800 steps (in [0.05, 0.5])"),
        ("with ν = 10 the tutor's guidance is continuous",
         "ν = 10, per trial: the smallest share of the gaze term over the eight 100-step "
         f"windows (> {continuous:g})"),
    ]
    steps = _steps(results, [low])
    if steps < THESIS_STEPS:
        return [_untestable("2.5", thesis, statistic, profile, THESIS_STEPS, steps)
                for thesis, statistic in specs]
    found = discovery_step(results[high]) <= LATE_START
    late = (_term_share(results[high], "reward", LATE_START, THESIS_STEPS)
            - _term_share(results[high], "novelty", LATE_START, THESIS_STEPS))[found]
    values = [
        (_window_shares(results[low], "gaze").min(1), "greater", dict(threshold=0.5)),
        ((_term_share(results[low], "reward", LATE_START, THESIS_STEPS),
          _term_share(results[low], "reward", 0, THESIS_STEPS - LATE_START)), "greater",
         dict(threshold=0.5)),
        (_term_share(results[low], "reward", LATE_START, THESIS_STEPS)
         - _term_share(results[low], "gaze", LATE_START, THESIS_STEPS), "less", {}),
        (_term_share(results[high], "novelty", 0, EARLY_END), "greater", dict(threshold=0.5)),
        (late, "greater", {}),
        (_term_share(results[high], "gaze", 0, THESIS_STEPS), "equivalent",
         dict(threshold=0.275, margin=0.225)),
        (_window_shares(results[high], "gaze").min(1), "greater", dict(threshold=continuous)),
    ]
    claims = []
    for (thesis, statistic), (x, direction, bounds) in zip(specs, values):
        if isinstance(x, tuple):  # paired values mostly equal: the sign test
            estimate, note = sign(x[0], x[1], "trials")
            x = x[0]
        else:
            estimate, note = interval("t", x, unit="trials")
        if x is late:
            note += f" (the {found.sum()} of {len(found)} that found the task by step 600)"
        claims.append(_claim(figure="2.5", thesis=thesis, statistic=statistic, found=(estimate, note),
                             direction=direction, profile=profile, n=len(x), **bounds))
    return claims


def claims_2_6(results, profile, nu_reward: float = 5) -> list[Claim]:
    """Figure 2.6's claims, the comparison with the rewarded agent at ν = ``nu_reward``.

    The thesis' figure shows ν = 5; ν = 1 and 10 are as reasonable readings."""
    names = FIGURES["2.6"]
    steps = _steps(results, names)
    five = "ANY/R0/mu1/nu5"
    specs = [(f"without reward, the tutor makes the task happen regularly (μ = 1 ≫ μ = 0, {_nu(n)})",
              f"blocks put in boxes ×100 by step 800: μ = 1 − μ = 0, {_nu(n)}", "greater")
             for n in _pick(names, mu=1.0)]
    specs += [(f"[ν = 5, μ = 1] performs better than [{_short(other)}] (non-overlapping IQRs)",
               f"blocks put in boxes ×100 by step 800, median paired difference: [ν = 5, μ = 1] − "
               f"[{_short(other)}]", "greater") for other in ("ANY/R0/mu1/nu1", "ANY/R0/mu1/nu10")]
    unrewarded, rewarded = f"ANY/R0/mu1/nu{nu_reward:g}", f"ANY/R100/mu1/nu{nu_reward:g}"
    if rewarded in results:
        specs.append(("learning without external reward remains less efficient than with it",
                      f"blocks put in boxes ×100 by step 800, ν = {nu_reward:g}, μ = 1: "
                      "R = 0 − R = 100", "less"))
    earlier = [(f"with a tutor, the task is discovered earlier without reward ({_nu(n)})",
                "share of the trial pairs whose order is known where μ = 1 puts a block in a box "
                f"first (a trial that never does is censored at step 800), {_nu(n)} (> 0.5)")
               for n in _pick(names, mu=1.0)]
    twins = [(n, n.replace("/R0/", "/R100/")) for n in _pick(names, mu=1.0)
             if n.replace("/R0/", "/R100/") in results]
    spread = [(f"far less uncertainty in the end-results without external reward ({_nu(n)})",
               "share of the trial pairs whose deviations from their configuration's median "
               f"differ in which R = 100's is larger, blocks in boxes ×100 at step 800, {_nu(n)}, "
               "μ = 1 (> 0.5)") for n, _ in twins]
    if steps < THESIS_STEPS:
        return [_untestable("2.6", thesis, statistic, profile, THESIS_STEPS, steps)
                for thesis, statistic, *_ in specs + earlier + spread]
    final = {n: _final(accumulated_placements(results[n])) for n in list(results)
             if n in names or n == rewarded or n in dict(twins).values()}
    pairs = [(n, n.replace("mu1", "mu0"), "paired_t") for n in _pick(names, mu=1.0)]
    pairs += [(five, other, "paired_median") for other in ("ANY/R0/mu1/nu1", "ANY/R0/mu1/nu10")]
    if rewarded in results:
        pairs.append((unrewarded, rewarded, "paired_t"))
    claims = []
    for (thesis, statistic, direction), (a, b, method) in zip(specs, pairs):
        estimate, note = _paired(final[a], final[b], method)
        if method == "paired_median":
            note += f"; IQRs {_iqr(final[a])} and {_iqr(final[b])}"
        claims.append(_claim(figure="2.6", thesis=thesis, statistic=statistic, found=(estimate, note),
                             direction=direction, profile=profile, n=len(final[a])))
    for (thesis, statistic), tutor in zip(earlier, _pick(names, mu=1.0)):
        first = [first_placement(results[n]) for n in (tutor, tutor.replace("mu1", "mu0"))]
        estimate, note = first_event(first[0], first[1], np.inf, "pairs of trials")
        claims.append(_claim(figure="2.6", thesis=thesis, statistic=statistic, found=(estimate, note),
                             direction="greater", profile=profile, n=len(first[0]), threshold=0.5))
    for (thesis, statistic), (calm, rewarded_twin) in zip(spread, twins):
        estimate, note = sign(_deviation(final[rewarded_twin]), _deviation(final[calm]),
                              "trials paired by generator")
        note += f"; IQRs {_iqr(final[calm])} (R = 0) and {_iqr(final[rewarded_twin])} (R = 100)"
        claims.append(_claim(figure="2.6", thesis=thesis, statistic=statistic, found=(estimate, note),
                             direction="greater", profile=profile, n=len(final[calm]), threshold=0.5))
    return claims


def _deviation(values) -> np.ndarray:
    """Each trial's distance to its configuration's median.

    It measures a spread that a two-valued outcome (the task found or not) does not make normal."""
    return np.abs(values - np.median(values))


def _iqr(values) -> str:
    q25, q75 = np.percentile(values, [25, 75])
    return f"[{q25:g}, {q75:g}]"


def _pick(names, **wanted):
    return [n for n in names if all(parse_name(n)[k] == v for k, v in wanted.items())]


def _short(name: str) -> str:
    parsed = parse_name(name)
    return f"ν = {parsed['nu']:g}, μ = {parsed['mu']:g}"


def claims_2_7(results, profile, measure: str = "window") -> list[Claim]:
    names = FIGURES["2.7"]
    how = CROSSING_MEASURES[measure]
    nus = sorted({parse_name(n)["nu"] for n in names})
    to_cross = f"steps after the switch to more OPPOSITE than MATCHING ({how})"
    first = (f"share of the pairs whose order is known in which the first crosses first, "
             f"{to_cross}")
    specs = [(f"R = 0 reacts faster to the switch than R = 100 ({_nu(f'SWITCH/R0/mu1/nu{nu:g}')})",
              f"{first}: R = 0 before R = 100, ν = {nu:g} (> 0.5)",
              f"SWITCH/R0/mu1/nu{nu:g}", f"SWITCH/R100/mu1/nu{nu:g}") for nu in nus]
    specs += [(f"a higher ν adapts faster (R = {r})",
               f"{first}: ν = 10 before ν = 1, R = {r} (> 0.5)",
               f"SWITCH/R{r}/mu1/nu10", f"SWITCH/R{r}/mu1/nu1") for r in (0, 100)]
    about = ("only about a thousand iterations are necessary for [R = 100, ν = 10, μ = 1] to "
             "do OPPOSITE more often than MATCHING")
    about_statistic = f"median {to_cross}, R = 100, ν = 10 (1000 ± 500)"
    training = [(f"in the MATCHING training phase the agent learns to match the colours "
                 f"(R = {r})", f"R = {r}, per trial, mean over ν = {', '.join(f'{nu:g}' for nu in nus)} "
                 f"of the share of MATCHING placements over the {SHARE_WINDOW} steps before the "
                 "switch (> 0.5)", r) for r in (0, 100)]
    config = results[names[0]][0].record["config"]
    after = config["steps"] - config["switch_step"]
    if config["switch_step"] < THESIS_STEPS or after < OPPOSITE_STEPS:
        reached = min(config["switch_step"], THESIS_STEPS) + min(after, OPPOSITE_STEPS)
        return [_untestable("2.7", thesis, statistic, profile, THESIS_STEPS + OPPOSITE_STEPS,
                            reached)
                for thesis, statistic, *_ in specs + [(about, about_statistic)] + training]
    crossing = {n: crossing_step(results[n], measure) for n in names}
    claims = []
    for thesis, statistic, a, b in specs:
        estimate, note = first_event(crossing[a], crossing[b], after, "pairs of trials")
        median = np.median(crossing[a] - crossing[b])
        claims.append(_claim(figure="2.7", thesis=thesis, statistic=statistic,
                             found=(estimate, f"{note}; median paired difference {median:,g} steps"),
                             direction="greater", profile=profile, n=len(crossing[a]), threshold=0.5))
    best = crossing["SWITCH/R100/mu1/nu10"]
    estimate = Estimate.of(median_interval_censored(best, after),
                        lambda c: median_interval_censored(best, after, c), "censored",
                        "sign-test interval of the median, censored",
                        samples=named_samples(best))
    never = int((best >= after).sum())
    claims.append(_claim(figure="2.7", thesis=about, statistic=about_statistic,
                         found=(estimate, f"sign-test interval of the median over {len(best)} "
                                f"trials; {never} never cross (censored at {after:,}: an upper end "
                                "on one is unbounded)"),
                         direction="equivalent", profile=profile, n=len(best), threshold=1000, margin=500))
    switch = config["switch_step"]
    for thesis, statistic, r in training:
        with np.errstate(invalid="ignore"):  # a trial without a placement in any window
            share = np.nanmean([running_share(results[f"SWITCH/R{r}/mu1/nu{nu:g}"])[:, switch - 1]
                                for nu in nus], axis=0)
        kept = share[~np.isnan(share)]
        estimate, note = interval("t", kept, unit="trials with a placement in the window")
        claims.append(_claim(figure="2.7", thesis=thesis, statistic=statistic, found=(estimate, note),
                             direction="greater", profile=profile, n=len(kept), threshold=0.5))
    return claims


def all_claims(results, profile) -> list[Claim]:
    """Every claim of Figures 2.3-2.7 on ``results``, in the page's order."""
    return [c for claims in (claims_2_3, claims_2_4, claims_2_5, claims_2_6, claims_2_7)
            for c in claims(results, profile)]


def sensitivity(results, planners, tutors, profile) -> list[SensitivityRow]:
    """The verdicts of the claims each deviation could move, under its default and its other value.

    The deviations are the readings of Figure 2.5's “continuous” (its last claims, at each end
    of :data:`CONTINUOUS_RANGE`) and of Figure 2.6's rewarded comparison (at ν = 1 and 10), the
    planner (Figure 2.3's claims on the planner comparison's trials), the tutor at the switch
    (Figure 2.7's on the sensitivity table's trials) and the crossing's share (Figure 2.7's)."""
    continuous, rewarded = claims_2_5(results, profile)[4:], claims_2_6(results, profile)[-1:]
    variants = [(reading_rows, f"“continuous” above {CONTINUOUS:g} → above {t:g}",
                 [continuous, claims_2_5(results, profile, t)[4:]]) for t in CONTINUOUS_RANGE]
    variants += [(reading_rows, f"Figure 2.6's rewarded comparison at ν = 5 → ν = {nu:g}",
                  [rewarded, claims_2_6(results, profile, nu)[-1:]]) for nu in (1, 10)]
    variants += [
        (setting_rows, "planner: value iteration → UCT",
         [claims_2_3(planners[p], profile) for p in ("vi", "uct")]),
        (setting_rows, "tutor at the switch: re-targets → keeps the old box",
         [claims_2_7(tutors[t], profile) for t in (True, False)]),
        (reading_rows, f"Figure 2.7's share: last {SHARE_WINDOW} steps → since the switch",
         [claims_2_7(results, profile, m) for m in CROSSING_MEASURES]),
    ]
    return [row for rows_of, deviation, (defaults, others) in variants
            for row in rows_of(deviation, zip(defaults, others))]
