"""Copy the thesis' captions of the figures the book regenerates into
``book/thesis_captions.json`` (with the section each figure sits in), so that
the chapter pages quote them without the thesis text at hand.

    .venv/bin/python scripts/extract_captions.py ../shared/thesis/thesis.txt
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

FIGURES = ["2.3", "2.4", "2.5", "2.6", "2.7", "3.3", "3.4", "3.5", "4.1", "4.2", "4.3", "4.4",
           "4.5", "4.6", "4.7"]
HEADING = re.compile(r"^#+ *(\d\.\d(?:\.\d)?) +(.+?)\s*$")
CAPTION = re.compile(r"^Figure (\d\.\d) – (.+)$")


def _math(text: str) -> str:
    """Inline ``$ x $`` as ``$x$`` (MyST's dollar math, which the pages typeset in
    outputs too), the text extraction's doubled spaces removed."""
    text = re.sub(r"\$\s*(.+?)\s*\$", lambda m: f"${m.group(1)}$", text)
    text = re.sub(r"\s+", " ", text)
    return re.sub(r" ([.,:;)])", r"\1", text).replace("( ", "(")


def extract(thesis: str) -> dict:
    section, captions = None, {}
    for line in thesis.splitlines():
        heading = HEADING.match(line)
        if heading:
            section = f"§{heading.group(1)} {heading.group(2)}"
        caption = CAPTION.match(line)
        if caption and caption.group(1) in FIGURES:
            captions[caption.group(1)] = {"section": section, "caption": _math(caption.group(2))}
    return captions


def main() -> int:
    thesis = Path(sys.argv[1]).read_text()
    out = Path(__file__).resolve().parent.parent / "book" / "thesis_captions.json"
    out.write_text(json.dumps(extract(thesis), indent=1, ensure_ascii=False) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
