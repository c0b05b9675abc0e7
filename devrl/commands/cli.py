"""Command line: ``python -m devrl COMMAND``, with one of the eight commands below.

``python -m devrl regenerate | status | fingerprint | decide | confirm | figure | verify | diff``.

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
fingerprints that guard each experiment's numerics version. ``decide`` computes
the runs that would decide an open claim (:mod:`devrl.verdicts.decided`), ``confirm`` the
fresh runs that judge the claims again (:mod:`devrl.runs.fresh`); ``verify`` checks
a checkout's stored runs, claims and fingerprints against each other
(:mod:`devrl.commands.verify`); ``diff`` lists the claims that changed between two
commits and why (:mod:`devrl.commands.between`); ``figure`` draws one figure again with other
settings and judges its claims on those runs (:mod:`devrl.book.rerun`).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from pathlib import Path

from devrl.book.build import Source, available_chapters, print_status, quiet_loggers, regenerate
from devrl.chapters import CHAPTERS, check_chapter, resolve_profile
from devrl.runs.profiles import PROFILE_ENV, PROFILES, get_profile
from devrl.runs.provenance import REPO_ROOT
from devrl.runs.validation import ParameterError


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
    regen.add_argument("--executor", help="where missing runs are computed, every missing run "
                       "of the chapters first: processes (the default: --jobs worker processes "
                       "of this machine), local (this process, one batch after another) or ray "
                       "(the tasks of a Ray cluster); also DEVRL_EXECUTOR")
    regen.add_argument("--jobs", type=int, help="worker processes of the processes executor, "
                       "and notebooks executed side by side with it (default: DEVRL_JOBS, else "
                       "the machine's cores)")
    regen.add_argument("--address", help="the Ray cluster to use (default: RAY_ADDRESS, else "
                       "a new one on this machine)")
    status.add_argument("--jobs", type=int, help="worker processes to share each estimate among, "
                        "as regenerate's (default: DEVRL_JOBS, else the machine's cores)")
    decide = commands.add_parser("decide", help="compute the runs that would decide an open "
                                 "claim, then regenerate its chapter")
    decide.add_argument("claim", help="the claim's id, as claims.json and the scorecard give it")
    decide.add_argument("--runs", type=int, help="runs per configuration of the claim's figure "
                        "(default: what its interval needs for 80%% power)")
    decide.add_argument("--profile", help="profile of the runs (default: the claim's)")
    decide.add_argument("--results", type=Path, help="result store (default: results/)")
    decide.add_argument("--jobs", type=int, help="worker processes that compute the runs "
                        "(default: DEVRL_JOBS, else the machine's cores)")
    decide.add_argument("--dry-run", action="store_true", help="print the plan and its cost")
    decide.add_argument("--no-regenerate", action="store_true",
                        help="compute and record the runs, leave the chapter as it is")
    confirm = commands.add_parser("confirm", help="compute the fresh runs that confirm the "
                                  "claims: new seeds of every configuration a claim reads")
    confirm.add_argument("--chapter", type=int, nargs="*", help="chapters (default: every one)")
    confirm.add_argument("--profile", help="profile of the runs (default: each chapter's)")
    confirm.add_argument("--results", type=Path, help="result store (default: results/)")
    confirm.add_argument("--jobs", type=int, help="worker processes that compute the runs "
                         "(default: DEVRL_JOBS, else the machine's cores)")
    confirm.add_argument("--dry-run", action="store_true", help="print what is stored and "
                         "what is missing, with its cost")
    confirm.add_argument("--frozen", action="store_true", help="judge the stored fresh runs "
                         "with the analysis frozen when they started, into "
                         "claims/fresh/ch<N>.frozen.json (computes no run)")
    finger = commands.add_parser("fingerprint", help="check or record the numerics fingerprints")
    finger.add_argument("experiment", nargs="*", help="gaze, abcl, clic (default: all)")
    finger.add_argument("--record", action="store_true", help="write the code's fingerprint "
                        "(refused if the numbers moved under the same numerics version)")
    check = commands.add_parser("verify", help="check a checkout's stored runs, claims and "
                                "fingerprints against each other; computes no run")
    check.add_argument("checkout", nargs="?", type=Path, default=REPO_ROOT,
                       help="the checkout's top directory (default: this one), or an archive "
                       "written by `make archive`")
    check.add_argument("--only", action="append",
                       choices=("store", "claims", "pages", "fingerprints"),
                       help="run only these checks (repeatable; default: all four)")
    again = commands.add_parser("figure", help="one figure again with other settings, and "
                                "its claims on those runs")
    again.add_argument("figure", help="the thesis figure, e.g. 4.3 (4.2: both its panels)")
    again.add_argument("--set", dest="overrides", default="{}", help="a JSON object of the "
                       "chapter's settings, e.g. '{\"hidden\": [400, 300]}' (default: the book's)")
    again.add_argument("--runs", type=int, help="runs per configuration (default: the profile's)")
    again.add_argument("--profile", help="profile of the runs (default: the chapter's committed one)")
    again.add_argument("--out", type=Path, default=Path("figure-rerun"),
                       help="where the figure's PNG, SVG and CSV go (default: ./figure-rerun)")
    again.add_argument("--results", type=Path, help="result store (default: results/)")
    again.add_argument("--dry-run", action="store_true", help="print the cost and stop")
    between = commands.add_parser("diff", help="the claims whose value, interval or verdict "
                                  "changed between two commits, and why")
    between.add_argument("rev_a", help="the earlier commit (any git revision)")
    between.add_argument("rev_b", nargs="?", default="HEAD", help="the later one (default: HEAD)")
    return parser


def _executor(args):
    """The executor that computes the chapters' missing runs before their notebooks run.

    None for ``local``: the notebooks compute what is missing in their own processes. The
    executor is checked (Ray imported and connected) before any compute."""
    from devrl.runs.executors import EXECUTOR_ENV, get_executor

    executor = get_executor(args.executor or os.environ.get(EXECUTOR_ENV) or "processes",
                            args.address, args.jobs)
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


def _kept(args) -> str:
    """What a stopped or failed command keeps and how to continue, in one line."""
    from devrl.runs.status import survey
    from devrl.runs.store import ResultStore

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
    return ("; ".join(kept) + "; " if kept else "") + f"every stored run is kept: `{again}` continues."


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``, a scheduler ending the job, a container stopping) as the same stop as Ctrl-C.

    It is raised so that worker processes are stopped and what came back is stored (by
    default the command would die at once and leave its workers training with nobody to
    store their runs)."""


