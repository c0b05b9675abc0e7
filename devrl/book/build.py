"""The book's build: the chapters' notebooks executed, their claims merged, the pages written.

It executes each chapter's notebook at a profile with papermill (its figures, its claims),
executes it again at ``small`` from stored runs for the scorecard's comparison, merges the
claims into ``claims.json`` with their adjusted verdicts, renders every place a page shows
a claim again from the final records, and writes the scorecard, the book's answer and the
provenance page.
:mod:`devrl.commands.cli` parses the command line and calls it."""

from __future__ import annotations

import functools
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from devrl.book import text_forms
from devrl.book.final_views import write_final_views
from devrl.book.transaction import Outputs, sweep
from devrl.chapters import CHAPTERS, resolve_profile
from devrl.runs.profiles import get_profile
from devrl.runs.provenance import REPO_ROOT
from devrl.runs.status import cost_per_run
from devrl.runs.store import ResultStore
from devrl.verdicts.records import collect_claims

#: Notebook metadata that changes at every execution (papermill's clock and paths).
VOLATILE_METADATA = ("start_time", "end_time", "duration", "input_path", "output_path")
#: The profile whose verdicts the scorecard shows beside each profile's (``claims/<it>/``).
COMPARED_PROFILES = {"paper": "small"}
#: Libraries whose own log lines (a kernel's death after Ctrl-C, the asyncio tasks it
#: leaves) would repeat on the terminal what the command's own lines say.
QUIET_LOGGERS = ("papermill", "nbclient", "traitlets", "asyncio")
#: Bytes a notebook's kernel may hold (the largest, Chapter 4's at paper, measured
#: 0.78 GB), beside its process's own: side by side, no more notebooks run than
#: the machine's memory holds (:func:`devrl.runs.executors.workers_fitting`).
NOTEBOOK_MEMORY = 1.0e9
#: Seconds a kernel is given to end once killed, or once its notebook's process is
#: gone (ipykernel checks its parent every second).
KERNEL_ORPHAN_WAIT = 2.0


@dataclass(frozen=True)
class Source:
    """Where a regeneration's notebooks read their runs, and how they treat what is not stored.

    Both are passed to each notebook as its parameters (never through the environment)."""

    #: The result store (None: ``results/`` at the top of the repository).
    results: Path | None = None
    #: A corrupt stored run is an error naming it, not recomputed.
    strict: bool = False
    #: How a notebook computes a run the plan did not foresee (in its own kernel).
    executor: str = "local"

    def store(self) -> ResultStore:
        return ResultStore(self.results, self.strict)

    def parameters(self) -> dict:
        """The notebook parameters that say it."""
        return {"results_dir": None if self.results is None else str(self.results.resolve()),
                "strict": self.strict, "executor": self.executor}


def quiet_loggers() -> None:
    """Silence :data:`QUIET_LOGGERS` in this process."""
    import logging

    for name in QUIET_LOGGERS:
        logging.getLogger(name).addHandler(logging.NullHandler())
        logging.getLogger(name).propagate = False


def available_chapters() -> list[int]:
    """Chapters whose notebook exists."""
    return [n for n, c in CHAPTERS.items() if (text_forms.NOTEBOOKS_DIR / c.notebook).exists()]


def print_status(profile: str | None, chapters: list[int], results: Path | None,
                 jobs: int = 1) -> list:
    """Print each chapter's :func:`devrl.runs.status.survey`; return the corrupt runs.

    Each survey's estimate is shared among ``jobs`` worker processes."""
    from devrl.runs.status import survey

    store, corrupt = ResultStore(results), []
    for chapter in chapters:
        status = survey(chapter, resolve_profile(profile, chapter), store)
        print(status.summary(jobs), flush=True)
        corrupt += status.corrupt
    return corrupt


