"""Chapter 4's claims, each tested on the regenerated data (thesis §4.3-4.5).

Seed s of every configuration draws from the same generators (the root seed
and s): agents and Bob's conditions are compared seed by seed, with paired t
intervals of the per-seed differences (or of per-seed contrasts such as a
difference of differences), and a variance claim with the Pitman–Morgan
interval of paired standard deviations (:mod:`devrl.verdicts.stats`, whose coverage
test verifies them at 4 and 10 seeds). A claim that keeps only the seeds with
an event (an object mastered, imitation after it) counts those in its n and
says how many it kept. The thesis' own time points, the LP bump "at 50k
steps" (Figure 4.5) and "step 400K" (Figure 4.7), are judged at those steps;
a profile whose runs end before them makes the claim not testable. The other
claims compare whole runs (mean C(k) over the run) or events.
"""

from __future__ import annotations

import functools
from itertools import combinations

import numpy as np
from scipy.stats import kendalltau

from devrl.book.numbers import readable
from devrl.clic.analysis import area, final, first_reach, global_competence, steps_of
from devrl.clic.experiments import SENSITIVITY_LABELS
from devrl.clic.layouts import LAYOUTS, shortest_path_length
from devrl.runs.store import stack
from devrl.runs.validation import check_choice
from devrl.verdicts.claims import Claim
from devrl.verdicts.estimates import interval, sign
from devrl.verdicts.sensitivity import (
    SensitivityRow,
    reading_rows,
    setting_rows,
)
from devrl.verdicts.stats import above, area_under_curve, at_least, below


def layout_facts() -> list[dict]:
    """§4.3.3's description of E6 and Eh, checked on the object lists used, as table rows.

    These are facts of the implementation (the same in every run, whatever the agent does),
    shown beside the claims but never counted as reproduced or refuted."""
    e6, eh = LAYOUTS["E6"], LAYOUTS["Eh"]
    shared = sum(len(set(a) & set(b)) for a, b in combinations(e6.objects, 2))
    spread = max(e6.lengths) - min(e6.lengths)
    not_nested = sum(not set(a) <= set(b) for a, b in zip(eh.objects, eh.objects[1:]))
    e6_path = shortest_path_length(e6.objects[0])
    expected = ("<", "<", "=", ">", ">", ">")  # thesis: O1, O2 easier, O3 same, O4-O6 harder
    observed = tuple("<" if p < e6_path else "=" if p == e6_path else ">"
                     for p in map(shortest_path_length, eh.objects))
    matches = sum(e == o for e, o in zip(expected, observed))
    facts = [("E6: objects are independent, L_i ∩ L_j = ∅", "cells shared by two E6 objects",
              shared, shared == 0),
             ("E6: objects have the same difficulty, l_i = l_j", "max l_i − min l_i in E6",
              spread, spread == 0),
             ("Eh: hierarchical objects, L_1 ⊂ L_2 ⊂ … ⊂ L_6",
              "pairs (L_i, L_i+1) with L_i ⊄ L_i+1", not_nested, not_nested == 0),
             ("Eh: O1, O2 easier than E6's objects, O3 the same, O4–O6 harder",
              f"Eh objects whose shortest path compares to E6's ({e6_path}) as stated",
              f"{matches} of {len(expected)}", matches == len(expected))]
    return [{"thesis (§4.3.3)": thesis, "measured on the lists used": measured, "value": str(value),
             "as the thesis says": "yes" if agrees else "no"}
            for thesis, measured, value, agrees in facts]


#: Competence at which an object counts as mastered, and below which it is not
#: yet being learnt (between the two, it is "in progress").
MASTERED, UNLEARNT = 0.9, 0.1
#: The thesis' time points: Figure 4.5's LP bump "at 50k steps" (to the nearest
#: 10K, looked for in the first 100K steps) and Figure 4.7's "step 400K" (the
#: logs within 20K of it).
BUMP_STEP, BUMP_MARGIN, BUMP_SEARCH = 50_000, 10_000, 100_000
LATE_STEP, LATE_MARGIN = 400_000, 20_000


#: A claim of this chapter, from keywords (:meth:`Claim.from_estimate`).
_claim = functools.partial(Claim.from_estimate, chapter=4)


