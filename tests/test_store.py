import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from toy import get_or_compute, toy

from devrl.runs.store import ResultStore, stack
from devrl.runs.validation import ParameterError
from devrl.runs.weights import UNWEIGHTED, RunWeights

WORKER = Path(__file__).with_name("store_worker.py")
CONFIG = {"root_seed": 3, "lr": 0.1}


class Counting:
    """A compute function that records which runs it was asked for."""

    def __init__(self):
        self.calls = []

    def __call__(self, config, runs, device):
        self.calls.append(list(runs))
        return [{"curve": np.full(4, 10.0 * r + config["lr"]), "steps": np.arange(4)}
                for r in runs]


def test_compute_then_skip(tmp_path):
    store, compute = ResultStore(tmp_path), Counting()
    first = get_or_compute(store, "toy", "smoke", CONFIG, [0, 1, 2], compute, numerics=1)
    again = get_or_compute(store, "toy", "smoke", CONFIG, [0, 1, 2], compute, numerics=1)
    assert compute.calls == [[0, 1, 2]]
    np.testing.assert_array_equal(stack(first, "curve"), stack(again, "curve"))
    np.testing.assert_array_equal(stack(again, "curve")[:, 0], [0.1, 10.1, 20.1])


def test_only_missing_runs_are_computed(tmp_path):
    store, compute = ResultStore(tmp_path), Counting()
    get_or_compute(store, "toy", "smoke", CONFIG, [0, 1], compute, numerics=1)
    get_or_compute(store, "toy", "smoke", CONFIG, [0, 1, 2, 3], compute, numerics=1, batch_size=1)
    assert compute.calls == [[0, 1], [2], [3]]


@pytest.mark.parametrize("change", [
    {"config": {"root_seed": 3, "lr": 0.2}}, {"numerics": 2}, {"profile": "small"}])
def test_changed_config_code_or_profile_is_never_served_a_stale_result(tmp_path, change):
    store, compute = ResultStore(tmp_path), Counting()
    get_or_compute(store, "toy", "smoke", CONFIG, [0], compute, numerics=1)
    args = {"experiment": "toy", "profile": "smoke", "config": CONFIG, "numerics": 1, **change}
    result = get_or_compute(store, args["experiment"], args["profile"], args["config"], [0],
                                  compute, numerics=args["numerics"])
    assert compute.calls == [[0], [0]]
    assert result[0].curves["curve"][0] == args["config"]["lr"]


def test_provenance_record(tmp_path):
    [result] = get_or_compute(ResultStore(tmp_path), "toy", "smoke", CONFIG, [1], Counting(),
                                                    numerics=1)
    record = result.record
    assert record["config"] == CONFIG and record["profile"] == "smoke" and record["run"] == 1
    assert record["seed"] == {"root_seed": 3, "spawn_key": [1]}
    assert record["numerics_version"] == 1 and len(record["git"]["commit"] or "x" * 40) == 40
    assert set(record["git"]) == {"commit", "dirty"}
    assert record["packages"]["numpy"] == np.__version__
    assert record["device"]["type"] == "cpu" and record["wall_time_s"] >= 0


def test_writes_are_atomic_and_leave_no_temporary_file(tmp_path):
    store = ResultStore(tmp_path)
    get_or_compute(store, "toy", "smoke", CONFIG, [0], Counting(), numerics=1)
    directory = store.config_dir("toy", "smoke", CONFIG, 1)
    assert sorted(p.name for p in directory.iterdir()) == ["run_0.json", "run_0.npz"]
    json.loads((directory / "run_0.json").read_text())


def test_wrong_number_of_runs_from_compute_is_an_error(tmp_path):
    with pytest.raises(RuntimeError, match="returned 0 runs for 2 requested"):
        get_or_compute(ResultStore(tmp_path), "toy", "smoke", CONFIG, [0, 1],
                                             lambda c, r, d: [], numerics=1)


