"""End to end: every chapter notebook at profile ``smoke`` through papermill (via
``python -m devrl regenerate``), the book built from them with warnings as
errors, and its pages loaded in headless Chromium."""

import functools
import hashlib
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import threading
from collections import Counter
from pathlib import Path

import nbformat
import pytest
from processes import kill, marked, outliving
from selenium.webdriver.support.ui import WebDriverWait

from devrl.book.build import available_chapters
from devrl.book.pdf import CHROMEDRIVER, CHROMIUM
from devrl.chapters import CHAPTERS
from devrl.runs.files import TMP_PREFIX
from devrl.verdicts.decision import VERDICTS

#: Not in `make unit`: it builds the book at smoke and loads its pages in Chromium.
pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
#: Figures each chapter's notebook must save: the thesis' its registry entry names.
EXPECTED_FIGURES = {n: list(c.figures) for n, c in CHAPTERS.items()}
#: Figures of the book's own beyond the thesis' (no claims attached).
EXTRA_FIGURES = {n: list(c.extra_figures) for n, c in CHAPTERS.items()}
#: Figures whose statements are facts of the implementation, shown but not claims.
FACTS_ONLY = {"4.1"}


def _renders_offscreen() -> bool:
    """Whether MuJoCo can make an offscreen GL context here, as Chapter 3's animation
    needs (``MUJOCO_GL=egl`` unless set); without one its page says why instead."""
    probe = ("import os; os.environ.setdefault('MUJOCO_GL', 'egl'); import mujoco; "
             "context = mujoco.GLContext(16, 16); context.make_current(); context.free()")
    return subprocess.run([sys.executable, "-c", probe], capture_output=True,
                          timeout=120).returncode == 0


#: Chapters whose page shows an animation of its agent (Chapter 3 only where MuJoCo renders offscreen).
ANIMATED = [2, 3, 4] if _renders_offscreen() else [2, 4]


def _regenerate(results, out, *args, env=None, cwd=None):
    env = {**(os.environ if env is None else env), "DEVRL_RESULTS": str(results),
           "TQDM_DISABLE": "1"}
    for name in ("DEVRL_PROFILE", "DEVRL_EXECUTOR", "DEVRL_JOBS"):  # the command's defaults
        env.pop(name, None)
    result = subprocess.run([sys.executable, "-m", "devrl", "regenerate", "--profile", "smoke",
                             "--out", str(out), *args], env=env, cwd=cwd, capture_output=True,
                            text=True, timeout=1500)
    assert result.returncode == 0, result.stderr[-5000:]
    return result


def _snapshot(directory):
    return {p.relative_to(directory): p.read_bytes() for p in sorted(directory.rglob("*"))
            if p.is_file()}


@pytest.fixture(scope="session")
def smoke_root(tmp_path_factory):
    return tmp_path_factory.mktemp("smoke")


@pytest.fixture(scope="session")
def first_regeneration(smoke_root):
    """The first regeneration at smoke: computes every result into a fresh store, and
    executes the notebooks, on two worker processes."""
    return _regenerate(smoke_root / "results", smoke_root / "out", "--jobs", "2")


@pytest.fixture(scope="session")
def regenerated(smoke_root, first_regeneration):
    return smoke_root / "out"


