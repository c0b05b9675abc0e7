"""What changed in the book's claims between two commits, and why.

``python -m devrl diff REV_A REV_B`` reads every chapter's ``claims/ch<n>.json``
at both commits and lists each claim whose value, interval or verdict changed
(or that appeared or vanished). For each it says what differs in what the claim
is computed from: the stored runs of its configurations (a folder of
``results/<experiment>/<profile>/`` added, removed or rewritten, named by its
configuration, its settings apart from the configuration's defaults and its
numerics version), its statistic or interval method, and otherwise the
chapter's analysis code.
"""

from __future__ import annotations

import json
import math
import subprocess
from dataclasses import dataclass
from pathlib import Path

from devrl.chapters import CHAPTERS
from devrl.runs.profiles import PROFILES
from devrl.runs.provenance import REPO_ROOT, git
from devrl.runs.validation import ParameterError
from devrl.verdicts.claims import slug

#: What a claim found: the fields whose change a diff lists.
COMPARED = ("value", "ci_low", "ci_high", "verdict")
#: How the claim is computed; a change of any is a change of its analysis.
ANALYSIS = ("statistic", "method", "note", "thesis")


def _git(root: Path, *args: str) -> str:
    try:
        return git(root, *args)
    except subprocess.CalledProcessError as error:
        raise ParameterError(f"git {' '.join(args)}: {error.stderr.strip()}") from None


def commit(root: Path, rev: str) -> str:
    """``rev``'s full commit hash, or a clear error naming it."""
    try:
        return _git(root, "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}").strip()
    except ParameterError:
        raise ParameterError(f"revision {rev!r}: no such commit in {root}") from None


def claims_at(root: Path, rev: str) -> dict[str, dict]:
    """Every claim committed at ``rev``, by id."""
    claims: dict = {}
    for chapter in CHAPTERS:
        path = f"claims/ch{chapter}.json"
        if path in _git(root, "ls-tree", "--name-only", rev, "claims/").split():
            claims.update((_id(c), c) for c in json.loads(_git(root, "show", f"{rev}:{path}")))
    return claims


def _id(claim: dict) -> str:
    """A claim's id (records written before ids were stored: as :attr:`Claim.id` makes it)."""
    return claim.get("id") or f"{claim['figure']}-{slug(claim['thesis'])}"


def _same(a, b) -> bool:
    """Equal, NaN equal to NaN, and floats equal to rounding (a sum's order)."""
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    return a == b


@dataclass(frozen=True)
class RunChange:
    """A folder of stored runs that differs between the two commits."""

    experiment: str
    profile: str
    name: str  # the configuration
    settings: str  # its settings apart from the configuration's defaults
    numerics: int
    how: str  # added / removed / rewritten
    runs: int

    def line(self) -> str:
        settings = f" ({self.settings})" if self.settings else ""
        return (f"{self.name}{settings}, numerics {self.numerics}: {self.runs} runs {self.how} "
                f"(results/{self.experiment}/{self.profile}/)")


def _record(root: Path, rev: str, folder: str) -> dict | None:
    names = _git(root, "ls-tree", "--name-only", rev, f"{folder}/").split()
    records = sorted(n for n in names if n.endswith(".json"))
    return json.loads(_git(root, "show", f"{rev}:{records[0]}")) if records else None


def _name(config: dict) -> str:
    """A configuration's name (Chapter 3's is its strategy)."""
    return config.get("name") or config["strategy"]


def _settings(record: dict) -> str:
    """The record's settings that its configuration's defaults at its profile do not hold."""
    module = CHAPTERS[next(n for n, c in CHAPTERS.items() if c.package == record["experiment"])]
    config = record["config"]
    try:
        default = module.experiment.make_config(_name(config), PROFILES[record["profile"]])
    except Exception:  # a configuration the code no longer knows: show nothing
        return ""
    return ", ".join(f"{k}={config[k]!r}" for k in sorted(config)
                     if k not in default or not _same(config[k], default[k]))


