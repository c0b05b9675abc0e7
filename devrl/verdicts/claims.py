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

import re
from dataclasses import dataclass, field, replace

import numpy as np

from devrl.verdicts import stats
from devrl.verdicts.decision import (
    DECIDED,
    INCONCLUSIVE,
    NO_VERDICT,
    NOT_TESTABLE,
    decision_p,
    tost,
    verdict,
)
from devrl.verdicts.estimates import METHOD_KEYS, Analysis, Estimate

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
    #: the claim under its other reasonable analyses (:class:`Alternative`; its
    #: numbers None for a sensitivity table's row, which gives the verdict only:
    #: :func:`devrl.verdicts.sensitivity.with_analyses`)
    alternatives: tuple[Alternative, ...] = ()
    #: the sensitivity table's rows that read the claim under another setting of
    #: the agent (the original code's, or another documented one): ``{"setting",
    #: "n", "default", "other"}`` each, the verdicts on that row's runs under the
    #: page's setting and the other (:func:`devrl.verdicts.sensitivity.with_analyses`);
    #: None: no row reads it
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
        """The claim's robustness on each axis it can be moved along (:data:`AXES`).

        The axes are the analysis (other readings and interval methods, and one run left
        out), the setting (the sensitivity table's other values), the seeds (fresh runs)."""
        return {"analysis": _analysis_axis(self), "setting": _setting_axis(self),
                "seeds": _seeds_axis(self)}

    @property
    def robustness(self) -> str:
        """The claim's robustness in one word: "robust", "fragile", "one analysis" or "".

        "robust" when the verdict is the same on every axis measured for it, "fragile" when
        one moves it (:attr:`flips` names what does), "one analysis" when no axis was
        measured; "" for a claim without a verdict (not testable, or no calibrated interval)."""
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
        """A stable name for the claim, from its figure and its sentence.

        E.g. ``3.3-active-eps-beats-random-eps``: the same at every profile and rerun."""
        return f"{self.figure}-{slug(self.thesis)}"

    @classmethod
    def test(cls, *, chapter, figure, thesis, statistic, value, ci, direction, profile, n,
             threshold=0.0, margin=0.0, note="", at=None, kind="", method="",
             alternatives=None, values=()) -> Claim:
        """Build a claim and compute its verdict from ``ci = (low, high)``.

        Also compute its p-value from ``at`` (the interval at any confidence) where given, and
        the verdict under each of ``alternatives`` (``{Analysis: (estimate, low, high)}``);
        ``values``: the per-run values behind it (:func:`named_samples`)."""
        low, high = (float(c) for c in ci)
        others = tuple(alternative(analysis, triple, direction,
                                   _threshold_of(triple, threshold), margin)
                       for analysis, triple in (alternatives or {}).items())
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
        """:meth:`test` from what an interval function returns, ``found = (estimate, note)``.

        It keeps what an :class:`Estimate` carries (a bare ``(estimate, low, high)`` triple
        carries nothing more); ``kwargs``: :meth:`test`'s others."""
        triple, note = found
        estimate = triple if isinstance(triple, Estimate) else Estimate.of(triple)
        return cls.test(value=estimate.value, ci=(estimate.low, estimate.high), note=note,
                        at=estimate.at, kind=estimate.kind, method=estimate.method,
                        alternatives=estimate.alternatives, values=estimate.samples, **kwargs)


def smallest_effect(c: Claim) -> float | None:
    """δ of the claim's two one-sided tests, or None.

    An equivalence claim's own margin, else the one declared for it
    (:data:`devrl.verdicts.effects.SMALLEST_EFFECTS`), else None."""
    from devrl.verdicts.effects import SMALLEST_EFFECTS

    if c.direction == "equivalent" and c.margin > 0:
        return c.margin
    declared = SMALLEST_EFFECTS.get(c.id)
    return None if declared is None else declared.delta


def _threshold_of(estimate, threshold: float) -> float:
    own = estimate.threshold if isinstance(estimate, Estimate) else None
    return threshold if own is None else own


@dataclass(frozen=True)
class Alternative:
    """A claim under one other analysis, with its verdict.

    Its numbers are None where only the verdict is known (a sensitivity table's row)."""

    analysis: Analysis
    verdict: str
    value: float | None = None
    ci_low: float | None = None
    ci_high: float | None = None

    def record(self) -> dict:
        """As ``claims.json`` holds it."""
        return {"analysis": self.analysis.name, "value": self.value, "ci_low": self.ci_low,
                "ci_high": self.ci_high, "verdict": self.verdict}

    @classmethod
    def from_record(cls, record: dict) -> Alternative:
        return cls(Analysis.named(record["analysis"]), record["verdict"], record["value"],
                   record["ci_low"], record["ci_high"])


def alternative(analysis: Analysis, estimate, direction: str, threshold: float = 0.0,
                margin: float = 0.0) -> Alternative:
    """One other analysis of a claim, with its verdict."""
    value, low, high = (float(x) for x in estimate)
    return Alternative(analysis, verdict(low, high, direction, threshold, margin), value, low,
                       high)


#: The axes a verdict can move along, and what each covers.
AXES = {"analysis": "the page's other readings of the thesis' sentence × the calibrated interval "
                    "methods, and each single run left out",
        "setting": "the sensitivity table's other settings of the agent (the original code's, "
                   "or another documented one), on that row's runs",
        "seeds": "the same claim judged on fresh runs the analysis never saw"}


