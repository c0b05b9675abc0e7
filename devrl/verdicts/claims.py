"""Claims: a thesis sentence about a figure, tested on the regenerated data.

Each claim is reduced to one statistic with a confidence interval (a
difference of areas under curves, a count, a proportion...) and a direction.
Its verdict is *holds* when the whole interval lies on the claimed side,
*does not hold* when the whole interval lies on the other side (or outside the
equivalence margin), *inconclusive* when it straddles the boundary, and *no
verdict* when no calibrated interval exists for these values. A claim about steps the
profile's runs do not reach (the thesis' "first 150K steps" in a 100K-step run)
is *not testable at this profile*: it is never judged on a rescaled window. A
claim that does not reproduce is reported as such: nothing here is tuned to
make it hold.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import asdict, dataclass, field, replace
from dataclasses import fields as dataclass_fields
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import norm

from devrl.runs.files import atomic_write
from devrl.runs.validation import check_choice, check_float
from devrl.verdicts import stats

HOLDS, FAILS, INCONCLUSIVE = "holds", "does not hold", "inconclusive"
NO_VERDICT, NOT_TESTABLE = "no verdict", "not testable at this profile"
VERDICTS = (HOLDS, FAILS, INCONCLUSIVE, NO_VERDICT, NOT_TESTABLE)
DECIDED = (HOLDS, FAILS)
#: greater: statistic > threshold; less: statistic < threshold;
#: equivalent: |statistic - threshold| < margin.
DIRECTIONS = ("greater", "less", "equivalent")
ROUNDING = 1e-9
#: Seed of every random draw behind a verdict (Chapter 3's simulated test noise), so the
#: same data give the same verdict.
VERDICT_SEED = 2019


def verdict_rng() -> np.random.Generator:
    """A fresh generator for a verdict's random draws."""
    return np.random.default_rng(VERDICT_SEED)


#: A statistic's interval at a given confidence: ``(estimate, low, high)``.
IntervalAt = Callable[[float], tuple[float, float, float]]
#: Per-run values, each sample named as the interval functions call it (:func:`named_samples`).
Samples = tuple[tuple[str, np.ndarray], ...]


@dataclass(frozen=True, eq=False)
class Estimate:
    """A statistic with its 95% interval, read as the triple ``(value, low, high)``
    (it unpacks and indexes as one), and what a claim built from it keeps."""

    value: float
    low: float
    high: float
    #: The interval at another confidence: what a claim's p-value and the book's
    #: multiplicity adjustment are computed from (None: not available).
    at: IntervalAt | None = None
    #: The measured kind of the values (:func:`devrl.verdicts.stats.measured_kind`).
    kind: str = ""
    #: The interval's name on the page.
    method: str = ""
    #: ``{analysis: Estimate}``: the same claim under another calibrated interval
    #: method or reading, whose verdict the claim records beside its own.
    alternatives: Mapping[str, Estimate] = field(default_factory=dict)
    #: The claim's boundary on this estimate's scale where it is not the claim's own
    #: (an alternative measuring the claim another way); None: the claim's.
    threshold: float | None = None
    #: The per-run values it was computed from, kept for the page's download.
    samples: Samples = ()

    @classmethod
    def of(cls, triple, at: IntervalAt | None = None, kind: str = "", method: str = "",
           **fields) -> Estimate:
        """The estimate of an ``(estimate, low, high)`` triple."""
        value, low, high = (float(x) for x in triple)
        return cls(value, low, high, at, kind, method, **fields)

    def __iter__(self) -> Iterator[float]:
        return iter((self.value, self.low, self.high))

    def __getitem__(self, index: int) -> float:
        return (self.value, self.low, self.high)[index]

    def __len__(self) -> int:
        return 3


#: What every interval function returns: an estimate and the note saying how it was
#: computed.
Found = tuple[Estimate, str]


#: The names of a claim's samples, as the interval functions of :mod:`devrl.verdicts.stats`
#: call their arguments: x for one sample, a and b for a pair (the statistic's a − b).
SAMPLE_NAMES = {1: ("x",), 2: ("a", "b")}


def named_samples(*samples) -> tuple[tuple[str, np.ndarray], ...]:
    """``((name, values), ...)``: each sample's values per seed or trial, in the
    order they entered the statistic (the pairing order for a pair), named by
    :data:`SAMPLE_NAMES`; read-only copies, so that what the caller later does
    to its arrays cannot change what a claim says it was computed from."""
    named = []
    for name, values in zip(SAMPLE_NAMES[len(samples)], samples, strict=True):
        values = np.array(values, dtype=float)
        values.flags.writeable = False
        named.append((name, values))
    return tuple(named)