@pytest.fixture(scope="session")
def built_book(regenerated, tmp_path_factory):
    book = tmp_path_factory.mktemp("book")
    for name in ("_config.yml", "_toc.yml"):
        shutil.copy(REPO / name, book / name)
    shutil.copytree(REPO / "book", book / "book")
    shutil.copytree(REPO / "_static", book / "_static")  # the book's stylesheet
    for page in ("scorecard.md", "scorecard.csv", "answer.md", "provenance.md"):
        shutil.copy(regenerated / "book" / page, book / "book")
    shutil.copy(regenerated / "claims.json", book)  # the scorecard's download
    (book / "notebooks").mkdir()
    # the pages show their figures as the files beside them
    shutil.copytree(regenerated / "figures", book / "notebooks" / "figures")
    for chapter in available_chapters():
        shutil.copy(regenerated / CHAPTERS[chapter].notebook, book / "notebooks")
    result = subprocess.run([str(BIN / "jupyter-book"), "build", str(book), "-W", "-n",
                             "--keep-going"], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, (result.stdout + result.stderr)[-5000:]
    return book / "_build" / "html"


def test_every_chapter_has_a_notebook_with_a_parameters_cell():
    assert available_chapters(), "no chapter notebook"
    for chapter in available_chapters():
        notebook = nbformat.read(REPO / "notebooks" / CHAPTERS[chapter].notebook, as_version=4)
        tagged = [c for c in notebook.cells if "parameters" in c.metadata.get("tags", [])]
        assert len(tagged) == 1 and "profile = None" in tagged[0].source


def test_notebooks_execute_at_smoke(regenerated):
    for chapter in available_chapters():
        notebook = nbformat.read(regenerated / CHAPTERS[chapter].notebook, as_version=4)
        assert notebook.metadata.papermill["parameters"]["profile"] == "smoke"
        assert not notebook.metadata.papermill["exception"]


def test_figures_saved_as_png_and_svg(regenerated):
    for chapter, numbers in EXPECTED_FIGURES.items():
        for number in numbers + EXTRA_FIGURES.get(chapter, []):
            for fmt in ("png", "svg"):
                path = regenerated / "figures" / f"fig{chapter}_{number}.{fmt}"
                assert path.stat().st_size > 1000, path


def test_each_animation_and_its_poster_are_saved_under_the_size_limit(regenerated):
    from devrl.book.animation import MAX_BYTES
    for chapter in ANIMATED:
        gif, poster = (regenerated / "figures" / f"anim{chapter}.{fmt}" for fmt in ("gif", "png"))
        assert 10_000 < gif.stat().st_size <= MAX_BYTES and poster.stat().st_size > 1000
        assert gif.read_bytes()[:6] == b"GIF89a"


def test_claims_collected_for_every_expected_figure(regenerated):
    claims = json.loads((regenerated / "claims.json").read_text())
    figures = {c["figure"].rstrip("ABCD") for c in claims}
    for chapter, numbers in EXPECTED_FIGURES.items():
        assert {f"{chapter}.{n}" for n in numbers} - FACTS_ONLY <= figures
    assert not FACTS_ONLY & figures
    assert {c["profile"] for c in claims} == {"smoke"}
    assert {c["verdict"] for c in claims} <= set(VERDICTS)


def test_regenerate_prints_the_status_of_every_chapter_first(first_regeneration):
    lines = first_regeneration.stdout.splitlines()
    for chapter, experiment in ((2, "gaze"), (3, "abcl"), (4, "clic")):
        assert any(line.startswith(f"chapter {chapter} ({experiment}) at smoke: ") and
                   "0 stored" in line and "to compute" in line for line in lines), lines


def test_a_second_regeneration_computes_nothing_and_rewrites_every_file_byte_for_byte(
        regenerated, smoke_root):
    """In one process this time: the notebooks executed side by side wrote what they
    write one after another."""
    before = _snapshot(regenerated)
    result = _regenerate(smoke_root / "results", regenerated, "--jobs", "1")
    assert all(line.endswith("nothing to compute") for line in result.stdout.splitlines()
               if line.startswith("chapter "))
    after = _snapshot(regenerated)
    assert sorted(after) == sorted(before)
    changed = [str(name) for name in before if after[name] != before[name]]
    assert not changed, changed


#: A user's environment that must change no page and no number: a headless server's
#: backend, another locale and time zone, odd thread counts, another working
#: directory, an empty home and no matplotlib cache.
HOSTILE = {"MPLBACKEND": "Agg", "LC_ALL": "C", "LANG": "C", "TZ": "America/Los_Angeles",
           "OMP_NUM_THREADS": "3", "MKL_NUM_THREADS": "5", "PYTHONHASHSEED": "123"}


def _chapter_outputs(out, chapter):
    """A chapter's regenerated files, its output folder's path masked in the notebook."""
    files = {name: data for name, data in _snapshot(out).items()
             if name.name.startswith((CHAPTERS[chapter].notebook, f"fig{chapter}_",
                                      f"anim{chapter}.", f"ch{chapter}.json"))}
    notebook = Path(CHAPTERS[chapter].notebook)
    files[notebook] = files[notebook].replace(str(out).encode(), b"OUT")
    return files


def test_the_environment_changes_no_page_figure_or_claim(regenerated, smoke_root, tmp_path):
    home, elsewhere = tmp_path / "home", tmp_path / "elsewhere"
    home.mkdir(), elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("MPL", "XDG_", "LC_"))}
    env.update(HOSTILE, HOME=str(home))
    out = tmp_path / "out"
    result = _regenerate(smoke_root / "results", out, "--chapter", "4", env=env, cwd=elsewhere)
    assert result.stdout.splitlines()[0].endswith("nothing to compute")
    hostile, clean = _chapter_outputs(out, 4), _chapter_outputs(regenerated, 4)
    assert sorted(hostile) == sorted(clean)
    assert hostile[Path(CHAPTERS[4].notebook)].count(b"class: devrl-figure") == len(
        EXPECTED_FIGURES[4])
    changed = [str(name) for name in clean if hostile[name] != clean[name]]
    assert not changed, changed


def test_executed_notebooks_carry_no_clock_and_no_machine_path(regenerated):
    for chapter in available_chapters():
        notebook = nbformat.read(regenerated / CHAPTERS[chapter].notebook, as_version=4)
        assert not {"start_time", "end_time", "duration", "input_path"} & set(
            notebook.metadata.papermill)
        for cell in notebook.cells:
            assert not {"execution", "papermill"} & set(cell.metadata), cell.id
        injected = [c for c in notebook.cells if "injected-parameters" in c.metadata.get("tags", [])]
        assert [c.id for c in injected] == ["injected-parameters"]
        text = nbformat.writes(notebook)
        assert str(REPO) not in text and ".venv" not in text


def test_regenerate_names_a_corrupt_curves_file_and_recovers_it(regenerated, smoke_root, tmp_path):
    results = tmp_path / "results"
    shutil.copytree(smoke_root / "results", results)
    [curves] = sorted(results.glob("abcl/smoke/*/run_1.npz"))[:1]
    curves.write_bytes(curves.read_bytes()[:100])
    result = _regenerate(results, tmp_path / "out", "--chapter", "3")
    assert f"corrupt: {curves}: checksum mismatch" in result.stdout
    assert "1 corrupt" in result.stdout
    record = json.loads(curves.with_suffix(".json").read_text())
    assert record["curves_sha256"] == hashlib.sha256(curves.read_bytes()).hexdigest()


def _is_kernel(pid: int) -> bool:
    try:
        return b"ipykernel" in Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:  # ended meanwhile
        return False


