"""``make archive`` and ``python -m devrl verify ARCHIVE``: a bundle whose every
file is vouched for by its SHA-256 manifest."""

import subprocess
import tarfile

import pytest

from devrl.book import archive
from devrl.commands import cli
from devrl.runs.validation import ParameterError


def _git(root, *args):
    subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t", *args],
                   check=True, capture_output=True)


@pytest.fixture
def checkout(tmp_path):
    root = tmp_path / "checkout"
    (root / "results" / "clic" / "paper" / "k-n2").mkdir(parents=True)
    (root / "results" / "clic" / "paper" / "k-n2" / "run_0.npz").write_bytes(b"curves")
    (root / "claims.json").write_text("[]")
    (root / "requirements.txt").write_text("numpy==2.4.6\n")
    _git(root.parent, "init", "-q", str(root))
    _git(root, "add", "-A")
    _git(root, "commit", "-qm", "c")
    (root / "_build" / "html").mkdir(parents=True)
    (root / "_build" / "html" / "index.html").write_text("<html></html>")
    (root / "_build" / "pdf").mkdir()
    (root / "_build" / "pdf" / "devrl.pdf").write_bytes(b"%PDF-1.4")
    return root


def test_the_archive_holds_the_committed_files_the_built_book_and_their_manifest(checkout, tmp_path):
    path = archive.write_archive(checkout, tmp_path / "out")
    with tarfile.open(path) as tar:
        names = sorted(n.split("/", 1)[1] for n in tar.getnames())
    assert names == ["MANIFEST.sha256", "_build/html/index.html", "_build/pdf/devrl.pdf",
                     "claims.json", "requirements.txt", "results/clic/paper/k-n2/run_0.npz"]
    top = archive.unpack(path, tmp_path / "unpacked")
    assert archive.check_manifest(top) == []


def test_a_tampered_or_added_file_is_named(checkout, tmp_path):
    top = archive.unpack(archive.write_archive(checkout, tmp_path / "out"), tmp_path / "u")
    (top / "results" / "clic" / "paper" / "k-n2" / "run_0.npz").write_bytes(b"curveS")
    (top / "extra.txt").write_text("x")
    assert archive.check_manifest(top) == [
        "results/clic/paper/k-n2/run_0.npz: its SHA-256 is not the manifest's (altered)",
        "extra.txt: not in MANIFEST.sha256 (added)"]


def test_verify_of_a_tampered_archive_fails_and_names_the_file(checkout, tmp_path, capsys):
    path = archive.write_archive(checkout, tmp_path / "out")
    top = archive.unpack(path, tmp_path / "u")
    (top / "claims.json").write_text('[{"edited": 1}]')
    tampered = tmp_path / "tampered.tar.gz"
    with tarfile.open(tampered, "w:gz") as tar:
        tar.add(top, arcname=top.name)
    assert cli.main(["verify", str(tampered), "--only", "store"]) == 1
    assert "claims.json: its SHA-256 is not the manifest's (altered)" in capsys.readouterr().out
    assert cli.main(["verify", str(path), "--only", "store"]) == 0


def test_an_archive_is_made_from_a_clean_commit_only(checkout, tmp_path):
    (checkout / "claims.json").write_text("[1]")
    with pytest.raises(ParameterError, match="uncommitted changes"):
        archive.write_archive(checkout, tmp_path / "out")


def test_what_is_not_an_archive_is_named(tmp_path):
    (tmp_path / "x.tar.gz").write_text("not a tar")
    with pytest.raises(ParameterError, match="x.tar.gz: not an archive"):
        archive.unpack(tmp_path / "x.tar.gz", tmp_path / "u")
