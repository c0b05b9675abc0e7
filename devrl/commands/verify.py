"""``python -m devrl verify [CHECKOUT | ARCHIVE]``: check that a copy of the book is what it says it is.

The check reads the copy's own files and computes no run.

0. **The manifest**, for an archive (``make archive``, :mod:`devrl.book.archive`):
   every file's SHA-256 is the manifest's, none is missing, none added.
1. **The store.** Every committed run (``results/<experiment>/<small|paper>/``):
   its curves file matches the checksum in its record, and its record's
   configuration hashes to the key it is stored under (``<hash>-n<numerics>``,
   with the record's numerics version), so an edited curve or record is named.
2. **The claims, figures and pages.** Every chapter is executed again into a
   scratch directory at its committed profile, from the stored runs only (a
   missing run is an error, never computed), and its claims are compared with
   the committed ``claims.json``: every field of every claim's record the same
   (value, interval, verdict, alternatives, settings, runs left out, fresh-run
   verdicts, robustness and each axis, adjusted verdicts, runs to decide, the
   bound ruled out, the two one-sided tests); every figure's CSV, SVG and PNG
   the committed bytes (the animations, whose frames a machine may draw a few
   pixels otherwise, aside); every cell of every executed notebook, its text
   and its outputs, the committed one's (:func:`compare_outputs`).
3. **The pages.** Each record's derived fields (robustness, axes, ruled-out
   bound) are what its own fields give, so an edited robustness word is named;
   every place a chapter page shows a claim (its claims tables, headline, "What
   reproduces", "many claims at once") and the scorecard are what the final
   records of ``claims.json`` render.
4. **The fingerprints** (:mod:`devrl.runs.fingerprint`): the code still computes the
   numbers its numerics versions stand for.

One line per chapter says what held; the exit status is 0 when everything did.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from devrl.chapters import CHAPTERS
from devrl.runs import provenance
from devrl.runs.files import sha256
from devrl.runs.store import COMMITTED_PROFILES

#: The steps of a verification, in order.
STEPS = ("store", "claims", "pages", "fingerprints")


@dataclass
class Findings:
    """What a verification found, per chapter: the problems, and what was checked."""

    problems: dict[int, list[str]] = field(default_factory=dict)
    checked: dict[int, list[str]] = field(default_factory=dict)

    def add(self, chapter: int, problem: str) -> None:
        self.problems.setdefault(chapter, []).append(problem)

    def note(self, chapter: int, checked: str) -> None:
        self.checked.setdefault(chapter, []).append(checked)

    @property
    def ok(self) -> bool:
        return not any(self.problems.values())


def check_store(root: Path, findings: Findings) -> None:
    """Step 1: every committed run's checksum and key."""
    for number, spec in CHAPTERS.items():
        runs = 0
        for profile in COMMITTED_PROFILES:
            for record_path in sorted((root / "results" / spec.package / profile).glob("*/run_*.json")):
                runs += 1
                directory, name = record_path.parent, record_path.name
                try:
                    record = json.loads(record_path.read_text())
                except (OSError, ValueError) as error:
                    findings.add(number, f"{record_path}: unreadable record ({error})")
                    continue
                curves = directory / name.replace(".json", ".npz")
                if not curves.exists() or sha256(curves.read_bytes()) != record.get("curves_sha256"):
                    findings.add(number, f"{curves}: its checksum is not its record's "
                                         "(altered, truncated or missing)")
                key = f"{provenance.stable_hash(record.get('config'))}-n{record.get('numerics_version')}"
                if directory.name != key:
                    findings.add(number, f"{record_path}: its configuration hashes to {key}, not "
                                         f"to the key it is stored under ({directory.name})")
        findings.note(number, f"{runs} runs' checksums and keys")


def _compare(number: int, committed: list[dict], again: list[dict], findings: Findings) -> None:
    old = {c["id"]: c for c in committed if c["chapter"] == number}
    new = {c["id"]: c for c in again if c["chapter"] == number}
    for claim_id in sorted(set(old) | set(new)):
        if claim_id not in new or claim_id not in old:
            findings.add(number, f"claim {claim_id}: {'not recomputed' if claim_id in old else 'new'}")
            continue
        fields = list(dict.fromkeys([*old[claim_id], *new[claim_id]]))
        moved = [k for k in fields if not _same(old[claim_id].get(k), new[claim_id].get(k))]
        if moved:
            findings.add(number, f"claim {claim_id}: {', '.join(moved)} differ "
                                 f"({', '.join(f'{old[claim_id][k]} → {new[claim_id][k]}' for k in moved)})")
    findings.note(number, f"{len(old)} claims recomputed from the stored runs")


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (a != a and b != b)  # NaN (no interval) equals NaN
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


#: The fields of a claim's record that it derives from its other fields.
DERIVED = ("id", "robustness", "axes", "ruled_out")