@pytest.mark.parametrize("signal_name", ["SIGTERM", "SIGKILL"])
def test_a_regeneration_stopped_while_its_notebooks_run_side_by_side_leaves_no_process(
        regenerated, smoke_root, tmp_path, signal_name):
    """SIGTERM (``kill``) or SIGKILL (``kill -9``, the out-of-memory killer) while two
    chapters' notebooks run side by side, a process and a kernel each: after SIGTERM
    the command's two lines and exit 143; after either, within seconds, none of its
    processes left (found by a marker their environments inherit), no scratch
    outputs of the unfinished chapters (their notebooks write claims figure by
    figure there), no claims in place but a finished chapter's, nor any log (a
    kernel's or the command's)."""
    import signal
    import time

    from devrl.book.build import NOTEBOOK_MEMORY
    from devrl.runs.executors import machine_memory, workers_fitting

    if not os.path.isdir("/proc"):
        pytest.skip("finding a command's processes reads /proc")
    if workers_fitting(2, machine_memory(), NOTEBOOK_MEMORY) < 2:
        pytest.skip("this machine's memory holds one notebook at a time")
    marker = f"DEVRL_TEST_MARK={tmp_path}"
    (tmp_path / "tmp").mkdir()
    env = {**os.environ, "DEVRL_RESULTS": str(smoke_root / "results"), "TQDM_DISABLE": "1",
           "DEVRL_TEST_MARK": str(tmp_path), "TMPDIR": str(tmp_path / "tmp")}
    for name in ("DEVRL_PROFILE", "DEVRL_EXECUTOR", "DEVRL_JOBS"):  # the command's defaults
        env.pop(name, None)
    process = subprocess.Popen([sys.executable, "-m", "devrl", "regenerate", "--profile", "smoke",
                                "--jobs", "2", "--out", str(tmp_path / "out")], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline, kernels = time.monotonic() + 120, []
        while len(kernels) < 2 and time.monotonic() < deadline:
            kernels = [pid for pid in marked(marker) if _is_kernel(pid)]
            time.sleep(0.2)
        assert len(kernels) == 2, "the two notebooks never ran side by side"
        out = tmp_path / "out"
        writing = f"{TMP_PREFIX}regenerate-*/claims/ch*.json"
        while not list(out.glob(writing)) and time.monotonic() < deadline:
            time.sleep(0.2)  # until a notebook has written its first figure's claims
        assert list(out.glob(writing)), "no notebook wrote claims in 120 s"
        process.send_signal(getattr(signal, signal_name))  # long before either ends
        _, err = process.communicate(timeout=60)
        if signal_name == "SIGTERM":
            lines = err.strip().splitlines()
            assert process.returncode == 143 and len(lines) == 2, err
            assert lines[0] == "error: stopped (SIGTERM)" and "every stored run is kept" in lines[1]
        assert not outliving(marker, 20)  # a process notices its parent is gone within a second
        assert not list(out.glob(f"{TMP_PREFIX}regenerate-*"))  # the scratch outputs removed
        for claims in out.glob("claims/ch*.json"):  # only a chapter that finished is in place
            chapter = int(claims.stem.removeprefix("ch"))
            assert (out / CHAPTERS[chapter].notebook).exists(), claims
        assert not list((tmp_path / "tmp").glob("devrl-*.log"))  # neither a kernel's nor its own
    finally:
        kill(marked(marker))  # a failed test leaves nothing running
        process.kill()
        process.wait()


def test_the_scorecard_counts_the_regenerated_claims(regenerated):
    claims = json.loads((regenerated / "claims.json").read_text())
    page = (regenerated / "book" / "scorecard.md").read_text()
    counts = Counter(c["verdict"] for c in claims)
    total = "| **all** | " + " | ".join(str(counts[v]) for v in VERDICTS) + f" | {len(claims)} |"
    # one row per claim, each linking to its own row on its chapter's page
    assert total in page and page.count('.html#claim-') == len(claims)


def test_compared_claims_come_from_the_stored_runs_alone(regenerated, smoke_root, tmp_path):
    from devrl.book.build import Source, compare_claims

    results = smoke_root / "results"
    before = _snapshot(results)
    path = tmp_path / "claims" / "smoke" / "ch3.json"
    assert compare_claims(3, "smoke", path, Source(results))
    # the same runs give the same verdicts as the page's own execution
    assert json.loads(path.read_text()) == json.loads((regenerated / "claims" / "ch3.json").read_text())
    stale = tmp_path / "claims" / "small" / "ch3.json"
    stale.parent.mkdir(parents=True)
    stale.write_text("[]")
    assert not compare_claims(3, "small", stale, Source(results))  # no small run stored: none computed
    assert not stale.exists() and _snapshot(results) == before


def test_the_provenance_page_counts_every_run_the_chapters_show(regenerated, smoke_root):
    from devrl.runs.profiles import get_profile
    from devrl.runs.status import survey
    from devrl.runs.store import ResultStore

    page = (regenerated / "book" / "provenance.md").read_text()
    store = ResultStore(smoke_root / "results")
    for chapter in available_chapters():
        runs = survey(chapter, get_profile("smoke"), store).runs
        assert f"| {chapter} | smoke | {runs} | " in page


def test_every_built_page_shows_each_claim_as_claims_json_says(built_book, regenerated):
    """The built chapter pages (their claims tables, read back from the HTML, and
    the verdicts their one-minute lists and "What reproduces" give) and the
    scorecard agree with the regeneration's ``claims.json``, claim by claim."""
    from bs4 import BeautifulSoup
    from pages import listed, scorecard_rows, table_rows
    from test_pages import disagreements

    records = json.loads((regenerated / "claims.json").read_text())
    sentences = {(r["figure"], r["thesis"]) for r in records}
    shown, lists = [], []
    for chapter in available_chapters():
        page = (built_book / "notebooks" / f"{Path(CHAPTERS[chapter].notebook).stem}.html")
        html = page.read_text()
        shown += table_rows(html, page.name)
        items = listed("\n".join("- " + " ".join(li.get_text(" ").split())
                                 for li in BeautifulSoup(html, "html.parser").find_all("li")))
        # a sentence with notation is typeset on the page: its items are matched by
        # the tables' anchors instead
        lists.append((page.name, chapter, [i for i in items if (i[1], i[2]) in sentences]))
    shown += scorecard_rows((regenerated / "book" / "scorecard.md").read_text())
    assert len(shown) == 2 * len(records)
    assert disagreements(records, shown, lists) == []


def test_book_builds_with_warnings_as_errors(built_book):
    for chapter in available_chapters():
        assert (built_book / "notebooks" / f"{Path(CHAPTERS[chapter].notebook).stem}.html").exists()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="session")
