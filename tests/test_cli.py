import re
import subprocess
import sys
from pathlib import Path

import pytest
from processes import kill, marked, outliving

#: Not in `make unit`: it regenerates chapters at smoke and interrupts them.
pytestmark = pytest.mark.slow


def _regenerate(*args):
    return subprocess.run([sys.executable, "-m", "devrl", "regenerate", *args],
                          capture_output=True, text=True, timeout=120)


def test_unknown_profile_exits_non_zero_naming_profile_and_allowed_values(tmp_path):
    result = _regenerate("--profile", "nonsense", "--out", str(tmp_path / "x"))
    assert result.returncode == 2
    assert "profile='nonsense'" in result.stderr
    assert "'smoke', 'small', 'paper'" in result.stderr
    assert not (tmp_path / "x").exists()


def test_unknown_chapter_exits_non_zero(tmp_path):
    result = _regenerate("--profile", "smoke", "--chapter", "9", "--out", str(tmp_path))
    assert result.returncode == 2 and "chapter=9 is not allowed" in result.stderr
    result = _regenerate("--profile", "smoke", "--chapter", "four", "--out", str(tmp_path))
    assert result.returncode == 2 and "chapter='four'" in result.stderr


def test_bad_profile_from_environment_exits_non_zero(tmp_path, monkeypatch):
    monkeypatch.setenv("DEVRL_PROFILE", "huge")
    result = _regenerate("--out", str(tmp_path))
    assert result.returncode == 2 and "profile='huge'" in result.stderr


def test_failing_notebook_exits_non_zero_in_two_lines_and_leaves_no_claims(tmp_path, monkeypatch,
                                                                          capsys):
    import tempfile

    import nbformat

    from devrl.book import text_forms
    from devrl.commands import cli

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # the kept log, kept there
    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    notebook = nbformat.v4.new_notebook()
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                       "language": "python"}
    parameters = nbformat.v4.new_code_cell("profile = None\nclaims_path = None\n"
                                           "figures_dir = None\nresults_dir = None")
    parameters.metadata["tags"] = ["parameters"]
    notebook.cells = [parameters, nbformat.v4.new_code_cell(
        "open(claims_path, 'w').write('[]')\nraise RuntimeError('broken chapter')")]
    nbformat.write(notebook, notebooks / "ch4_clic.ipynb")
    monkeypatch.setattr(text_forms, "NOTEBOOKS_DIR", notebooks)
    text_forms.write_text_form(4)
    out = tmp_path / "out"
    capsys.readouterr()
    assert cli.main(["regenerate", "--profile", "smoke", "--chapter", "4", "--executor", "local",
                     "--results", str(tmp_path / "results"), "--out", str(out)]) == 1
    # one line for the chapter (the cell's error, its traceback in a log), one for the run
    err = capsys.readouterr().err
    failed = re.search(r"chapter 4 \(ch4_clic\.ipynb\) failed in cell \[\d+\]: RuntimeError: "
                       r"broken chapter; traceback: (\S+)\n", err)
    assert failed and "broken chapter" in open(failed.group(1)).read()
    assert re.search(r"error: 1 notebook\(s\) failed \(above\); chapter 4: 0 runs stored, \d+ to "
                     r"compute; every stored run is kept: `python -m devrl regenerate", err)
    assert not (out / "claims" / "ch4.json").exists()
    assert (out / "claims.json").read_text().strip() == "[]"


def test_a_failed_comparison_at_another_profile_fails_the_regeneration(tmp_path, monkeypatch):
    """The scorecard's small column is the chapter executed again at small: when that
    execution fails, regenerate says so in its exit status instead of dropping the
    column silently; a comparison skipped for lack of stored runs is no failure."""
    from devrl.book import build

    monkeypatch.setattr(build, "_execute", lambda *args: True)  # the book's own execution
    for outcome, failed in ((False, 1), (None, 0), (True, 0)):
        monkeypatch.setattr(build, "compare_claims", lambda *args, o=outcome: o)
        assert build.regenerate("paper", [4], tmp_path, build.Source()) == failed