def regenerate(profile: str | None, chapters: list[int], out: Path | None,
               source: Source = Source(), jobs: int = 1) -> int:
    """Execute the chapters' notebooks; return the number that failed.

    Up to ``jobs`` run at a time as the memory holds (each in a kernel of its own). A chapter at
    ``paper`` is also executed at ``small`` when the store holds all its small runs
    (:func:`compare_claims`), for the scorecard's comparison."""
    nb_dir = (out or text_forms.NOTEBOOKS_DIR).resolve()
    root = (out or REPO_ROOT).resolve()
    claims_dir = root / "claims"
    claims_dir.mkdir(parents=True, exist_ok=True)
    sweep(root)  # what a killed regeneration left
    succeeded = _execute_chapters(chapters, jobs, profile, nb_dir, root, source)
    failed = [chapter for chapter, ok in succeeded.items() if not ok]
    collect_claims(claims_dir, root / "claims.json")
    notebooks = {n: nb_dir / c.notebook if (nb_dir / c.notebook).exists()
                 else text_forms.NOTEBOOKS_DIR / c.notebook for n, c in CHAPTERS.items()}
    write_final_views({c: p for c, p in notebooks.items() if p.parent == nb_dir},
                      root / "claims.json")
    from devrl.book.answer import write_answer
    from devrl.book.provenance_page import write_appendix
    from devrl.book.scorecard import write_scorecard

    profiles = {c: resolve_profile(profile, c).name for c in available_chapters()}
    write_scorecard(root / "claims.json", notebooks, root / "book" / "scorecard.md",
                    {p: claims_dir / p for p in set(COMPARED_PROFILES.values())},
                    cost_per_run(profiles, source.store()))
    write_answer(root / "claims.json", notebooks, root / "book" / "answer.md")
    write_appendix(profiles, source.store(), root / "book" / "provenance.md")
    return len(failed)


def _execute_chapters(chapters: list[int], jobs: int, profile: str | None, nb_dir: Path,
                      root: Path, source: Source) -> dict[int, bool]:
    """{chapter: whether :func:`_execute_with_comparison` succeeded}, in ``chapters``' order.

    The chapters run in this process or, for several chapters and jobs, side by side in
    ``min(jobs, len(chapters))`` processes, as many as the memory holds
    (:data:`NOTEBOOK_MEMORY`; :func:`_side_by_side`)."""
    from tqdm import tqdm

    from devrl.runs.executors import machine_memory, workers_fitting

    execute = functools.partial(_execute_with_comparison, profile=profile, nb_dir=nb_dir,
                                root=root, source=source)
    workers = workers_fitting(min(jobs, len(chapters)), machine_memory(), NOTEBOOK_MEMORY)
    succeeded = {}
    with tqdm(total=len(chapters), desc="regenerate", unit="chapter") as bar:
        if workers > 1:
            succeeded = _side_by_side(_most_runs_first(chapters, profile), workers, execute,
                                      root / "claims", bar)
        else:
            for chapter in chapters:
                succeeded[chapter] = execute(chapter)
                bar.update()
    return {chapter: succeeded[chapter] for chapter in chapters}


def _side_by_side(chapters: list[int], workers: int, execute, claims_dir: Path, bar
                  ) -> dict[int, bool]:
    """{chapter: whether it succeeded}, from ``execute`` of each chapter in ``workers`` processes.

    The processes are spawned and take the chapters in this order (a notebook's kernel does
    the work; its process waits on it). Stopped (Ctrl-C, SIGTERM), the processes are
    ended, each with its kernel, removing the scratch
    outputs and the kernel log being written; killed outright, they end so by
    themselves (:func:`_notebook_worker`). A process that dies fails the chapters it
    took with it (their scratch swept once their orphaned kernels have ended, their
    previous outputs kept)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    from devrl.runs.executors import terminate_workers

    pool, succeeded, lost = None, {}, []
    try:
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_notebook_worker, initargs=(os.getpid(),))
        chapter_of = {pool.submit(execute, chapter): chapter for chapter in chapters}
        for future in as_completed(chapter_of):
            try:
                succeeded[chapter_of[future]] = future.result()
            except BrokenProcessPool:
                lost.append(chapter_of[future])
            bar.update()
    except BaseException:
        terminate_workers(pool)  # each kills its kernel, removes what it was writing
        raise
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    if lost:  # an orphaned kernel notices within a second, and may write until then
        time.sleep(KERNEL_ORPHAN_WAIT)
        sweep(claims_dir.parent)  # their scratch outputs; their previous ones stand
        print(f"chapters {', '.join(map(str, sorted(lost)))}: not executed (a notebook's "
              f"process died)", file=sys.stderr)
    return {**succeeded, **dict.fromkeys(lost, False)}


#: In a notebook's process: the kernel it runs (its ``Popen``), the scratch folder of
#: its outputs and the kernel log it writes, which a stop kills and removes.
_RUNNING: dict = {}


def _notebook_worker(command: int) -> None:
    """Prepare a notebook's process, which leaves Ctrl-C to the ``command`` (which ends it).

    Ended (SIGTERM) or orphaned (the command killed outright), the process kills its kernel
    and removes the scratch outputs and the kernel log being written before it exits; its
    lines reach the terminal as they are printed; papermill's loggers are as quiet as the
    command's."""
    import signal

    from devrl.runs import progress

    progress.watch_parent(command, before_exit=_end_running)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _end_and_exit)
    if hasattr(sys.stdout, "reconfigure"):
        sys.stdout.reconfigure(line_buffering=True)
    quiet_loggers()


