"""The claims judged again on fresh seeds, and the book's confidence checked against what they give.

:mod:`devrl.runs.fresh` computes the runs. The fresh runs of a chapter are runs
``n … 2n − 1`` of the configurations its claims read; they judge each claim alone and
pooled with the book's (:func:`devrl.verdicts.claims.with_seeds`) under the analysis frozen
at the commit that started them (:data:`FROZEN_AT`). Three checks follow, per chapter and
for the book:

- the share of decided verdicts the fresh runs confirm (Clopper–Pearson), beside
  the share the book predicted (:func:`predicted_confirmation`);
- the open claims whose runs-to-decide was at most the pooled number, and how
  many the pooled runs decided (against the 80% power promised);
- an A/A comparison (:func:`aa_decisions`): each comparison claim's statistic
  between the book's runs of one configuration and its own fresh runs, two
  samples of the same thing, which the gate should leave undecided 95% of the
  time.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats as scipy_stats

from devrl.runs.profiles import Profile
from devrl.runs.store import ResultStore
from devrl.verdicts import stats
from devrl.verdicts.claims import CONFIRMED, POOLED_DECIDES, Claim, confirmation, with_seeds
from devrl.verdicts.decision import DECIDED, HOLDS, INCONCLUSIVE
from devrl.verdicts.estimates import interval
from devrl.verdicts.power import POWER, runs_to_decide

#: The commit that started the fresh runs: its analysis (each claim's statistic,
#: window, threshold, margin and interval method), with the smallest effects of
#: interest declared in the commit after it, judges them.
FROZEN_AT = "29639d4"
#: The power at which the book sized each open claim's runs-to-decide.
POWER_PROMISED = POWER
#: The fields of a claim's record that say how it is judged: a change of any
#: after :data:`FROZEN_AT` is listed with both verdicts (:func:`frozen_changes`).
ANALYSIS_FIELDS = ("statistic", "direction", "threshold", "margin", "method", "kind", "note")


def main_runs(chapter: int, profile: Profile):
    """The chapter's fresh runs of the configurations its page's claims read.

    They are the sets without settings overrides: those are a sensitivity row's."""
    from devrl.runs.fresh import fresh_runs

    return [f for f in fresh_runs(chapter, profile) if not f.claim.overrides]


def fresh_stored(chapter: int, profile: Profile, store: ResultStore) -> bool:
    """Whether every fresh run of the chapter's claims is stored."""
    sets = main_runs(chapter, profile)
    return bool(sets) and all(None not in f.stored(profile, store) for f in sets)


def pooled_results(chapter: int, profile: Profile, store: ResultStore):
    """``({name: [book runs, then fresh runs]}, n)`` of the chapter's claims, or None.

    n is the book's runs per configuration; None unless every fresh run is stored (this
    never computes one)."""
    if not fresh_stored(chapter, profile, store):
        return None
    sets = main_runs(chapter, profile)
    found: dict[str, list] = {}
    for fresh in sets:
        found.update(fresh.compute(profile, store))  # every run is stored: loads them
    return found, sets[0].claim.runs


def with_fresh_runs(claims: list[Claim], evaluate, pooled) -> tuple[list[Claim], list[Claim]]:
    """``(claims with their seeds axis, the claims on the fresh runs alone)``.

    Both come from ``evaluate(results)`` (the page's claims from ``{name: runs}``) on the
    fresh runs alone and on all of ``pooled`` (:func:`pooled_results`); ``(claims, [])``
    where ``pooled`` is None."""
    if pooled is None:
        return claims, []
    runs, n = pooled
    fresh = evaluate({name: found[n:] for name, found in runs.items()})
    return with_seeds(claims, fresh, evaluate(runs)), fresh


def predicted_confirmation(c: Claim) -> float | None:
    """The probability that a fresh set of the same size decides a decided claim the same way.

    It is computed as if its observed effect and spread were the truth (normal theory: the fresh
    estimate ~ N(value, se²), se the claim's interval half-width on the boundary's side over
    1.96, and the fresh interval as wide as the book's). An observed effect that was selected by
    being decided is optimistic: this is an upper reading. None for an undecided claim or one
    without an interval."""
    if c.verdict not in DECIDED or not (np.isfinite(c.ci_low) and np.isfinite(c.ci_high)):
        return None
    z = scipy_stats.norm.ppf(0.975)
    if c.direction == "equivalent":
        if c.verdict == HOLDS:  # inside ± margin: both ends must stay inside
            se = (c.ci_high - c.ci_low) / (2 * z)
            upper = (c.threshold + c.margin - c.value) / se - z
            lower = (c.value - (c.threshold - c.margin)) / se - z
            return float(max(0.0, scipy_stats.norm.cdf(upper) + scipy_stats.norm.cdf(lower) - 1))
        # outside the margin: the interval must stay beyond its nearer edge
        edge = c.threshold + c.margin if c.value > c.threshold else c.threshold - c.margin
        half = c.value - c.ci_low if c.value > edge else c.ci_high - c.value
        return float(scipy_stats.norm.cdf(abs(c.value - edge) / (half / z) - z))
    beyond = (c.direction == "greater") == (c.verdict == HOLDS)  # decided above the threshold
    half = c.value - c.ci_low if beyond else c.ci_high - c.value
    if half <= 0:
        return None
    return float(scipy_stats.norm.cdf(abs(c.value - c.threshold) / (half / z) - z))