def decision_p(at, direction: str, threshold: float = 0.0, margin: float = 0.0) -> float | None:
    """The p-value of a claim's verdict, by inverting its interval: with c* the
    largest confidence at which the interval ``at(c)`` still decides the claim (it
    holds, or it does not hold), p = 1 − c*, so that the claim is decided at 95%
    exactly when p < 0.05. One decision per claim, whichever way it goes: this is
    what a family-wise or false-discovery adjustment over the book's claims
    takes. None without ``at``; 1 when no confidence decides it."""
    if at is None:
        return None

    def decided(confidence):
        _, low, high = at(confidence)
        return verdict(low, high, direction, threshold, margin) in (HOLDS, FAILS)

    low, high = 0.0, 1.0 - 1e-12
    if not decided(low + 1e-9):
        return 1.0
    if decided(high):
        return 1e-12
    for _ in range(50):  # intervals nest as the confidence grows: bisect the boundary
        middle = (low + high) / 2
        low, high = (middle, high) if decided(middle) else (low, middle)
    return 1.0 - low


#: The intervals a claim may use: function, name on the page, and the key its
#: coverage is verified under in :data:`devrl.verdicts.stats.CALIBRATED`.
INTERVALS: dict[str, tuple[Callable[..., tuple[float, float, float]], str, str]] = {
             "t": (stats.t_interval, "t", "t"),
             "paired_t": (stats.paired_t_interval, "paired t", "paired_t"),
             "paired_sd_ratio": (stats.paired_sd_ratio_interval, "Pitman–Morgan interval",
                                 "paired_sd_ratio"),
             "median": (stats.median_interval, "sign-test interval of the median", "median"),
             "paired_median": (stats.paired_median_interval,
                               "sign-test interval of the median paired difference", "median")}
#: The key under which each interval a claim names (its page name) is verified
#: (:data:`devrl.verdicts.stats.CALIBRATED`, :data:`devrl.verdicts.stats.TOST_CALIBRATED`).
METHOD_KEYS = {**{name: key for _, name, key in INTERVALS.values()},
               "Clopper–Pearson": "binomial",
               "sign-test interval of the median, censored": "median"}
#: The other reasonable method for the same location (the mean or the median):
#: a claim records its verdict under it, and when the values' measured kind
#: rules the first out, the verdict is the other's.
OTHER_METHOD = {"t": "median", "median": "t", "paired_t": "paired_median",
                "paired_median": "paired_t"}


def _estimate(method: str, kind: str, samples, support) -> Estimate | None:
    """``method``'s Estimate on ``samples`` when it is calibrated for ``kind`` at
    their n, else None."""
    function, name, key = INTERVALS[method]
    if len(samples[0]) < 3 or not stats.calibrated(key, kind, len(samples[0])):
        return None

    def at(confidence):
        found = function(*samples, confidence=confidence)
        return found if support is None else stats.clipped(found, *support)
    triple = at(0.95)
    return None if np.isnan(triple[1]) else Estimate.of(triple, at, kind, name)


def _share_of_ones(x, unit: str) -> tuple[Estimate, str]:
    """The share of 1s among 0/1 values and its Clopper–Pearson interval (exact;
    a t interval on 0/1 values that are all 1 would be [1, 1])."""
    x = x[np.isfinite(x)]
    k, n = int(x.sum()), len(x)
    return (Estimate.of(stats.binomial_interval(k, n), lambda c: stats.binomial_interval(k, n, c),
                     "binary", "Clopper–Pearson"),
            f"Clopper–Pearson over {n} {unit} (binary values: their mean is a share)")


def interval(method: str, *samples, unit: str = "seeds",
             support: tuple[float, float] | None = None) -> tuple[Estimate, str]:
    """``((estimate, low, high), note)`` of ``method`` on ``samples`` (one value
    per seed or trial each), when :func:`devrl.verdicts.stats.calibrated` verifies it for
    the kind of values they hold, measured from them
    (:func:`devrl.verdicts.stats.measured_kind`), at their n. Where it is not verified and
    the other method for the same location (:data:`OTHER_METHOD`: the sign-test
    median for a t interval) is, the verdict is the other's, and the note says
    so (a t interval on 0/1 values is always Clopper–Pearson's on their share); with neither,
    the interval is (nan, nan), so the claim has no verdict, and the note says
    why. The other method's estimate, where calibrated, rides along as an
    alternative analysis. ``support``: the values the statistic can
    take (a share's [0, 1]); the interval is cut to it (:func:`devrl.verdicts.stats.clipped`,
    which keeps its coverage). Whichever interval it is, the estimate carries
    ``samples`` (:func:`named_samples`): the single gate every chapter's claims
    go through is where their per-run values are all at hand."""
    check_choice("method", method, INTERVALS)
    samples = tuple(np.asarray(s, dtype=float) for s in samples)
    estimate, note = _interval(method, samples, unit, support)
    return replace(estimate, samples=named_samples(*samples)), note


