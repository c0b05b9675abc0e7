"""Command line: ``python -m devrl regenerate``.

``regenerate`` executes chapter notebooks with papermill at a profile. With
``--out DIR`` the executed notebooks go to ``DIR``, figures to
``DIR/figures/fig<chapter>_<n>.{png,svg}`` and every claim to
``DIR/claims.json``; without it, the book's own notebooks (``notebooks/``),
``figures/`` and ``claims.json`` are regenerated in place. Results come from
(and missing ones go to) the result store, ``results/`` by default.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import asdict
from pathlib import Path

from devrl.claims import read_claims
from devrl.profiles import DEFAULT_PROFILES, PROFILE_ENV, PROFILES, check_chapter, get_profile
from devrl.provenance import REPO_ROOT
from devrl.validation import ParameterError

NOTEBOOKS_DIR = REPO_ROOT / "notebooks"
CHAPTER_NOTEBOOKS = {2: "ch2_gaze.ipynb", 3: "ch3_abcl.ipynb", 4: "ch4_clic.ipynb"}


def available_chapters() -> list[int]:
    """Chapters whose notebook exists."""
    return [c for c, name in CHAPTER_NOTEBOOKS.items() if (NOTEBOOKS_DIR / name).exists()]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m devrl", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    regen = commands.add_parser("regenerate", help="execute chapter notebooks at a profile")
    regen.add_argument("--profile", help=f"one of {', '.join(PROFILES)} (default: "
                       f"${PROFILE_ENV}, else each chapter's committed profile "
                       f"{DEFAULT_PROFILES})")
    regen.add_argument("--chapter", action="append", help="chapter to regenerate "
                       "(repeatable; default: every chapter with a notebook)")
    regen.add_argument("--out", type=Path, help="output directory (default: the book itself)")
    regen.add_argument("--results", type=Path, help="result store (default: results/)")
    return parser


def _chapters(values) -> list[int]:
    if not values:
        return available_chapters()
    chapters = []
    for value in values:
        chapter = check_chapter(int(value) if value.isdigit() else value)
        if chapter not in available_chapters():
            raise ParameterError(f"chapter={chapter} has no notebook yet; available: "
                                 f"{', '.join(map(str, available_chapters()))}")
        chapters.append(chapter)
    return sorted(set(chapters))


def regenerate(profile: str | None, chapters: list[int], out: Path | None,
               results: Path | None) -> int:
    """Execute the chapters' notebooks; return the number that failed."""
    import papermill
    from tqdm.auto import tqdm

    nb_dir = (out or NOTEBOOKS_DIR).resolve()
    root = (out or REPO_ROOT).resolve()
    claims_dir = root / "claims"
    claims_dir.mkdir(parents=True, exist_ok=True)
    failed = []
    for chapter in tqdm(chapters, desc="regenerate", unit="chapter"):
        name = CHAPTER_NOTEBOOKS[chapter]
        claims_path = claims_dir / f"ch{chapter}.json"
        claims_path.unlink(missing_ok=True)
        parameters = {"profile": profile, "figures_dir": str(root / "figures"),
                      "claims_path": str(claims_path),
                      "results_dir": None if results is None else str(results.resolve())}
        try:
            papermill.execute_notebook(NOTEBOOKS_DIR / name, nb_dir / name,
                                       parameters=parameters, cwd=str(NOTEBOOKS_DIR),
                                       progress_bar=False)
        except Exception as error:  # papermill raises many types; report and go on
            failed.append(chapter)
            claims_path.unlink(missing_ok=True)  # a failed chapter's claims are not its verdicts
            print(f"chapter {chapter} ({name}) failed: {type(error).__name__}: {error}",
                  file=sys.stderr)
        if (nb_dir / name).exists():
            _hide_injected_parameters(nb_dir / name)
    _collect_claims(claims_dir, root / "claims.json")
    return len(failed)


def _hide_injected_parameters(path: Path) -> None:
    """Tag papermill's injected cell ``remove-cell``: its machine-specific paths are
    not part of the chapter (the page states its profile itself)."""
    import nbformat

    notebook = nbformat.read(path, as_version=4)
    for cell in notebook.cells:
        tags = cell.metadata.get("tags", [])
        if "injected-parameters" in tags and "remove-cell" not in tags:
            cell.metadata["tags"] = [*tags, "remove-cell"]
    nbformat.write(notebook, path)


def _collect_claims(claims_dir: Path, path: Path) -> None:
    """Merge every chapter's claims into one file, keeping chapters not rerun."""
    claims = []
    for chapter_file in sorted(claims_dir.glob("ch*.json")):
        claims.extend(asdict(c) for c in read_claims(chapter_file))
    path.write_text(json.dumps(claims, indent=1, ensure_ascii=False) + "\n")


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.profile is not None:
            get_profile(args.profile)
        elif os.environ.get(PROFILE_ENV):
            get_profile(os.environ[PROFILE_ENV])
        chapters = _chapters(args.chapter)
    except ParameterError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    if not chapters:
        print("error: no chapter notebook found in notebooks/", file=sys.stderr)
        return 2
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
    failures = regenerate(args.profile, chapters, args.out, args.results)
    if failures:
        print(f"{failures} notebook(s) failed", file=sys.stderr)
    return 1 if failures else 0
