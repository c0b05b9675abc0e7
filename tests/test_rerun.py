"""``python -m devrl figure``: one figure again with other settings, computed into
a store of its own, drawn, and its claims judged; bad settings refused before any
compute."""

import json
import re

import pytest

from devrl.book.rerun import command, figure_names, rerunnable
from devrl.chapters import chapter
from devrl.commands.cli import main
from devrl.gaze.experiments import FIGURES
from devrl.runs.store import ResultStore


def test_a_figures_configurations_are_those_its_claims_compare():
    assert figure_names(chapter(4), "4.2") == FIGURES_4_2
    gaze = figure_names(chapter(2), "2.6")
    assert gaze[:len(FIGURES["2.6"])] == FIGURES["2.6"] and "ANY/R100/mu1/nu5" in gaze


FIGURES_4_2 = ["E6/CLIC/none", "E6/CLIC/123", "E6/CLIC/all", "Eh/CLIC/none", "Eh/CLIC/4",
               "Eh/CLIC/56"]


def test_a_figure_reruns_with_another_setting_into_its_own_files(tmp_path, capsys):
    store, out = tmp_path / "store", tmp_path / "out"
    args = ["figure", "2.3", "--profile", "smoke", "--set", json.dumps({"sweeps": 5}),
            "--results", str(store), "--out", str(out)]
    assert main(args + ["--dry-run"]) == 0
    assert "16 of 8 × 2 runs to compute" in capsys.readouterr().out
    assert not store.exists() or not any(store.rglob("run_*.json"))  # a dry run computes nothing
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == ["fig2_3.csv", "fig2_3.png", "fig2_3.svg"]
    assert "2.3 “the tutor's gaze leads to better policies (ν = 10)”:" in printed
    assert len(list(store.rglob("run_*.json"))) == 16
    assert main(args + ["--dry-run"]) == 0  # now stored
    assert "all 8 × 2 runs stored: nothing to compute" in capsys.readouterr().out
    next(store.rglob("run_0.npz")).write_bytes(b"truncated")  # a corrupt run is not served
    assert main(args + ["--dry-run"]) == 0
    assert "1 of 8 × 2 runs to compute" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["figure", "2.9"], "figure='2.9' is not allowed"),
    (["figure", "2.3", "--set", "[1]"], "--set must be a JSON object of settings"),
    (["figure", "2.3", "--set", '{"sweps": 5}'], "unknown"),
])
def test_a_bad_figure_or_setting_is_refused_before_any_compute(tmp_path, capsys, args, message):
    assert main(args + ["--results", str(tmp_path), "--dry-run"]) == 2
    assert message in capsys.readouterr().err
    assert not any(tmp_path.rglob("run_*.json"))


def test_the_rerun_command_is_written_as_a_reader_types_it():
    assert command("4.3", {"hidden": [400, 300]}, 3) == \
        "python -m devrl figure 4.3 --set '{\"hidden\": [400, 300]}' --runs 3"
    assert command("2.3") == "python -m devrl figure 2.3"


def test_a_figures_section_gives_its_rerun_command_and_cost(tmp_path):
    """In a fresh store (nothing of its own to estimate from) the cost comes from the
    committed runs' records, and the line says so."""
    from devrl.book.rerun import rerun_line
    line = rerun_line("4.5", "smoke", ResultStore(tmp_path))
    assert line.startswith("Rerun with another setting, e.g. `python -m devrl figure 4.5 --set "
                           "'{\"hidden\": [400, 300]}'`: its 2 configurations × 2 seeds at "
                           "profile smoke take ≈ ")
    # priced from smoke runs of that setting where this machine keeps some (smoke's are
    # not committed), else estimated from the committed runs at other settings
    assert re.search(r"of one core here, (priced|estimated) from the (chapter's )?committed runs",
                     line)


def test_a_figure_is_rerunnable_when_it_is_numbered_and_has_configurations_behind_it():
    assert rerunnable(chapter(4), "4.3")
    assert not rerunnable(chapter(4), "4.1")  # the environment's drawing: no runs behind it
    assert not rerunnable(chapter(2), "2.3_planners")  # the book's own figure


def test_a_figures_cost_is_estimated_for_the_batch_of_its_missing_runs(tmp_path, monkeypatch):
    """Figure 2.3 at smoke with a new setting: 8 configurations × 2 trials missing
    are estimated as one batch of 16 runs (each configuration once per missing run),
    not as 8 runs taken twice."""
    from devrl.book import rerun
    from devrl.runs.status import TimeEstimate

    asked = []
    monkeypatch.setattr(rerun, "estimate", lambda store, experiment, profile, configs:
                        asked.append(configs) or TimeEstimate({"cpu": 1.0}, "basis", "stored"))
    line = rerun.cost("2.3", "smoke", ResultStore(tmp_path), {"sweeps": 5})
    assert line.startswith("16 of 8 × 2 runs to compute, ≈ 1 s of one cpu worker")
    [configs] = asked
    assert len(configs) == 16 and len({json.dumps(c, sort_keys=True) for c in configs}) == 8


def test_a_figures_rerun_line_estimates_its_runs_as_the_one_batch_the_command_computes(
        tmp_path, monkeypatch):
    """Figure 4.5 at smoke: its 2 configurations × 2 seeds are estimated as one batch of
    4 runs, and the line gives that batch's time (not one run of each, taken twice)."""
    from devrl.book import rerun
    from devrl.runs.status import TimeEstimate

    asked = []
    monkeypatch.setattr(rerun, "estimate", lambda store, experiment, profile, configs:
                        asked.append(configs) or TimeEstimate({"cpu": 10.0}, "basis", "committed"))
    line = rerun.rerun_line("4.5", "smoke", ResultStore(tmp_path))
    assert "2 configurations × 2 seeds at profile smoke take ≈ 10 s of one core here" in line
    [configs] = asked
    assert len(configs) == 4 and len({json.dumps(c, sort_keys=True) for c in configs}) == 2


def test_the_rerun_line_prices_a_stored_setting_from_those_runs_measured_cost():
    """Figure 4.3's example (the code's 400 × 300 network) at the thesis protocol:
    the committed store holds runs of that setting (the sensitivity table's), so
    the line's price is theirs (20 runs at their mean compute time, within 20%),
    not the 32 × 32 runs' (≈ 25 times cheaper)."""
    import numpy as np

    from devrl.book.rerun import rerun_line
    from devrl.runs.profiles import get_profile
    from devrl.runs.provenance import REPO_ROOT
    from devrl.runs.store import RunResult

    experiment, paper = chapter(4).experiment, get_profile("paper")
    store = ResultStore(REPO_ROOT / "results")
    configs = [experiment.make_config(n, paper, hidden=[400, 300]) for n in experiment.figures["4.3"]]
    stored = [store.stored(experiment, "paper", c, r) for c in configs for r in range(3)]
    measured = np.mean([s.record["compute_time_s"] for s in stored if isinstance(s, RunResult)])
    line = rerun_line("4.3", "paper")
    assert "priced from the committed runs of this setting" in line
    amount, unit = re.search(r"take ≈ ([\d.]+) (h|min)\b", line).groups()
    seconds = float(amount) * {"h": 3600, "min": 60}[unit]
    assert abs(seconds / (20 * measured) - 1) < 0.2