def _paired(a, b, unit="seeds"):
    """mean(a − b) over seeds paired by index, its t interval and note."""
    return interval("paired_t", a, b, unit=unit)


def _mean(x, unit="seeds"):
    return interval("t", x, unit=unit)


def _kept_pairs(a, b) -> tuple[np.ndarray, np.ndarray]:
    """The seeds where both per-seed values are defined."""
    keep = ~np.isnan(a) & ~np.isnan(b)
    return a[keep], b[keep]


def _untestable(figure, thesis, statistic, profile, needs, reached) -> Claim:
    return Claim.untestable(chapter=4, figure=figure, thesis=thesis, statistic=statistic,
                            profile=profile, needs=needs, reached=reached)


def claims_4_2(results, profile) -> list[Claim]:
    """Figure 4.2: Bob's influence in E6 (A) and Eh (B)."""
    e6 = {bob: f"E6/CLIC/{bob}" for bob in ("none", "123", "all")}
    eh = {bob: f"Eh/CLIC/{bob}" for bob in ("none", "4", "56")}
    n = len(results[e6["all"]])
    competence_4 = stack(results[eh["4"]], "competence")
    shown, later = _plateau(results[e6["123"]])
    kept = int((~np.isnan(shown)).sum())
    auc = "mean C(k) over the run"

    def faster(figure, thesis, a, b):
        """"a learns faster than b": the paired difference of their areas under C(k)."""
        (label_a, name_a), (label_b, name_b) = a, b
        return _claim(figure=figure, thesis=thesis, statistic=f"{auc}: {label_a} − {label_b}",
                      found=_paired(area(results[name_a]), area(results[name_b])),
                      direction="greater", profile=profile, n=n)

    claims = [
        faster("4.2A", "CLIC learns faster the more objects Bob acts on: all > O1–O3",
               ("Bob on all", e6["all"]), ("Bob on O1–O3", e6["123"])),
        faster("4.2A", "CLIC learns faster the more objects Bob acts on: O1–O3 > none",
               ("Bob on O1–O3", e6["123"]), ("no Bob", e6["none"])),
    ]
    estimate, note = _mean(shown[~np.isnan(shown)], "seeds that master O1–O3")
    claims.append(_claim(
        figure="4.2A",
        thesis="with Bob on O1–O3, CLIC first reaches C ≈ 0.5 by mastering the objects Bob controls",
        statistic="Bob on O1–O3: mean C_k of O4–O6 when O1–O3 first reach mean competence 0.9 "
                  "(< 0.1)",
        found=(estimate, note), direction="less", profile=profile, n=kept, threshold=UNLEARNT))
    estimate, note = _mean(later[~np.isnan(later)], "seeds that master O1–O3")
    claims.append(_claim(
        figure="4.2A", thesis="then CLIC explores the rest of the objects autonomously",
        statistic="Bob on O1–O3: final mean C_k of O4–O6 (last 10% of logs) − theirs at that time",
        found=(estimate, note), direction="greater", profile=profile, n=kept))
    claims += [
        _claim(figure="4.2B", thesis="in Eh, Bob on O5, O6 yields control of all objects",
               statistic="final C(k) (last 10% of logs), Bob on O5, O6 (> 0.9)",
               found=_mean(final(global_competence(results[eh["56"]]))), direction="greater",
               profile=profile, n=n, threshold=MASTERED),
        _claim(figure="4.2B", thesis="Bob on O4 yields control of O1–O4",
               statistic="final mean C_k over O1–O4, Bob on O4 (> 0.9)",
               found=_mean(final(competence_4[..., :4].mean(-1))), direction="greater", profile=profile,
               n=n, threshold=MASTERED),
        # O5, O6 stay at 0 with no Bob too: "not discovered" alone could not fail; what the
        # thesis contrasts is Bob on O4 with the Bob whose demonstrations do discover them.
        _claim(figure="4.2B", thesis="with Bob on O4, the harder O5, O6 are not discovered (as they are "
               "with Bob on O5, O6)", statistic="final mean C_k over O5, O6: Bob on O4 − Bob on O5, O6",
               found=_paired(final(competence_4[..., 4:].mean(-1)),
                        final(stack(results[eh["56"]], "competence")[..., 4:].mean(-1))), direction="less",
               profile=profile, n=n),
        faster("4.2B", "no Bob learns least: Bob on O4 > none", ("Bob on O4", eh["4"]),
               ("no Bob", eh["none"])),
        faster("4.2B", "no Bob learns least: Bob on O5, O6 > none", ("Bob on O5, O6", eh["56"]),
               ("no Bob", eh["none"])),
    ]
    return claims