def _end_and_exit(*_) -> None:
    """A notebook's process on SIGTERM: :func:`_end_running`, then exit whatever it raised."""
    try:
        _end_running()
    finally:
        os._exit(1)


def _end_running() -> None:
    """Kill this process's running kernel, then remove the scratch outputs it was writing and its log.

    It waits (briefly) until the kernel is gone before removing them; a stopped chapter has
    no failure to read in its kernel's log. A kernel ended already is not signalled: its pid
    may be another process's since."""
    import shutil
    import subprocess

    running = dict(_RUNNING)  # the chapter's own thread may clear it meanwhile
    kernel, scratch, log = (running.get(key) for key in ("kernel", "scratch", "log"))
    if kernel is not None and kernel.poll() is None:
        kernel.kill()
        try:
            kernel.wait(timeout=KERNEL_ORPHAN_WAIT)
        except subprocess.TimeoutExpired:
            pass
    if scratch is not None:
        shutil.rmtree(scratch, ignore_errors=True)
    if log is not None:
        log.unlink(missing_ok=True)


def _most_runs_first(chapters: list[int], profile: str | None) -> list[int]:
    """``chapters`` by the runs their notebooks read at ``profile``, most first.

    The longest notebooks start first, so that none starts last while the others idle."""
    def runs(chapter: int) -> int:
        return sum(n for _, n in CHAPTERS[chapter].experiment.book_configs(
            resolve_profile(profile, chapter)))

    return sorted(chapters, key=runs, reverse=True)


def _execute_with_comparison(chapter: int, profile: str | None, nb_dir: Path, root: Path,
                             source: Source) -> bool:
    """Execute one chapter's notebook, then its comparison; return whether both ran.

    The comparison is at the profile :data:`COMPARED_PROFILES` names; a comparison skipped
    for lack of stored runs is no failure."""
    claims_dir = root / "claims"
    if not _execute(chapter, profile, Targets.of_book(chapter, nb_dir, root), source):
        return False
    compared = COMPARED_PROFILES.get(resolve_profile(profile, chapter).name)
    return not (compared and compare_claims(chapter, compared, claims_dir / compared /
                                            f"ch{chapter}.json", source) is False)


def _logged_kernel(log):
    """A kernel manager whose kernels write their own messages to ``log`` instead of the terminal.

    Their messages are the transport warning at start and the tracebacks of a shutdown after
    Ctrl-C; ``log`` is an open file; the cells' outputs are the notebook's."""
    from jupyter_client.manager import AsyncKernelManager

    class LoggedKernelManager(AsyncKernelManager):
        async def start_kernel(self, **kw):
            kw.setdefault("stderr", log)
            try:
                return await super().start_kernel(**kw)
            finally:  # also a kernel started whose start then failed
                _RUNNING["kernel"] = getattr(self.provisioner, "process", None)  # a stop kills it

    return LoggedKernelManager


@dataclass(frozen=True)
class Targets:
    """Where one chapter's execution writes: its executed notebook's and figures' folders, claims file.

    Those under ``root`` are the book's, written as one transaction
    (:class:`devrl.book.transaction.Outputs`)."""

    notebooks: Path
    figures: Path
    claims: Path
    root: Path

    @classmethod
    def of_book(cls, chapter: int, nb_dir: Path, root: Path) -> Targets:
        return cls(nb_dir, root / "figures", root / "claims" / f"ch{chapter}.json", root)


