"""Numbers and claims as a page writes them: decimals shown together, intervals,
a claim named by its figure and sentence."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from devrl.verdicts.claims import Claim


def _decimals(numbers) -> int:
    """Decimals for numbers shown together: none for whole numbers or from 100 on,
    else three significant digits of the largest."""
    finite = [abs(x) for x in numbers if np.isfinite(x)]
    if not finite or all(float(x).is_integer() for x in finite) or max(finite) >= 100:
        return 0
    return 1 if max(finite) >= 10 else 2 if max(finite) >= 1 else 3


def readable(x: float, *shown_with: float) -> str:
    """A number as a reader wants it, with the decimals of the numbers it is shown
    with (a statistic and its interval get the same): thousands separators,
    three significant digits of the largest, none for whole numbers, "—" when
    undefined."""
    if np.isnan(x):
        return "—"
    return f"{x:,.{_decimals([x, *shown_with])}f}"


def bracket(low: str, high: str) -> str:
    """An interval's formatted bounds, written unambiguously: ``[0.05, 0.19]``, but
    ``[-1,549; 609]`` when a bound has a thousands separator."""
    return f"[{low}{'; ' if ',' in low + high else ', '}{high}]"


def quoted(c: Claim) -> str:
    """A claim named by its figure and sentence."""
    return f"Figure {c.figure}, “{c.thesis}”"