@dataclass(frozen=True)
class Axis:
    """A claim's robustness along one axis (:data:`AXES`).

    Whether anything was measured there, how many analyses, settings or run sets, and what
    moves the verdict, in words."""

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
    """The analysis axis: the readings, interval methods and single runs that move the verdict.

    Other readings and interval methods that give another verdict (one without a
    calibrated interval says nothing), and the single runs without which it changes."""
    judged = [a for a in c.alternatives if a.verdict not in (NO_VERDICT, NOT_TESTABLE)]
    moves = [f"“{a.verdict}” under {a.analysis.words}" for a in judged if a.verdict != c.verdict]
    influence = c.influence or ()
    for without in dict.fromkeys(r["without"] for r in influence):
        rows = [r for r in influence if r["without"] == without]
        moves.append(f"“{without}” without {_which_runs(rows, c.n)}")
    measured = bool(judged) or c.influence is not None
    return Axis(measured, len(judged) + (c.influence is not None), tuple(moves))


def setting_move(default: str, other: str) -> str:
    """How another setting moves a verdict on the same runs, in words.

    "same", "reverses it", "decides it" or "undecides it" ("" where either setting has no
    verdict on them: no calibrated interval on the row's few runs compares nothing)."""
    if {default, other} & {NO_VERDICT, NOT_TESTABLE}:
        return ""
    if other == default:
        return "same"
    if default in DECIDED and other in DECIDED:
        return "reverses it"
    return "undecides it" if default in DECIDED else "decides it"


def _setting_axis(c: Claim) -> Axis:
    """The setting axis: the rows whose runs under the page's setting read the page's verdict.

    Only those count, so that the other setting is the only difference (a row whose
    few runs already read otherwise under the page's own setting judges nothing)."""
    rows = [r for r in (c.settings or ()) if setting_move(r["default"], r["other"])
            and r["default"] == c.verdict]
    moves = [f"{setting_move(r['default'], r['other'])} (“{r['default']}” → “{r['other']}”) "
             f"under {r['setting']}, on {r['n']} {'runs' if r['n'] != 1 else 'run'}"
             for r in rows if setting_move(r["default"], r["other"]) != "same"]
    return Axis(bool(rows), len(rows), tuple(moves))


def with_seeds(claims: list[Claim], fresh: list[Claim], pooled: list[Claim]) -> list[Claim]:
    """``claims`` with their verdicts on the fresh runs alone and on the book's and fresh runs pooled.

    ``fresh`` is the same page's claims evaluated on the fresh runs, ``pooled`` on the book's
    and fresh runs pooled: the seeds axis of each."""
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
    """What the fresh runs say of a claim, or "" where they say nothing.

    A decided claim is :data:`CONFIRMED` when its fresh runs give the same verdict, else
    :data:`NOT_CONFIRMED`; an inconclusive one is :data:`POOLED_DECIDES` or :data:`POOLED_OPEN`
    by its pooled runs' verdict; "" without fresh runs or without a verdict on the book's."""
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
    """What an undecided claim's 95% interval excludes, in its statistic's units.

    Values below ``below`` and above ``above`` (None: that side excludes nothing the
    claim is about)."""

    below: float | None
    above: float | None


def ruled_out(c: Claim) -> RuledOut | None:
    """The bound an inconclusive claim's interval rules out on the side the thesis claims.

    For "a > b" the largest effect still compatible with the data (its interval's upper end: a
    larger one is ruled out at 95%), for "a < b" its lower end, for an equivalence both ends.
    None for a decided claim, one without an interval, or an end that excludes nothing:
    unbounded (a censored time) or at the limit a share cannot pass (an interval of a share
    reaching 0 or 1)."""
    if c.verdict != INCONCLUSIVE or not (np.isfinite(c.ci_low) or np.isfinite(c.ci_high)):
        return None
    share = all(0.0 <= x <= 1.0 for x in (c.value, c.ci_low, c.ci_high, c.threshold))
    low, high = (x if np.isfinite(x) and not (share and x in (0.0, 1.0)) else None
                 for x in (c.ci_low, c.ci_high))
    found = {"greater": RuledOut(None, high), "less": RuledOut(low, None),
             "equivalent": RuledOut(low, high)}.get(c.direction)
    return None if found is None or (found.below is None and found.above is None) else found


def single_run_influence(evaluate, results: dict[str, list], unit: str = "run") -> list[dict]:
    """The verdicts that one run alone turns, in both directions.

    A decided verdict that is undecided or reversed without it, and an undecided one that is
    decided without it. ``evaluate(results)`` gives a page's claims from
    ``{name: [run per seed]}``; each is evaluated again without run i of every name (run i
    shares its seed across names, so paired runs stay paired). Rows ``figure``, ``claim``,
    ``verdict``, ``unit``, ``run`` (its index), ``without`` (the verdict then) for every claim
    that is judged (not "not testable") and whose verdict changes, when the interval without
    the run is still calibrated: a verdict that changes only because no interval is verified
    at n − 1 says nothing about the run. ``unit`` names a run on the page ("run", "seed",
    "trial")."""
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


def with_influence(claims: list[Claim], influence: list[dict]) -> list[Claim]:
    """``claims`` with the single runs without which each one's verdict changes.

    The runs are rows of :func:`single_run_influence`, which evaluated every claim: the
    analysis axis measured for each, () where no run changes it."""
    return [replace(c, influence=tuple(
        {"unit": r["unit"], "run": r["run"], "without": r["without"]} for r in influence
        if (r["figure"], r["claim"]) == (c.figure, c.thesis) and r["verdict"] == c.verdict))
        if c.verdict != NOT_TESTABLE else c for c in claims]