def test_a_figure_says_its_profile_unless_it_is_the_thesis_one(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from devrl.book.page import open_chapter

    for profile, label in (("small", "profile small: 4 runs × 100,000 steps"), ("paper", None)):
        chapter = open_chapter(3, profile=profile, results_dir=tmp_path, figures_dir=tmp_path)
        fig = plt.figure()
        chapter.save_figure(fig, 3)
        assert [t.get_text() for t in fig.texts] == ([label] if label else [])
        plt.close(fig)


def test_thesis_figures_are_quoted_with_their_section_and_the_books_own_are_not():
    from devrl.book.page import thesis_caption
    caption = thesis_caption("2.3")
    assert caption.startswith("```{admonition} Thesis, Figure 2.3 (§2.3 Experiments on "
                              "task-oriented exploration)\n")
    assert "Performances are best for $\\mu = 1$ and $\\nu = 10$." in caption
    assert thesis_caption("2.3_planners") is None


def test_a_fault_during_a_run_ends_in_two_lines_and_a_log(tmp_path, monkeypatch, capsys):
    """A failure the command cannot recover from (here the store's disk failing
    while the status is read) ends in one line saying what failed and one saying
    what is kept and how to continue, with the traceback in a log file: exit 1."""
    import tempfile

    from devrl.commands import cli

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # the log, written there

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(cli, "print_status", full_disk)
    code = cli.main(["regenerate", "--profile", "smoke", "--chapter", "2", "--results",
                     str(tmp_path), "--dry-run"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 2
    assert err[0] == "error: OSError: [Errno 28] No space left on device"
    assert "chapter 2: 0 runs stored" in err[1] and "every stored run is kept" in err[1]
    assert "`python -m devrl regenerate --profile smoke --chapter 2" in err[1]
    log = err[1].rsplit("Traceback: ", 1)[1]
    assert log.startswith(str(tmp_path)) and "No space left on device" in open(log).read()


def _default_sigint():
    """A child's Ctrl-C as a shell gives it: an ignored SIGINT is inherited across exec,
    and Python then turns it into no KeyboardInterrupt (the test process may ignore it,
    as a library of an earlier test may have set)."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_during_a_notebook_ends_in_two_lines_and_exit_130(tmp_path):
    """Ctrl-C while a chapter's notebook runs: the command's two lines (what
    stopped, what is kept), no kernel traceback on the terminal nor log of the
    command's (a stop is no fault), exit 130."""
    import os
    import signal
    import time

    root = str(tmp_path)
    cell = f"import time; open({str(tmp_path / 'running')!r}, 'w').close(); time.sleep(120)"
    script = "\n".join([
        "import nbformat", "from pathlib import Path", "from devrl.book import text_forms",
        "from devrl.commands import cli",
        f"root = Path({root!r})", "(root / 'notebooks').mkdir()",
        "notebook = nbformat.v4.new_notebook()",
        "notebook.metadata['kernelspec'] = {'name': 'python3', 'display_name': 'Python 3',"
        " 'language': 'python'}",
        "parameters = nbformat.v4.new_code_cell('profile = None\\nclaims_path = None\\n"
        "figures_dir = None\\nresults_dir = None')",
        "parameters.metadata['tags'] = ['parameters']",
        f"notebook.cells = [parameters, nbformat.v4.new_code_cell({cell!r})]",
        "nbformat.write(notebook, root / 'notebooks' / 'ch4_clic.ipynb')",
        "text_forms.NOTEBOOKS_DIR = root / 'notebooks'", "text_forms.write_text_form(4)",
        "raise SystemExit(cli.main(['regenerate', '--profile', 'smoke', '--chapter', '4', "
        "'--executor', 'local', '--results', str(root / 'results'), '--out', str(root / 'out')]))"])
    env = {k: v for k, v in os.environ.items() if k != "DEVRL_EXECUTOR"}
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env={**env, "TQDM_DISABLE": "1"},
                               preexec_fn=_default_sigint)
    deadline = time.monotonic() + 120  # a fresh environment's first kernel starts slowly
    while not (tmp_path / "running").exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    process.send_signal(signal.SIGINT)  # while the notebook's cell runs
    _, err = process.communicate(timeout=60)
    lines = err.strip().splitlines()
    assert process.returncode == 130, err
    assert lines[0] == "error: stopped (Ctrl-C)" and len(lines) == 2, err
    assert "every stored run is kept" in lines[1] and "Traceback" not in lines[1]


def test_a_result_store_that_cannot_be_written_is_refused_before_any_compute(tmp_path):
    """A results path that is not a writable directory (here under a file; as root a
    read-only directory is writable) ends in one line naming it, exit 2, nothing run."""
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    result = _regenerate("--profile", "smoke", "--chapter", "2", "--results",
                         str(blocked / "results"), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1].startswith(
        f"error: results='{blocked / 'results'}': the result store cannot be written there")
    assert not (tmp_path / "out").exists()


@pytest.fixture
def regenerating_with_workers(tmp_path):
    """``regenerate`` of Chapter 2 at smoke on two worker processes, started in a
    process of its own once both workers train, and the marker its environment
    (and its workers') holds; whatever still holds it afterwards is killed."""
    import os
    import time

    if not os.path.isdir("/proc"):
        pytest.skip("finding a command's workers reads /proc")
    marker = f"DEVRL_TEST_MARK={tmp_path}"
    # in-process commands of other tests leave DEVRL_EXECUTOR=local for their kernels
    env = {k: v for k, v in os.environ.items() if k != "DEVRL_EXECUTOR"}
    process = subprocess.Popen(
        [sys.executable, "-m", "devrl", "regenerate", "--profile", "smoke", "--chapter", "2",
         "--executor", "processes", "--jobs", "2", "--results", str(tmp_path / "results"),
         "--out", str(tmp_path / "out")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**env, "TQDM_DISABLE": "1", "DEVRL_TEST_MARK": str(tmp_path)},
        preexec_fn=_default_sigint)
    deadline = time.monotonic() + 120  # the command, its tracker and its two workers
    while len(marked(marker)) < 4 and time.monotonic() < deadline:
        time.sleep(0.5)
    assert len(marked(marker)) >= 4, "the command's two workers did not start in 120 s"
    time.sleep(3)  # in their batches (Chapter 2 at smoke takes ≈ 1 min)
    yield process, marker
    kill(marked(marker))  # a failed test leaves nothing training
    process.kill()
    process.wait()


@pytest.mark.parametrize("signal_name, code, said", [("SIGINT", 130, "Ctrl-C"),
                                                     ("SIGTERM", 143, "SIGTERM")])
def test_ctrl_c_or_kill_while_workers_compute_stops_them_and_ends_in_two_lines(
        regenerating_with_workers, signal_name, code, said):
    """Ctrl-C (here sent to the command alone, as `kill -INT` would) or SIGTERM (`kill`,
    a scheduler's stop) while worker processes compute a chapter's missing runs: the
    workers are stopped rather than waited for or left training, the command says
    what is kept, and exits with the shell's code for the signal."""
    import signal
    import time

    process, marker = regenerating_with_workers
    process.send_signal(getattr(signal, signal_name))
    started = time.monotonic()
    _, err = process.communicate(timeout=120)
    assert time.monotonic() - started < 30, "the command waited for its workers' batches"
    lines = err.strip().splitlines()
    assert process.returncode == code, err
    assert lines[-2] == f"error: stopped ({said})" and "every stored run is kept" in lines[-1]
    assert outliving(marker, 10) == [], "a worker outlived the command"


def test_workers_whose_command_is_killed_outright_stop_instead_of_training_on(
        regenerating_with_workers):
    """SIGKILL (the out-of-memory killer, `kill -9`) leaves the command no time to stop
    its workers: each exits within a second or so, rather than train for hours with
    nobody to store its runs."""
    import signal

    process, marker = regenerating_with_workers
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=10)
    assert outliving(marker, 10) == [], "the workers went on training without their command"


def test_the_notebooks_reading_the_most_runs_start_first():
    """Side by side, the longest notebooks start first: at smoke Chapter 4 reads 101
    runs, Chapter 2 79, Chapter 3 15 (their notebooks take ≈ 40, 20 and 20 s)."""
    from devrl.book import build

    assert build._most_runs_first([2, 3, 4], "smoke") == [4, 2, 3]
    assert build._most_runs_first([3, 2], "smoke") == [2, 3]


def test_a_chapter_ended_leaves_nothing_for_a_stop_to_kill_or_remove(tmp_path, monkeypatch):
    """While a chapter's notebook runs, its process holds the scratch folder its
    outputs are written to and the kernel log (what a stop removes); once it ended,
    nothing: a stop while it waits for its next chapter removes no finished
    chapter's outputs. A finished chapter's claims move into place; a failed one's
    scratch is discarded, its previous claims kept and its log kept (its line names
    it); a stopped one's kernel is killed while its scratch is still there (it may be
    writing it), then the scratch and the log are removed."""
    import tempfile

    import papermill

    from devrl.book import build

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "logs"))  # the kernel logs
    (tmp_path / "logs").mkdir()
    claims = tmp_path / "claims" / "ch3.json"
    targets = build.Targets(tmp_path / "notebooks", tmp_path / "figures", claims, tmp_path)
    seen = []

    def notebook(*args, parameters, cwd, **kwargs):
        seen.append(dict(build._RUNNING))
        (Path(cwd) / parameters["claims_path"]).write_text(f"[{len(seen)}]")

    monkeypatch.setattr(papermill, "execute_notebook", notebook)
    assert build._execute(3, "smoke", targets, build.Source())
    assert list(seen[0]) == ["scratch", "log"] and seen[0]["scratch"].parent == tmp_path
    assert build._RUNNING == {} and claims.read_text() == "[1]" and not seen[0]["log"].exists()
    assert not seen[0]["scratch"].exists()

    def ending(error):
        def run(*args, **kwargs):
            notebook(*args, **kwargs)
            raise error
        return run

    monkeypatch.setattr(papermill, "execute_notebook", ending(RuntimeError("a cell failed")))
    assert not build._execute(3, "smoke", targets, build.Source())
    assert build._RUNNING == {} and claims.read_text() == "[1]" and seen[-1]["log"].exists()
    assert not seen[-1]["scratch"].exists()
    seen[-1]["log"].unlink()

    class Kernel:
        def poll(self):
            return None

        def kill(self):
            killed.append(seen[-1]["scratch"].exists())

        def wait(self, timeout):
            return -9

    def stopped(*args, **kwargs):
        build._RUNNING["kernel"] = Kernel()
        ending(KeyboardInterrupt())(*args, **kwargs)

    killed = []
    monkeypatch.setattr(papermill, "execute_notebook", stopped)
    with pytest.raises(KeyboardInterrupt):
        build._execute(3, "smoke", targets, build.Source())
    assert killed == [True] and build._RUNNING == {} and claims.read_text() == "[1]"
    assert not seen[-1]["scratch"].exists() and not list((tmp_path / "logs").glob("devrl-ch3-*"))