def check_records(root: Path, findings: Findings) -> None:
    """Step 3, first part: each record's derived fields are what its own fields give."""
    from devrl.verdicts.records import claim_from_record, claim_record

    records = json.loads((root / "claims.json").read_text())
    for record in records:
        again = claim_record(claim_from_record(record))
        moved = [k for k in DERIVED if not _same(record.get(k), again[k])]
        if moved:
            findings.add(record["chapter"], f"claim {record['id']}: {', '.join(moved)} not what "
                         "its record gives (" + ", ".join(f"{record.get(k)} → {again[k]}"
                                                          for k in moved) + ")")
    for number in CHAPTERS:
        findings.note(number, f"{sum(r['chapter'] == number for r in records)} records' "
                              "derived fields")


def check_pages(root: Path, findings: Findings) -> None:
    """Step 3: the records' derived fields, then the chapter pages' claims and the scorecard.

    Every chapter page's claims and the scorecard are checked against what the final records
    of ``claims.json`` render."""
    import shutil

    import nbformat

    from devrl.book.final_views import write_final_views

    check_records(root, findings)
    with tempfile.TemporaryDirectory() as scratch:
        for number, spec in CHAPTERS.items():
            page = root / "notebooks" / spec.notebook
            if not page.exists():
                continue
            again = Path(scratch) / spec.notebook
            shutil.copy(page, again)
            try:
                write_final_views({number: again}, root / "claims.json")
            except ValueError as error:
                findings.add(number, f"{spec.notebook}: {error}")
                continue
            kept, rendered = nbformat.read(page, as_version=4), nbformat.read(again, as_version=4)
            differ = [i for i, (a, b) in enumerate(zip(kept.cells, rendered.cells))
                      if a.get("outputs") != b.get("outputs")]
            for i in differ:
                findings.add(number, f"{spec.notebook}, cell {i} ({kept.cells[i].get('id')}): "
                             "its claims are not what claims.json renders")
            findings.note(number, "its page's claims")
    _check_scorecard(root, findings)


def _check_scorecard(root: Path, findings: Findings) -> None:
    from devrl.book.build import COMPARED_PROFILES
    from devrl.book.scorecard import scorecard_text
    from devrl.runs.profiles import get_profile
    from devrl.runs.status import cost_per_run
    from devrl.runs.store import ResultStore

    kept = root / "book" / "scorecard.md"
    notebooks = {n: root / "notebooks" / c.notebook for n, c in CHAPTERS.items()}
    if not kept.exists() or not all(p.exists() for p in notebooks.values()):
        return
    profiles = {n: get_profile(c.profile).name for n, c in CHAPTERS.items()}
    claims_dir = root / "claims"
    text = scorecard_text(root / "claims.json", notebooks,
                          {p: claims_dir / p for p in set(COMPARED_PROFILES.values())},
                          cost_per_run(profiles, ResultStore(root / "results")))
    if text != kept.read_text():
        for number in CHAPTERS:
            findings.add(number, "book/scorecard.md: not what claims.json renders")
    from devrl.book.answer import answer_text
    from devrl.verdicts.records import read_claims

    answer = root / "book" / "answer.md"
    if not answer.exists() or answer_text(read_claims(root / "claims.json"),
                                          notebooks) != answer.read_text():
        for number in CHAPTERS:
            findings.add(number, "book/answer.md: not what claims.json renders")


def check_claims(root: Path, findings: Findings) -> None:
    """Step 2: every chapter executed again from the stored runs, its claims compared."""
    committed = json.loads((root / "claims.json").read_text())
    with tempfile.TemporaryDirectory() as scratch:
        env = dict(os.environ, DEVRL_STRICT="1", TQDM_DISABLE="1", PYTHONPATH=str(root))
        env.pop("DEVRL_PROFILE", None)
        status = subprocess.run([sys.executable, "-m", "devrl", "regenerate", "--dry-run"],
                                cwd=root, env=env, capture_output=True, text=True)
        missing = [line for line in status.stdout.splitlines() if re.search(r": \d+ to compute", line)]
        if status.returncode or missing:
            for number in CHAPTERS:
                findings.add(number, "the store lacks runs (nothing recomputed): "
                             + ("; ".join(missing) or status.stderr.strip()))
            return
        run = subprocess.run([sys.executable, "-m", "devrl", "regenerate", "--out", scratch],
                             cwd=root, env=env, capture_output=True, text=True)
        again_path = Path(scratch) / "claims.json"
        if run.returncode or not again_path.exists():
            for number in CHAPTERS:
                findings.add(number, f"its regeneration failed: {run.stderr.strip()[-300:]}")
            return
        again = json.loads(again_path.read_text())
        compare_outputs(root, Path(scratch), findings)
    for number in CHAPTERS:
        _compare(number, committed, again, findings)


#: Figure files a regeneration writes the same bytes of on any machine that has the
#: pinned versions (drawn from stored curves, without clocks); the animations' frames
#: may differ by a few pixels (:data:`devrl.book.animation.REDRAWN_PIXELS`).
COMPARED_FIGURES = ("fig*.csv", "fig*.svg", "fig*.png", "claims*.csv")


