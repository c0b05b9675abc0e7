"""No function of the library takes more than six parameters (``self`` and
``cls`` not counted) unless a record of them would be worse, each exception
below with its reason: a new long signature fails here until it is either
shortened (pass an object, not its pieces) or listed with why not."""

import ast

from devrl.runs.provenance import REPO_ROOT

MOST = 6
#: function (``path:name``) -> why a record of its parameters would be worse.
LONG = {
    "devrl/verdicts/claims.py:test": "the keyword-only constructor of the Claim record: each "
    "argument is one of its fields, named at every call (a second record would rename them)",
    "devrl/verdicts/claims.py:untestable": "the same constructor, for a claim not testable",
    "devrl/learning/nets.py:zero_rows_drop_exactly": "a functools.cache key: every argument is "
    "one of the things a kernel's order of summation depends on",
    "devrl/clic/agent.py:double_dqn_target": "the terms of eq. 4.2, tensors of one batch",
    "devrl/gaze/planning.py:__init__": "UCT(λ)'s hyperparameters (§2.1.2), each checked and "
    "named at its one call",
    "devrl/gaze/model.py:__init__": "a forest's own settings (TEXPLORE's), named at its one call",
    "devrl/book/plotting.py:band_plot": "matplotlib's style of keyword options for one line",
    "devrl/commands/decide.py:main": "one parameter per command-line option, named at its one "
    "call (devrl.commands.cli)",
    "devrl/book/rerun.py:main": "one parameter per command-line option, named at its one call",
    "devrl/book/page.py:open_chapter": "one parameter per notebook parameter (papermill's), "
    "named at each notebook's one call",
}


def _long_functions() -> dict[str, int]:
    found = {}
    for path in sorted((REPO_ROOT / "devrl").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                args = node.args
                names = [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs]
                names = names[1:] if names[:1] in (["self"], ["cls"]) else names
                if len(names) > MOST:
                    found[f"{path.relative_to(REPO_ROOT)}:{node.name}"] = len(names)
    return found


def test_no_function_takes_more_than_six_parameters_without_a_stated_reason():
    unexplained = {name: n for name, n in _long_functions().items() if name not in LONG}
    assert unexplained == {}


def test_every_stated_exception_is_still_a_long_function():
    assert set(LONG) <= set(_long_functions())
