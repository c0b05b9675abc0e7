"""Command line: ``python -m devrl regenerate | status | fingerprint``.

``regenerate`` prints what the store holds for each chapter (``status``), then
executes the chapter notebooks with papermill at a profile. With ``--out DIR``
the executed notebooks go to ``DIR``, figures to
``DIR/figures/fig<chapter>_<n>.{png,svg}`` and every claim to
``DIR/claims.json``; without it, the book's own notebooks (``notebooks/``),
``figures/`` and ``claims.json`` are regenerated in place. Results come from
(and missing ones go to) the result store, ``results/`` by default. A chapter
executed at ``paper`` is executed again at ``small`` from its stored small runs
(never computing one), into ``claims/small/``, for the scorecard's comparison.

``status`` prints, per chapter, how many runs are stored, stale, corrupt or
missing and how long computing the missing ones would take; it computes
nothing. ``fingerprint`` checks (or, with ``--record``, records) the
fingerprints that guard each experiment's numerics version.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from devrl.chapters import CHAPTERS
from devrl.claims import claim_record, read_claims
from devrl.profiles import (
    PROFILE_ENV,
    PROFILES,
    check_chapter,
    get_profile,
    resolve_profile,
)
from devrl.provenance import REPO_ROOT
from devrl.validation import ParameterError

NOTEBOOKS_DIR = REPO_ROOT / "notebooks"
#: Notebook metadata that changes at every execution (papermill's clock and paths).
VOLATILE_METADATA = ("start_time", "end_time", "duration", "input_path", "output_path")
#: The profile whose verdicts the scorecard shows beside each profile's (``claims/<it>/``).
COMPARED_PROFILES = {"paper": "small"}


def available_chapters() -> list[int]:
    """Chapters whose notebook exists."""
    return [n for n, c in CHAPTERS.items() if (NOTEBOOKS_DIR / c.notebook).exists()]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m devrl", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    regen = commands.add_parser("regenerate", help="execute chapter notebooks at a profile")
    status = commands.add_parser("status", help="what the store holds; computes nothing")
    for sub in (regen, status):
        sub.add_argument("--profile", help=f"one of {', '.join(PROFILES)} (default: "
                         f"${PROFILE_ENV}, else each chapter's committed profile "
                         f"{ {n: c.profile for n, c in CHAPTERS.items()} })")
        sub.add_argument("--chapter", action="append", help="chapter (repeatable; default: "
                         "every chapter with a notebook)")
        sub.add_argument("--results", type=Path, help="result store (default: results/)")
    regen.add_argument("--out", type=Path, help="output directory (default: the book itself)")
    regen.add_argument("--strict", action="store_true", help="a corrupt stored run is an "
                       "error naming every bad file, before any compute (also DEVRL_STRICT=1)")
    regen.add_argument("--dry-run", action="store_true", help="print the status and stop")
    regen.add_argument("--executor", help="where missing runs are computed: local (this "
                       "process, the default) or ray (every missing run of the chapters first, "
                       "as tasks of a Ray cluster; also DEVRL_EXECUTOR)")
    regen.add_argument("--address", help="the Ray cluster to use (default: RAY_ADDRESS, else "
                       "a new one on this machine)")
    decide = commands.add_parser("decide", help="compute the runs that would decide an open "
                                 "claim, then regenerate its chapter")
    decide.add_argument("claim", help="the claim's id, as claims.json and the scorecard give it")
    decide.add_argument("--runs", type=int, help="runs per configuration of the claim's figure "
                        "(default: what its interval needs for 80%% power)")
    decide.add_argument("--profile", help="profile of the runs (default: the claim's)")
    decide.add_argument("--results", type=Path, help="result store (default: results/)")
    decide.add_argument("--dry-run", action="store_true", help="print the plan and its cost")
    decide.add_argument("--no-regenerate", action="store_true",
                        help="compute and record the runs, leave the chapter as it is")
    finger = commands.add_parser("fingerprint", help="check or record the numerics fingerprints")
    finger.add_argument("experiment", nargs="*", help="gaze, abcl, clic (default: all)")
    finger.add_argument("--record", action="store_true", help="write the code's fingerprint "
                        "(refused if the numbers moved under the same numerics version)")
    return parser


def _executor(args):
    """The Ray executor when asked for (None: the notebooks compute what is missing
    in their own processes); checked, Ray imported and connected, before any compute."""
    from devrl.executors import EXECUTOR_ENV, get_executor

    executor = get_executor(args.executor, args.address)
    # the notebooks' kernels inherit this: they find every run stored, and compute
    # in their own process whatever the plan could not foresee
    os.environ[EXECUTOR_ENV] = "local"
    return None if executor.name == "local" else executor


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


def print_status(profile: str | None, chapters: list[int], results: Path | None) -> list:
    """Print each chapter's :func:`devrl.status.survey`; return the corrupt runs."""
    from devrl.status import survey
    from devrl.store import ResultStore

    store, corrupt = ResultStore(results), []
    for chapter in chapters:
        status = survey(chapter, resolve_profile(profile, chapter), store)
        print(status.summary(), flush=True)
        corrupt += status.corrupt
    return corrupt