def test_unknown_profile_rejected_before_compute(tmp_path):
    compute = Counting()
    with pytest.raises(ParameterError, match="profile='tiny'"):
        get_or_compute(ResultStore(tmp_path), "toy", "tiny", CONFIG, [0], compute, numerics=1)
    assert compute.calls == []


def _worker(root, log, mode):
    return subprocess.Popen([sys.executable, str(WORKER), str(root), str(log), mode])


def _finished(root):
    return sorted(p.name for p in Path(root).rglob("run_*.json"))


def test_resume_after_kill_loses_nothing_finished(tmp_path):
    root, log = tmp_path / "store", tmp_path / "log.txt"
    process = _worker(root, log, "slow")
    deadline = time.monotonic() + 60
    while len(_finished(root)) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    done_before = _finished(root)
    assert 2 <= len(done_before) < 6
    computed_before = log.read_text().split("\n")[:-1]

    assert _worker(root, log, "normal").wait() == 0
    computed_after = log.read_text().split("\n")[len(computed_before):-1]
    finished_runs = {int(name[4:-5]) for name in done_before}
    assert not finished_runs & {int(r) for r in computed_after}
    assert len(_finished(root)) == 6
    _check_store_matches_fresh_run(root, tmp_path)


def test_kill_in_the_middle_of_a_write_leaves_no_corrupt_result(tmp_path):
    root, log = tmp_path / "store", tmp_path / "log.txt"
    assert _worker(root, log, "die-mid-write").wait() == -signal.SIGKILL
    assert _finished(root) == ["run_0.json", "run_1.json"]
    assert not list(root.rglob("run_2.npz"))
    assert _worker(root, log, "normal").wait() == 0
    assert not [p for p in root.rglob("*") if p.name.startswith(".tmp-")]
    _check_store_matches_fresh_run(root, tmp_path)


def _check_store_matches_fresh_run(root, tmp_path):
    fresh = tmp_path / "fresh"
    assert _worker(fresh, tmp_path / "fresh.log", "normal").wait() == 0
    config = {"root_seed": 3, "lr": 0.1}
    resumed = get_or_compute(ResultStore(root), "toy", "smoke", config, range(6), None, numerics=1)
    clean = get_or_compute(ResultStore(fresh), "toy", "smoke", config, range(6), None, numerics=1)
    np.testing.assert_array_equal(stack(resumed, "curve"), stack(clean, "curve"))


def test_checkpoint_path_is_given_per_batch_and_removed_once_the_batch_is_stored(tmp_path):
    store, seen = ResultStore(tmp_path), []

    def compute(pairs, device, checkpoint):
        assert not checkpoint.exists()
        checkpoint.parent.mkdir(parents=True, exist_ok=True)
        checkpoint.write_text("progress")  # what a batch saves while it computes
        seen.append(checkpoint)
        return [{"curve": np.full(2, float(run))} for _, run in pairs]

    store.runs(toy(compute, checkpointed=True), "smoke", [CONFIG], range(4), batch_size=2)
    assert len(set(seen)) == 2 and all(p.parent.name == ".checkpoints" for p in seen)
    assert not any(p.exists() for p in seen)
    assert seen[0] == store.checkpoint_path("toy", "smoke", [(CONFIG, 0), (CONFIG, 1)], 1)
    assert seen[0] != store.checkpoint_path("toy", "smoke", [(CONFIG, 0), (CONFIG, 1)], 2)
    assert store.load("toy", "smoke", CONFIG, 1, 3).record["resumed"] is False


def test_a_batch_finding_its_checkpoint_is_recorded_as_resumed(tmp_path):
    store = ResultStore(tmp_path)
    path = store.checkpoint_path("toy", "smoke", [(CONFIG, 0)], 1)
    path.parent.mkdir(parents=True)
    path.write_text("progress of a killed process")

    def compute(pairs, device, checkpoint):
        assert checkpoint == path and checkpoint.exists()
        return [{"curve": np.zeros(2)}]

    store.runs(toy(compute, checkpointed=True), "smoke", [CONFIG], [0])
    assert store.load("toy", "smoke", CONFIG, 1, 0).record["resumed"] is True
    assert not path.exists()