def served_book(built_book):
    handler = functools.partial(_QuietHandler, directory=str(built_book))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    assert Path(CHROMIUM).exists() and Path(CHROMEDRIVER).exists(), \
        "install Debian's chromium and chromium-driver (`make browser`)"
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    # Every host but the local server's is unresolvable: the pages must not need the network.
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync",
                 f"--user-data-dir={tmp_path_factory.mktemp('chromium')}"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


def _images(driver):
    return driver.execute_script(
        "return Array.from(document.images).map(i => [i.src, i.complete, i.naturalWidth]);")


def test_pages_figures_and_math_load_in_chromium_without_network(served_book, browser):
    """Every page loads with its figures; the chapters' formulas are typeset by
    the book's own MathJax (the browser resolves no host but the local server)."""
    pages = ["index.html", "book/intro.html", "book/scorecard.html", "book/provenance.html"] + [
        f"notebooks/{Path(CHAPTERS[c].notebook).stem}.html" for c in available_chapters()]
    for page in pages:
        browser.get(f"{served_book}/{page}")
        WebDriverWait(browser, 30).until(lambda d: d.execute_script(
            "return document.readyState === 'complete' && "
            "Array.from(document.images).every(i => i.complete)"))
        assert "devrl" in browser.title, page
        images = _images(browser)
        broken = [src for src, complete, width in images if not (complete and width > 0)]
        assert not broken, (page, broken)
        if page.startswith("notebooks/"):
            figures = [src for src, _, _ in images if "/_images/" in src]
            assert len(figures) >= 1, page
            chapter = int(page.split("/ch")[1][0])
            animations = browser.execute_script(
                "return Array.from(document.querySelectorAll('img.devrl-animation'))"
                ".map(i => i.naturalWidth);")
            assert len(animations) == (chapter in ANIMATED) and all(animations), page
            WebDriverWait(browser, 30).until(lambda d: d.execute_script(
                "return document.querySelectorAll('mjx-container').length > 0"), message=page)
        _assert_no_raw_math(browser, page)


#: What a formula left untypeset shows in a page's prose: MathJax's delimiters, or
#: a TeX command (``\\mu``) whose delimiters were lost.
RAW_MATH = re.compile(r"\\\(|\\\[|\$\$|\\[A-Za-z]{2,}")


def _assert_no_raw_math(driver, page):
    """MathJax (served by the book itself) has typeset every formula: no
    delimiter or TeX command is left in the page's text outside code."""
    text = driver.execute_script(
        "if (!document.body) return '';"  # index.html's redirect, before the page it loads
        "const body = document.body.cloneNode(true);"
        "body.querySelectorAll('pre, code, mjx-container, script').forEach(e => e.remove());"
        "return body.innerText;")
    raw = [text[max(0, m.start() - 60):m.end() + 60] for m in RAW_MATH.finditer(text)]
    assert not raw, (page, raw[:5])


def _pages() -> list[str]:
    """Every page of the book a reader opens, the chapters present here included."""
    return ["book/intro.html", "book/scorecard.html", "book/provenance.html",
            "book/glossary.html"] + [f"notebooks/{Path(CHAPTERS[c].notebook).stem}.html"
                                     for c in available_chapters()]


def _load(browser, url):
    browser.get(url)
    WebDriverWait(browser, 30).until(lambda d: d.execute_script(
        "return document.readyState === 'complete' && "
        "Array.from(document.images).every(i => i.complete)"))


#: The cells of a claims table (its heading names them) a reader must see without
#: scrolling, at a desktop's width and at a phone's.
SEEN = {1400: ("verdict", "value [95% CI]"), 400: ("verdict",)}


@pytest.mark.parametrize("width", [1400, 400])
def test_every_claims_verdict_value_and_interval_lie_inside_the_column(served_book, browser,
                                                                       width):
    """In every table of claims (a "verdict" column: the chapters', the scorecard's, the
    answer's), each claim's verdict cell (and at 1400 px its value and interval) lies
    inside the text column, where no scrolling is needed to read it."""
    browser.set_window_size(width, 900)
    try:
        for page in _pages():
            _load(browser, f"{served_book}/{page}")
            hidden = browser.execute_script("""
                const column = document.querySelector('.bd-article').getBoundingClientRect();
                const hidden = [];
                for (const table of document.querySelectorAll('.bd-article table')) {
                  if (!table.tHead || !table.tHead.rows.length || !table.tBodies.length) continue;
                  const heads = Array.from(table.tHead.rows[table.tHead.rows.length - 1].cells)
                    .map(th => th.textContent.trim());
                  for (const name of arguments[0]) {
                    const i = heads.indexOf(name);
                    if (i < 0) continue;
                    for (const row of table.tBodies[0].rows) {
                      if (!row.cells[i]) continue;  // a row spanning the table (a note)
                      const box = row.cells[i].getBoundingClientRect();
                      if (box.width === 0 || box.left < column.left - 1
                          || box.right > column.right + 1)
                        hidden.push(name + ': ' + row.cells[0].textContent.slice(0, 50));
                    }
                  }
                }
                return hidden;""", list(SEEN[width]))
            assert not hidden, (page, width, hidden[:3])
    finally:
        browser.set_window_size(1400, 900)


#: The tallest a chapter page may be at 1400 px: what a reader rarely needs is folded.
TALLEST_PAGE_PX = 17_000


def test_every_chapter_page_is_at_most_17000_px_tall_at_a_desktops_width(served_book, browser):
    browser.set_window_size(1400, 900)
    for chapter in available_chapters():
        page = f"notebooks/{Path(CHAPTERS[chapter].notebook).stem}.html"
        _load(browser, f"{served_book}/{page}")
        height = browser.execute_script("return document.documentElement.scrollHeight;")
        assert height <= TALLEST_PAGE_PX, (page, height)


#: An A4 page's text width in CSS pixels, at the 1 cm margins a browser prints with.
A4_TEXT_PX = 718


