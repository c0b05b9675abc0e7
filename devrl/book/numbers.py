"""Numbers and claims as a page writes them.

Decimals shown together, intervals, a claim named by its figure and sentence."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from devrl.verdicts.claims import Claim


def _decimals(numbers) -> int:
    """The number of decimals for numbers shown together.

    None for whole numbers or from 100 on, else three significant digits of the largest."""
    finite = [abs(x) for x in numbers if np.isfinite(x)]
    if not finite or all(float(x).is_integer() for x in finite) or max(finite) >= 100:
        return 0
    return 1 if max(finite) >= 10 else 2 if max(finite) >= 1 else 3


#: The thousands separator of every number a page shows: a narrow no-break space
#: (ISO 80000-1), so that the comma only ever separates an interval's bounds.
THOUSANDS = "\u202f"


def readable(x: float, *shown_with: float) -> str:
    """A number as a reader wants it, "—" when undefined.

    It gets the decimals of the numbers it is shown with (a statistic and its
    interval get the same): three significant digits of the largest, none for
    whole numbers; thousands are set apart by :data:`THOUSANDS` and a negative
    number has a true minus sign ("−1 549")."""
    if np.isnan(x):
        return "—"
    text = f"{x:,.{_decimals([x, *shown_with])}f}".replace(",", THOUSANDS)
    return text.replace("-", "−")


def bracket(low: str, high: str) -> str:
    """An interval's formatted bounds, ``[0.05, 0.19]`` (``[−1 549, 609]``: :func:`readable`)."""
    return f"[{low}, {high}]"


def quoted(c: Claim) -> str:
    """A claim named by its figure and sentence."""
    return f"Figure {c.figure}, “{c.thesis}”"
