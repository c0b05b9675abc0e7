"""Claims as ``claims.json`` holds them: one record per claim, written and read back to an equal claim."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from dataclasses import asdict, replace
from dataclasses import fields as dataclass_fields
from pathlib import Path
from typing import Any

from devrl.runs.files import atomic_write
from devrl.verdicts.claims import Alternative, Claim

#: Significant digits a claim's numbers keep in ``claims.json``. numpy's reductions take
#: the order of the CPU's instruction set, so the same stored runs give values a few ulps
#: apart on two machines; ten digits make a regeneration on another machine write the same
#: bytes (a few-ulp difference crosses a rounding boundary about once in 10^6 values),
#: while keeping six more digits than any page or verdict uses.
DIGITS = 10


def stable_number(value: Any) -> Any:
    """``value`` with every float rounded to :data:`DIGITS` significant digits.

    In lists, tuples and dicts too; NaN, infinities and everything else unchanged."""
    if isinstance(value, float):
        return float(f"{value:.{DIGITS}g}")
    if isinstance(value, dict):
        return {k: stable_number(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(stable_number(v) for v in value)
    return value


def claim_record(claim: Claim) -> dict:
    """A claim as ``claims.json`` holds it: its id, its fields, its robustness.

    Its numbers to :data:`DIGITS` significant digits (:func:`stable_number`). Not its
    per-run values: the figure's CSV holds them, so that claims.json stays the
    size and the bytes it was."""
    record = asdict(replace(claim, values=(), alternatives=()))
    del record["values"]
    record["alternatives"] = [a.record() for a in claim.alternatives]
    bound = claim.ruled_out
    return stable_number({
        "id": claim.id, **record, "robustness": claim.robustness,
        "axes": {name: {"status": axis.status, "checked": axis.checked,
                        "moves": list(axis.moves)} for name, axis in claim.axes.items()},
        "ruled_out": None if bound is None else asdict(bound)})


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
    """The claim a record of ``claims.json`` holds.

    The record's fields that a claim derives from its others (its id, robustness, axes and
    ruled-out bound) are left out."""
    fields = {f.name for f in dataclass_fields(Claim)}
    kept: dict[str, Any] = {k: tuple(v) if k in _SEQUENCES and v is not None else v
                            for k, v in record.items() if k in fields}
    kept["alternatives"] = tuple(map(Alternative.from_record, kept.get("alternatives", ())))
    return Claim(**kept)


def collect_claims(claims_dir: Path, path: Path) -> None:
    """Merge every chapter's claims into one file, keeping chapters not rerun.

    Each claim is written with its verdicts adjusted over the book's claims and, where open,
    the runs that would decide it."""
    import numpy as np

    from devrl.verdicts.power import ADJUSTMENTS, adjusted_verdicts, runs_to_decide

    claims = [c for chapter_file in sorted(claims_dir.glob("ch*.json"))
              for c in read_claims(chapter_file)]
    adjusted = {method: adjusted_verdicts(claims, method) for method in ADJUSTMENTS}
    records = []
    for i, c in enumerate(claims):
        needed = runs_to_decide(c)
        records.append({**claim_record(c),
                        "adjusted": {method: verdicts[i] for method, verdicts in adjusted.items()},
                        "runs_to_decide": None if np.isnan(needed) else
                        "no feasible number" if np.isinf(needed) else int(needed)})
    text = (json.dumps(records, indent=1, ensure_ascii=False) + "\n").encode()
    atomic_write(path, lambda handle: handle.write(text))