def _page_cells(path: Path) -> list[tuple[str, str, str]]:
    """(id, source, outputs) of each cell of an executed notebook but papermill's injected one.

    The injected cell is where each execution names its own folders; the notebook's figures'
    folder is written as the book's (``figures/``, wherever the notebook was executed)."""
    import nbformat

    cells = []
    for cell in nbformat.read(path, as_version=4).cells:
        if "injected-parameters" in cell.metadata.get("tags", []):
            continue
        outputs = json.dumps(cell.get("outputs"), sort_keys=True).replace("../figures/", "figures/")
        cells.append((cell.get("id"), cell.source, outputs))
    return cells


def compare_outputs(root: Path, again: Path, findings: Findings) -> None:
    """Name every committed figure file and executed notebook cell that the regeneration does not repeat.

    Those are the files and cells of ``root`` that are not what the regeneration into
    ``again`` (``--out`` layout) wrote."""
    for number, spec in CHAPTERS.items():
        for pattern in (p.replace("*", f"{number}_*", 1) for p in COMPARED_FIGURES):
            for kept in sorted((root / "figures").glob(pattern)):
                drawn = again / "figures" / kept.name
                if not drawn.exists() or drawn.read_bytes() != kept.read_bytes():
                    findings.add(number, f"figures/{kept.name}: not what the stored runs draw")
        page, executed = root / "notebooks" / spec.notebook, again / spec.notebook
        if not (page.exists() and executed.exists()):
            continue
        kept_cells, drawn_cells = _page_cells(page), _page_cells(executed)
        if len(kept_cells) != len(drawn_cells):
            findings.add(number, f"{spec.notebook}: {len(kept_cells)} cells, its execution "
                                 f"{len(drawn_cells)}")
            continue
        for i, (a, b) in enumerate(zip(kept_cells, drawn_cells)):
            what = [w for w, x, y in (("text", a[1], b[1]), ("outputs", a[2], b[2])) if x != y]
            if what:
                findings.add(number, f"{spec.notebook}, cell {i} ({a[0]}): its "
                                     f"{' and '.join(what)} not what its execution gives")
        findings.note(number, "its figures and page")


def check_fingerprints(root: Path, findings: Findings) -> None:
    """Step 3: the fingerprints, as ``python -m devrl fingerprint`` checks them."""
    env = dict(os.environ, TQDM_DISABLE="1", PYTHONPATH=str(root))
    for number, spec in CHAPTERS.items():
        run = subprocess.run([sys.executable, "-m", "devrl", "fingerprint", spec.package],
                             cwd=root, env=env, capture_output=True, text=True)
        if run.returncode:
            findings.add(number, f"fingerprint of {spec.package}: {run.stdout.strip()} "
                                 f"{run.stderr.strip()[:300]}")
        else:
            findings.note(number, "the fingerprint")


def check_archive(root: Path, findings: Findings) -> None:
    """Step 0: the archive's files against its manifest (reported under every chapter)."""
    from devrl.book.archive import MANIFEST, check_manifest

    problems = check_manifest(root)
    for number in CHAPTERS:
        for problem in problems:
            findings.add(number, problem)
        if not problems:
            findings.note(number, f"the archive's {MANIFEST}")


def verify(root: Path, steps=STEPS) -> Findings:
    """The findings of the checks ``steps`` on the checkout (or unpacked archive) at ``root``.

    An archive's manifest is checked first, before anything writes beside its files."""
    from devrl.book.archive import MANIFEST

    findings = Findings()
    if (root / MANIFEST).exists():
        check_archive(root, findings)
    if "store" in steps:
        check_store(root, findings)
    if "claims" in steps:
        check_claims(root, findings)
    if "pages" in steps:
        check_pages(root, findings)
    if "fingerprints" in steps:
        check_fingerprints(root, findings)
    return findings


def report(findings: Findings) -> list[str]:
    """One line per chapter, then one per problem."""
    lines = []
    for number, spec in CHAPTERS.items():
        problems = findings.problems.get(number, [])
        checked = ", ".join(findings.checked.get(number, [])) or "nothing checked"
        verdict = "verified" if not problems else f"{len(problems)} problem(s)"
        lines.append(f"chapter {number} ({spec.package}): {verdict}: {checked}")
        lines += [f"  {p}" for p in problems]
    return lines


def main(checkout: Path, only) -> int:
    """``python -m devrl verify``: one line per chapter; 1 if anything did not hold.

    An archive (a file) is unpacked into a scratch folder first."""
    from devrl.book.archive import unpack
    from devrl.runs.validation import ParameterError

    with tempfile.TemporaryDirectory() as scratch:
        root = checkout.resolve()
        if root.is_file():
            root = unpack(root, Path(scratch))
        if not (root / "claims.json").exists() or not (root / "results").is_dir():
            raise ParameterError(f"checkout={str(checkout)!r}: no claims.json and results/ "
                                 "there (a devrl checkout's top directory, or its archive)")
        findings = verify(root, tuple(only or STEPS))
    print("\n".join(report(findings)))
    return 0 if findings.ok else 1