def test_a_printed_page_shows_every_table_whole_and_no_control(served_book, browser):
    """Printed (the print stylesheet, at an A4 page's width), every table of every page fits
    the text column (no column cut off), what the screen folds is printed open, and no
    control (filter box, play button, code toggles, sidebars) is printed."""
    browser.set_window_size(1400, 900)
    try:
        for page in _pages():
            _load(browser, f"{served_book}/{page}")
            browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
            browser.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
                "width": A4_TEXT_PX, "height": 1000, "deviceScaleFactor": 1, "mobile": False})
            printed = browser.execute_script("""
                const column = document.querySelector('.bd-article').getBoundingClientRect();
                const cut = Array.from(document.querySelectorAll('.bd-article table'))
                  .filter(t => t.getBoundingClientRect().right > column.right + 1
                               || t.scrollWidth > t.clientWidth + 1)
                  .map(t => t.textContent.trim().slice(0, 60));
                const shown = (e) => e.getClientRects().length > 0
                  && getComputedStyle(e).visibility !== 'hidden';
                const controls = Array.from(document.querySelectorAll(
                  '.devrl-filter, .devrl-play, .toggle-button, .bd-sidebar-primary, '
                  + '.bd-sidebar-secondary, .bd-header, .devrl-pdf-link')).filter(shown)
                  .map(e => e.className);
                const folded = Array.from(document.querySelectorAll(
                  'details.devrl-fold > :not(summary, style, script)')).filter(e => !shown(e)).length;
                return [cut, controls, folded];""")
            assert printed == [[], [], 0], (page, printed)
    finally:
        browser.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})
        browser.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
        browser.set_window_size(1400, 900)


def test_the_right_hand_contents_lists_every_claim_under_its_section(served_book, browser):
    """Each chapter page's contents lists every claim, under the heading of the section
    that judges it, linked to the claim's anchor and showing its verdict's badge; a
    section's claims are open while that section is read."""
    browser.set_window_size(1400, 900)
    for chapter in available_chapters():
        _load(browser, f"{served_book}/notebooks/{Path(CHAPTERS[chapter].notebook).stem}.html")
        listed = browser.execute_script("""
            const out = [];
            document.querySelectorAll('#pst-page-toc-nav li.devrl-toc-claim > a').forEach(a => {
              const section = a.closest('li.toc-h2').querySelector(':scope > a').hash.slice(1);
              const anchor = document.getElementById(a.hash.slice(1));
              out.push([a.hash.slice(1),
                        anchor !== null && document.getElementById(section).contains(anchor),
                        a.querySelector('.verdict') !== null]);
            });
            return out;""")
        anchors = browser.execute_script(
            "return Array.from(document.querySelectorAll('.bd-article a[id^=\"claim-\"]'))"
            ".map(a => a.id);")
        assert anchors and [a for a, _, _ in listed] == anchors, chapter
        assert all(inside and badge for _, inside, badge in listed), (chapter, listed)
        opened = browser.execute_script(
            "const a = document.getElementById(arguments[0]);"
            "window.scrollTo(0, a.getBoundingClientRect().top + window.scrollY - 50);"
            "window.dispatchEvent(new Event('scroll'));"
            "return document.querySelector('#pst-page-toc-nav a[href=\"#' + arguments[0] + '\"]')"
            ".getBoundingClientRect().height;", anchors[-1])
        assert opened > 0, chapter


#: What a page must never show a reader: a label inside a label, a count of one-item
#: lists, a subscript or a dollar left as TeX.
UNREAD = re.compile(r"analysis: analysis:|all [12] analyses|\w_k\(|\$")


def test_no_page_shows_raw_notation_or_doubled_labels_in_its_text_or_alt_text(served_book,
                                                                              browser):
    for page in _pages():
        _load(browser, f"{served_book}/{page}")
        text, alts = browser.execute_script(
            "const body = document.querySelector('.bd-article').cloneNode(true);"
            "body.querySelectorAll('pre, code, mjx-container, script, .cell_input')"
            ".forEach(e => e.remove());"
            "return [body.innerText, Array.from(document.images).map(i => i.alt).join(' | ')];")
        found = [m.group() for m in UNREAD.finditer(text + " | " + alts)]
        assert not found, (page, found[:5])


def test_every_verdict_in_every_table_is_a_badge(served_book, browser):
    """A table cell that says a verdict (alone, or first in the cell) shows it as the
    scorecard's badge, never as a plain word."""
    for page in _pages():
        _load(browser, f"{served_book}/{page}")
        plain = browser.execute_script(
            "const verdicts = arguments[0];"
            "return Array.from(document.querySelectorAll('.bd-article td'))"
            ".filter(td => verdicts.some(v => td.textContent.trim() === v"
            " || td.textContent.trim().startsWith(v + ' ')))"
            ".filter(td => !td.querySelector('span.verdict'))"
            ".map(td => td.textContent.trim().slice(0, 60));", list(VERDICTS))
        assert not plain, (page, plain[:5])


def test_a_figure_wider_than_a_phone_says_it_scrolls(served_book, browser):
    """At 400 px a figure wider than its column carries a visible cue under it; one that
    fits carries none."""
    browser.set_window_size(400, 900)
    try:
        for chapter in available_chapters():
            _load(browser, f"{served_book}/notebooks/{Path(CHAPTERS[chapter].notebook).stem}.html")
            boxes = browser.execute_script(
                "return Array.from(document.querySelectorAll('.devrl-figure-box')).map(b => ["
                "b.scrollWidth > b.clientWidth + 1, b.nextElementSibling.matches('.devrl-scroll-cue')"
                " && !b.nextElementSibling.hidden]);")
            assert boxes and any(wide for wide, _ in boxes), chapter
            assert all(wide == cue for wide, cue in boxes), (chapter, boxes)
    finally:
        browser.set_window_size(1400, 900)