def _plateau(runs) -> tuple[np.ndarray, np.ndarray]:
    """Per seed, the mean C_k of O4–O6 when O1–O3 first reach mean competence 0.9, and its rise.

    The rise runs from then to the end (last 10% of logs); both are NaN for a seed that
    never masters O1–O3."""
    competence = stack(runs, "competence")
    when = first_reach(competence[..., :3].mean(-1), MASTERED)
    rest = competence[..., 3:].mean(-1)
    at = np.array([rest[s, t] if t < rest.shape[1] else np.nan for s, t in enumerate(when)])
    return at, final(rest) - at


def _order_agreement(runs, objects=slice(None)) -> np.ndarray:
    """Per seed, Kendall's τ between the order of ``objects`` and their mastery times.

    ``objects`` are all by default; the mastery time of those never mastered is the run's
    length; τ is NaN unless two times differ."""
    when = first_reach(stack(runs, "competence")[..., objects], MASTERED)
    order = np.arange(when.shape[1])
    return np.array([kendalltau(order, w).statistic if len(set(w)) > 1 else np.nan
                     for w in when])


#: "In progress" for Figure 4.3's "one object at a time": between unlearnt and
#: mastered, and the band's reasonable ends either side of this page's.
BAND, BANDS = (UNLEARNT, MASTERED), ((0.2, 0.8), (0.05, 0.95))
#: The margin of "≈ 0" (mean C(k) differences, Figures 4.3 and 4.4), and the
#: reasonable ends either side of this page's: half of it and twice it.
MARGIN, MARGINS = 0.05, (0.025, 0.1)


def _one_at_a_time(runs, band=BAND) -> np.ndarray:
    """Per seed, the share of the logs with an object in progress at which only one is.

    An object is in progress when its C_k is inside ``band``; the share is NaN if none ever is."""
    c = stack(runs, "competence")
    in_progress = (above(c, band[0]) & below(c, band[1])).sum(-1)
    learning = in_progress > 0
    return np.array([(p[m] == 1).mean() if m.any() else np.nan
                     for p, m in zip(in_progress, learning)])


def _mastered_before_shown(runs, objects=slice(3, 6)) -> np.ndarray:
    """Per seed, how many of ``objects`` reach competence 0.9 before Bob first demonstrates them."""
    mastered = first_reach(stack(runs, "competence")[..., objects], MASTERED)
    shown = first_reach(stack(runs, "bob_object")[..., objects], 0.5)
    logs = runs[0].curves["competence"].shape[0]
    return ((mastered < shown) & (mastered < logs)).sum(-1).astype(float)


ONE_AT_A_TIME = "CLIC learns almost always one object at a time"
NO_SPEED_UP = "following Bob's order gives no global speed-up in E6"


def _index(claims: list[Claim], thesis: str) -> int:
    return next(i for i, c in enumerate(claims) if c.thesis == thesis)