def _interval(method: str, samples: tuple, unit: str, support) -> tuple[Estimate, str]:
    """:func:`interval` on validated float ``samples``, without their values."""
    n, nan = len(samples[0]), float("nan")
    if not any(np.isfinite(s).any() for s in samples):
        return Estimate(nan, nan, nan), f"no value over {n} {unit}: no verdict"
    kind = stats.measured_kind(*samples)
    if kind == "binary" and method == "t":  # a mean of 0/1 values is a share: exact interval,
        return _share_of_ones(samples[0], unit)  # which a t interval is not near 0 or 1
    other = OTHER_METHOD.get(method)
    found = _estimate(method, kind, samples, support)
    second = _estimate(other, kind, samples, support) if other else None
    name = INTERVALS[method][1]
    if found is not None:
        if second is not None:
            found = replace(found, alternatives={f"interval: {second.method}": second})
        return found, f"{name} over {n} {unit} ({kind.replace('_', ' ')} values)"
    if second is not None:
        return second, (f"{second.method} over {n} {unit}: the {name} interval is not verified "
                        f"for {kind.replace('_', ' ')} values at n = {n}")
    estimate = INTERVALS[method][0](*samples) if n >= 3 else (nan, nan, nan)
    return (Estimate(estimate[0], nan, nan, kind=kind, method=name),
            f"{name} not verified for {kind.replace('_', ' ')} values at n = {n} {unit}: no verdict")


#: The fewest pairs whose order is known that can decide a time-to-event claim at
#: 95%: with 5, even 5 of 5 leave the Clopper–Pearson interval across ½.
MIN_INFORMATIVE = 6


def first_event(a, b, horizon: float, unit: str = "trials") -> Found:
    """``((share, low, high), note)``: in how many of the pairs (a[i], b[i]) whose
    order is known a's event comes first, for times to an event that may never
    happen within the run (a time ≥ ``horizon`` is censored). A claim "a reacts
    faster than b" is this share > ½. Pairs where neither event happens are no
    evidence for either side, never a tie that refutes the claim: with fewer than
    :data:`MIN_INFORMATIVE` informative pairs the interval cannot exclude ½ and
    the note says so."""
    estimate, informative, neither = stats.paired_first_event(a, b, horizon)
    estimate = Estimate.of(estimate, lambda c: stats.paired_first_event(a, b, horizon, c)[0],
                        "censored", "Clopper–Pearson of the paired first event",
                        samples=named_samples(a, b))
    censored = ("a trial without the event censored" if np.isinf(horizon) else
                f"events censored at {horizon:,g}")
    note = (f"Clopper–Pearson over the {informative} of {len(a)} {unit} whose order is known "
            f"({censored}); in {neither} neither event happens")
    if informative < MIN_INFORMATIVE:
        note += f": fewer than {MIN_INFORMATIVE} informative pairs cannot decide"
    return replace(estimate, alternatives=restricted_mean(a, b, horizon)), note


