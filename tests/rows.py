"""Sensitivity rows written as a page's full table shows them (``deviation``,
``claim``, ``default``, ``other value``, ``n``; "analysis: …" for another
reading), as the typed rows the library passes around."""

from devrl.verdicts.sensitivity import READING, SETTING, SensitivityRow


def as_rows(rows) -> list[SensitivityRow]:
    """``rows`` (dicts as the table shows them, or rows already) as SensitivityRows."""
    return [r if isinstance(r, SensitivityRow) else SensitivityRow(
        READING if r["deviation"].startswith("analysis: ") else SETTING,
        r["deviation"].removeprefix("analysis: "), r["claim"], r["default"], r["other value"],
        r["n"]) for r in rows]