def claims_4_3(results, profile, band=BAND, margin=MARGIN) -> list[Claim]:
    """Figure 4.3: following a teaching Bob in E6."""
    rnd, clic = results["E6/CLIC-RND/teaching"], results["E6/CLIC/teaching"]
    n = len(clic)
    tau = _order_agreement(clic)
    kept_tau = tau[~np.isnan(tau)]
    estimate, note = _mean(kept_tau, "seeds that master an object before another")
    claims = [_claim(figure="4.3", thesis="CLIC follows the order of Bob's demonstrations",
                     statistic="CLIC: Kendall τ(mastery time, object order) (> 0.5)",
                     found=(estimate, note), direction="greater", profile=profile, n=len(kept_tau),
                     threshold=0.5)]
    both = _kept_pairs(tau, _order_agreement(rnd))
    estimate, note = _paired(*both, unit="seeds where both master an object before another")
    claims.append(_claim(figure="4.3", thesis="by contrast with CLIC-RND, CLIC strictly follows the "
                         "curriculum taught by Bob", statistic="Kendall τ(mastery time, object order): "
                         "CLIC − CLIC-RND", found=(estimate, note), direction="greater", profile=profile,
                         n=len(both[0])))
    starts = _kept_pairs(_order_agreement(rnd, slice(0, 3)), _order_agreement(rnd, slice(3, 6)))
    estimate, note = _paired(*starts, unit="seeds where both halves have an order")
    claims.append(_claim(figure="4.3",
                         thesis="CLIC-RND starts to follow Bob's order but does not do so up to "
                         "the end",
                         statistic="CLIC-RND: Kendall τ(mastery time, object order) over O1–O3 − "
                         "over O4–O6", found=(estimate, note), direction="greater", profile=profile,
                         n=len(starts[0])))
    early = _mastered_before_shown(rnd), _mastered_before_shown(clic)
    estimate, note = sign(*early)
    mean_gap = float(np.mean(early[0] - early[1]))
    claims.append(_claim(figure="4.3", thesis="CLIC-RND learns O4–O6 before Bob shows them, CLIC does not",
                         statistic="objects of O4–O6 mastered before Bob first demonstrates them: share of "
                         "the seeds that differ in which CLIC-RND masters more (> 0.5)",
                         found=(estimate, f"{note}; mean difference {mean_gap:.2g} objects"),
                         direction="greater", profile=profile, n=n, threshold=0.5))
    share = _one_at_a_time(clic, band)
    kept = share[~np.isnan(share)]
    estimate, note = _mean(kept)
    claims.append(_claim(figure="4.3", thesis=ONE_AT_A_TIME,
                         statistic=f"CLIC: share of the logs with an object in progress ({band[0]:g} < C_k "
                         f"< {band[1]:g}) at which only one is (> 0.8)", found=(estimate, note),
                         direction="greater", profile=profile, n=len(kept), threshold=0.8))
    claims.append(_claim(figure="4.3", thesis=NO_SPEED_UP,
                         statistic=f"mean C(k) over the run: CLIC − CLIC-RND (≈ 0 ± {margin:g})",
                         found=_paired(area(clic), area(rnd)), direction="equivalent", profile=profile, n=n,
                         margin=margin))
    return claims


def claims_4_4(results, profile, margin=MARGIN) -> list[Claim]:
    """Figure 4.4: uncontrollable objects in E6, E3, E1."""
    auc = {name: area(results[name]) for name in
           [f"{e}/{a}/all" for e in ("E6", "E3", "E1") for a in ("CLIC", "CLIC-RND")]}
    gain = {e: auc[f"{e}/CLIC/all"] - auc[f"{e}/CLIC-RND/all"] for e in ("E6", "E3", "E1")}
    n = len(auc["E6/CLIC/all"])
    diff = "mean C(k) over the run: CLIC − CLIC-RND"
    return [
        _claim(figure="4.4", thesis="in E6, CLIC ≈ CLIC-RND", statistic=f"{diff}, E6 (≈ 0 ± {margin:g})",
               found=_mean(gain["E6"]), direction="equivalent", profile=profile, n=n, margin=margin),
        _claim(figure="4.4", thesis="in E3, CLIC learns faster than CLIC-RND", statistic=f"{diff}, E3",
               found=_mean(gain["E3"]), direction="greater", profile=profile, n=n),
        _claim(figure="4.4", thesis="in E1, CLIC learns faster than CLIC-RND", statistic=f"{diff}, E1",
               found=_mean(gain["E1"]), direction="greater", profile=profile, n=n),
        _claim(figure="4.4", thesis="the gap is wider in E1 than in E3",
               statistic=f"({diff}) in E1 − in E3", found=_paired(gain["E1"], gain["E3"]),
               direction="greater", profile=profile, n=n),
        _claim(figure="4.4",
               thesis="having fewer objects to master boosts CLIC-RND only slightly (less than "
               "CLIC)", statistic="mean C(k) over the run, E1 − E6: CLIC-RND − CLIC",
               found=_paired(auc["E1/CLIC-RND/all"] - auc["E6/CLIC-RND/all"],
                        auc["E1/CLIC/all"] - auc["E6/CLIC/all"]), direction="less", profile=profile, n=n),
        _claim(figure="4.4", thesis="CLIC-RND's variance grows with the number of uncontrollable objects",
               statistic="sd over seeds of CLIC-RND's mean C(k): E1 / E6 (> 1)",
               found=interval("paired_sd_ratio", auc["E1/CLIC-RND/all"],
                         auc["E6/CLIC-RND/all"]), direction="greater", profile=profile, n=n, threshold=1.0),
    ]


