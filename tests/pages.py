"""What a reader sees of each claim, read back from the pages themselves (a
chapter's HTML, its notebook's outputs, the scorecard's Markdown) with an HTML
parser, not with the code that renders them: the tests compare it with
``claims.json``."""

import re
from dataclasses import dataclass

from bs4 import BeautifulSoup

#: The qualifiers of the "What reproduces" list that say a claim holds but may not stand.
FRAGILE_QUALIFIERS = ("{term}`fragile`", "narrowly")


@dataclass(frozen=True)
class Shown:
    """One claim as one place shows it: its row's anchor, its verdict, the
    robustness column's text and the interval's text ("" where the place shows none);
    the adjusted verdicts where the place shows them."""

    where: str
    anchor: str
    verdict: str
    robustness: str = ""
    interval: str = ""
    adjusted: tuple = ()


def _text(node) -> str:
    """The node's text, its runs of spaces and line breaks made one space (a number's
    thousands separator, a narrow no-break space, kept)."""
    return re.sub(r"[ \t\r\n]+", " ", node.get_text(" ")).strip()


def _robustness(cell, label: str) -> str:
    """The robustness a row shows: its whole text where the row folds it
    (``.devrl-robustness``), else its column's label."""
    whole = cell.find(class_="devrl-robustness") if cell is not None else None
    return _text(whole) if whole is not None else label.replace("—", "")


def table_rows(html: str, where: str) -> list[Shown]:
    """The claims of every claims table in ``html`` (rows anchored ``claim-…``)."""
    soup = BeautifulSoup(html, "html.parser")
    shown = []
    for table in soup.find_all("table"):
        heads = [_text(th) for th in table.find("thead").find_all("th")] if table.find(
            "thead") else []
        if "robustness" not in heads:
            continue
        for row in table.find("tbody").find_all("tr", recursive=False):
            cells = dict(zip(heads, row.find_all("td", recursive=False)))
            anchor = cells["claim"].find("a", id=re.compile("^claim-"))
            shown.append(Shown(where, anchor["id"], _text(cells["verdict"]),
                               _robustness(cells["claim"], _text(cells["robustness"])),
                               _text(cells["value [95% CI]"])))
    return shown


def scorecard_rows(markdown: str) -> list[Shown]:
    """The claims of the scorecard's tables (its Markdown, each row linking to the
    claim's row on its chapter's page; the adjusted verdicts on the claim's second line)."""
    shown = []
    heads = []
    for line in markdown.splitlines():
        if not line.startswith("|"):
            heads = []
            continue
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        if "robustness" in cells:
            heads = cells
            continue
        if not heads or set(line) <= set("|- :"):
            continue
        row = dict(zip(heads, cells))
        anchor = re.search(r"#(claim-[a-z0-9-]+)", row["thesis claim"]).group(1)
        verdict = _text(BeautifulSoup(row["verdict"], "html.parser"))
        claim = BeautifulSoup(row["thesis claim"], "html.parser")
        adjusted = _text(claim.find(class_="devrl-adjusted"))
        holm, bh = re.fullmatch(r"Holm (.+) · BH (.+)", adjusted).groups()
        more = _text(claim.find(class_="devrl-more"))
        robustness = _text(BeautifulSoup(row["robustness"], "html.parser"))
        whole = next((part for part in more.split(" · ") if part.startswith("fragile:")), "")
        shown.append(Shown("scorecard", anchor, verdict, whole or robustness.replace("—", ""),
                           row["value [95% CI]"], (holm, bh)))
    return shown


#: A verdict as the one-minute list says it.
_VERDICT = "holds|does not hold|inconclusive|no verdict|not testable at this profile"


def listed(markdown: str) -> list[tuple[str, str, str, str]]:
    """The claims a page's one-minute list or "What reproduces" names: (verdict, its
    qualifier or "", figure, thesis sentence) per item, as the item says them."""
    items = []
    for line in markdown.splitlines():
        minute = re.match(rf"- Figure ([^,]+), “(.+?)”: ({_VERDICT})[,;.]", line)
        label = re.match(r"- \{term\}`([^`<]+?)(?: <[^>]*>)?`(?: \(([^)]*)\))?: "
                         r"Figure ([^,]+), “(.+?)”:", line)
        if minute:
            items.append((minute.group(3), "", minute.group(1), minute.group(2)))
        elif label:
            verdict, qualifier, figure, thesis = label.groups()
            items.append((verdict.strip(), qualifier or "", figure, thesis))
    return items
