"""Corrupt stored runs are reported with their path and recomputed (or, strict,
an error naming every one before any compute); the committed store refuses
results from uncommitted code; ``status`` counts stored, stale, corrupt and
missing runs and estimates what computing costs."""

import json

import numpy as np
import pytest
from toy import toy

from devrl.abcl import experiments as abcl
from devrl.runs import provenance
from devrl.runs import store as store_module
from devrl.runs.profiles import get_profile
from devrl.runs.status import survey
from devrl.runs.store import CorruptResults, ResultStore, UncommittedCode
from devrl.runs.weights import RunWeights

CONFIG = {"root_seed": 3, "lr": 0.1, "steps": 600}


class Counting:
    def __init__(self):
        self.calls = []

    def __call__(self, specs, device):
        self.calls.append([run for _, run in specs])
        return [{"curve": np.full(4, 10.0 * run + config["lr"])} for config, run in specs]


def _stored(tmp_path, runs=3):
    store, compute = ResultStore(tmp_path), Counting()
    store.runs(toy(compute), "smoke", [CONFIG], range(runs))[0]
    return store, store.config_dir("toy", "smoke", CONFIG, 1)


def _truncate(d):
    data = (d / "run_1.npz").read_bytes()
    (d / "run_1.npz").write_bytes(data[:len(data) // 2])
    return d / "run_1.npz"


def _empty(d):
    (d / "run_1.npz").write_bytes(b"")
    return d / "run_1.npz"


def _flip_a_byte(d):
    data = bytearray((d / "run_1.npz").read_bytes())
    data[len(data) // 2] ^= 0x01
    (d / "run_1.npz").write_bytes(bytes(data))
    return d / "run_1.npz"


def _garble_the_record(d):
    (d / "run_1.json").write_text('{"config": ')
    return d / "run_1.json"


def _delete_the_curves(d):
    (d / "run_1.npz").unlink()
    return d / "run_1.npz"


CORRUPTIONS = [_truncate, _empty, _flip_a_byte, _garble_the_record, _delete_the_curves]


@pytest.mark.parametrize("corrupt", CORRUPTIONS)
def test_a_corrupt_run_is_named_and_recomputed(tmp_path, capsys, corrupt):
    store, directory = _stored(tmp_path)
    bad = corrupt(directory)
    compute = Counting()
    results = store.runs(toy(compute), "smoke", [CONFIG], range(3))[0]
    assert compute.calls == [[1]]
    assert str(bad) in capsys.readouterr().err
    np.testing.assert_array_equal(results[1].curves["curve"], np.full(4, 10.1))
    assert store.load("toy", "smoke", CONFIG, 1, 1).record["curves_sha256"]


@pytest.mark.parametrize("corrupt", CORRUPTIONS)
def test_strict_mode_names_every_bad_file_before_any_compute(tmp_path, corrupt, monkeypatch):
    _, directory = _stored(tmp_path)
    bad = [corrupt(directory)]
    (directory / "run_2.npz").write_bytes(b"not a zip")
    bad.append(directory / "run_2.npz")
    monkeypatch.setenv("DEVRL_STRICT", "1")
    compute = Counting()
    with pytest.raises(CorruptResults) as error:
        ResultStore(tmp_path).runs(toy(compute), "smoke", [CONFIG], range(3))[0]
    assert compute.calls == []
    assert all(str(path) in str(error.value) for path in bad)


@pytest.mark.parametrize("killed_at", ["curves written", "curves half-renamed"])
def test_a_store_killed_between_its_two_files_leaves_no_corrupt_run(tmp_path, monkeypatch,
                                                                    capsys, killed_at):
    """A process killed after the curves file is in place but before its record
    is (or while the curves' temporary file is still there): the run reads as
    absent, not corrupt, strict mode does not refuse, the rerun computes it once,
    sweeps the leftovers, and stores what an uninterrupted run stores."""
    reference, directory = _stored(tmp_path / "reference")
    expected = {p.name: p.read_bytes() for p in directory.glob("run_*.npz")}
    store, writes = ResultStore(tmp_path / "killed"), []

    def dying(path, write):
        writes.append(path.name)
        if path.suffix == ".json" and path.name == "run_1.json":
            if killed_at == "curves half-renamed":
                (path.parent / ".tmp-run_1.npz").write_bytes(b"partial")
            raise KeyboardInterrupt  # the process dies here
        return real(path, write)
    real = store_module.atomic_write
    monkeypatch.setattr(store_module, "atomic_write", dying)
    with pytest.raises(KeyboardInterrupt):
        store.runs(toy(Counting()), "smoke", [CONFIG], range(3))[0]
    monkeypatch.setattr(store_module, "atomic_write", real)
    killed = store.config_dir("toy", "smoke", CONFIG, 1)
    assert (killed / "run_1.npz").exists() and not (killed / "run_1.json").exists()
    assert store.read("toy", "smoke", CONFIG, 1, 1) is None  # absent, not corrupt
    monkeypatch.setenv("DEVRL_STRICT", "1")  # strict refuses corruption, not interruption
    compute = Counting()
    ResultStore(tmp_path / "killed").runs(toy(compute), "smoke", [CONFIG], range(3))[0]
    assert compute.calls == [[1, 2]] and "corrupt" not in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in killed.glob("run_*.npz")} == expected
    assert not list(killed.glob(".tmp*"))


def test_the_record_holds_the_checksum_of_its_curves_file(tmp_path):
    store, directory = _stored(tmp_path, runs=1)
    record = json.loads((directory / "run_0.json").read_text())
    assert record["curves_sha256"] == store_module.sha256((directory / "run_0.npz").read_bytes())


@pytest.fixture
def committed_store(tmp_path, monkeypatch):
    """A store standing for the repository's own results/, with uncommitted code."""
    monkeypatch.setattr(store_module, "DEFAULT_ROOT", tmp_path)
    monkeypatch.setattr(provenance, "code_at_start", lambda: {
        "commit": "0" * 40, "dirty": True, "changed": ["devrl/abcl/agent.py"]})
    monkeypatch.delenv("DEVRL_ALLOW_DIRTY", raising=False)
    return ResultStore(tmp_path)


def test_committed_profiles_refuse_uncommitted_code_before_any_compute(committed_store):
    compute = Counting()
    with pytest.raises(UncommittedCode, match="devrl/abcl/agent.py.*DEVRL_ALLOW_DIRTY"):
        committed_store.runs(toy(compute), "small", [CONFIG], [0])[0]
    assert compute.calls == []


def test_uncommitted_code_may_compute_smoke_elsewhere_or_when_allowed(committed_store, tmp_path,
                                                                      monkeypatch):
    compute = Counting()
    committed_store.runs(toy(compute), "smoke", [CONFIG], [0])[0]
    ResultStore(tmp_path / "elsewhere").runs(toy(compute), "paper", [CONFIG], [0])[0]
    monkeypatch.setenv("DEVRL_ALLOW_DIRTY", "1")
    committed_store.runs(toy(compute), "paper", [CONFIG], [0])[0]
    assert compute.calls == [[0], [0], [0]]


def test_status_counts_stored_stale_corrupt_and_missing_runs_and_estimates_their_time(tmp_path):
    """Chapter 3 at smoke: 3 strategies × 2 runs, as many with the code's noise and
    ACTIVE-ε's 2 with the code's window N (the sensitivity table) and the
    animation's run. Stored for the current version: baseline's two runs (one of
    them then corrupted); random's run 0 only under an older version (stale); the
    rest never computed. Every record says 60 s for 600 steps, so each of the 14
    runs to compute is estimated at 60 s."""
    profile = get_profile("smoke")
    (baseline, _), (random, _), *_ = abcl.book_configs(profile)
    store = ResultStore(tmp_path)

    def fake(specs, device):
        return [{"success": np.zeros(3)} for _ in specs]

    store.runs(toy(fake, "abcl", abcl.NUMERICS), "smoke", [baseline], [0, 1])
    store.runs(toy(fake, "abcl", abcl.NUMERICS - 1), "smoke", [random], [0])
    for path in tmp_path.rglob("run_*.json"):
        record = json.loads(path.read_text())
        path.write_text(json.dumps(dict(record, wall_time_s=60.0, compute_time_s=60.0)))
    bad = _flip_a_byte(store.config_dir("abcl", "smoke", baseline, abcl.NUMERICS))

    status = survey(3, profile, store)
    assert (status.runs, status.stored, status.stale, len(status.corrupt)) == (15, 1, 1, 1)
    assert status.to_compute == 14 and status.corrupt[0].path == bad
    assert status.estimate == {"cpu": pytest.approx(14 * 60.0)}
    assert "14 to compute, ≈ 14 min on cpu" in status.summary() and str(bad) in status.summary()


def test_the_estimate_uses_the_rate_of_batches_of_the_size_to_compute(tmp_path):
    """Stored: one run alone at 1 s a step (its start-up is all its own), four in
    a batch at 0.1 s an agent-step. Four runs to compute are estimated at the
    four-run batch's rate; one run at the lone run's; a resumed record that kept
    its last process only tells no rate."""
    from devrl.runs.status import estimate
    store = ResultStore(tmp_path)

    def fake(specs, device):
        return [{"curve": np.zeros(2)} for _ in specs]
    alone, batched, resumed = ({"root_seed": s, "steps": 100} for s in (1, 2, 3))
    store.runs(toy(fake), "smoke", [alone], [0])
    store.runs(toy(fake), "smoke", [batched], [0, 1, 2, 3])
    store.runs(toy(fake), "smoke", [resumed], [0, 1, 2, 3])
    for path in tmp_path.rglob("run_*.json"):
        r = json.loads(path.read_text())
        seed = r["config"]["root_seed"]
        per_run = {1: 100.0, 2: 10.0, 3: 0.001}[seed]
        r.update(wall_time_s=per_run, compute_time_s=per_run)
        if seed == 3:
            del r["compute_time_s"]
            r["resumed"] = True
        path.write_text(json.dumps(r))
    four = [{"root_seed": 9, "steps": 100}] * 4
    assert estimate(store, _toy(_same_cost), "smoke", four)[0] == {"cpu": pytest.approx(4 * 10.0)}
    assert estimate(store, _toy(_same_cost), "smoke", four[:1])[0] == {"cpu": pytest.approx(100.0)}
    # the four-run batch's agent-steps cost 2 (its 0.1 s is 0.05 s per unit); the
    # configuration to compute costs 3: 0.15 s an agent-step, 15 s a run
    assert estimate(store, _toy(_costs), "smoke", four)[0] == {"cpu": pytest.approx(4 * 15.0)}


def _toy(step_cost):
    return toy(None, weights=RunWeights(step_cost))


def _same_cost(config):
    return 1.0


def _costs(config):
    """A toy experiment's cost of an agent-step: its seeds 2 and 9 train wider networks."""
    return {2: 2.0, 9: 3.0}.get(config["root_seed"], 1.0)


def test_a_fresh_store_is_estimated_from_the_committed_runs_and_shared_among_the_jobs(
        tmp_path, capsys):
    """A store holding no run of the experiment (a reader's new one) takes its
    rates from the committed store's records, and says so; ``status --jobs 2``
    shares the estimate between two workers."""
    from devrl.commands.cli import main
    from devrl.gaze import experiments as gaze
    from devrl.runs.status import estimate

    paper = get_profile("paper")
    config = gaze.make_config("ANY/R100/mu1/nu10", paper)
    totals, basis, source, _ = estimate(ResultStore(tmp_path), gaze.EXPERIMENT, "paper", [config])
    assert totals["cpu"] > 0 and "committed gaze runs" in basis and source == "committed"
    assert main(["status", "--chapter", "2", "--profile", "paper", "--results", str(tmp_path),
                 "--jobs", "2"]) == 0
    line = capsys.readouterr().out.strip()
    assert "never computed" in line and "with 2 jobs" in line and "committed gaze runs" in line


def test_a_store_of_smoke_runs_takes_a_paper_runs_rate_from_its_committed_record(tmp_path):
    """The store's own records come first only at each kind of record: a paper
    configuration with a committed record of its own is estimated from it, not
    from the store's smoke run of another configuration; that smoke
    configuration, from the store's record."""
    from devrl.gaze import experiments as gaze
    from devrl.runs.status import estimate

    smoke = gaze.make_config("ANY/R100/mu1/nu10", get_profile("smoke"))
    store = ResultStore(tmp_path / "mine")
    store.runs(toy(lambda specs, device: [{"action": np.zeros(2)} for _ in specs], "gaze",
                   gaze.NUMERICS), "smoke", [smoke], [0])
    paper = gaze.make_config("ANY/R100/mu1/nu10", get_profile("paper"))
    found = estimate(store, gaze.EXPERIMENT, "paper", [paper])
    fresh = estimate(ResultStore(tmp_path / "empty"), gaze.EXPERIMENT, "paper", [paper])
    assert found.source == "committed" and found.seconds == fresh.seconds
    own = estimate(store, gaze.EXPERIMENT, "smoke", [smoke])
    assert own.source == "stored" and "1 stored gaze runs" in own.basis


def test_an_estimate_is_shared_among_no_more_jobs_than_there_are_runs():
    """Two runs of 10 minutes in all: 5 minutes with 2 jobs or more, never 2.5 with 4."""
    from devrl.runs.status import ChapterStatus

    status = ChapterStatus(2, "gaze", "paper", runs=2, estimate={"cpu": 600.0}, basis="b")
    assert "(≈ 5 min with 2 jobs)" in status.summary(jobs=2)
    assert "(≈ 5 min with 4 jobs)" in status.summary(jobs=4)