def test_a_notebooks_process_ended_kills_its_kernel_and_removes_what_it_wrote(tmp_path,
                                                                           monkeypatch):
    """What a stop runs in a notebook's process: its kernel is killed, the scratch
    outputs and the log being written are removed; a kernel ended already is not
    signalled (its pid may be another process's since)."""
    import subprocess

    from devrl.book import build

    kernel = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    scratch, log = tmp_path / ".tmp-regenerate-ch3-1-x", tmp_path / "devrl-ch3.log"
    (scratch / "claims").mkdir(parents=True)
    (scratch / "claims" / "ch3.json").write_text("half")
    log.write_text("half")
    monkeypatch.setattr(build, "_RUNNING", {"kernel": kernel, "scratch": scratch, "log": log})
    build._end_running()
    assert kernel.wait(timeout=10) == -9
    assert not scratch.exists() and not log.exists()

    class Ended:
        def poll(self):
            return 0

        def kill(self):
            raise AssertionError("an ended kernel was signalled")

    monkeypatch.setattr(build, "_RUNNING", {"kernel": Ended()})
    build._end_running()


def test_no_more_notebooks_run_side_by_side_than_the_memory_holds(tmp_path, monkeypatch):
    """Each notebook needs its kernel's :data:`NOTEBOOK_MEMORY` beside its process's
    ``WORKER_MEMORY``: with three chapters and three jobs on a machine whose runs may
    hold 75% of 3.2 GB (2.4 GB: two notebooks of 1.4 GB would not fit), they run
    one after another; with 8 GB (6 GB), three side by side."""
    from devrl.book import build
    from devrl.runs import executors

    ran = []
    monkeypatch.setattr(build, "_execute_with_comparison",
                        lambda chapter, **_: ran.append(("alone", chapter)) or True)
    monkeypatch.setattr(build, "_side_by_side", lambda chapters, workers, *_: (
        ran.append(("side by side", workers)) or dict.fromkeys(chapters, True)))
    for total, expected in ((3.2e9, [("alone", 2), ("alone", 3), ("alone", 4)]),
                            (8e9, [("side by side", 3)])):
        ran.clear()
        monkeypatch.setattr(executors, "machine_memory", lambda total=total: total)
        assert build._execute_chapters([2, 3, 4], 3, "smoke", tmp_path, tmp_path, None) == {
            2: True, 3: True, 4: True}
        assert ran == expected