#: Figure 4.5's "once O1 is mastered": the logs after C_k(O1) first reaches 0.9
#: (this page), or the run's last 100,000 steps, when every seed has long mastered it.
AFTER_MASTERY = {"mastery": "after C_k(O1) first reaches 0.9", "last 100K": "over the last 100K steps"}
#: Figure 4.5's "a bump at 50k steps", read per seed: where its LP_k(O1) peaks in
#: the first 100K steps (the page's reading: the bump is the curve's maximum), or
#: whether its LP around 50K (40K-60K) stands above both flanks of that span (the
#: first 20K and 80K-100K: a bump, wherever exactly its top falls).
BUMPS = {"peak": "the step of the largest LP", "window": "LP at 40K-60K above both flanks"}
BUMP_WINDOW, BUMP_FLANK = (40_000, 60_000), 20_000


def _share_after_mastery(imitation, competence, a: int, among=slice(None),
                         start: int | None = None) -> np.ndarray:
    """Per seed, I(O_a) over the imitation of the objects ``among``, once O_a is mastered.

    ``among`` is all objects by default. The imitation is summed over the logs after C_k(O_a)
    first reaches 0.9, or after log ``start`` where given (NaN for a seed that never masters
    O_a or imitates none of them after)."""
    when = first_reach(competence[..., a], MASTERED)
    if start is not None:
        when = np.where(when < competence.shape[1], start, when)
    shares = []
    for seed, t in enumerate(when):
        after = imitation[seed, t + 1:]
        total = after[:, among].sum()
        shares.append(after[:, a].sum() / total if total > 0 else np.nan)
    return np.array(shares)


def _share_of(imitation, a: int, b: int) -> np.ndarray:
    """Per seed, the imitation of O_a over that of O_a and O_b, over the whole run."""
    total = imitation[..., a].sum(1) + imitation[..., b].sum(1)
    return np.where(total > 0, imitation[..., a].sum(1) / np.maximum(total, 1), np.nan)


def _bump(clic, steps, bump: str, profile) -> Claim:
    """Figure 4.5's LP bump of O1 at 50K, read as ``bump`` (:data:`BUMPS`)."""
    thesis, n = "CLIC's CP on O1 has a bump at 50k steps", len(clic)
    if check_choice("bump", bump, BUMPS) == "peak":
        statistic = (f"step of CLIC's largest LP_k(O1) in the first {BUMP_SEARCH:,} steps "
                     f"({BUMP_STEP:,} ± {BUMP_MARGIN:,})")
    else:
        statistic = (f"CLIC's mean LP_k(O1) over {BUMP_WINDOW[0]:,}–{BUMP_WINDOW[1]:,} steps "
                     f"minus the larger of its means over the first {BUMP_FLANK:,} and the "
                     f"{BUMP_FLANK:,} up to {BUMP_SEARCH:,} (> 0)")
    if steps[-1] < BUMP_SEARCH:
        return _untestable("4.5", thesis, statistic, profile, BUMP_SEARCH, int(steps[-1]))
    progress = stack(clic, "progress")[..., 0]
    if bump == "peak":
        early = steps <= BUMP_SEARCH
        peak = steps[early][progress[:, early].argmax(1)]
        return _claim(figure="4.5", thesis=thesis, statistic=statistic, found=_mean(peak),
                      direction="equivalent", profile=profile, n=n, threshold=BUMP_STEP, margin=BUMP_MARGIN)

    def mean_over(start, end):
        return progress[:, (steps >= start) & (steps <= end)].mean(1)
    flanks = np.maximum(mean_over(0, BUMP_FLANK), mean_over(BUMP_SEARCH - BUMP_FLANK, BUMP_SEARCH))
    return _claim(figure="4.5", thesis=thesis, statistic=statistic,
                  found=_mean(mean_over(*BUMP_WINDOW) - flanks), direction="greater", profile=profile, n=n)


