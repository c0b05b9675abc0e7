"""A self-contained copy of the book that anyone can verify (``make archive``).

``python -m devrl.book.archive [--out DIR]`` writes ``devrl-<commit>.tar.gz``: one
folder holding every committed file of a clean checkout (the library, the
notebooks and their text forms, the stored runs, the claims, the figures, the
environment's pins), the built book (``_build/html``) and its PDF
(``_build/pdf/devrl.pdf``), and ``MANIFEST.sha256``: the SHA-256 of every other
file, one ``<hash>  <path>`` line each (``sha256sum -c`` reads it).
``python -m devrl verify ARCHIVE`` checks the manifest, then the stored runs,
the claims and the fingerprints from the archive's own code and files.
"""

from __future__ import annotations

import argparse
import sys
import tarfile
from pathlib import Path

from devrl.runs.files import sha256
from devrl.runs.provenance import REPO_ROOT, git
from devrl.runs.validation import ParameterError

MANIFEST = "MANIFEST.sha256"
#: What the archive holds beside the committed files, when built.
BUILT = ("_build/html", "_build/pdf/devrl.pdf")


def files(root: Path) -> list[str]:
    """The archive's files, relative to ``root``: every committed file, then the built book."""
    if git(root, "status", "--porcelain", "--untracked-files=no").strip():
        raise ParameterError(f"{root}: the checkout has uncommitted changes; an archive is "
                             "made from a clean commit (commit or stash them)")
    listed = git(root, "ls-files", "-z").split("\0")
    paths = [p for p in listed if p and (root / p).is_file()]
    for built in BUILT:
        path = root / built
        if not path.exists():
            raise ParameterError(f"{path}: not built (`make book` and `make pdf` first)")
        paths += sorted(str(p.relative_to(root)) for p in ([path] if path.is_file()
                                                            else path.rglob("*")) if p.is_file())
    return paths


def manifest(root: Path, paths: list[str]) -> str:
    """``sha256sum``'s lines for ``paths`` under ``root``."""
    return "".join(f"{sha256((root / p).read_bytes())}  {p}\n" for p in paths)


def write_archive(root: Path, out: Path) -> Path:
    """Write ``out/devrl-<commit>.tar.gz`` from the checkout at ``root``."""
    paths = files(root)
    name = f"devrl-{git(root, 'rev-parse', '--short=12', 'HEAD').strip()}"
    out.mkdir(parents=True, exist_ok=True)
    target = out / f"{name}.tar.gz"
    listing = out / f".{name}.manifest"
    listing.write_text(manifest(root, paths))
    try:
        with tarfile.open(target, "w:gz") as tar:
            for path in paths:
                tar.add(root / path, arcname=f"{name}/{path}", recursive=False)
            tar.add(listing, arcname=f"{name}/{MANIFEST}")
    finally:
        listing.unlink()
    return target


def unpack(archive: Path, into: Path) -> Path:
    """Extract ``archive`` into ``into``; return its top folder."""
    try:
        tar = tarfile.open(archive)
    except tarfile.ReadError:
        raise ParameterError(f"{archive}: not an archive (a .tar.gz from `make archive`)") from None
    with tar:
        tops = {Path(m.name).parts[0] for m in tar.getmembers()}
        if len(tops) != 1:
            raise ParameterError(f"{archive}: not a devrl archive (one top folder expected, "
                                 f"found {sorted(tops)[:3]})")
        tar.extractall(into, filter="data")
    return into / tops.pop()


def check_manifest(root: Path) -> list[str]:
    """What in the folder at ``root`` its manifest does not vouch for, one problem each.

    The problems are a file whose checksum differs or that is missing, and a file the
    manifest does not list."""
    problems, listed = [], set()
    for line in (root / MANIFEST).read_text().splitlines():
        digest, path = line.split("  ", 1)
        listed.add(path)
        file = root / path
        if not file.is_file():
            problems.append(f"{path}: listed in {MANIFEST} but missing")
        elif sha256(file.read_bytes()) != digest:
            problems.append(f"{path}: its SHA-256 is not the manifest's (altered)")
    present = {str(p.relative_to(root)) for p in root.rglob("*")
               if p.is_file() and "__pycache__" not in p.parts}  # Python's own, on import
    problems += [f"{path}: not in {MANIFEST} (added)"
                 for path in sorted(present - listed - {MANIFEST})]
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m devrl.book.archive",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "_build" / "archive",
                        help="where the archive goes (default: _build/archive/)")
    args = parser.parse_args(argv)
    try:
        print(write_archive(REPO_ROOT, args.out))
    except ParameterError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