def test_side_by_side_a_failed_notebook_fails_and_a_dead_process_loses_its_chapter(
        tmp_path, monkeypatch, capsys):
    """In the notebooks' processes: a chapter whose notebook fails is counted failed
    (its scratch outputs are its own to discard); one whose process dies is failed
    too, with one line, and the scratch outputs it was writing are swept; the
    chapters finished before it keep theirs."""
    import functools

    import fake_chapters
    from tqdm import tqdm

    from devrl.book import build

    monkeypatch.setattr(build, "KERNEL_ORPHAN_WAIT", 0.0)  # no kernel to wait for here
    execute = functools.partial(fake_chapters.execute, root=str(tmp_path))
    with tqdm(disable=True) as bar:  # one process: the chapters run in this order
        assert build._side_by_side([2, 3, 4], 1, execute, tmp_path / "claims", bar) == {
            2: True, 3: False, 4: False}
    assert sorted(path.name for path in (tmp_path / "claims").glob("ch*.json")) == ["ch2.json"]
    assert not list(tmp_path.glob(".tmp-regenerate-*"))
    assert capsys.readouterr().err == "chapters 4: not executed (a notebook's process died)\n"


def test_a_regeneration_passes_its_settings_to_the_notebooks_as_parameters_not_the_environment(
        tmp_path, monkeypatch):
    """The command writes no DEVRL_* variable (a later command in the same process would
    inherit it); each notebook gets the store, strictness and executor as parameters,
    and the page opens its store with them."""
    import os

    from devrl.book.build import Source
    from devrl.book.page import open_chapter
    from devrl.commands import cli
    from devrl.runs.executors import LocalExecutor

    for name in ("DEVRL_EXECUTOR", "DEVRL_STRICT", "DEVRL_JOBS"):
        monkeypatch.delenv(name, raising=False)
    before = {k: v for k, v in os.environ.items() if k.startswith("DEVRL_")}
    assert cli.main(["regenerate", "--profile", "smoke", "--chapter", "2", "--strict",
                     "--dry-run", "--results", str(tmp_path)]) == 0
    assert {k: v for k, v in os.environ.items() if k.startswith("DEVRL_")} == before
    assert Source(tmp_path, True).parameters() == {"results_dir": str(tmp_path.resolve()),
                                                   "strict": True, "executor": "local"}
    chapter = open_chapter(2, profile="smoke", results_dir=str(tmp_path), strict=True,
                           executor="local")
    assert chapter.store.strict and isinstance(chapter.store.executor, LocalExecutor)