def claims_4_5(results, profile, after: str = "mastery", bump: str = "peak") -> list[Claim]:
    """Figure 4.5: the E1 runs of Figure 4.4, object by object.

    "Once O1 is mastered" is read as ``after`` (:data:`AFTER_MASTERY`), the bump as ``bump``
    (:data:`BUMPS`)."""
    rnd, clic = results["E1/CLIC-RND/all"], results["E1/CLIC/all"]
    imitation = {a: stack(r, "imitation") for a, r in (("rnd", rnd), ("clic", clic))}
    steps, n = steps_of(clic), len(clic)
    claims = [_bump(clic, steps, bump, profile)]
    start = (None if check_choice("after", after, AFTER_MASTERY) == "mastery" else
             int(np.searchsorted(steps, steps[-1] - 100_000, side="right")) - 1)
    shares = _share_after_mastery(imitation["clic"], stack(clic, "competence"), 0, [0, 5],
                                  start)
    kept = shares[~np.isnan(shares)]
    estimate, note = _mean(kept, "seeds that master O1 and imitate after")
    return claims + [
        _claim(figure="4.5", thesis="CLIC imitates O1 more than CLIC-RND",
               statistic="Σ_k I_k(O1): CLIC − CLIC-RND",
               found=_paired(imitation["clic"][..., 0].sum(1), imitation["rnd"][..., 0].sum(1)),
               direction="greater", profile=profile, n=n),
        _claim(figure="4.5", thesis="CLIC imitates the uncontrollable O6 less than CLIC-RND",
               statistic="Σ_k I_k(O6): CLIC − CLIC-RND",
               found=_paired(imitation["clic"][..., 5].sum(1), imitation["rnd"][..., 5].sum(1)),
               direction="less", profile=profile, n=n),
        _claim(figure="4.5", thesis="CLIC-RND imitates O1 as often as the uncontrollable O6 (its curves at "
               "the same level)", statistic="CLIC-RND: Σ_k I_k(O1) / (Σ_k I_k(O1) + Σ_k I_k(O6)) "
               "(≈ 0.5 ± 0.1)", found=_mean(_share_of(imitation["rnd"], 0, 5)), direction="equivalent",
               profile=profile, n=n, threshold=0.5, margin=0.1),
        _claim(figure="4.5", thesis="once O1 is mastered, CLIC imitates O1 and O6 equally again",
               statistic=f"CLIC, {AFTER_MASTERY[after]}: I(O1) / (I(O1) + I(O6)) (≈ 0.5 ± 0.1)",
               found=(estimate, note), direction="equivalent", profile=profile, n=len(kept), threshold=0.5,
               margin=0.1),
    ]


#: Figure 4.6's "at least early in learning": the first 100K of the 500K steps, and
#: the reasonable readings either side (a tenth and 30% of the run).
EARLY, EARLY_WINDOWS = 100_000, (50_000, 150_000)


def early_area(runs, end: int) -> np.ndarray:
    """Per seed, mean C(k) over the logs up to step ``end``."""
    steps = steps_of(runs)
    inside = steps <= end
    return area_under_curve(global_competence(runs)[:, inside], steps[inside])


def claims_4_6(results, profile, early: int = EARLY) -> list[Claim]:
    """Figure 4.6: CLIC against CLIC-RND in Eh, Bob random or teaching.

    "Early in learning" is the first ``early`` steps."""
    gain = {b: area(results[f"Eh/CLIC/{b}"]) - area(results[f"Eh/CLIC-RND/{b}"])
            for b in ("all", "teaching")}
    n = len(gain["all"])
    diff = "mean C(k) over the run: CLIC − CLIC-RND"
    thesis = "the same effect holds when Bob acts on random objects, at least early in learning"
    statistic = f"mean C(k) over the first {early:,} steps: CLIC − CLIC-RND, Bob random"
    steps = steps_of(results["Eh/CLIC/all"])
    if steps[-1] < early:
        first = _untestable("4.6", thesis, statistic, profile, early, int(steps[-1]))
    else:
        first = _claim(figure="4.6", thesis=thesis, statistic=statistic,
                       found=_paired(early_area(results["Eh/CLIC/all"], early),
                                early_area(results["Eh/CLIC-RND/all"], early)), direction="greater",
                       profile=profile, n=n)
    return [first,
        _claim(figure="4.6", thesis="in Eh, CLIC beats CLIC-RND when Bob acts on random objects",
               statistic=f"{diff}, Bob random", found=_mean(gain["all"]), direction="greater",
               profile=profile, n=n),
        _claim(figure="4.6", thesis="in Eh, CLIC beats CLIC-RND when Bob teaches",
               statistic=f"{diff}, Bob teaching", found=_mean(gain["teaching"]), direction="greater",
               profile=profile, n=n),
        _claim(figure="4.6", thesis="the benefit is larger when Bob teaches",
               statistic=f"({diff}) teaching − random", found=_paired(gain["teaching"], gain["all"]),
               direction="greater", profile=profile, n=n),
    ]