@dataclass(frozen=True)
class Share:
    """k of n, with its Clopper–Pearson 95% interval."""

    k: int
    n: int

    @property
    def interval(self) -> tuple[float, float]:
        if self.n == 0:
            return float("nan"), float("nan")
        _, low, high = stats.binomial_interval(self.k, self.n)
        return low, high


@dataclass(frozen=True)
class Confirmation:
    """What the fresh runs say of a set of claims.

    The decided verdicts they confirm, the share the book predicted, the open claims the
    pooled runs were expected to decide (runs-to-decide at most the pooled number) and how
    many they did."""

    confirmed: Share
    predicted: float | None
    not_confirmed: tuple[Claim, ...]
    decidable: Share
    judged: int

    @classmethod
    def of(cls, claims: list[Claim]) -> Confirmation:
        judged = [c for c in claims if c.seeds]
        decided = [c for c in judged if c.verdict in DECIDED]
        predictions = [p for p in map(predicted_confirmation, decided) if p is not None]
        decidable = [c for c in judged if c.verdict == INCONCLUSIVE
                     and runs_to_decide(c) <= c.fresh["n_pooled"]]
        return cls(Share(sum(confirmation(c) == CONFIRMED for c in decided), len(decided)),
                   float(np.mean(predictions)) if predictions else None,
                   tuple(c for c in decided if confirmation(c) != CONFIRMED),
                   Share(sum(confirmation(c) == POOLED_DECIDES for c in decidable),
                         len(decidable)), len(judged))


def _gate(method: str):
    """``(old, new) -> (value, low, high)``: the interval of ``method`` (a paired statistic's key)."""
    def found(old, new):
        estimate, _ = interval(method, old, new)
        return tuple(estimate)
    return found


def _ordered(test):
    """``(old, new) -> (share, low, high)``: a share's interval from :mod:`devrl.verdicts.stats`."""
    def found(old, new):
        return test(old, new)[0]
    return found


#: The A/A test of each comparison (by the claim's method): the same statistic between
#: the book's and the fresh runs of one configuration, ``(interval, value of no
#: difference)``. A time to an event is censored as the claims read it (a run without
#: the event holds ∞, or the run's length, which ties with any other such run either way).
AA_TESTS = {
    "paired t": (_gate("paired_t"), 0.0),
    "sign-test interval of the median paired difference": (_gate("paired_median"), 0.0),
    "Pitman–Morgan interval": (_gate("paired_sd_ratio"), 1.0),
    "Clopper–Pearson of the paired first event": (
        _ordered(lambda old, new: stats.paired_first_event(old, new, np.inf)), 0.5),
    "sign test": (_ordered(stats.paired_sign_interval), 0.5),
}


def aa_decisions(book: list[Claim], fresh: list[Claim]) -> Share:
    """A/A: how many comparison statistics between the book's and the fresh runs are decided.

    For each comparison claim (two samples, a paired statistic), its statistic between the
    book's values of each sample and the fresh runs' values of the same sample, through the
    same interval (:data:`AA_TESTS`), against no difference: how many are decided, of
    those with an interval. The samples are independent, so any pairing is valid; a sample
    read by several claims in the same way counts once."""
    seen, decided, tested = set(), 0, 0
    for b, f in zip(book, fresh, strict=True):
        if b.method not in AA_TESTS or len(b.values) != 2 or len(f.values) != 2:
            continue
        test, null = AA_TESTS[b.method]
        for (_, old), (_, new) in zip(b.values, f.values):
            key = (b.method, old.tobytes(), new.tobytes())
            if key in seen or len(old) != len(new):
                continue
            seen.add(key)
            value, low, high = test(old, new)
            if not (np.isfinite(value) and np.isfinite(low) and np.isfinite(high)):
                continue  # no interval, or no pair whose order is known
            tested += 1
            decided += not (low <= null <= high)
    return Share(decided, tested)


