"""The whole book as one PDF, made offline from Jupyter Book's single-page HTML build.

The build is opened in headless Chromium (the browser the tests use) and printed once
every image has loaded and the book's own MathJax has typeset every formula.

    python -m devrl.book.pdf [BOOK_DIR] [--out PDF] [--ship]     (``make pdf``; ``make book`` ships it)
"""

from __future__ import annotations

import argparse
import base64
import subprocess
import sys
from pathlib import Path

from devrl.runs.provenance import REPO_ROOT

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
#: A4, with the margins of a printed report (inches).
PAGE = {"paperWidth": 8.27, "paperHeight": 11.69, "marginTop": 0.6, "marginBottom": 0.6,
        "marginLeft": 0.6, "marginRight": 0.6, "printBackground": True,
        "displayHeaderFooter": True, "headerTemplate": "<span></span>",
        "footerTemplate": '<div style="font-size:8px;width:100%;text-align:center">'
                          '<span class="pageNumber"></span> / <span class="totalPages"></span></div>'}


#: The PDF's name in the built HTML, beside its first page's folder (``_static/devrl.js``
#: links every page to it).
SHIPPED = "devrl.pdf"


def single_page(book: Path) -> Path:
    """Build the book (already executed: nothing is computed) as one HTML page."""
    jupyter_book = Path(sys.executable).parent / "jupyter-book"
    result = subprocess.run([str(jupyter_book), "build", str(book), "--builder", "singlehtml",
                             "-n", "--keep-going"], capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError("the single-page build failed:\n" + (result.stdout + result.stderr)[-3000:])
    root = book / "_build" / "singlehtml"
    pages = [p for p in root.rglob("*.html")
             if p.name not in ("index.html", "book.html") and "_static" not in p.parts]
    if len(pages) != 1:
        raise RuntimeError(f"expected one page in the single-page build, found {pages}")
    # the page names its scripts, styles and images from the build's top folder
    # (Sphinx writes it where the book's first page lies, book/): read it from there
    page = root / "book.html"
    page.write_text(pages[0].read_text())
    return page


def _browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    for program in (CHROMIUM, CHROMEDRIVER):
        if not Path(program).exists():
            raise FileNotFoundError(f"{program}: install Debian's chromium and chromium-driver "
                                    "(`make browser`)")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


def print_page(page: Path, pdf: Path, timeout: float = 120) -> int:
    """Print an HTML page to ``pdf``; return the number of formulas MathJax typeset.

    The page is printed once its images and formulas are done."""
    from selenium.webdriver.support.ui import WebDriverWait

    driver = _browser()
    try:
        driver.set_script_timeout(timeout)
        driver.get(page.resolve().as_uri())
        WebDriverWait(driver, timeout).until(lambda d: d.execute_script(
            "return document.readyState === 'complete' && "
            "Array.from(document.images).every(i => i.complete)"))
        driver.execute_async_script(
            "const done = arguments[arguments.length - 1];"
            "const wait = () => window.MathJax && MathJax.startup && MathJax.startup.promise"
            " ? MathJax.startup.promise.then(() => done(true)) : setTimeout(wait, 100);"
            "wait();")
        formulas = driver.execute_script("return document.querySelectorAll('mjx-container').length")
        data = driver.execute_cdp_cmd("Page.printToPDF", PAGE)["data"]
    finally:
        driver.quit()
    pdf.parent.mkdir(parents=True, exist_ok=True)
    pdf.write_bytes(base64.b64decode(data))
    return formulas


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m devrl.book.pdf", description=__doc__.split("\n\n")[0])
    parser.add_argument("book", nargs="?", type=Path, default=REPO_ROOT,
                        help="the book's folder (default: this checkout)")
    parser.add_argument("--out", type=Path, help="the PDF (default: BOOK/_build/pdf/devrl.pdf)")
    parser.add_argument("--ship", action="store_true",
                        help=f"also copy it into the built HTML (BOOK/_build/html/{SHIPPED}), "
                             "where every page links it")
    args = parser.parse_args(argv)
    pdf = args.out or args.book / "_build" / "pdf" / "devrl.pdf"
    formulas = print_page(single_page(args.book), pdf)
    print(f"{pdf}: the whole book, {formulas} formulas typeset")
    if args.ship:
        print(f"{ship(pdf, args.book / '_build' / 'html')}: linked from every page")
    return 0


def ship(pdf: Path, html: Path) -> Path:
    """Copy ``pdf`` into the built HTML folder ``html``; its path there."""
    if not (html / "index.html").exists():
        raise FileNotFoundError(f"{html}: no built book (jupyter-book build first)")
    shipped = html / SHIPPED
    shipped.write_bytes(pdf.read_bytes())
    return shipped


if __name__ == "__main__":
    sys.exit(main())