def _imitation_of_mastered(runs, steps, start: int, end: int) -> np.ndarray:
    """Per seed, the share of imitation minibatches spent on objects already mastered.

    An object is mastered when C_k ≥ 0.9 at the previous log; the share is over the logs in
    (start, end]."""
    competence, imitation = stack(runs, "competence"), stack(runs, "imitation")
    mastered = at_least(competence[:, :-1], MASTERED)
    inside = ((steps > start) & (steps <= end))[1:]
    spent = (imitation[:, 1:] * mastered)[:, inside].sum((1, 2))
    total = imitation[:, 1:][:, inside].sum((1, 2))
    return np.where(total > 0, spent / np.maximum(total, 1), np.nan)


def claims_4_7(results, profile) -> list[Claim]:
    """Figure 4.7: imitation of mastered objects in Eh with a teaching Bob."""
    rnd, clic = results["Eh/CLIC-RND/teaching"], results["Eh/CLIC/teaching"]
    o1 = _kept_pairs(*(_share_after_mastery(stack(r, "imitation"),
                                            stack(r, "competence"), 0) for r in (clic, rnd)))
    estimate, note = _paired(*o1, unit="seeds where both master O1 and imitate after")
    claims = [_claim(figure="4.7", thesis="CLIC stops imitating O1 once it masters it (unlike CLIC-RND)",
                     statistic="share of imitation on O1 after C_k(O1) ≥ 0.9: CLIC − CLIC-RND",
                     found=(estimate, note), direction="less", profile=profile, n=len(o1[0]))]
    thesis = "at step 400K, CLIC-RND keeps imitating mastered easy objects"
    statistic = ("share of imitation on mastered objects, 380K-420K: CLIC-RND − CLIC")
    steps = steps_of(clic)
    if steps[-1] < LATE_STEP + LATE_MARGIN:
        return claims + [_untestable("4.7", thesis, statistic, profile, LATE_STEP + LATE_MARGIN,
                                     int(steps[-1]))]
    window = (LATE_STEP - LATE_MARGIN, LATE_STEP + LATE_MARGIN)
    spent = _kept_pairs(_imitation_of_mastered(rnd, steps, *window),
                        _imitation_of_mastered(clic, steps, *window))
    estimate, note = _paired(*spent, unit="seeds where both imitate in the window")
    return claims + [_claim(figure="4.7", thesis=thesis, statistic=statistic, found=(estimate, note),
                            direction="greater", profile=profile, n=len(spent[0]))]


#: The figures whose claims each deviation of the sensitivity table could move
#: (their configurations are those of :data:`devrl.clic.experiments.SENSITIVITY`).
SENSITIVE_FIGURES = {"reward": ("4.2A", "4.4", "4.5"), "empty_demos": ("4.3", "4.5"),
                     "target_after_imitation": ("4.3", "4.5"), "lp": ("4.4", "4.6"),
                     "early_lp": ("4.4", "4.6")}
CLAIMS = {"4.2A": claims_4_2, "4.3": claims_4_3, "4.4": claims_4_4, "4.5": claims_4_5,
          "4.6": claims_4_6}


def all_claims(results, profile) -> list[Claim]:
    """Every claim of Figures 4.2-4.7 on ``results``, in the page's order."""
    return [c for claims in (*CLAIMS.values(), claims_4_7) for c in claims(results, profile)]