def regenerate(profile: str | None, chapters: list[int], out: Path | None,
               results: Path | None) -> int:
    """Execute the chapters' notebooks; return the number that failed. A chapter at
    ``paper`` is also executed at ``small`` when the store holds all its small runs
    (:func:`compare_claims`), for the scorecard's comparison."""
    from tqdm import tqdm

    nb_dir = (out or NOTEBOOKS_DIR).resolve()
    root = (out or REPO_ROOT).resolve()
    claims_dir = root / "claims"
    claims_dir.mkdir(parents=True, exist_ok=True)
    failed = []
    for chapter in tqdm(chapters, desc="regenerate", unit="chapter"):
        claims_path = claims_dir / f"ch{chapter}.json"
        if not _execute(chapter, profile, nb_dir, root / "figures", claims_path, results):
            failed.append(chapter)
            continue
        compared = COMPARED_PROFILES.get(resolve_profile(profile, chapter).name)
        if compared and compare_claims(chapter, compared, claims_dir / compared /
                                       f"ch{chapter}.json", results) is False:
            failed.append(chapter)  # its comparison's notebook failed: never silently
    _collect_claims(claims_dir, root / "claims.json")
    notebooks = {n: nb_dir / c.notebook if (nb_dir / c.notebook).exists()
                 else NOTEBOOKS_DIR / c.notebook for n, c in CHAPTERS.items()}
    write_multiplicity({c: p for c, p in notebooks.items() if p.parent == nb_dir}, claims_dir)
    from devrl.appendix import write_appendix
    from devrl.scorecard import write_scorecard
    from devrl.store import ResultStore

    profiles = {c: resolve_profile(profile, c).name for c in available_chapters()}
    write_scorecard(root / "claims.json", notebooks, root / "book" / "scorecard.md",
                    {p: claims_dir / p for p in set(COMPARED_PROFILES.values())},
                    cost_per_run(profiles, ResultStore(results)))
    write_appendix(profiles, ResultStore(results), root / "book" / "provenance.md")
    return len(failed)


def write_multiplicity(notebooks: dict[int, Path], claims_dir: Path) -> None:
    """Rewrite each page's "many claims at once" output (the cell ``multiplicity``)
    from every chapter's claims as they now are: a page executed before the
    other chapters could only see their previous claims, and a second
    regeneration must rewrite nothing."""
    import nbformat

    from devrl.claims import multiplicity

    claims = {int(p.stem[2:]): read_claims(p) for p in sorted(claims_dir.glob("ch*.json"))}
    for chapter, path in notebooks.items():
        if chapter not in claims:
            continue
        notebook = nbformat.read(path, as_version=4)
        cells = [c for c in notebook.cells if c.get("id") == "multiplicity"]
        if not cells:
            continue
        others = [c for ch, found in claims.items() if ch != chapter for c in found]
        text = multiplicity(claims[chapter], others)
        cells[0].outputs = [nbformat.v4.new_output(
            "execute_result", data={"text/markdown": text,
                                    "text/plain": "<IPython.core.display.Markdown object>"},
            execution_count=cells[0].execution_count)]
        nbformat.write(notebook, path)


def cost_per_run(profiles: dict[int, str], store) -> dict[int, float]:
    """Each chapter's mean wall time per stored run at its profile (seconds), for
    the scorecard's cost of the runs an open claim needs."""
    from devrl.status import survey

    costs = {}
    for chapter, profile in profiles.items():
        records = survey(chapter, get_profile(profile), store).records
        if records:
            costs[chapter] = sum(r["wall_time_s"] for r in records) / len(records)
    return costs