def _execute(chapter: int, profile: str | None, targets: Targets, source: Source) -> bool:
    """Execute one chapter's notebook, its figures and its claims into ``targets``; whether it succeeded.

    The outputs are moved into place together only if it succeeded; it returns False (the
    previous outputs left as they were) if it failed, with one line that says why
    (:func:`failure_line`), whose kernel log is kept; stopped, neither its new outputs nor
    its log are left."""
    import tempfile

    import papermill

    name = CHAPTERS[chapter].notebook
    outputs = Outputs(targets.root, chapter)
    nb_dir, claims = outputs.path(targets.notebooks), outputs.path(targets.claims)
    for folder in (nb_dir, claims.parent):
        folder.mkdir(parents=True, exist_ok=True)
    parameters = {"profile": profile, "figures_dir": _path_for(outputs.path(targets.figures), nb_dir),
                  "claims_path": _path_for(claims, nb_dir), **source.parameters()}
    log = Path(tempfile.mkstemp(prefix=f"devrl-ch{chapter}-", suffix=".log")[1])
    ok = reported = False
    _RUNNING.update(scratch=outputs.scratch, log=log)
    try:
        with log.open("w") as kernel_messages:
            papermill.execute_notebook(text_forms.source_notebook(chapter), nb_dir / name,
                                       parameters=parameters, cwd=str(nb_dir),
                                       progress_bar=False,
                                       kernel_manager_class=_logged_kernel(kernel_messages))
        if (nb_dir / name).exists():
            clean_notebook(nb_dir / name)
        _RUNNING.pop("scratch")  # finished: a stop may no longer discard it
        outputs.commit()
        ok = True
    except Exception as error:  # papermill raises many types; report and go on
        print(failure_line(chapter, error, log), file=sys.stderr)
        reported = True
    finally:
        if not ok and not reported:  # stopped: its kernel may be writing still
            _end_running()
        if not reported:  # the log of a failure is where its line sends the reader
            log.unlink(missing_ok=True)
        if not ok:  # a failed or stopped chapter's outputs are not its page
            outputs.discard()
        _RUNNING.clear()  # ended: nothing of this chapter's is left for a stop to end
    return ok


def failure_line(chapter: int, error: BaseException, log: Path) -> str:
    """One line for a chapter whose notebook failed: the error raised in its cell, and ``log``'s path.

    The error is papermill's, whose text is the cell's whole traceback; the traceback is added
    to ``log`` (which holds the kernel's own messages), whose path the line gives."""
    import traceback

    from papermill.exceptions import PapermillExecutionError

    with log.open("a") as handle:
        handle.write("".join(traceback.format_exception(error)))
    if isinstance(error, PapermillExecutionError):
        what = f"{error.ename}: {str(error.evalue).splitlines()[0] if error.evalue else ''}"
        where = f" in cell [{error.exec_count}]"
    else:
        what = f"{type(error).__name__}: {str(error).splitlines()[0] if str(error) else ''}"
        where = ""
    return (f"chapter {chapter} ({CHAPTERS[chapter].notebook}) failed{where}: {what}; "
            f"traceback: {log}")


def compare_claims(chapter: int, profile: str, claims_path: Path,
                   source: Source) -> bool | None:
    """Write the chapter's claims on its stored runs at ``profile`` to ``claims_path``; whether it ran.

    The scorecard shows them beside the book's verdicts, so that a reader sees which ones the
    longer runs changed. They come only from stored runs: if the store lacks any, nothing is
    computed, ``claims_path`` is removed, so no stale set remains, and the result is None.
    Otherwise the result is whether the notebook ran."""
    import tempfile

    from devrl.runs.status import survey

    status = survey(chapter, get_profile(profile), source.store())
    if not status.runs or status.to_compute:
        claims_path.unlink(missing_ok=True)
        print(f"chapter {chapter}: not compared with {profile}: {status.to_compute} of "
              f"{status.runs} runs not stored")
        return None
    with tempfile.TemporaryDirectory() as scratch:  # its notebook and figures are not the book's
        return _execute(chapter, profile, Targets(Path(scratch), Path(scratch) / "figures",
                                                  claims_path, claims_path.parent), source)


def _path_for(path: Path, nb_dir: Path) -> str:
    """``path`` as the notebook, run in the folder it is written to (``nb_dir``), reaches it.

    It is relative when both lie in the repository or ``path`` lies beside the notebook, so
    that the committed notebooks name no machine's paths and a page's figures are found next
    to it wherever it is built; else absolute."""
    path = path.resolve()
    inside = path.is_relative_to(REPO_ROOT) and nb_dir.is_relative_to(REPO_ROOT)
    return os.path.relpath(path, nb_dir) if inside or path.is_relative_to(nb_dir) else str(path)


def clean_notebook(path: Path) -> None:
    """Make an executed notebook depend on its inputs only.

    Papermill's injected cell is hidden (the page states its profile itself) with a fixed id,
    and no metadata holds execution times, durations or absolute paths."""
    import nbformat

    notebook = nbformat.read(path, as_version=4)
    for key in VOLATILE_METADATA:
        notebook.metadata.get("papermill", {}).pop(key, None)
    notebook.metadata.pop("jupytext", None)  # the text form's own, not the page's
    for cell in notebook.cells:
        for key in ("execution", "papermill"):
            cell.metadata.pop(key, None)
        tags = cell.metadata.get("tags", [])
        if "injected-parameters" in tags:
            cell.id = "injected-parameters"
            if "remove-cell" not in tags:
                cell.metadata["tags"] = [*tags, "remove-cell"]
    nbformat.write(notebook, path)