def test_each_pages_first_use_of_a_glossary_term_links_to_its_entry(served_book, browser):
    """The page script links the first use of every glossary term (read from the glossary)
    in a page's prose, once, to the entry that defines it."""
    _load(browser, f"{served_book}/book/glossary.html")
    defined = set(browser.execute_script(
        "return Array.from(document.querySelectorAll('dt[id]')).map(d => d.id);"))
    for chapter in available_chapters():
        _load(browser, f"{served_book}/notebooks/{Path(CHAPTERS[chapter].notebook).stem}.html")
        WebDriverWait(browser, 30).until(lambda d: d.execute_script(
            "return document.querySelectorAll('a.devrl-first-use').length > 3"))
        links = browser.execute_script(
            "return Array.from(document.querySelectorAll('a.devrl-first-use'))"
            ".map(a => [a.textContent, a.getAttribute('href').split('#')[1]]);")
        words = [word for word, _ in links]
        assert len(words) == len(set(words)), (chapter, words)
        assert {anchor for _, anchor in links} <= defined, (chapter, links)
        if chapter == 4:
            assert {"Bob", "CLIC-RND", "E6", "Eh"} <= set(words), words


def test_dark_mode_draws_no_figure_on_a_light_rectangle(served_book, browser):
    """In dark mode every figure and animation (drawn on white) is shown inverted, its
    hues kept, so that no bright rectangle sits on the dark page."""
    for chapter in available_chapters():
        _load(browser, f"{served_book}/notebooks/{Path(CHAPTERS[chapter].notebook).stem}.html")
        browser.execute_script("document.documentElement.dataset.theme = 'dark';"
                               "document.documentElement.dataset.mode = 'dark';")
        filters = browser.execute_script(
            "return Array.from(document.querySelectorAll('img.devrl-figure, img.devrl-animation,"
            " .devrl-animation-box canvas')).map(i => getComputedStyle(i).filter);")
        assert filters and all("invert" in f for f in filters), (chapter, filters)


@pytest.mark.parametrize("width", [1400, 400])
def test_no_table_is_wider_than_its_text_column(served_book, browser, width):
    """At a desktop's width and a phone's, every table fits its column: a wide
    one scrolls inside its own box (``_static/devrl.css``), so no column is cut off."""
    pages = ["book/scorecard.html", "book/provenance.html"] + [
        f"notebooks/{Path(CHAPTERS[c].notebook).stem}.html" for c in available_chapters()]
    browser.set_window_size(width, 900)
    try:
        for page in pages:
            browser.get(f"{served_book}/{page}")
            WebDriverWait(browser, 30).until(
                lambda d: d.execute_script("return document.readyState === 'complete'"))
            overflowing = browser.execute_script(
                "const article = document.querySelector('.bd-article');"
                "const right = article.getBoundingClientRect().right;"
                "return Array.from(article.querySelectorAll('table'))"
                ".filter(t => t.getBoundingClientRect().right > right + 1)"
                ".map(t => t.innerText.slice(0, 60));")
            assert not overflowing, (page, width, overflowing[:3])
    finally:
        browser.set_window_size(1400, 900)


#: Figures whose alt text is written rather than drawn from their data (a map, not curves
#: or points), with what it must say.
WRITTEN_ALT = {"fig4_1": r"grids, E6 and Eh.*numbered in the order"}


def test_every_figure_has_data_alt_text_and_its_svg_and_csv(served_book, browser):
    """A figure on a page is described from its data (what is plotted, where each
    series ends) and offers its vector form and the data it plots."""
    for chapter in available_chapters():
        browser.get(f"{served_book}/notebooks/{Path(CHAPTERS[chapter].notebook).stem}.html")
        figures = browser.execute_script(
            "return Array.from(document.querySelectorAll('img.devrl-figure'))"
            ".map(i => [i.src.split('/').pop(), i.alt]);")
        links = browser.execute_script(
            "return Array.from(document.querySelectorAll('a.download')).map(a => a.href);")
        shown = {name.rsplit(".", 1)[0] for name, _ in figures}
        assert shown == {f"fig{chapter}_{n}" for n in EXPECTED_FIGURES[chapter]
                         + EXTRA_FIGURES.get(chapter, [])}, chapter
        for name, alt in figures:
            stem = name.rsplit(".", 1)[0]
            said = WRITTEN_ALT.get(name.rsplit(".", 1)[0], r"ends at|points")
            assert alt.startswith("Figure ") and re.search(said, alt), (name, alt)
            for suffix in (".svg", ".csv"):
                assert any(link.endswith(f"/{stem}{suffix}") for link in links), (stem, suffix)


@pytest.fixture(scope="session")
def shipped_pdf(built_book, tmp_path_factory):
    """The book printed as one PDF and shipped into the built HTML, as ``make book`` does;
    (its path there, the number of formulas MathJax typeset)."""
    from devrl.book.pdf import print_page, ship, single_page

    book = built_book.parent.parent  # the folder the built book came from
    pdf = tmp_path_factory.mktemp("pdf") / "book.pdf"
    formulas = print_page(single_page(book), pdf)
    return ship(pdf, built_book), formulas


def test_the_pdf_holds_every_chapter_with_its_formulas_typeset(shipped_pdf):
    """``make pdf``: the book printed as one PDF, every chapter and page in it, its
    formulas typeset by MathJax (no TeX left in its text)."""
    import pypdf

    pdf, formulas = shipped_pdf
    text = "".join(page.extract_text() for page in pypdf.PdfReader(pdf).pages)
    for chapter in available_chapters():
        assert CHAPTERS[chapter].title in " ".join(text.split()), chapter
    assert "Which of the thesis" in text and "Provenance" in text
    assert formulas > 20 and not RAW_MATH.search(text)