def _execute(chapter: int, profile: str | None, nb_dir: Path, figures: Path,
             claims_path: Path, results: Path | None) -> bool:
    """Execute one chapter's notebook into ``nb_dir``, its figures to ``figures`` and
    its claims to ``claims_path``; False (and no claims file) if it failed."""
    import papermill

    name = CHAPTERS[chapter].notebook
    claims_path.parent.mkdir(parents=True, exist_ok=True)
    claims_path.unlink(missing_ok=True)
    parameters = {"profile": profile, "figures_dir": _path_for(figures),
                  "claims_path": _path_for(claims_path),
                  "results_dir": None if results is None else str(results.resolve())}
    try:
        papermill.execute_notebook(NOTEBOOKS_DIR / name, nb_dir / name, parameters=parameters,
                                   cwd=str(NOTEBOOKS_DIR), progress_bar=False)
        ok = True
    except Exception as error:  # papermill raises many types; report and go on
        claims_path.unlink(missing_ok=True)  # a failed chapter's claims are not its verdicts
        print(f"chapter {chapter} ({name}) failed: {type(error).__name__}: {error}",
              file=sys.stderr)
        ok = False
    if (nb_dir / name).exists():
        clean_notebook(nb_dir / name)
    return ok


def compare_claims(chapter: int, profile: str, claims_path: Path,
                   results: Path | None) -> bool | None:
    """The chapter's claims on its stored runs at ``profile`` (the scorecard shows them
    beside the book's verdicts, so that a reader sees which ones the longer runs
    changed), written to ``claims_path``; only from stored runs: if the store lacks
    any, nothing is computed, ``claims_path`` is removed, so no stale set remains,
    and the result is None. Otherwise whether the notebook ran."""
    import tempfile

    from devrl.status import survey
    from devrl.store import ResultStore

    claims_path.unlink(missing_ok=True)
    status = survey(chapter, get_profile(profile), ResultStore(results))
    if not status.runs or status.to_compute:
        print(f"chapter {chapter}: not compared with {profile}: {status.to_compute} of "
              f"{status.runs} runs not stored")
        return None
    with tempfile.TemporaryDirectory() as scratch:  # its notebook and figures are not the book's
        return _execute(chapter, profile, Path(scratch), Path(scratch) / "figures",
                        claims_path, results)


def _path_for(path: Path) -> str:
    """``path`` as the notebook (run in ``notebooks/``) reaches it: relative inside
    the repository, so that the committed notebooks name no machine's paths."""
    return os.path.relpath(path, NOTEBOOKS_DIR) if path.is_relative_to(REPO_ROOT) else str(path)


def clean_notebook(path: Path) -> None:
    """Make an executed notebook depend on its inputs only: papermill's injected
    cell hidden (the page states its profile itself) with a fixed id, and no
    execution times, durations or absolute paths in any metadata."""
    import nbformat

    notebook = nbformat.read(path, as_version=4)
    for key in VOLATILE_METADATA:
        notebook.metadata.get("papermill", {}).pop(key, None)
    for cell in notebook.cells:
        for key in ("execution", "papermill"):
            cell.metadata.pop(key, None)
        tags = cell.metadata.get("tags", [])
        if "injected-parameters" in tags:
            cell.id = "injected-parameters"
            if "remove-cell" not in tags:
                cell.metadata["tags"] = [*tags, "remove-cell"]
    nbformat.write(notebook, path)


def _collect_claims(claims_dir: Path, path: Path) -> None:
    """Merge every chapter's claims into one file, keeping chapters not rerun, each
    with its verdicts adjusted over the book's claims and, where open, the runs
    that would decide it."""
    import numpy as np

    from devrl.claims import ADJUSTMENTS, adjusted_verdicts, runs_to_decide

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
    path.write_text(json.dumps(records, indent=1, ensure_ascii=False) + "\n")


def fingerprints(experiments: list[str], record: bool) -> int:
    """Check or record the fingerprints; return 0 when all agree (or were recorded)."""
    from devrl import fingerprint

    failed = 0
    for experiment in experiments or fingerprint.EXPERIMENTS:
        if experiment not in fingerprint.EXPERIMENTS:
            raise ParameterError(f"experiment={experiment!r} is not allowed; allowed: "
                                 f"{', '.join(fingerprint.EXPERIMENTS)}")
    for experiment in experiments or fingerprint.EXPERIMENTS:
        if record:
            try:
                print(fingerprint.record(experiment))
            except fingerprint.FingerprintMoved as error:
                print(f"not recorded: {error}", file=sys.stderr)
                failed += 1
            continue
        result = fingerprint.check(experiment)
        compared = "both blocks" if result.same_platform else "the early block (another platform)"
        print(f"{experiment}: {'agrees' if result.ok else 'MOVED'} ({compared})")
        if not result.ok:
            print(result.message(), file=sys.stderr)
            failed += 1
    return failed


