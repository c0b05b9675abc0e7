"""The runs behind the sensitivity tables (Chapters 3 and 4), on a toy compute."""

import numpy as np
import pytest
from rows import as_rows
from toy import toy

from devrl.runs.profiles import get_profile
from devrl.runs.store import ResultStore
from devrl.verdicts.sensitivity import deviation_runs


def _toy(pairs, device, checkpoint=None):
    return [{"curve": np.full(3, 10.0 * config["root_seed"] + run)} for config, run in pairs]


def test_each_deviations_runs_come_back_by_label_with_the_book_runs_seeds(tmp_path):
    configs = [("lp", {"name": "x", "root_seed": 1}), ("lp", {"name": "y", "root_seed": 2}),
               ("reward", {"name": "x", "root_seed": 3})]
    store = ResultStore(tmp_path)
    out = deviation_runs(toy(_toy, device="cpu"), get_profile("smoke"), configs, lambda d: 2,
                         "name", store)
    assert {d: sorted(runs) for d, runs in out.items()} == {"lp": ["x", "y"], "reward": ["x"]}
    assert [r.curves["curve"][0] for r in out["reward"]["x"]] == [30.0, 31.0]  # runs 0 and 1
    assert out["lp"]["y"][1].record["config"] == configs[1][1]
    again = deviation_runs(toy(lambda *a, **k: 1 / 0, device="cpu"), get_profile("smoke"),
                           configs, lambda d: 2, "name", store)  # stored: nothing is computed
    assert again["lp"]["x"][0].curves["curve"].tolist() == [10.0] * 3


def test_a_deviation_can_have_fewer_runs_than_the_others(tmp_path):
    configs = [("lp", {"name": "x", "root_seed": 1}), ("hidden", {"name": "x", "root_seed": 4})]
    store = ResultStore(tmp_path)
    out = deviation_runs(toy(_toy, device="cpu"), get_profile("smoke"), configs,
                         lambda deviation: 1 if deviation == "hidden" else 3, "name", store)
    assert list(out) == ["lp", "hidden"]  # in the order of configs
    assert [r.curves["curve"][0] for r in out["lp"]["x"]] == [10.0, 11.0, 12.0]
    assert [r.curves["curve"][0] for r in out["hidden"]["x"]] == [40.0]
    from devrl.clic.experiments import sensitivity_runs
    paper = get_profile("paper")
    assert sensitivity_runs(paper) == 5 and sensitivity_runs(paper, "hidden") == 3


def test_the_condensed_table_keeps_the_rows_that_move_a_verdict_with_what_to_conclude():
    from devrl.verdicts.claims import Claim
    from devrl.verdicts.sensitivity import condensed

    def claim(thesis, verdict):
        return Claim(4, "4.2A", thesis, "Δ", 1.0, 0.5, 1.5, verdict, "paper", 10)

    claims = [claim("first", "holds"), claim("second", "holds"), claim("third", "inconclusive")]
    rows = [  # in the table's order, not the page's
        {"deviation": "reward = 'code'", "claim": "third", "default": "inconclusive",
         "other value": "holds", "n": 5},
        {"deviation": "reward = 'code'", "claim": "first", "default": "holds",
         "other value": "does not hold", "n": 5},
        {"deviation": "reward = 'code'", "claim": "second", "default": "holds",
         "other value": "holds", "n": 5},  # moves nothing: left out
        {"deviation": "analysis: margin ±0.05 → ±0.1", "claim": "second", "default": "holds",
         "other value": "inconclusive", "n": 10},
        {"deviation": "empty_demos = True", "claim": "second", "default": "inconclusive",
         "other value": "holds", "n": 5},
        {"deviation": "empty_demos = True", "claim": "first", "default": "holds",
         "other value": "inconclusive", "n": 5},
    ]
    table = condensed(as_rows(rows), claims)
    assert [(r["claim"], r["deviation or reading"]) for r in table] == [
        ("first", "reward = 'code'"), ("first", "empty_demos = True"),
        ("second", "analysis: margin ±0.05 → ±0.1"), ("second", "empty_demos = True"),
        ("third", "reward = 'code'")]
    assert [r["conclude"].split(":")[0] for r in table] == [
        "the deviation reverses the verdict", "the deviation undecides it on these 5 runs",
        "fragile", "on these 5 runs the page's own setting already reads “inconclusive”",
        "the deviation decides it (“holds”) on these 5 runs"]
    assert table[0]["on the page"] == "holds" and table[0]["figure"] == "4.2A"


@pytest.mark.parametrize("module", ["devrl.abcl.experiments", "devrl.clic.experiments"])
def test_every_deviation_is_named_in_words_then_by_the_setting_that_reruns_it(module):
    """The sensitivity table names a deviation as a reader says it, then the setting a
    rerun passes (``--set``), e.g. "… (empty_demos = True)"."""
    import importlib

    experiments = importlib.import_module(module)
    assert set(experiments.SENSITIVITY_LABELS) == set(experiments.SENSITIVITY)
    for deviation, (override, _) in experiments.SENSITIVITY.items():
        label = experiments.SENSITIVITY_LABELS[deviation]
        setting = ", ".join(f"{k} = {v!r}" for k, v in override.items())
        assert label.endswith(f"({setting})") or label.endswith(f"; {setting})"), label
        assert len(label) > len(setting) + 10, label  # words before the setting