#: Whether this command was sent SIGTERM: Ray's waits turn any KeyboardInterrupt
#: into a plain one, so the exception's type cannot say it.
_terminated = False


def _terminate(signum, frame):
    global _terminated
    _terminated = True
    # a second SIGTERM must not cut short the stopping of the workers (SIG_IGN
    # would be inherited by the notebook kernels a later command starts)
    signal.signal(signal.SIGTERM, lambda *args: None)
    raise Terminated()


def _on_sigterm_stop():
    """Handle SIGTERM as :func:`_terminate` says; return the handler to put back.

    Only where signals can be handled (the main thread)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, _terminate)


def _stopped(error: BaseException, args) -> int:
    """Report a run that stopped, and return the command's exit status.

    One line for what stopped it, one for what is kept and how to continue. A fault's
    traceback goes to a log file whose path is printed; a stop asked for (Ctrl-C, SIGTERM)
    has no fault to show, so it leaves no file behind."""
    import tempfile
    import traceback

    if isinstance(error, KeyboardInterrupt):
        print(f"error: stopped ({'SIGTERM' if _terminated else 'Ctrl-C'})", file=sys.stderr)
        print(_kept(args), file=sys.stderr)
        return 143 if _terminated else 130  # the shells' codes: 128 + the signal's number
    log = Path(tempfile.mkstemp(prefix="devrl-", suffix=".log")[1])
    log.write_text("".join(traceback.format_exception(error)))
    first = str(error).splitlines()[0] if str(error) else ""
    print(f"error: {type(error).__name__}: {first}", file=sys.stderr)
    print(f"{_kept(args)} Traceback: {log}", file=sys.stderr)
    return 1


def main(argv=None) -> int:
    quiet_loggers()
    # workers stopped by Ctrl-C leave their queues' semaphores to multiprocessing's
    # tracker, whose warning at exit says nothing the command's own lines do not; the
    # tracker is a process of its own, started with this interpreter's -W options
    sys.warnoptions.append("ignore::UserWarning:multiprocessing.resource_tracker")
    args = _parser().parse_args(argv)
    args.argv = argv
    global _terminated
    _terminated, previous = False, _on_sigterm_stop()
    try:
        return _main(args)
    except ParameterError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Exception) as error:  # noqa: BLE001 — every fault ends in two lines
        return _stopped(error, args)
    finally:
        if previous is not None:  # None: no handler (another thread, or one set from C)
            signal.signal(signal.SIGTERM, previous)


def _main(args) -> int:
    try:
        if args.command == "fingerprint":
            from devrl.runs import fingerprint

            return 1 if fingerprint.main(args.experiment, args.record) else 0
        if args.command == "decide":
            from devrl.commands import decide

            return decide.main(args.claim, args.runs, args.profile, args.results, args.jobs,
                               args.dry_run, args.no_regenerate)
        if args.command == "confirm":
            from devrl.commands import confirm

            if args.frozen:
                return confirm.judge_frozen(args.chapter, args.profile, args.results)
            return confirm.main(args.chapter, args.profile, args.results, args.jobs,
                                args.dry_run)
        if args.command == "verify":
            from devrl.commands import verify

            return verify.main(args.checkout, args.only)
        if args.command == "figure":
            from devrl.book import rerun

            return rerun.main(args.figure, args.profile, args.overrides, args.runs, args.out,
                              args.results, args.dry_run)
        if args.command == "diff":
            from devrl.commands import between

            return between.main(args.rev_a, args.rev_b)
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
        from devrl.runs.executors import resolve_jobs

        print_status(args.profile, chapters, args.results, resolve_jobs(args.jobs))
        return 0
    corrupt = print_status(args.profile, chapters, args.results,
                           getattr(executor, "jobs", 1))
    if corrupt and args.strict:
        print("error: corrupt stored runs (strict mode), nothing computed:\n"
              + "\n".join(f"  {c}" for c in corrupt), file=sys.stderr)
        return 2
    if args.dry_run:
        return 0
    from devrl.runs.store import ResultStore

    try:
        ResultStore(args.results).check_writable()
    except ParameterError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
    if executor is not None:
        from devrl.runs.precompute import compute_missing
        from devrl.runs.store import ResultStore

        computed = compute_missing(chapters, args.profile,
                                   ResultStore(args.results, args.strict or None), executor)
        # before the notebooks' own lines, which their processes print
        print(f"computed {computed} runs with the {executor.name} executor", flush=True)
    # the notebooks run `jobs` at a time too (the local executor keeps to this process)
    # the notebooks find every run stored, and compute in their own kernel whatever
    # the plan could not foresee
    failures = regenerate(args.profile, chapters, args.out,
                          Source(args.results, bool(args.strict), "local"),
                          getattr(executor, "jobs", 1))
    if failures:
        print(f"error: {failures} notebook(s) failed (above); {_kept(args)}", file=sys.stderr)
    return 1 if failures else 0
