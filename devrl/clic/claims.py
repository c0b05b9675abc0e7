"""Chapter 4's claims, each tested on the regenerated data (thesis §4.3-4.5)."""

from __future__ import annotations

from itertools import combinations

import numpy as np
from scipy.stats import kendalltau

from devrl.claims import Claim, verdict_rng
from devrl.clic.analysis import (area, final, first_reach, global_competence, per_object,
                                 steps_of)
from devrl.clic.layouts import LAYOUTS, shortest_path_length
from devrl.stats import bootstrap_ci, bootstrap_contrast_ci


def _exact(value, **kwargs) -> Claim:
    """A claim about the environment definitions: an exact count, no sampling."""
    return Claim.test(chapter=4, figure="4.1", value=value, ci=(value, value), **kwargs)


def layout_claims(profile: str) -> list[Claim]:
    """§4.3.3's description of E6 and Eh, checked on the object lists used."""
    e6, eh = LAYOUTS["E6"], LAYOUTS["Eh"]
    shared = sum(len(set(a) & set(b)) for a, b in combinations(e6.objects, 2))
    spread = max(e6.lengths) - min(e6.lengths)
    not_nested = sum(not set(a) <= set(b) for a, b in zip(eh.objects, eh.objects[1:]))
    e6_path = shortest_path_length(e6.objects[0])
    expected = ("<", "<", "=", ">", ">", ">")  # thesis: O1, O2 easier, O3 same, O4-O6 harder
    observed = tuple("<" if p < e6_path else "=" if p == e6_path else ">"
                     for p in map(shortest_path_length, eh.objects))
    matches = sum(e == o for e, o in zip(expected, observed))
    return [
        _exact(thesis="E6: objects are independent, L_i ∩ L_j = ∅",
               statistic="cells shared by two E6 objects", value=shared,
               direction="less", threshold=0.5, profile=profile, n=len(e6.objects)),
        _exact(thesis="E6: objects have the same difficulty, l_i = l_j",
               statistic="max l_i − min l_i in E6", value=spread,
               direction="equivalent", threshold=0, margin=0.5, profile=profile,
               n=len(e6.objects)),
        _exact(thesis="Eh: hierarchical objects, L_1 ⊂ L_2 ⊂ … ⊂ L_6",
               statistic="pairs (L_i, L_i+1) with L_i ⊄ L_i+1", value=not_nested,
               direction="less", threshold=0.5, profile=profile, n=len(eh.objects) - 1),
        _exact(thesis="Eh: O1, O2 easier than E6's objects, O3 the same, O4–O6 harder",
               statistic="Eh objects whose shortest path compares to E6's (14) as stated",
               value=matches, direction="equivalent", threshold=len(expected), margin=0.5,
               profile=profile, n=len(expected)),
    ]


#: Competence at which an object counts as mastered.
MASTERED = 0.9


def _claim(figure, thesis, statistic, estimate, direction, profile, n, **kwargs) -> Claim:
    return Claim.from_estimate(estimate, chapter=4, figure=figure, thesis=thesis,
                               statistic=statistic, direction=direction, profile=profile, n=n,
                               **kwargs)


def _mean(values):
    values = np.asarray(values, dtype=float)
    values = values[~np.isnan(values)]
    if len(values) < 2:
        return float("nan"), float("nan"), float("nan")
    return bootstrap_ci(values, rng=verdict_rng())


def _contrast(groups, weights):
    return bootstrap_contrast_ci(groups, weights, rng=verdict_rng())


def _kept(kept, which: str) -> str:
    """The note of a CLIC vs CLIC-RND claim that keeps only the seeds with an event."""
    return f"percentile bootstrap over the seeds {which}: {kept[0]} CLIC, {kept[1]} CLIC-RND"


def _auc_difference(results, a, b):
    return _contrast((area(results[a]), area(results[b])), (1, -1))


