"""Estimates: statistics with their calibrated 95% intervals, and the analyses they carry.

A statistic with its calibrated 95% interval (:class:`Estimate`), the interval chosen for
the values measured (:func:`interval`, from :mod:`devrl.verdicts.stats`), the comparisons
of first events and signs, and the other analyses an estimate carries (:class:`Analysis`)."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from devrl.runs.validation import check_choice
from devrl.verdicts import stats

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
    """A statistic with its 95% interval, read as the triple ``(value, low, high)``.

    It unpacks and indexes as one, and holds what a claim built from it keeps."""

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
    #: ``{Analysis: Estimate}``: the same claim under another calibrated interval
    #: method or reading, whose verdict the claim records beside its own.
    alternatives: Mapping[Analysis, Estimate] = field(default_factory=dict)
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
    """``((name, values), ...)``: each sample's values per seed or trial, named by :data:`SAMPLE_NAMES`.

    The values are in the order they entered the statistic (the pairing order for a pair),
    as read-only copies, so that what the caller later does to its arrays cannot change
    what a claim says it was computed from."""
    named = []
    for name, values in zip(SAMPLE_NAMES[len(samples)], samples, strict=True):
        values = np.array(values, dtype=float)
        values.flags.writeable = False
        named.append((name, values))
    return tuple(named)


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
    """``method``'s Estimate on ``samples`` when it is calibrated for ``kind`` at their n, else None."""
    function, name, key = INTERVALS[method]
    if len(samples[0]) < 3 or not stats.calibrated(key, kind, len(samples[0])):
        return None

    def at(confidence):
        found = function(*samples, confidence=confidence)
        return found if support is None else stats.clipped(found, *support)
    triple = at(0.95)
    return None if np.isnan(triple[1]) else Estimate.of(triple, at, kind, name)


def _share_of_ones(x, unit: str) -> tuple[Estimate, str]:
    """The share of 1s among 0/1 values and its Clopper–Pearson interval.

    The interval is exact; a t interval on 0/1 values that are all 1 would be [1, 1]."""
    x = x[np.isfinite(x)]
    k, n = int(x.sum()), len(x)
    return (Estimate.of(stats.binomial_interval(k, n), lambda c: stats.binomial_interval(k, n, c),
                     "binary", "Clopper–Pearson"),
            f"Clopper–Pearson over {n} {unit} (binary values: their mean is a share)")


def interval(method: str, *samples, unit: str = "seeds",
             support: tuple[float, float] | None = None) -> tuple[Estimate, str]:
    """``(estimate, note)``: ``method``'s interval on ``samples``, else the other method's, else none.

    Each sample holds one value per seed or trial. ``method``'s interval is used where its
    coverage is verified for their measured kind at their n, else the other method's
    (:data:`OTHER_METHOD`), else none (nan).

    The note says which and why; the other method's estimate, where verified,
    rides along as an alternative; ``support`` (a share's [0, 1]) clips the
    interval; the estimate keeps ``samples`` (:func:`named_samples`)."""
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
            found = replace(found, alternatives={Analysis(interval=second.method): second})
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
    """``((share, low, high), note)``: in how many pairs whose order is known a's event comes first.

    The pairs are (a[i], b[i]), of times to an event that may never happen within the run
    (a time ≥ ``horizon`` is censored). A claim "a reacts faster than b" is this share > ½.
    Pairs where neither event happens are no evidence for either side, never a tie that
    refutes the claim: with fewer than :data:`MIN_INFORMATIVE` informative pairs the
    interval cannot exclude ½ and the note says so."""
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


def restricted_mean(a, b, horizon: float) -> dict[Analysis, Estimate]:
    """The comparison of :func:`first_event` read as a difference of times.

    How much earlier a's event comes than b's on average, each time capped at the horizon (a
    restricted mean time: a censored run counts as the horizon, a lower bound of its time), over
    the pairs, > 0 when a is faster. With an infinite ``horizon`` (an event that never happens
    is inf) the cap is the latest event seen in either sample. ``{Analysis: Estimate}``: the
    paired t interval where the differences' measured kind admits it (:func:`interval`), else
    nothing. Never the median difference: where most pairs are censored ties it is 0 on [0, 0],
    the refutation by ties that :func:`first_event` exists to avoid."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    seen = np.concatenate([a[np.isfinite(a)], b[np.isfinite(b)]])
    cap = horizon if np.isfinite(horizon) else (seen.max() if seen.size else np.nan)
    if not np.isfinite(cap):
        return {}
    found, _ = interval("paired_t", np.minimum(b, cap), np.minimum(a, cap))
    if found.method != INTERVALS["paired_t"][1] or not np.isfinite(found[1]):
        return {}
    found = replace(found, threshold=0.0, alternatives={})
    return {Analysis(f"restricted mean time to {cap:,g} steps", found.method): found}


def sign(a, b, unit: str = "seeds") -> Found:
    """``((share, low, high), note)``: the share of the pairs (a[i], b[i]) that differ in which a > b.

    The interval is the sign test's Clopper–Pearson interval. A claim "a exceeds b" on counts
    that are mostly tied (0 and 0) is this share > ½: ties are no evidence for either side, and
    with fewer than :data:`MIN_INFORMATIVE` untied pairs the note says the test cannot
    decide."""
    estimate, untied = stats.paired_sign_interval(a, b)
    estimate = Estimate.of(estimate, lambda c: stats.paired_sign_interval(a, b, c)[0],
                        stats.measured_kind(a, b), "sign test", samples=named_samples(a, b))
    note = f"sign test: Clopper–Pearson over the {untied} of {len(a)} {unit} that differ"
    if untied < MIN_INFORMATIVE:
        note += f": fewer than {MIN_INFORMATIVE} cannot decide"
    return estimate, note


@dataclass(frozen=True)
class Analysis:
    """Which other analysis of a claim: another reading, another interval method, or both.

    Another reading of the thesis' sentence (``reading``, e.g. another window), another
    calibrated interval method (``interval``), or a reading with its own method; "" for the
    page's own."""

    reading: str = ""
    interval: str = ""

    @property
    def name(self) -> str:
        """As the pages and ``claims.json`` write it: "analysis: …, interval: …"."""
        return ", ".join([f"analysis: {self.reading}"] * bool(self.reading)
                         + [f"interval: {self.interval}"] * bool(self.interval))

    @property
    def words(self) -> str:
        """The analysis in a sentence.

        "another reading (…)", "the … interval", or the reading with its interval."""
        method = self.interval and (f"the {self.interval}" if "interval" in self.interval
                                    or "test" in self.interval else f"the {self.interval} interval")
        if not self.reading:
            return method
        reading = f"another reading ({self.reading})"
        return f"{reading} with {method}" if method else reading

    @classmethod
    def named(cls, name: str) -> Analysis:
        """The analysis a :attr:`name` names (``claims.json``'s records)."""
        head, found, interval = name.rpartition("interval: ")
        head = head if found else name
        return cls(head.removesuffix(", ").removeprefix("analysis: "), interval if found else "")