def frozen_claims(chapter: int, profile: Profile, results: Path, commit: str = FROZEN_AT
                  ) -> list[dict]:
    """The chapter's claims on its fresh runs as the code at ``commit`` judges them.

    The code is run in a worktree of that commit, on the store at ``results``, which
    must hold every fresh run (nothing is computed)."""
    from devrl.chapters import chapter as chapter_spec
    from devrl.runs.provenance import REPO_ROOT, git

    package = f"devrl.{chapter_spec(chapter).package}"
    (n,) = {f.claim.runs for f in main_runs(chapter, profile)}
    names = [name for f in main_runs(chapter, profile) for name in f.claim.names]
    script = (
        "import json, sys\n"
        f"from {package}.claims import all_claims\n"
        f"from {package}.experiments import results\n"
        # the shared modules' paths at the frozen commit (before their grouping)
        "from devrl.claims import write_claims\n"
        "from devrl.profiles import get_profile\n"
        "from devrl.store import ResultStore\n"
        f"profile = get_profile({profile.name!r})\n"
        f"runs = results(profile, ResultStore({str(results)!r}), names={names!r}, runs={2 * n})\n"
        f"fresh = {{k: v[{n}:] for k, v in runs.items()}}\n"
        "write_claims(sys.argv[1], all_claims(fresh, profile.name))\n")
    with tempfile.TemporaryDirectory() as scratch:
        tree = Path(scratch) / "frozen"
        git(REPO_ROOT, "worktree", "add", "--detach", str(tree), commit)
        try:
            out = Path(scratch) / "claims.json"
            subprocess.run([sys.executable, "-c", script, str(out)], cwd=tree, check=True,
                           env={**os.environ, "PYTHONPATH": str(tree), "TQDM_DISABLE": "1"})
            return json.loads(out.read_text())
        finally:
            git(REPO_ROOT, "worktree", "remove", "--force", str(tree))


@dataclass(frozen=True)
class FrozenChange:
    """A claim whose analysis changed after the fresh runs started.

    The fields that changed (frozen → now) and its verdict on the fresh runs under each."""

    claim: str
    fields: tuple[tuple[str, object, object], ...]
    frozen: str
    now: str


def frozen_changes(frozen: list[dict], now: list[Claim]) -> list[FrozenChange]:
    """Every claim of ``now`` whose analysis differs from ``frozen``, with both verdicts.

    ``now`` is judged on the fresh runs by today's analysis, ``frozen`` is the same runs
    judged at :data:`FROZEN_AT`; the analysis differs in a field of :data:`ANALYSIS_FIELDS`
    or in its verdict."""
    by_sentence = {(r["figure"], r["thesis"]): r for r in frozen}
    out = []
    for c in now:
        old = by_sentence.get((c.figure, c.thesis))
        if old is None:
            out.append(FrozenChange(c.id, (("claim", "absent", c.thesis),), "—", c.verdict))
            continue
        moved = tuple((k, old.get(k), getattr(c, k)) for k in ANALYSIS_FIELDS
                      if old.get(k) != getattr(c, k))
        if moved or old["verdict"] != c.verdict:
            out.append(FrozenChange(c.id, moved, old["verdict"], c.verdict))
    return out



def fresh_files(claims_dir: Path, chapter: int) -> tuple[Path, Path, Path]:
    """Where a chapter's fresh-run judgments lie beside its claims file.

    The claims on the fresh runs alone, the A/A comparison, and the claims as the frozen
    analysis judges the fresh runs (``python -m devrl confirm --frozen``)."""
    base = claims_dir / "fresh" / f"ch{chapter}"
    return (base.with_suffix(".json"), base.with_suffix(".aa.json"),
            base.with_suffix(".frozen.json"))


def stored_aa(claims_dir: Path, chapter: int) -> Share | None:
    """The chapter's A/A comparison as its regeneration stored it (None where not)."""
    aa_path = fresh_files(claims_dir, chapter)[1]
    if not aa_path.exists():
        return None
    found = json.loads(aa_path.read_text())
    return Share(found["decided"], found["tested"])


def stored_checks(claims_dir: Path, chapter: int) -> tuple[Share | None, list | None]:
    """The chapter's A/A comparison and its changes since the frozen analysis, as stored.

    Both are as its regeneration stored them (None where not stored); the frozen judgment is
    read from ``claims_dir`` or, for a regeneration elsewhere, the checkout's."""
    from devrl.runs.provenance import REPO_ROOT
    from devrl.verdicts.records import read_claims

    fresh, _, frozen = fresh_files(claims_dir, chapter)
    if not frozen.exists():
        frozen = fresh_files(REPO_ROOT / "claims", chapter)[2]
    changes = (frozen_changes(json.loads(frozen.read_text()), read_claims(fresh))
               if frozen.exists() and fresh.exists() else None)
    return stored_aa(claims_dir, chapter), changes