def claims_4_2(results, profile) -> list[Claim]:
    """Figure 4.2: Bob's influence in E6 (A) and Eh (B)."""
    e6 = {bob: f"E6/CLIC/{bob}" for bob in ("none", "123", "all")}
    eh = {bob: f"Eh/CLIC/{bob}" for bob in ("none", "4", "56")}
    n = len(results[e6["all"]])
    plateau = _plateau_at_shown_objects(results[e6["123"]])
    competence_4 = per_object(results[eh["4"]], "competence")
    auc = "mean C(k) over the run"
    return [
        _claim("4.2A", "CLIC learns faster the more objects Bob acts on: all > O1–O3",
               f"{auc}: Bob on all − Bob on O1–O3", _auc_difference(results, e6["all"], e6["123"]),
               "greater", profile, n),
        _claim("4.2A", "CLIC learns faster the more objects Bob acts on: O1–O3 > none",
               f"{auc}: Bob on O1–O3 − no Bob", _auc_difference(results, e6["123"], e6["none"]),
               "greater", profile, n),
        _claim("4.2A", "with Bob on O1–O3, C(k) first plateaus near 0.5",
               "C(k) when O1–O3 first reach mean competence 0.9 (≈ 0.5 ± 0.15)",
               _mean(plateau), "equivalent", profile, int(np.sum(~np.isnan(plateau))),
               threshold=0.5, margin=0.15),
        _claim("4.2B", "in Eh, Bob on O5, O6 yields control of all objects",
               "final C(k) (last 10% of logs), Bob on O5, O6 (> 0.9)",
               _mean(final(global_competence(results[eh["56"]]))), "greater", profile, n,
               threshold=MASTERED),
        _claim("4.2B", "Bob on O4 yields control of O1–O4",
               "final mean C_k over O1–O4, Bob on O4 (> 0.9)",
               _mean(final(competence_4[..., :4].mean(-1))), "greater", profile, n,
               threshold=MASTERED),
        _claim("4.2B", "with Bob on O4, the harder O5, O6 are not discovered",
               "final mean C_k over O5, O6, Bob on O4 (< 0.1)",
               _mean(final(competence_4[..., 4:].mean(-1))), "less", profile, n, threshold=0.1),
        _claim("4.2B", "no Bob learns least: Bob on O4 > none", f"{auc}: Bob on O4 − no Bob",
               _auc_difference(results, eh["4"], eh["none"]), "greater", profile, n),
        _claim("4.2B", "no Bob learns least: Bob on O5, O6 > none",
               f"{auc}: Bob on O5, O6 − no Bob", _auc_difference(results, eh["56"], eh["none"]),
               "greater", profile, n),
    ]


def _plateau_at_shown_objects(runs) -> np.ndarray:
    shown = per_object(runs, "competence")[..., :3].mean(-1)
    when = first_reach(shown, MASTERED)
    c = global_competence(runs)
    return np.array([c[s, t] if t < c.shape[1] else np.nan for s, t in enumerate(when)])


def _order_agreement(runs) -> np.ndarray:
    """Per seed, Kendall's τ between the objects' mastery times and their order."""
    when = first_reach(per_object(runs, "competence"), MASTERED)
    order = np.arange(when.shape[1])
    return np.array([kendalltau(order, w).statistic if len(set(w)) > 1 else np.nan
                     for w in when])


def _objects_in_progress(runs) -> np.ndarray:
    """Per seed, the mean number of objects being learnt (0.1 < C_k < 0.9) at a time."""
    c = per_object(runs, "competence")
    return ((c > 0.1) & (c < MASTERED)).sum(-1).mean(-1)


def claims_4_3(results, profile) -> list[Claim]:
    """Figure 4.3: following a teaching Bob in E6."""
    rnd, clic = results["E6/CLIC-RND/teaching"], results["E6/CLIC/teaching"]
    tau_rnd, tau_clic = _order_agreement(rnd), _order_agreement(clic)
    valid = lambda x: x[~np.isnan(x)]  # noqa: E731
    tau = (_contrast((valid(tau_clic), valid(tau_rnd)), (1, -1))
           if min(len(valid(tau_clic)), len(valid(tau_rnd))) >= 2 else (np.nan,) * 3)
    n = len(clic)
    kept = (len(valid(tau_clic)), len(valid(tau_rnd)))
    return [
        _claim("4.3", "CLIC follows Bob's teaching order more closely than CLIC-RND",
               "Kendall τ(mastery time, object order): CLIC − CLIC-RND", tau, "greater",
               profile, sum(kept), note=_kept(kept, "that master two objects at different times")),
        _claim("4.3", "CLIC learns mostly one object at a time",
               "mean number of objects with 0.1 < C_k < 0.9: CLIC − CLIC-RND",
               _contrast((_objects_in_progress(clic), _objects_in_progress(rnd)), (1, -1)),
               "less", profile, n),
        _claim("4.3", "following Bob's order gives no global speed-up in E6",
               "mean C(k): CLIC − CLIC-RND (≈ 0 ± 0.05)",
               _auc_difference(results, "E6/CLIC/teaching", "E6/CLIC-RND/teaching"),
               "equivalent", profile, n, margin=0.05),
    ]