def decide(args) -> int:
    """``python -m devrl decide``: plan (and unless ``--dry-run`` compute) the runs
    that would decide a claim (:mod:`devrl.decide`), then regenerate its chapter."""
    from devrl import decide as deciding
    from devrl.store import ResultStore

    store = ResultStore(args.results)
    claim = deciding.find_claim(args.claim, REPO_ROOT / "claims.json")
    plan = deciding.plan(claim, args.runs, args.profile, store)
    print(plan.describe(), flush=True)
    if args.dry_run:
        return 0
    deciding.execute(plan, store)
    if args.no_regenerate:
        return 0
    return 1 if regenerate(plan.profile.name, [claim.chapter], None, args.results) else 0


def _stopped(error: BaseException, args) -> int:
    """A run that stopped on a fault: one line for what failed, one for what is kept
    and how to continue; the traceback in a log file whose path is printed."""
    import tempfile
    import traceback

    from devrl.status import survey
    from devrl.store import ResultStore

    log = Path(tempfile.mkstemp(prefix="devrl-", suffix=".log")[1])
    log.write_text("".join(traceback.format_exception(error)))
    what = "stopped (Ctrl-C)" if isinstance(error, KeyboardInterrupt) else (
        f"{type(error).__name__}: {str(error).splitlines()[0] if str(error) else ''}")
    kept = []
    try:
        for chapter in _chapters(getattr(args, "chapter", None)):
            status = survey(chapter, resolve_profile(getattr(args, "profile", None), chapter),
                            ResultStore(getattr(args, "results", None)))
            kept.append(f"chapter {chapter}: {status.stored} runs stored, "
                        f"{status.to_compute} to compute")
    except Exception:  # noqa: BLE001 — the store itself may be what failed: say nothing of it
        kept = []
    again = "python -m devrl " + " ".join(args.argv if args.argv is not None else sys.argv[1:])
    print(f"error: {what}", file=sys.stderr)
    print(("; ".join(kept) + "; " if kept else "") + f"every stored run is kept: `{again}` "
          f"continues. Traceback: {log}", file=sys.stderr)
    return 130 if isinstance(error, KeyboardInterrupt) else 1


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    args.argv = argv
    try:
        return _main(args)
    except ParameterError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Exception) as error:  # noqa: BLE001 — every fault ends in two lines
        return _stopped(error, args)


def _main(args) -> int:
    try:
        if args.command == "fingerprint":
            return 1 if fingerprints(args.experiment, args.record) else 0
        if args.command == "decide":
            return decide(args)
        if args.profile is not None:
            get_profile(args.profile)
        elif os.environ.get(PROFILE_ENV):
            get_profile(os.environ[PROFILE_ENV])
        chapters = _chapters(args.chapter)
        executor = _executor(args) if args.command == "regenerate" else None
    except ParameterError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    if not chapters:
        print("error: no chapter notebook found in notebooks/", file=sys.stderr)
        return 2
    if args.command == "status":
        print_status(args.profile, chapters, args.results)
        return 0
    if args.strict:
        from devrl.store import STRICT_ENV

        os.environ[STRICT_ENV] = "1"  # the notebooks' kernels inherit it
    corrupt = print_status(args.profile, chapters, args.results)
    if corrupt and args.strict:
        print("error: corrupt stored runs (strict mode), nothing computed:\n"
              + "\n".join(f"  {c}" for c in corrupt), file=sys.stderr)
        return 2
    if args.dry_run:
        return 0
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
    if executor is not None:
        from devrl.precompute import compute_missing
        from devrl.store import ResultStore

        computed = compute_missing(chapters, args.profile, ResultStore(args.results), executor)
        print(f"computed {computed} runs with the {executor.name} executor")
    failures = regenerate(args.profile, chapters, args.out, args.results)
    if failures:
        print(f"{failures} notebook(s) failed", file=sys.stderr)
    return 1 if failures else 0