def test_every_page_links_the_pdf_shipped_in_the_built_book(shipped_pdf, served_book, browser):
    """The PDF lies in the built HTML and every page's header links it (it loads)."""
    import urllib.request

    pdf, _ = shipped_pdf
    assert pdf.parent.name == "html" and pdf.stat().st_size > 100_000
    for page in _pages():
        browser.get(f"{served_book}/{page}")
        href = browser.execute_script(
            "const a = document.querySelector('.article-header-buttons a.devrl-pdf-link');"
            "return a && a.href;")
        assert href, page
        with urllib.request.urlopen(href) as response:
            assert response.read(5) == b"%PDF-", (page, href)


def test_each_page_opens_with_the_headline_of_its_final_claims(regenerated):
    from devrl.book.reporting import page_headline
    from devrl.verdicts.records import read_claims

    for chapter in available_chapters():
        notebook = nbformat.read(regenerated / CHAPTERS[chapter].notebook, as_version=4)
        code = [c for c in notebook.cells if c.cell_type == "code"]
        cell = next(c for c in code if c.source.strip() == "chapter.headline()")
        assert code.index(cell) <= 3, "the headline comes before the figures"
        claims = read_claims(regenerated / "claims" / f"ch{chapter}.json")
        assert cell.outputs[0]["data"]["text/markdown"] == page_headline(claims)
        assert page_headline(claims).startswith("**In one minute.**")


def test_the_scorecards_claims_sort_by_a_column_and_filter_by_text(served_book, browser):
    browser.get(f"{served_book}/book/scorecard.html")
    WebDriverWait(browser, 30).until(lambda d: d.execute_script(
        "return document.querySelectorAll('input.devrl-filter').length > 0"))
    # the claim table with the most distinct verdicts (at smoke a chapter's may have one)
    table = ("const pairs = Array.from(document.querySelectorAll('input.devrl-filter')).map(i =>"
             " [i, i.nextElementSibling.matches('table') ? i.nextElementSibling"
             " : i.nextElementSibling.querySelector('table')]);"
             "const distinct = ([, t]) => { const h = Array.from(t.tHead.rows[t.tHead.rows.length - 1]"
             ".cells).findIndex(th => th.textContent.trim() === 'verdict');"
             " return new Set(Array.from(t.tBodies[0].rows).map(r => r.cells[h].textContent.trim())).size; };"
             "const [input, table] = pairs.reduce((a, b) => distinct(b) > distinct(a) ? b : a);")
    column = table + ("const col = Array.from(table.tHead.rows[table.tHead.rows.length - 1]"
                      ".cells).findIndex(th => th.textContent.trim() === 'verdict');")
    visible = "Array.from(table.tBodies[0].rows).filter(r => !r.hidden)"
    verdicts = browser.execute_script(
        column + "table.tHead.rows[table.tHead.rows.length - 1].cells[col].click();"
        f"return {visible}.map(r => r.cells[col].textContent.trim());")
    assert verdicts == sorted(verdicts) and len(set(verdicts)) > 1
    claims = browser.execute_script(table + f"return {visible}.map(r => r.cells[1].textContent);")
    phrase = claims[-1].strip()
    shown = browser.execute_script(
        table + "input.value = arguments[0]; input.dispatchEvent(new Event('input'));"
        f"return {visible}.map(r => r.textContent);", phrase)
    assert shown and all(all(w in row.lower() for w in phrase.lower().split()) for row in shown)
    assert len(shown) < len(claims)


def test_every_verdict_word_links_to_its_glossary_entry(served_book, browser):
    """The scorecard's badges and the chapters' verdict cells link to the glossary,
    and the glossary defines every term they link to. (The badges the right-hand
    contents repeats beside each claim link to the claim.)"""
    links = set()
    pages = ["book/scorecard.html"] + [f"notebooks/{Path(CHAPTERS[c].notebook).stem}.html"
                                       for c in available_chapters()]
    for page in pages:
        browser.get(f"{served_book}/{page}")
        unlinked = browser.execute_script(
            "return Array.from(document.querySelectorAll('.bd-article span.verdict'))"
            ".filter(s => !s.closest('a.devrl-term')).length")
        assert unlinked == 0, page
        hrefs = browser.execute_script(
            "return Array.from(document.querySelectorAll('a.devrl-term, a.reference[href*=\"glossary\"]'))"
            ".map(a => a.href);")
        assert hrefs, page
        links |= {href.split("#", 1)[1] for href in hrefs if "#" in href}
    browser.get(f"{served_book}/book/glossary.html")
    defined = set(browser.execute_script(
        "return Array.from(document.querySelectorAll('dt[id]')).map(d => d.id);"))
    assert {f"term-{v.replace(' ', '-')}" for v in VERDICTS} <= links
    assert links <= defined, links - defined


#: The smallest text a figure may show, in screen pixels, at any width.
LEGIBLE_PX = 10


@pytest.mark.parametrize("width", [1400, 400])
def test_every_figures_smallest_text_is_legible_and_its_box_fits_the_column(
        served_book, built_book, browser, width):
    """The smallest text of every figure (recorded in its PNG by
    :func:`devrl.book.plotting.save_figure`) is at least ``LEGIBLE_PX`` high as the page
    shows it, at a desktop's width and a phone's; a figure wider than its column
    scrolls inside its own box, which fits the column."""
    from PIL import Image

    from devrl.book.plotting import SMALLEST_TEXT_KEY

    browser.set_window_size(width, 900)
    try:
        for chapter in available_chapters():
            page = f"notebooks/{Path(CHAPTERS[chapter].notebook).stem}.html"
            browser.get(f"{served_book}/{page}")
            WebDriverWait(browser, 30).until(lambda d: d.execute_script(
                "return document.readyState === 'complete' && "
                "Array.from(document.images).every(i => i.complete)"))
            shown = browser.execute_script(
                "const right = document.querySelector('.bd-article').getBoundingClientRect().right;"
                "return Array.from(document.querySelectorAll('img.devrl-figure')).map(i => ["
                "i.src.split('/_images/').pop(), i.getBoundingClientRect().width, i.naturalWidth,"
                "i.parentElement.getBoundingClientRect().right <= right + 1]);")
            assert shown, page
            for name, rendered, natural, fits in shown:
                smallest = float(Image.open(built_book / "_images" / name).text[SMALLEST_TEXT_KEY])
                assert smallest * rendered / natural >= LEGIBLE_PX, (page, width, name, rendered)
                assert fits, (page, width, name)
    finally:
        browser.set_window_size(1400, 900)