def claims_4_4(results, profile) -> list[Claim]:
    """Figure 4.4: uncontrollable objects in E6, E3, E1."""
    auc = {name: area(results[name]) for name in
           [f"{e}/{a}/all" for e in ("E6", "E3", "E1") for a in ("CLIC", "CLIC-RND")]}
    n = len(auc["E6/CLIC/all"])
    diff = "mean C(k): CLIC − CLIC-RND"
    return [
        _claim("4.4", "in E6, CLIC ≈ CLIC-RND", f"{diff}, E6 (≈ 0 ± 0.05)",
               _contrast((auc["E6/CLIC/all"], auc["E6/CLIC-RND/all"]), (1, -1)),
               "equivalent", profile, n, margin=0.05),
        _claim("4.4", "in E3, CLIC learns faster than CLIC-RND", f"{diff}, E3",
               _contrast((auc["E3/CLIC/all"], auc["E3/CLIC-RND/all"]), (1, -1)),
               "greater", profile, n),
        _claim("4.4", "in E1, CLIC learns faster than CLIC-RND", f"{diff}, E1",
               _contrast((auc["E1/CLIC/all"], auc["E1/CLIC-RND/all"]), (1, -1)),
               "greater", profile, n),
        _claim("4.4", "the gap is wider in E1 than in E3", f"({diff}) in E1 − in E3",
               _contrast((auc["E1/CLIC/all"], auc["E1/CLIC-RND/all"], auc["E3/CLIC/all"],
                          auc["E3/CLIC-RND/all"]), (1, -1, -1, 1)), "greater", profile, n),
        _claim("4.4", "CLIC-RND's variance grows with the number of uncontrollable objects",
               "std over seeds of CLIC-RND's mean C(k): E1 − E6",
               bootstrap_contrast_ci((auc["E1/CLIC-RND/all"], auc["E6/CLIC-RND/all"]), (1, -1),
                                     statistic=np.std, rng=verdict_rng()), "greater", profile, n),
    ]


def _late_share(imitation: np.ndarray, a: int, b: int, fraction: float = 0.25) -> np.ndarray:
    """Per seed, I(O_a) / (I(O_a) + I(O_b)) over the last ``fraction`` of the logs."""
    n = max(1, int(round(imitation.shape[1] * fraction)))
    late = imitation[:, -n:].sum(1)
    total = late[:, a] + late[:, b]
    return np.where(total > 0, late[:, a] / np.maximum(total, 1), np.nan)


def claims_4_5(results, profile) -> list[Claim]:
    """Figure 4.5: the E1 runs of Figure 4.4, object by object."""
    rnd, clic = results["E1/CLIC-RND/all"], results["E1/CLIC/all"]
    imitation = {a: per_object(r, "imitation") for a, r in (("rnd", rnd), ("clic", clic))}
    peak = steps_of(clic)[per_object(clic, "progress")[..., 0].argmax(1)]
    n = len(clic)
    return [
        _claim("4.5", "CLIC's LP on O1 has a bump around 50K steps",
               "step of CLIC's largest LP_k(O1) (≈ 50,000 ± 25,000)", _mean(peak),
               "equivalent", profile, n, threshold=50_000, margin=25_000),
        _claim("4.5", "CLIC imitates O1 more than CLIC-RND", "Σ_k I_k(O1): CLIC − CLIC-RND",
               _contrast((imitation["clic"][..., 0].sum(1), imitation["rnd"][..., 0].sum(1)),
                         (1, -1)), "greater", profile, n),
        _claim("4.5", "CLIC imitates the uncontrollable O6 less than CLIC-RND",
               "Σ_k I_k(O6): CLIC − CLIC-RND",
               _contrast((imitation["clic"][..., 5].sum(1), imitation["rnd"][..., 5].sum(1)),
                         (1, -1)), "less", profile, n),
        _claim("4.5", "once O1 is mastered, CLIC imitates O1 and O6 equally again",
               "CLIC, last quarter: I(O1) / (I(O1) + I(O6)) (≈ 0.5 ± 0.1)",
               _mean(_late_share(imitation["clic"], 0, 5)), "equivalent", profile, n,
               threshold=0.5, margin=0.1),
    ]


