import sys

import pytest

from devrl import provenance


@pytest.fixture
def module_dir(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    for name in [n for n in sys.modules if n.startswith("toy_algo")]:
        del sys.modules[name]


def _version(module_dir, source, name="toy_algo"):
    (module_dir / f"{name}.py").write_text(source)
    sys.modules.pop(name, None)
    return provenance.code_version.__wrapped__(name)


def test_code_version_ignores_docstrings_and_comments(module_dir):
    plain = _version(module_dir, "def f(x):\n    return 2 * x\n")
    documented = _version(module_dir, '"""Module."""\n\ndef f(x):\n    """Double."""\n'
                          "    # why: the thesis says so\n    return 2 * x\n")
    assert plain == documented


def test_code_version_changes_with_the_computation(module_dir):
    assert _version(module_dir, "def f(x):\n    return 2 * x\n") != \
        _version(module_dir, "def f(x):\n    return 3 * x\n")


def test_code_version_of_a_package_covers_its_modules():
    assert provenance.code_version("devrl.clic") != provenance.code_version("devrl.store")


def test_stable_hash_ignores_key_order():
    assert provenance.stable_hash({"a": 1, "b": [1, 2]}) == \
        provenance.stable_hash({"b": [1, 2], "a": 1})
    assert provenance.stable_hash({"a": 1}) != provenance.stable_hash({"a": 2})


def test_git_state_reads_this_repository():
    state = provenance.git_state()
    assert len(state["commit"]) == 40 and isinstance(state["dirty"], bool)