def run_changes(root: Path, a: str, b: str) -> list[RunChange]:
    """Every folder of stored runs added, removed or rewritten from ``a`` to ``b``."""
    folders: dict[str, set[str]] = {}
    for line in _git(root, "diff", "--name-status", "--no-renames", a, b, "--", "results/").splitlines():
        status, path = line.split("\t", 1)
        parts = path.split("/")
        if len(parts) == 5 and not parts[3].startswith("."):
            folders.setdefault("/".join(parts[:4]), set()).add(status)
    changes = []
    for folder, statuses in sorted(folders.items()):
        how = ("added" if statuses == {"A"} else "removed" if statuses == {"D"} else "rewritten")
        record = _record(root, a if how == "removed" else b, folder)
        if record is None:
            continue
        runs = len([n for n in _git(root, "ls-tree", "--name-only", a if how == "removed" else b,
                                    f"{folder}/").split() if n.endswith(".json")])
        changes.append(RunChange(record["experiment"], record["profile"], _name(record["config"]),
                                 _settings(record), record["numerics_version"], how, runs))
    return changes


def _analysis_code(root: Path, a: str, b: str, package: str) -> list[str]:
    # the shared analysis, in its group and where it lived before the grouping
    paths = [f"devrl/{package}/", "devrl/verdicts/", "devrl/claims.py", "devrl/stats.py",
             "devrl/sensitivity.py"]
    return _git(root, "diff", "--name-only", a, b, "--", *paths).split()


@dataclass(frozen=True)
class ClaimChange:
    id: str
    moved: dict[str, tuple]  # field -> (before, after)
    reasons: list[str]


def diff(root: Path, rev_a: str, rev_b: str) -> list[ClaimChange]:
    """The claims whose value, interval or verdict differ from ``rev_a`` to ``rev_b``."""
    a, b = commit(root, rev_a), commit(root, rev_b)
    before, after = claims_at(root, a), claims_at(root, b)
    runs = run_changes(root, a, b)
    changes = []
    for claim_id in sorted(set(before) | set(after)):
        old, new = before.get(claim_id), after.get(claim_id)
        if old is None or new is None:
            changes.append(ClaimChange(claim_id, {}, ["new claim" if old is None else
                                                      "claim removed"]))
            continue
        moved = {k: (old.get(k), new.get(k)) for k in COMPARED if not _same(old.get(k), new.get(k))}
        if moved:
            changes.append(ClaimChange(claim_id, moved, _reasons(root, a, b, old, new, runs)))
    return changes


def _reasons(root, a, b, old, new, runs: list[RunChange]) -> list[str]:
    spec = CHAPTERS[new["chapter"]]
    names = set(spec.experiment.claim_configs.get(new["figure"], ()))
    reasons = [f"runs: {r.line()}" for r in runs
               if r.experiment == spec.package and r.profile == new["profile"]
               and (r.name in names or not names)]
    reasons += [f"{k}: {old.get(k)!r} -> {new.get(k)!r}" for k in ANALYSIS
                if not _same(old.get(k), new.get(k))]
    if not reasons:
        code = _analysis_code(root, a, b, spec.package)
        reasons.append("no stored run of its configurations changed; the analysis code did: "
                       + ", ".join(code) if code else "no stored run, statistic or analysis "
                       "code of the chapter changed")
    return reasons


def _value(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def report(changes: list[ClaimChange], rev_a: str, rev_b: str) -> str:
    if not changes:
        return f"No claim's value, interval or verdict changed from {rev_a} to {rev_b}."
    lines = [f"{len(changes)} claims changed from {rev_a} to {rev_b}:"]
    for change in changes:
        moved = "; ".join(f"{k} {_value(x)} -> {_value(y)}" for k, (x, y) in change.moved.items())
        lines.append(f"- {change.id}" + (f": {moved}" if moved else ""))
        lines += [f"    {reason}" for reason in change.reasons]
    return "\n".join(lines)


def main(rev_a: str, rev_b: str, root: Path = REPO_ROOT) -> int:
    print(report(diff(root, rev_a, rev_b), rev_a, rev_b))
    return 0