def restricted_mean(a, b, horizon: float) -> dict[str, Estimate]:
    """The comparison of :func:`first_event` read as a difference of times: how
    much earlier a's event comes than b's on average, each time capped at the
    horizon (a restricted mean time: a censored run counts as the horizon, a lower
    bound of its time), over the pairs, > 0 when a is faster. With an infinite
    ``horizon`` (an event that never happens is inf) the cap is the latest event
    seen in either sample. ``{analysis: Estimate}``: the paired t interval where
    the differences' measured kind admits it (:func:`interval`), else nothing.
    Never the median difference: where most pairs are censored ties it is 0 on
    [0, 0], the refutation by ties that :func:`first_event` exists to avoid."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    seen = np.concatenate([a[np.isfinite(a)], b[np.isfinite(b)]])
    cap = horizon if np.isfinite(horizon) else (seen.max() if seen.size else np.nan)
    if not np.isfinite(cap):
        return {}
    found, _ = interval("paired_t", np.minimum(b, cap), np.minimum(a, cap))
    if found.method != INTERVALS["paired_t"][1] or not np.isfinite(found[1]):
        return {}
    found = replace(found, threshold=0.0, alternatives={})
    return {f"restricted mean time to {cap:,g} steps, interval: {found.method}": found}


def sign(a, b, unit: str = "seeds") -> Found:
    """``((share, low, high), note)``: the share of the pairs (a[i], b[i]) that
    differ in which a > b (the sign test's Clopper–Pearson interval). A claim
    "a exceeds b" on counts that are mostly tied (0 and 0) is this share > ½:
    ties are no evidence for either side, and with fewer than
    :data:`MIN_INFORMATIVE` untied pairs the note says the test cannot decide."""
    estimate, untied = stats.paired_sign_interval(a, b)
    estimate = Estimate.of(estimate, lambda c: stats.paired_sign_interval(a, b, c)[0],
                        stats.measured_kind(a, b), "sign test", samples=named_samples(a, b))
    note = f"sign test: Clopper–Pearson over the {untied} of {len(a)} {unit} that differ"
    if untied < MIN_INFORMATIVE:
        note += f": fewer than {MIN_INFORMATIVE} cannot decide"
    return estimate, note


def verdict(low: float, high: float, direction: str, threshold: float = 0.0,
            margin: float = 0.0) -> str:
    """The verdict of a claim whose statistic has confidence interval [low, high]."""
    check_choice("direction", direction, DIRECTIONS)
    check_float("margin", margin, low=0.0)
    if np.isnan(low) or np.isnan(high):  # no calibrated interval, or no value at all
        return NO_VERDICT
    if low > high:
        raise ValueError(f"confidence interval [{low}, {high}] has low > high")
    # Bounds within ROUNDING of the boundary count as on it: float rounding
    # (an interval bound of 1e-16 for an exact 0) never decides a verdict.
    # An unbounded end (a censored upper bound) stays unbounded.
    low, high = (round(x / ROUNDING) * ROUNDING if np.isfinite(x) else x for x in (low, high))
    if direction == "greater":
        return HOLDS if low > threshold else FAILS if high <= threshold else INCONCLUSIVE
    if direction == "less":
        return HOLDS if high < threshold else FAILS if low >= threshold else INCONCLUSIVE
    if threshold - margin < low and high < threshold + margin:
        return HOLDS
    if high <= threshold - margin or low >= threshold + margin:
        return FAILS
    return INCONCLUSIVE


#: Greek letters and signs of the thesis' sentences, spelt out in claim ids.
_SPELT = {"ε": "eps", "ν": "nu", "μ": "mu", "≈": "approx", "≫": "much-more-than", ">": "gt",
          "<": "lt", "=": "eq", "≤": "le", "≥": "ge", "⊂": "subset", "–": "-", "−": "minus"}


def slug(text: str) -> str:
    """``text`` as a lower-case, hyphenated name, its signs spelt out."""
    for sign, spelt in _SPELT.items():
        text = text.replace(sign, f" {spelt} ")
    parts = (p.strip(".") for p in re.findall(r"[a-z0-9.]+", text.lower().replace("'", "")))
    return "-".join(p for p in parts if p)


@dataclass(frozen=True)
class Claim:
    """One thesis claim about one figure, with its test on the data."""

    chapter: int
    figure: str  # e.g. "4.2A"
    thesis: str  # the thesis' sentence, abridged
    statistic: str  # what is measured, e.g. "AUC C(k): CLIC - CLIC-RND"
    value: float
    ci_low: float
    ci_high: float
    verdict: str
    profile: str
    n: int  # seeds (or items) that entered the statistic
    note: str = ""  # how the interval was computed, or why the claim is not testable
    p_value: float | None = None  # of its verdict (:func:`decision_p`); None: none
    direction: str = ""  # of the claim (:data:`DIRECTIONS`), against threshold ± margin
    threshold: float = 0.0
    margin: float = 0.0
    kind: str = ""  # of the values, measured (:func:`devrl.verdicts.stats.measured_kind`)
    method: str = ""  # of the interval
    #: the claim under its other reasonable analyses: ``{"analysis", "value",
    #: "ci_low", "ci_high", "verdict"}`` each (None: a sensitivity table's row,
    #: which gives the verdict only; :func:`with_analyses`)
    alternatives: tuple = ()
    #: the sensitivity table's rows that read the claim under another setting of
    #: the agent (the original code's, or another documented one): ``{"setting",
    #: "n", "default", "other"}`` each, the verdicts on that row's runs under the
    #: page's setting and the other (:func:`with_analyses`); None: no row reads it
    settings: tuple | None = None
    #: the single runs without which the verdict changes: ``{"unit", "run",
    #: "without"}`` each (:func:`single_run_influence`, :func:`with_influence`);
    #: None: not measured
    influence: tuple | None = None
    #: the claim judged on the fresh runs and on the book's and fresh runs pooled
    #: (:func:`with_seeds`): ``{"fresh", "fresh_value", "fresh_ci", "n_fresh",
    #: "pooled", "n_pooled"}``; None until they are in
    seeds: dict | None = None
    #: the smallest effect of interest around the boundary (:mod:`devrl.verdicts.effects`,
    #: or an equivalence claim's own margin) and the two one-sided tests' verdict
    #: against it (:data:`TOST`), "" without one
    delta: float | None = None
    tost: str = ""
    #: the per-run values it was computed from, ``((name, values), ...)``
    #: (:func:`named_samples`): the page's download of them, never claims.json
    #: (:func:`claim_record`), so a claim read back has none and equals the one written
    values: tuple = field(default=(), compare=False, repr=False)

    @property
    def fresh(self) -> dict:
        """:attr:`seeds`, for a claim already judged on its fresh runs."""
        if self.seeds is None:
            raise ValueError(f"claim {self.id} is not judged on fresh runs yet")
        return self.seeds

    @property
    def axes(self) -> dict[str, Axis]:
        """The claim's robustness on each axis it can be moved along
        (:data:`AXES`): the analysis (other readings and interval methods, and one
        run left out), the setting (the sensitivity table's other values), the
        seeds (fresh runs)."""
        return {"analysis": _analysis_axis(self), "setting": _setting_axis(self),
                "seeds": _seeds_axis(self)}

    @property
    def robustness(self) -> str:
        """"robust" when the verdict is the same on every axis measured for it,
        "fragile" when one moves it (:attr:`flips` names what does), "one
        analysis" when no axis was measured; "" for a claim without a verdict
        (not testable, or no calibrated interval)."""
        if self.verdict in (NOT_TESTABLE, NO_VERDICT):
            return ""
        measured = [a for a in self.axes.values() if a.measured]
        if not measured:
            return "one analysis"
        return "fragile" if any(a.moves for a in measured) else "robust"

    @property
    def flips(self) -> list[str]:
        """What moves the verdict, axis by axis, in words."""
        return [f"{name}: {move}" for name, axis in self.axes.items() for move in axis.moves]

    @property
    def ruled_out(self) -> RuledOut | None:
        """What an undecided claim's interval excludes (:func:`ruled_out`)."""
        return ruled_out(self)

    @property
    def id(self) -> str:
        """A stable name for the claim, from its figure and its sentence, e.g.
        ``3.3-active-eps-beats-random-eps``: the same at every profile and rerun."""
        return f"{self.figure}-{slug(self.thesis)}"

    @classmethod
    def test(cls, *, chapter, figure, thesis, statistic, value, ci, direction, profile, n,
             threshold=0.0, margin=0.0, note="", at=None, kind="", method="",
             alternatives=None, values=()) -> Claim:
        """Build a claim and compute its verdict from ``ci = (low, high)``, its
        p-value from ``at`` (the interval at any confidence) where given, and the
        verdict under each of ``alternatives`` (``{analysis: (estimate, low, high)}``);
        ``values``: the per-run values behind it (:func:`named_samples`)."""
        low, high = (float(c) for c in ci)
        others = tuple(alternative(name, triple, direction, _threshold_of(triple, threshold),
                                   margin) for name, triple in (alternatives or {}).items())
        claim = cls(chapter, figure, thesis, statistic, float(value), low, high,
                    verdict(low, high, direction, threshold, margin), profile, int(n), note,
                    decision_p(at, direction, threshold, margin), direction, float(threshold),
                    float(margin), kind, method, others, values=tuple(values))
        delta = smallest_effect(claim)
        if delta is None or at is None:
            return claim
        verified = stats.calibrated(METHOD_KEYS.get(method, ""), kind, int(n),
                                    stats.TOST_CALIBRATED)
        return replace(claim, delta=delta,
                       tost=tost(at, float(threshold), delta) if verified else NO_VERDICT)

    @classmethod
    def untestable(cls, *, chapter, figure, thesis, statistic, profile, needs: int,
                   reached: int) -> Claim:
        """A claim about step ``needs`` of runs that end at step ``reached``."""
        nan = float("nan")
        return cls(chapter, figure, thesis, statistic, nan, nan, nan, NOT_TESTABLE, profile, 0,
                   f"needs runs of {needs:,} steps; this profile's end at {reached:,}")

    @classmethod
    def from_estimate(cls, *, found: tuple[Estimate | tuple, str], **kwargs) -> Claim:
        """:meth:`test` from what an interval function returns, ``found = (estimate,
        note)``, keeping what an :class:`Estimate` carries (a bare ``(estimate, low,
        high)`` triple carries nothing more); ``kwargs``: :meth:`test`'s others."""
        triple, note = found
        estimate = triple if isinstance(triple, Estimate) else Estimate.of(triple)
        return cls.test(value=estimate.value, ci=(estimate.low, estimate.high), note=note,
                        at=estimate.at, kind=estimate.kind, method=estimate.method,
                        alternatives=estimate.alternatives, values=estimate.samples, **kwargs)


def smallest_effect(c: Claim) -> float | None:
    """δ of the claim's two one-sided tests: an equivalence claim's own margin, else
    the one declared for it (:data:`devrl.verdicts.effects.SMALLEST_EFFECTS`), else None."""
    from devrl.verdicts.effects import SMALLEST_EFFECTS

    if c.direction == "equivalent" and c.margin > 0:
        return c.margin
    declared = SMALLEST_EFFECTS.get(c.id)
    return None if declared is None else declared.delta


def _threshold_of(estimate, threshold: float) -> float:
    own = estimate.threshold if isinstance(estimate, Estimate) else None
    return threshold if own is None else own


def alternative(analysis: str, estimate, direction: str, threshold: float = 0.0,
                margin: float = 0.0) -> dict:
    """One other analysis of a claim, with its verdict."""
    value, low, high = (float(x) for x in estimate)
    return {"analysis": analysis, "value": value, "ci_low": low, "ci_high": high,
            "verdict": verdict(low, high, direction, threshold, margin)}


#: The axes a verdict can move along, and what each covers.
AXES = {"analysis": "the page's other readings of the thesis' sentence × the calibrated interval "
                    "methods, and each single run left out",
        "setting": "the sensitivity table's other settings of the agent (the original code's, "
                   "or another documented one), on that row's runs",
        "seeds": "the same claim judged on fresh runs the analysis never saw"}


@dataclass(frozen=True)
class Axis:
    """A claim's robustness along one axis (:data:`AXES`): whether anything was
    measured there, how many analyses, settings or run sets, and what moves the
    verdict, in words."""

    measured: bool
    checked: int = 0
    moves: tuple[str, ...] = ()

    @property
    def status(self) -> str:
        if not self.measured:
            return "not measured"
        return "moves it" if self.moves else "same"


def _which_runs(rows: list[dict], n: int) -> str:
    unit = rows[0]["unit"]
    if len(rows) <= 3:
        return _join_words([f"{unit} {r['run']}" for r in rows])
    return f"any one of {len(rows)} of its {n} {unit}s"


def _join_words(parts: list[str]) -> str:
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def _analysis_axis(c: Claim) -> Axis:
    """Other readings and interval methods that give another verdict (one without a
    calibrated interval says nothing), and the single runs without which it changes."""
    judged = [a for a in c.alternatives if a["verdict"] not in (NO_VERDICT, NOT_TESTABLE)]
    moves = [f"“{a['verdict']}” under {a['analysis']}" for a in judged
             if a["verdict"] != c.verdict]
    influence = c.influence or ()
    for without in dict.fromkeys(r["without"] for r in influence):
        rows = [r for r in influence if r["without"] == without]
        moves.append(f"“{without}” without {_which_runs(rows, c.n)}")
    measured = bool(judged) or c.influence is not None
    return Axis(measured, len(judged) + (c.influence is not None), tuple(moves))


def setting_move(default: str, other: str) -> str:
    """How another setting moves a verdict on the same runs: "same", "reverses
    it", "decides it" or "undecides it" ("" where either setting has no verdict on
    them: no calibrated interval on the row's few runs compares nothing)."""
    if {default, other} & {NO_VERDICT, NOT_TESTABLE}:
        return ""
    if other == default:
        return "same"
    if default in DECIDED and other in DECIDED:
        return "reverses it"
    return "undecides it" if default in DECIDED else "decides it"


def _setting_axis(c: Claim) -> Axis:
    """The setting axis: the rows whose runs under the page's setting read the
    page's verdict, so that the other setting is the only difference (a row whose
    few runs already read otherwise under the page's own setting judges nothing)."""
    rows = [r for r in (c.settings or ()) if setting_move(r["default"], r["other"])
            and r["default"] == c.verdict]
    moves = [f"{setting_move(r['default'], r['other'])} (“{r['default']}” → “{r['other']}”) "
             f"under {r['setting']}, on {r['n']} {'runs' if r['n'] != 1 else 'run'}"
             for r in rows if setting_move(r["default"], r["other"]) != "same"]
    return Axis(bool(rows), len(rows), tuple(moves))


def with_seeds(claims: list[Claim], fresh: list[Claim], pooled: list[Claim]) -> list[Claim]:
    """``claims`` with their verdicts on the fresh runs alone (``fresh``: the same
    page's claims evaluated on them) and on the book's and fresh runs pooled
    (``pooled``): the seeds axis of each."""
    out = []
    for c, f, p in zip(claims, fresh, pooled, strict=True):
        if not (c.figure, c.thesis) == (f.figure, f.thesis) == (p.figure, p.thesis):
            raise ValueError(f"fresh runs gave {f.thesis!r} where {c.thesis!r} was expected")
        out.append(replace(c, seeds={"fresh": f.verdict, "fresh_value": f.value,
                                     "fresh_ci": [f.ci_low, f.ci_high], "n_fresh": f.n,
                                     "pooled": p.verdict, "n_pooled": p.n}))
    return out


#: What the fresh runs say of a claim (:func:`confirmation`).
CONFIRMED, NOT_CONFIRMED, POOLED_DECIDES, POOLED_OPEN = (
    "confirmed", "not confirmed", "decided by the pooled runs", "open on the pooled runs")


def confirmation(c: Claim) -> str:
    """A decided claim is :data:`CONFIRMED` when its fresh runs give the same
    verdict, else :data:`NOT_CONFIRMED`; an inconclusive one is
    :data:`POOLED_DECIDES` or :data:`POOLED_OPEN` by its pooled runs' verdict;
    "" without fresh runs or without a verdict on the book's."""
    if not c.seeds or c.verdict in (NO_VERDICT, NOT_TESTABLE):
        return ""
    if c.verdict in DECIDED:
        return CONFIRMED if c.seeds["fresh"] == c.verdict else NOT_CONFIRMED
    return POOLED_DECIDES if c.seeds["pooled"] in DECIDED else POOLED_OPEN


def _seeds_axis(c: Claim) -> Axis:
    if not c.seeds:
        return Axis(False)
    fresh = c.seeds
    if fresh["fresh"] in (NO_VERDICT, NOT_TESTABLE):
        return Axis(False)
    moves = () if fresh["fresh"] == c.verdict else (
        f"“{fresh['fresh']}” on the {fresh['n_fresh']} fresh runs",)
    return Axis(True, 1, moves)


@dataclass(frozen=True)
class RuledOut:
    """What an undecided claim's 95% interval excludes, in its statistic's units:
    values below ``below`` and above ``above`` (None: that side excludes nothing the
    claim is about)."""

    below: float | None
    above: float | None


def ruled_out(c: Claim) -> RuledOut | None:
    """The bound an inconclusive claim's interval rules out on the side the thesis
    claims: for "a > b" the largest effect still compatible with the data (its
    interval's upper end: a larger one is ruled out at 95%), for "a < b" its lower
    end, for an equivalence both ends. None for a decided claim, one without an
    interval, or an end that excludes nothing: unbounded (a censored time) or at
    the limit a share cannot pass (an interval of a share reaching 0 or 1)."""
    if c.verdict != INCONCLUSIVE or not (np.isfinite(c.ci_low) or np.isfinite(c.ci_high)):
        return None
    share = all(0.0 <= x <= 1.0 for x in (c.value, c.ci_low, c.ci_high, c.threshold))
    low, high = (x if np.isfinite(x) and not (share and x in (0.0, 1.0)) else None
                 for x in (c.ci_low, c.ci_high))
    found = {"greater": RuledOut(None, high), "less": RuledOut(low, None),
             "equivalent": RuledOut(low, high)}.get(c.direction)
    return None if found is None or (found.below is None and found.above is None) else found


#: The verdicts of the two one-sided tests at α = 0.05 against ±δ (the 90% interval
#: of the claim's own method inside (boundary − δ, boundary + δ), or not), and
#: :data:`NO_VERDICT` where that interval's one-sided coverage is not verified for
#: the claim's values (:data:`devrl.verdicts.stats.TOST_CALIBRATED`).
EQUIVALENT, NOT_SHOWN = "equivalent within ±δ", "not shown equivalent"
TOST = (EQUIVALENT, NOT_SHOWN, NO_VERDICT)
#: The confidence of the interval the two one-sided tests at 5% each read.
TOST_CONFIDENCE = 0.90


def tost(at, boundary: float, delta: float) -> str:
    """The two one-sided tests' verdict against ``boundary`` ± ``delta`` from a
    claim's interval at any confidence (``at``): :data:`EQUIVALENT` when its 90%
    interval lies strictly inside, :data:`NOT_SHOWN` otherwise or without one."""
    _, low, high = at(TOST_CONFIDENCE)
    if not (np.isfinite(low) and np.isfinite(high)):
        return NOT_SHOWN
    return EQUIVALENT if boundary - delta < low and high < boundary + delta else NOT_SHOWN


def single_run_influence(evaluate, results: dict[str, list], unit: str = "run") -> list[dict]:
    """The verdicts that one run alone turns, in both directions: a decided
    verdict that is undecided or reversed without it, and an undecided one that
    is decided without it. ``evaluate(results)`` gives a page's claims from
    ``{name: [run per seed]}``; each is evaluated again without run i of every
    name (run i shares its seed across names, so paired runs stay paired). Rows
    ``figure``, ``claim``, ``verdict``, ``unit``, ``run`` (its index), ``without``
    (the verdict then) for every claim that is judged (not "not testable") and
    whose verdict changes, when the interval without the run is still
    calibrated: a verdict that changes only because no interval is verified at
    n − 1 says nothing about the run. ``unit`` names a run on the page ("run",
    "seed", "trial")."""
    full = evaluate(results)
    rows = []
    for i in range(max(len(runs) for runs in results.values())):
        without = evaluate({name: list(runs[:i]) + list(runs[i + 1:])
                            for name, runs in results.items()})
        for a, b in zip(full, without, strict=True):
            if (a.figure, a.thesis) != (b.figure, b.thesis):
                raise ValueError(f"evaluate gave {b.thesis!r} where {a.thesis!r} was expected")
            if a.verdict != NOT_TESTABLE and b.verdict != a.verdict and not np.isnan(b.ci_low):
                rows.append({"figure": a.figure, "claim": a.thesis, "verdict": a.verdict,
                             "unit": unit, "run": i, "without": b.verdict})
    return rows


#: The power at which :func:`runs_to_decide` sizes a claim's runs, and the most
#: runs (a multiple of the current ones) it calls feasible.
POWER, FEASIBLE = 0.8, 20


def runs_to_decide(c: Claim) -> float:
    """How many runs (seeds or trials, of each configuration the claim compares)
    an undecided claim needs for its interval to decide it with 80% power, if the
    effect and spread are what its data show: its interval's half-width h on the
    side of the nearest boundary, at distance d from the estimate, shrinks as
    1/√n, and must reach d·z₀.₉₇₅ / (z₀.₉₇₅ + z₀.₈), so n' = n (h (z₀.₉₇₅ + z₀.₈) /
    (z₀.₉₇₅ d))² (normal theory: a guide, not a guarantee). inf when the estimate
    sits on a boundary or n' exceeds :data:`FEASIBLE` times n (no feasible number
    of runs decides it at the observed effect); NaN for a claim that is decided,
    not testable, or without an interval."""
    if c.verdict != INCONCLUSIVE or not (np.isfinite(c.ci_low) and np.isfinite(c.ci_high)):
        return float("nan")
    bounds = [b for b in (c.threshold - c.margin, c.threshold + c.margin) if np.isfinite(b)]
    nearest = min(bounds, key=lambda b: abs(b - c.value))
    distance = abs(nearest - c.value)
    half = (c.ci_high - c.value) if nearest > c.value else (c.value - c.ci_low)
    if distance == 0 or half <= 0:
        return float("inf")
    z, z_power = norm.ppf(0.975), norm.ppf(POWER)
    needed = c.n * (half * (z + z_power) / (z * distance)) ** 2
    return float(np.ceil(needed)) if needed <= FEASIBLE * c.n else float("inf")


#: The adjustments of the book's verdicts for testing many claims at once.
ADJUSTMENTS = {"Holm": "family-wise error (Holm)", "BH": "false discovery rate (Benjamini–Hochberg)"}


def adjusted_verdicts(claims: list[Claim], method: str) -> list[str | None]:
    """Each claim's verdict when its p-value is adjusted over all ``claims`` by
    ``method`` (:data:`ADJUSTMENTS`): a decided claim stays decided when its
    adjusted p-value is below 0.05, and is inconclusive otherwise; an undecided
    claim stays so. The family is every claim with a p-value; a decided claim
    without one has no adjusted verdict (None)."""
    check_choice("method", method, ADJUSTMENTS)
    tested = [i for i, c in enumerate(claims) if c.p_value is not None]
    p = np.array([claims[i].p_value for i in tested])
    adjusted = dict(zip(tested, stats.holm(p) if method == "Holm" else stats.benjamini_hochberg(p)))
    out: list[str | None] = []
    for i, c in enumerate(claims):
        if c.verdict in (HOLDS, FAILS) and i not in adjusted:
            out.append(None)
        elif c.verdict in (HOLDS, FAILS):
            out.append(c.verdict if adjusted[i] < 0.05 else INCONCLUSIVE)
        else:
            out.append(c.verdict)
    return out


def claim_record(claim: Claim) -> dict:
    """A claim as ``claims.json`` holds it: its id, its fields, its robustness;
    not its per-run values (the figure's CSV holds them: claims.json stays the
    size and the bytes it was)."""
    record = asdict(replace(claim, values=()))
    del record["values"]
    bound = claim.ruled_out
    return {"id": claim.id, **record, "robustness": claim.robustness,
            "axes": {name: {"status": axis.status, "checked": axis.checked,
                            "moves": list(axis.moves)} for name, axis in claim.axes.items()},
            "ruled_out": None if bound is None else asdict(bound)}


def with_analyses(claims: list[Claim], sensitivity: list[dict]) -> list[Claim]:
    """``claims`` with, among their alternatives, the analysis rows of a
    sensitivity table (deviation labels starting "analysis:": another reading of
    the same runs, not another agent) that concern them, and among their
    :attr:`Claim.settings` its other rows (another setting of the agent), the
    analysis rows crossed with the
    interval methods of each: a row whose other reading's claim rides along
    (``_other``, as :func:`devrl.verdicts.sensitivity.table_rows` keeps it) enters with its
    numbers, and each of that claim's own interval alternatives enters as the
    combination "reading, interval: method", so that every combination of a
    reading and an interval method is judged."""
    out = []
    for c in claims:
        rows = [r for r in sensitivity if r["claim"] == c.thesis and r["default"] == c.verdict
                and r["deviation"].startswith("analysis:")]
        known = {a["analysis"] for a in c.alternatives}
        extra = []
        for r in rows:
            other = r.get("_other")
            found = [] if other is None else [
                {"analysis": r["deviation"], "value": other.value, "ci_low": other.ci_low,
                 "ci_high": other.ci_high, "verdict": other.verdict},
                *({**a, "analysis": f"{r['deviation']}, {a['analysis']}"}
                  for a in other.alternatives if a["analysis"].startswith("interval:"))]
            found = found or [{"analysis": r["deviation"], "value": None, "ci_low": None,
                               "ci_high": None, "verdict": r["other value"]}]
            extra += [a for a in found if a["analysis"] not in known]
            known |= {a["analysis"] for a in found}
        settings = tuple({"setting": r["deviation"], "n": r["n"], "default": r["default"],
                          "other": r["other value"]} for r in sensitivity
                         if r["claim"] == c.thesis and not r["deviation"].startswith("analysis:"))
        out.append(replace(c, alternatives=c.alternatives + tuple(extra),
                           settings=(c.settings or ()) + settings if settings else c.settings))
    return out


def with_influence(claims: list[Claim], influence: list[dict]) -> list[Claim]:
    """``claims`` with the single runs without which each one's verdict changes
    (rows of :func:`single_run_influence`, which evaluated every claim): the
    analysis axis measured for each, () where no run changes it."""
    return [replace(c, influence=tuple(
        {"unit": r["unit"], "run": r["run"], "without": r["without"]} for r in influence
        if (r["figure"], r["claim"]) == (c.figure, c.thesis) and r["verdict"] == c.verdict))
        if c.verdict != NOT_TESTABLE else c for c in claims]


def write_claims(path: str | os.PathLike, claims: Iterable[Claim]) -> None:
    """Write claims as a JSON list (replacing the file atomically)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps([claim_record(c) for c in claims], indent=1).encode()
    atomic_write(path, lambda handle: handle.write(text))


def read_claims(path: str | os.PathLike) -> list[Claim]:
    """Claims written by :func:`write_claims`."""
    return [claim_from_record(record) for record in json.loads(Path(path).read_text())]


#: The fields of a claim's record that hold a sequence (JSON lists, tuples here).
_SEQUENCES = ("alternatives", "settings", "influence")


def claim_from_record(record: dict) -> Claim:
    """The claim a record of ``claims.json`` holds (the fields it derives from
    them, its id, robustness, axes and ruled-out bound, left out)."""
    fields = {f.name for f in dataclass_fields(Claim)}
    kept: dict[str, Any] = {k: tuple(v) if k in _SEQUENCES and v is not None else v
                            for k, v in record.items() if k in fields}
    return Claim(**kept)