@pytest.mark.parametrize("page", ["book/intro.html", "book/scorecard.html",
                                  "book/provenance.html", "book/glossary.html"]
                         + [f"notebooks/{Path(c.notebook).stem}.html" for c in CHAPTERS.values()])
def test_dark_mode_darkens_the_pages_output_boxes_and_tables(served_book, browser, page):
    """In the theme's dark mode the outputs (run tables, claim tables, text) are not
    left on light boxes: every output and table cell is drawn on a dark
    background (its own or the page's) in a light text colour."""
    if page.startswith("notebooks/") and int(page.split("/ch")[1][0]) not in available_chapters():
        pytest.skip(f"{page}: its chapter has no notebook here")
    browser.get(f"{served_book}/{page}")
    browser.execute_script("document.documentElement.dataset.theme = 'dark';"
                           "document.documentElement.dataset.mode = 'dark';")
    light = browser.execute_script("""
        const rgb = (c) => (c.match(/[\\d.]+/g) || []).map(Number);
        const luminance = ([r, g, b]) => (0.2126 * r + 0.7152 * g + 0.0722 * b) / 255;
        const background = (e) => {  // the first background that is not transparent
          for (; e; e = e.parentElement) {
            const c = rgb(getComputedStyle(e).backgroundColor);
            if (c.length && (c.length < 4 || c[3] > 0.5)) return c;
          }
          return [255, 255, 255];
        };
        return Array.from(document.querySelectorAll(
            '.cell_output .output, .cell_output pre, .bd-article table td'))
          .filter(e => e.getClientRects().length)
          .filter(e => luminance(background(e)) > 0.5 || luminance(rgb(getComputedStyle(e).color)) < 0.5)
          .map(e => e.className + ': ' + e.textContent.slice(0, 40));""")
    assert not light, (page, light[:5])


def test_every_animation_pauses_and_plays_from_its_button(served_book, browser):
    """Each chapter's animation has a pause/play button: pausing shows the frozen
    frame (a canvas over the GIF), playing shows the GIF again."""
    for chapter in ANIMATED:
        browser.get(f"{served_book}/notebooks/{Path(CHAPTERS[chapter].notebook).stem}.html")
        WebDriverWait(browser, 30).until(lambda d: d.execute_script(
            "return document.readyState === 'complete' && "
            "Array.from(document.images).every(i => i.complete)"))
        state = ("const box = document.querySelector('.devrl-animation-box');"
                 "const b = box.querySelector('button.devrl-play');"
                 "return [b.getAttribute('aria-pressed'), box.querySelector('canvas').hidden,"
                 "box.querySelector('img').style.visibility, "
                 "box.querySelector('img').getBoundingClientRect().width];")
        pressed, hidden, visibility, width = browser.execute_script(state)
        assert (pressed, hidden, visibility) == ("false", True, "visible"), chapter
        assert width >= 300, (chapter, width)  # the agent visible on the page
        browser.execute_script("document.querySelector('button.devrl-play').click();")
        assert browser.execute_script(state)[:3] == ["true", False, "hidden"], chapter
        browser.execute_script("document.querySelector('button.devrl-play').click();")
        assert browser.execute_script(state)[:3] == ["false", True, "visible"], chapter


def test_a_regeneration_killed_at_any_point_leaves_the_previous_pages_whole(regenerated,
                                                                           smoke_root, tmp_path):
    """Chapter 3 at smoke regenerated into a copy of the book, then killed outright
    (SIGKILL, the command with its kernel and workers) at several points of its
    notebook: every output is byte for byte the previous one (nothing half
    executed, no claims lost); the scratch it leaves is gitignored (``.tmp-…``) and
    swept by the next regeneration, whose outputs are the same bytes again."""
    import signal
    import time

    from processes import kill, marked

    out = tmp_path / "out"
    shutil.copytree(regenerated, out)
    def kept_files(snapshot):  # a scratch folder or an atomic write's temporary file is
        # gitignored (``.tmp-…``) and never a page's: what a kill may leave beside them
        return {p: b for p, b in snapshot.items()
                if not any(part.startswith(TMP_PREFIX) for part in p.parts)}

    before = kept_files(_snapshot(out))
    env = {**os.environ, "DEVRL_RESULTS": str(smoke_root / "results"), "TQDM_DISABLE": "1"}
    for name in ("DEVRL_PROFILE", "DEVRL_EXECUTOR", "DEVRL_JOBS"):
        env.pop(name, None)
    for i, delay in enumerate((3.0, 8.0, 14.0)):
        marker = f"DEVRL_TEST_KILL_{os.getpid()}_{i}"
        process = subprocess.Popen(
            [sys.executable, "-m", "devrl", "regenerate", "--profile", "smoke", "--chapter", "3",
             "--out", str(out)], env={**env, marker: "1"}, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True)
        time.sleep(delay)
        os.killpg(process.pid, signal.SIGKILL)
        kill(marked(marker))  # a kernel in a session of its own
        process.wait(timeout=60)
        kept = kept_files(_snapshot(out))
        assert kept.keys() == before.keys(), delay
        changed = [str(p) for p in kept if kept[p] != before[p]]
        assert not changed, (delay, changed)
    _regenerate(smoke_root / "results", out, "--chapter", "3")
    assert not list(out.glob(".tmp-regenerate-*"))  # swept
    assert kept_files(_snapshot(out)) == before  # the same bytes written