def test_the_record_names_the_cpu_and_torchs_kernels(tmp_path):
    import torch

    from devrl.runs import provenance

    [result] = get_or_compute(ResultStore(tmp_path), "toy", "smoke", CONFIG, [0], Counting(),
                                                    numerics=1)
    machine = result.record["machine"]
    assert machine["torch_cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert machine["cpu"] == provenance.cpu_model()


def test_a_resumed_batchs_record_carries_the_compute_time_of_every_process(tmp_path):
    """A batch killed after computing 100 s (its checkpoint says so) and resumed:
    its record's compute time counts those 100 s and this process's; its wall
    time this process's only; the checkpoint and its time file go once stored."""
    from devrl.runs.checkpoint import elapsed_path
    store = ResultStore(tmp_path)
    path = store.checkpoint_path("toy", "smoke", [(CONFIG, 0), (CONFIG, 1)], 1)
    path.parent.mkdir(parents=True)
    path.write_text("progress")
    elapsed_path(path).write_text('{"elapsed_s": 100.0}')

    def compute(pairs, device, checkpoint):
        return [{"curve": np.zeros(2)} for _ in pairs]
    store.runs(toy(compute, checkpointed=True), "smoke", [CONFIG], [0, 1])
    record = store.load("toy", "smoke", CONFIG, 1, 0).record
    assert record["resumed"] is True and record["wall_time_s"] < 5.0
    assert 50.0 <= record["compute_time_s"] < 55.0  # (100 s + this process's) over 2 runs
    assert not path.exists() and not elapsed_path(path).exists()


def test_a_checkpointer_saves_the_time_spent_and_adds_it_on_resume(tmp_path, monkeypatch):
    """Saved after 30 s of a first process and 20 s of a second resuming it: the
    time file says 30, then 50; and the agent-steps trained, 5 then 8 steps of 3
    runs (a file from before the count was kept says none)."""
    import torch

    import devrl.runs.checkpoint as checkpoint
    from devrl.runs.runner import Batch

    class Toy(Batch):
        def __init__(self, done_steps):
            self.device, self.R, self.done_steps = torch.device("cpu"), 3, done_steps
    clock = iter([0.0, 30.0, 30.0, 100.0, 120.0, 120.0])  # start, due?, saved; twice
    monkeypatch.setattr(checkpoint.time, "monotonic", lambda: next(clock))
    path = tmp_path / "c.pt"
    checkpoint.Checkpointer(path, every=0.0).save_if_due(Toy(5))  # started at 0, saved at 30
    assert (checkpoint.elapsed_before(path), checkpoint.trained_before(path)) == (30.0, 15)
    checkpoint.Checkpointer(path, every=0.0).save_if_due(Toy(8))  # resumed at 100, saved at 120
    assert (checkpoint.elapsed_before(path), checkpoint.trained_before(path)) == (50.0, 24)
    checkpoint.elapsed_path(path).write_text('{"elapsed_s": 50.0}')
    assert checkpoint.trained_before(path) == 0


def test_a_batch_costs_its_runs_mean_step_and_holds_what_its_dearest_run_holds():
    """Two runs of a configuration and one four times dearer: (1 + 1 + 4) / 3 = 2 a
    step, 9 bytes; without weights a step costs 1 and memory is unknown (0)."""
    weights = RunWeights(lambda c: c["cost"], lambda c: c["bytes"])
    cheap, dear = {"cost": 1.0, "bytes": 5}, {"cost": 4.0, "bytes": 9}
    assert weights.cost([cheap, cheap, dear]) == 2.0 and weights.memory([cheap, cheap, dear]) == 9
    assert UNWEIGHTED.cost([dear]) == 1.0 and UNWEIGHTED.memory([dear]) == 0.0