def analysis_rows(results, profile) -> list[SensitivityRow]:
    """The verdicts under readings as reasonable as this page's, on all its runs.

    The readings are the "in progress" band of "one object at a time", the reading of the
    LP bump (:data:`BUMPS`), the window of "once O1 is mastered", that of "early in
    learning" and the margin of "≈ 0", each at the ends of its range
    (:data:`BANDS`, :data:`EARLY_WINDOWS`, :data:`MARGINS`)."""
    rows = []
    default_43, default_44 = claims_4_3(results, profile), claims_4_4(results, profile)
    one, speed = (_index(default_43, t) for t in (ONE_AT_A_TIME, NO_SPEED_UP))
    for band in BANDS:
        other = claims_4_3(results, profile, band=band)
        rows += reading_rows(f"“in progress” {BAND[0]:g}–{BAND[1]:g} → {band[0]:g}–{band[1]:g}",
                           [(default_43[one], other[one])])
    rows += reading_rows(f"Figure 4.5's bump at 50K, {BUMPS['peak']} → "
                       f"{BUMPS['window']}", [(claims_4_5(results, profile)[0],
                                               claims_4_5(results, profile, bump="window")[0])])
    rows += reading_rows(f"“once O1 is mastered” {AFTER_MASTERY['mastery']} → "
                       f"{AFTER_MASTERY['last 100K']}",
                       [(claims_4_5(results, profile)[-1],
                         claims_4_5(results, profile, "last 100K")[-1])])
    for early in EARLY_WINDOWS:
        rows += reading_rows(f"Figure 4.6's “early in learning” first {EARLY:,} → "
                           f"first {early:,} steps",
                           [(claims_4_6(results, profile)[0],
                             claims_4_6(results, profile, early)[0])])
    for margin in MARGINS:
        other_43, other_44 = claims_4_3(results, profile, margin=margin), claims_4_4(
            results, profile, margin=margin)
        rows += reading_rows(f"margin of “≈ 0” ±{MARGIN:g} → ±{margin:g}",
                           [(default_43[speed], other_43[speed]), (default_44[0], other_44[0])])
    return rows


def width_values(results, wide: dict[str, list], profile) -> list[dict]:
    """Rows of claims' statistics at the code's width and at this page's 32 × 32, on the same seeds.

    The claims are Figure 4.2A's, 4.3's and 4.5's and Figure 4.4's in E1 (Figure 4.5's runs);
    their statistics on the seeds run at the code's width (``wide``: ``{name: runs}`` at
    400 × 300) and on the same seeds of this page's 32 × 32 runs stand side by side: too few
    seeds for an interval, they show whether the width moves the numbers the claims are about."""
    seeds = len(next(iter(wide.values())))
    narrow = {n: r[:seeds] for n, r in results.items()}
    rows = []
    e1 = "in E1, CLIC learns faster than CLIC-RND"  # Figure 4.4's claim on the same runs
    pairs = [(a, b) for a, b in zip(claims_4_2(narrow, profile),
                                    claims_4_2({**narrow, **wide}, profile)) if a.figure == "4.2A"]
    pairs += zip(claims_4_3(narrow, profile), claims_4_3({**narrow, **wide}, profile))
    pairs += [(a, b) for a, b in zip(claims_4_4(narrow, profile),
                                     claims_4_4({**narrow, **wide}, profile)) if a.thesis == e1]
    pairs += zip(claims_4_5(narrow, profile), claims_4_5({**narrow, **wide}, profile))
    for a, b in pairs:
        rows.append({"figure": a.figure, "claim": a.thesis, "statistic": a.statistic,
                     "32 × 32 (this page)": readable(a.value, b.value),
                     "400 × 300 (the code's)": readable(b.value, a.value), "seeds": seeds})
    return rows


def sensitivity(results, variants, profile) -> list[SensitivityRow]:
    """The verdicts of the claims each deviation could move, on the sensitivity runs' seeds.

    They are given under this page's default (the same seeds of the book's runs) and under
    the deviation's other value. ``variants``:
    :func:`devrl.clic.experiments.sensitivity_results` (CLIC-RND's runs stand
    for themselves under the LP variants, which do not change them)."""
    rows = analysis_rows(results, profile)
    for deviation, figures in SENSITIVE_FIGURES.items():
        seeds = len(next(iter(variants[deviation].values())))
        default = {n: r[:seeds] for n, r in results.items()}
        other = {**default, **variants[deviation]}
        for figure in figures:
            pairs = zip(CLAIMS[figure](default, profile), CLAIMS[figure](other, profile))
            rows += setting_rows(SENSITIVITY_LABELS[deviation],
                               ((a, b) for a, b in pairs if a.figure == figure))
    return rows