def claims_4_6(results, profile) -> list[Claim]:
    """Figure 4.6: CLIC against CLIC-RND in Eh, Bob random or teaching."""
    auc = {name: area(results[name]) for name in
           [f"Eh/{a}/{b}" for a in ("CLIC", "CLIC-RND") for b in ("all", "teaching")]}
    n = len(auc["Eh/CLIC/all"])
    diff = "mean C(k): CLIC − CLIC-RND"
    return [
        _claim("4.6", "in Eh, CLIC beats CLIC-RND when Bob acts on random objects",
               f"{diff}, Bob random",
               _contrast((auc["Eh/CLIC/all"], auc["Eh/CLIC-RND/all"]), (1, -1)), "greater",
               profile, n),
        _claim("4.6", "in Eh, CLIC beats CLIC-RND when Bob teaches", f"{diff}, Bob teaching",
               _contrast((auc["Eh/CLIC/teaching"], auc["Eh/CLIC-RND/teaching"]), (1, -1)),
               "greater", profile, n),
        _claim("4.6", "the benefit is larger when Bob teaches",
               f"({diff}) teaching − random",
               _contrast((auc["Eh/CLIC/teaching"], auc["Eh/CLIC-RND/teaching"],
                          auc["Eh/CLIC/all"], auc["Eh/CLIC-RND/all"]), (1, -1, -1, 1)),
               "greater", profile, n),
    ]


def _imitation_of_mastered(runs, start_fraction: float = 0.5) -> np.ndarray:
    """Per seed, the share of imitation minibatches spent on objects already
    mastered (C_k ≥ 0.9 at the previous log), over the second half of the run."""
    competence, imitation = per_object(runs, "competence"), per_object(runs, "imitation")
    mastered = competence[:, :-1] >= MASTERED
    imitation = imitation[:, 1:]
    start = int(imitation.shape[1] * start_fraction)
    spent = (imitation * mastered)[:, start:].sum((1, 2))
    total = imitation[:, start:].sum((1, 2))
    return np.where(total > 0, spent / np.maximum(total, 1), np.nan)


def _imitation_of_o1_after_mastery(runs) -> np.ndarray:
    """Per seed, the share of imitation spent on O1 after C_k(O1) first reaches 0.9."""
    competence, imitation = per_object(runs, "competence"), per_object(runs, "imitation")
    when = first_reach(competence[..., 0], MASTERED)
    shares = []
    for seed, t in enumerate(when):
        after = imitation[seed, t + 1:]
        total = after.sum()
        shares.append(after[:, 0].sum() / total if total > 0 else np.nan)
    return np.array(shares)


def claims_4_7(results, profile) -> list[Claim]:
    """Figure 4.7: imitation of mastered objects in Eh with a teaching Bob."""
    rnd, clic = results["Eh/CLIC-RND/teaching"], results["Eh/CLIC/teaching"]
    after = {a: _imitation_of_o1_after_mastery(r) for a, r in (("clic", clic), ("rnd", rnd))}
    valid = {a: v[~np.isnan(v)] for a, v in after.items()}
    kept_o1 = (len(valid["clic"]), len(valid["rnd"]))
    o1 = (_contrast((valid["clic"], valid["rnd"]), (1, -1))
          if min(map(len, valid.values())) >= 2 else (np.nan,) * 3)
    mastered = {a: _imitation_of_mastered(r) for a, r in (("clic", clic), ("rnd", rnd))}
    valid = {a: v[~np.isnan(v)] for a, v in mastered.items()}
    kept_spent = (len(valid["clic"]), len(valid["rnd"]))
    spent = (_contrast((valid["rnd"], valid["clic"]), (1, -1))
             if min(map(len, valid.values())) >= 2 else (np.nan,) * 3)
    return [
        _claim("4.7", "CLIC stops imitating O1 once it masters it (unlike CLIC-RND)",
               "share of imitation on O1 after C_k(O1) ≥ 0.9: CLIC − CLIC-RND", o1, "less",
               profile, sum(kept_o1), note=_kept(kept_o1, "that master O1 and imitate after")),
        _claim("4.7", "CLIC-RND keeps imitating mastered easy objects",
               "share of imitation on mastered objects, 2nd half: CLIC-RND − CLIC", spent,
               "greater", profile, sum(kept_spent),
               note=_kept(kept_spent, "that imitate in the 2nd half")),
    ]
