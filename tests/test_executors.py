"""The executor seam: batches computed here, on worker processes of this machine
or on a local Ray cluster give the same stored runs, however they are split; a
killed worker is retried, a failing batch named; without Ray the local and
process paths work."""

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import ray_tasks
import torch
from toy import toy

from devrl.runs.executors import (
    MEMORY_SHARE,
    WORKER_MEMORY,
    BatchFailed,
    BatchTask,
    LocalExecutor,
    ProcessExecutor,
    RayExecutor,
    fitting,
    machine_memory,
    memory_for_runs,
    split_for,
)
from devrl.runs.precompute import compute_missing
from devrl.runs.store import ResultStore

#: Not in `make unit`: it starts worker pools and a Ray cluster.
pytestmark = pytest.mark.slow

CONFIGS = [{"name": "a", "root_seed": 1}, {"name": "b", "root_seed": 2}]


def _stored(store, experiment, profile="smoke"):
    """Every stored run's curves and the record fields that do not depend on when
    or where it ran."""
    out = {}
    for path in sorted((store.root / experiment / profile).glob("*/run_*.json")):
        result = store.read(experiment, profile, *_key(path))
        record = {k: result.record[k] for k in ("config", "seed", "numerics_version", "git",
                                                "curves_sha256", "run")}
        out[path.parent.name, path.name] = (record, result.curves)
    return out


def _key(path):
    import json
    record = json.loads(path.read_text())
    return record["config"], record["numerics_version"], record["run"]


def _assert_same(a, b):
    assert a.keys() == b.keys() and a
    for key in a:
        assert a[key][0] == b[key][0], key
        for name, values in a[key][1].items():
            np.testing.assert_array_equal(values, b[key][1][name])


def _chapter_pairs(chapter: str):
    """Four (config, run) pairs of a torch chapter at (nearly) smoke sizes."""

    from devrl.runs.profiles import PROFILES
    smoke = PROFILES["smoke"]
    if chapter == "abcl":
        from devrl.abcl.experiments import make_config, train
        configs = [make_config(s, smoke) for s in ("baseline", "active")]
    else:
        from devrl.clic.experiments import EXPERIMENT, make_config, train
        tiny = EXPERIMENT.resized(smoke, steps=1500, log_every=250, warmup=200, demo_every=500)
        configs = [make_config(n, tiny, replay=5000, n_imit=10, demos=5, bob_horizon=60,
                               target_every=100) for n in ("E6/CLIC/all", "E1/CLIC-RND/all")]
    return train, tuple((c, r) for c in configs for r in (0, 1))


@pytest.fixture
def two_threads():
    """The caller's torch at two threads, where a batched product's result can depend
    on the batch's size (Chapter 3's did: a run alone and in a batch of six differed)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    yield
    torch.set_num_threads(threads)


@pytest.mark.parametrize("chapter", ["abcl", "clic"])
def test_a_run_alone_has_the_numbers_it_has_in_a_batch_whatever_the_callers_threads(
        chapter, two_threads):
    compute, pairs = _chapter_pairs(chapter)
    whole = BatchTask(chapter, "smoke", 2, compute, pairs, tuple(range(4)), torch.device("cpu"))
    [done] = LocalExecutor().run([whole])
    first, rest = whole.cut(2)
    parts = list(LocalExecutor().run([first, *rest.cut(1)]))
    assert [len(p.task.pairs) for p in parts] == [2, 1, 1]
    assert torch.get_num_threads() == 2  # the caller's count is restored
    split = [c for p in parts for c in p.curves]
    for a, b in zip(done.curves, split, strict=True):
        for name in a:
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert {p.context["device"]["threads"] for p in [done, *parts]} == {1}  # as recorded


@pytest.mark.parametrize("chapter", ["abcl", "clic"])
def test_worker_processes_give_a_batch_the_numbers_it_has_in_this_process(chapter):
    compute, pairs = _chapter_pairs(chapter)
    whole = BatchTask(chapter, "smoke", 2, compute, pairs, tuple(range(4)), torch.device("cpu"))
    [done] = LocalExecutor().run([whole])
    parts = list(ProcessExecutor(2).run([whole]))  # split in two, one batch per worker
    assert sorted(len(p.task.pairs) for p in parts) == [2, 2]
    split = {k: c for p in parts for k, c in zip(p.task.keys, p.curves)}
    for key, a in zip(whole.keys, done.curves, strict=True):
        for name in a:
            np.testing.assert_array_equal(a[name], split[key][name], err_msg=name)
    assert {p.context["device"]["threads"] for p in parts} == {1}


def test_worker_processes_store_what_this_process_stores_and_name_a_failing_batch(tmp_path):
    here, there = ResultStore(tmp_path / "here"), ResultStore(tmp_path / "there")
    here.runs(toy(ray_tasks.toy), "smoke", CONFIGS, range(3), executor=LocalExecutor())
    there.runs(toy(ray_tasks.toy), "smoke", CONFIGS, range(3), executor=ProcessExecutor(2))
    _assert_same(_stored(here, "toy"), _stored(there, "toy"))
    with pytest.raises(BatchFailed, match=r"(?s)toy batch of 1 run \(configurations a; "
                                          r"runs \[0\]\) failed:.*ValueError: no numbers"):
        ResultStore(tmp_path / "failing").runs(toy(ray_tasks.always_fails), "smoke", CONFIGS[:1], range(1),
                                               executor=ProcessExecutor(2))


def test_the_workers_report_every_agent_step_they_train_to_the_executors_bar_and_show_none(
        tmp_path, monkeypatch, capfd):
    monkeypatch.delenv("TQDM_DISABLE", raising=False)  # the workers' tqdm would show bars
    configs = [{"root_seed": 1, "steps": 40}, {"root_seed": 2, "steps": 40}]
    executor = ProcessExecutor(2)
    ResultStore(tmp_path).runs(toy(ray_tasks.counts_steps), "smoke", configs, range(3), executor=executor)
    assert executor.trained == 2 * 3 * 40  # runs × steps, over both workers' batches
    assert "toy" not in capfd.readouterr().err  # the workers' loops draw no bar of their own


def test_a_resumed_runs_bar_starts_from_the_agent_steps_its_checkpoints_hold(
        tmp_path, monkeypatch, capfd):
    """One batch of 3 runs × 40 steps whose checkpoint holds 30 steps of each: a
    line says so, the bar starts at 90 and ends at 120 of 120; the workers trained 30."""
    import devrl.runs.executors as executors
    from devrl.runs.checkpoint import elapsed_path

    bar = {}

    class Recorded(executors.tqdm):  # shown even where TQDM_DISABLE hid bars at import
        def __init__(self, *args, **kwargs):
            bar["initial"] = kwargs.get("initial", 0)
            super().__init__(*args, **{**kwargs, "disable": False})

        def close(self):
            bar["last"] = self.n
            super().close()
    monkeypatch.setattr(executors, "tqdm", Recorded)
    config = {"root_seed": 1, "steps": 40}
    store = ResultStore(tmp_path)
    checkpoint = store.checkpoint_path("toy", "smoke", [(config, run) for run in range(3)], 1)
    checkpoint.parent.mkdir(parents=True)
    checkpoint.write_text("progress")
    elapsed_path(checkpoint).write_text('{"elapsed_s": 10.0, "agent_steps": 90}')
    executor = ProcessExecutor(1)
    store.runs(toy(ray_tasks.counts_steps_from_checkpoint, checkpointed=True), "smoke", [config], range(3),
               executor=executor)
    assert (executor.resumed, executor.trained) == (90, 30)
    assert bar == {"initial": 90, "last": 120}
    assert ("resumed: 1 of 1 batches from their checkpoints, which hold 90 agent-steps of 120 "
            "(75%)") in capfd.readouterr().err


@pytest.fixture(scope="module")
def chapter_3_here(tmp_path_factory):
    """Every missing run of Chapter 3 at smoke (the sensitivity runs and the watched
    run too), computed in this process: what every executor must store."""
    store = ResultStore(tmp_path_factory.mktemp("here"))
    assert compute_missing([3], "smoke", store, LocalExecutor()) == 15
    return _stored(store, "abcl")


def test_a_chapter_regenerated_with_two_jobs_stores_the_bytes_one_process_stores(
        chapter_3_here, tmp_path):
    """What ``regenerate --jobs 2`` computes before the notebooks (every missing run of
    Chapter 3 at smoke, split over two worker processes) is stored byte for byte as
    in one process: the same records and curves' checksums."""
    two = ResultStore(tmp_path / "two")
    assert compute_missing([3], "smoke", two, ProcessExecutor(2)) == 15
    _assert_same(chapter_3_here, _stored(two, "abcl"))


def _kill_when_started(marker, wait: float):
    """A started thread that SIGKILLs the process whose id ``dies_once`` writes to
    ``marker``, once it appears (within ``wait`` seconds)."""
    import threading

    def kill():
        deadline = time.time() + wait
        while not marker.exists() and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(0.3)
        os.kill(int(marker.read_text()), signal.SIGKILL)

    killer = threading.Thread(target=kill)
    killer.start()
    return killer


def test_a_killed_worker_process_loses_its_batch_and_the_rerun_resumes_from_its_checkpoint(
        tmp_path):
    """The worker dies (SIGKILL) mid-batch: the run stops naming the lost batch; the
    rerun resumes from the batch's checkpoint and stores what an uninterrupted run does."""
    marker = tmp_path / "pid"
    configs = [dict(CONFIGS[0], marker=str(marker))]
    reference = ResultStore(tmp_path / "reference")
    reference.runs(toy(ray_tasks.toy), "smoke", configs, range(1), executor=LocalExecutor())
    store = ResultStore(tmp_path / "killed")

    killer = _kill_when_started(marker, wait=120)
    with pytest.raises(BatchFailed, match=r"was lost \(its worker process died\)"):
        store.runs(toy(ray_tasks.dies_once, checkpointed=True), "smoke", configs, range(1),
                   executor=ProcessExecutor(1))
    killer.join()
    [[run]] = store.runs(toy(ray_tasks.dies_once, checkpointed=True), "smoke", configs, range(1),
                         executor=ProcessExecutor(1))
    assert run.record["resumed"]
    _assert_same(_stored(reference, "toy"), _stored(store, "toy"))


def test_the_jobs_come_from_the_environment_or_the_cores_and_a_bad_count_is_named(monkeypatch):
    from devrl.runs.executors import default_jobs
    from devrl.runs.validation import ParameterError
    monkeypatch.delenv("DEVRL_JOBS", raising=False)
    assert default_jobs() == os.cpu_count()
    monkeypatch.setenv("DEVRL_JOBS", "3")
    assert ProcessExecutor().jobs == 3
    monkeypatch.setenv("DEVRL_JOBS", "many")
    with pytest.raises(ParameterError, match="DEVRL_JOBS='many'"):
        ProcessExecutor()


def test_without_ray_the_ray_executor_says_how_to_install_it_and_local_works(tmp_path):
    blocked = "import sys; sys.modules['ray'] = None; from devrl.commands.cli import main; "
    env = {**os.environ, "DEVRL_RESULTS": str(tmp_path)}
    ray_run = subprocess.run([sys.executable, "-c", blocked + "sys.exit(main(['regenerate', "
                              "'--executor', 'ray', '--dry-run']))"], env=env,
                             capture_output=True, text=True, timeout=300)
    assert ray_run.returncode == 2
    assert "pip install -r requirements-cluster.txt" in ray_run.stderr
    local = subprocess.run([sys.executable, "-c", blocked + "from devrl.runs.store import ResultStore; "
                            "import ray_tasks; from toy import toy; print(len(ResultStore().runs("
                            "toy(ray_tasks.toy), 'smoke', [{'root_seed': 1}], [0, 1])[0]))"],
                           env={**env, "PYTHONPATH": os.path.dirname(__file__)},
                           capture_output=True, text=True, timeout=300)
    assert local.returncode == 0 and local.stdout.strip() == "2", local.stderr


def test_a_new_local_cluster_runs_its_workers_at_the_drivers_priority():
    """Ray's workers default to niceness 15, where any other busy process starves them."""
    pytest.importorskip("ray")
    script = ("import os, ray; from devrl.runs.executors import RayExecutor; RayExecutor(); "
              "print(os.nice(0), ray.get(ray.remote(lambda: os.nice(0)).remote()))")
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
    run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    driver, worker = run.stdout.split()
    assert worker == driver


CTRL_C_DRIVER = """
import faulthandler
import signal
import sys
faulthandler.register(signal.SIGUSR1)  # the test asks a driver that does not stop where it is
# Ctrl-C as a terminal gives it: a test run in the background of a shell without job
# control (`make test &` in a script) inherits SIGINT ignored, and Python keeps it so
signal.signal(signal.SIGINT, signal.default_int_handler)
import ray
import ray_tasks
from devrl.runs.executors import RayExecutor
from devrl.runs.store import ResultStore
from toy import toy
ray.cloudpickle.register_pickle_by_value(ray_tasks)
ResultStore(sys.argv[1]).runs(toy(ray_tasks.slow_when_asked), "smoke", ray_tasks.CONFIGS, [0],
                              batch_size=1, executor=RayExecutor())
"""


def test_a_driver_stopped_with_ctrl_c_keeps_what_came_back_and_a_rerun_computes_the_rest(
        tmp_path):
    pytest.importorskip("ray")
    env = {**{k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"},
           "PYTHONPATH": os.path.dirname(__file__)}
    driver = subprocess.Popen([sys.executable, "-c", CTRL_C_DRIVER, str(tmp_path)], env=env,
                              stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while not list(tmp_path.rglob("run_*.json")) and time.monotonic() < deadline:
        time.sleep(0.5)  # the fast batch (one of the two Ray tasks) comes back
    assert list(tmp_path.rglob("run_*.json")), "the fast batch did not come back in 240 s"
    driver.send_signal(signal.SIGINT)
    try:
        _, stderr = driver.communicate(timeout=120)  # the slow task would wait 300 s
    except subprocess.TimeoutExpired:  # say where it hung
        driver.send_signal(signal.SIGUSR1)
        time.sleep(5)
        driver.kill()
        _, stderr = driver.communicate(timeout=60)
        pytest.fail(f"the driver did not stop within 120 s of Ctrl-C; its threads:\n"
                    f"{stderr[-8000:]}")
    finally:
        driver.kill()  # if still running: neither it nor its cluster outlives the test
        driver.wait()
    assert driver.returncode != 0 and "KeyboardInterrupt" in stderr
    store = ResultStore(tmp_path)
    stored, tasks = store.plan(toy(ray_tasks.toy), "smoke", ray_tasks.CONFIGS, [0])
    assert list(stored) == [(0, 0)] and [t.pairs for t in tasks] == [((ray_tasks.CONFIGS[1], 0),)]
    assert sorted(p.suffix for p in tmp_path.rglob("*") if p.is_file()) == [".json", ".npz"]


@pytest.fixture(scope="module")
def ray_cluster():
    ray = pytest.importorskip("ray")
    ray.cloudpickle.register_pickle_by_value(ray_tasks)  # the workers cannot import tests/
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             _system_config={"worker_niceness": 0})  # as RayExecutor starts one
    yield ray
    ray.shutdown()


def test_a_chapter_through_ray_stores_what_the_local_executor_stores(ray_cluster, chapter_3_here,
                                                                    tmp_path):
    remote = ResultStore(tmp_path / "ray")
    executor = RayExecutor()
    assert executor.workers() == 2
    assert compute_missing([3], "smoke", remote, executor) == 15
    _assert_same(chapter_3_here, _stored(remote, "abcl"))
    assert compute_missing([3], "smoke", remote, executor) == 0  # nothing left to compute


def test_ray_splits_a_batch_for_idle_workers_with_the_same_numbers(ray_cluster, tmp_path):
    whole = ResultStore(tmp_path / "whole")
    whole.runs(toy(ray_tasks.toy), "smoke", CONFIGS, range(3), executor=LocalExecutor())
    split = ResultStore(tmp_path / "split")
    _, [task] = split.plan(toy(ray_tasks.toy), "smoke", CONFIGS, range(3))
    assert [len(t.pairs) for t in RayExecutor().plan([task])] == [3, 3]
    split.runs(toy(ray_tasks.toy), "smoke", CONFIGS, range(3), executor=RayExecutor())
    _assert_same(_stored(whole, "toy"), _stored(split, "toy"))


def test_a_killed_worker_is_retried_from_its_checkpoint_and_the_store_equals_an_uninterrupted_run(
        ray_cluster, tmp_path):
    marker = tmp_path / "pid"
    configs = [dict(CONFIGS[0], marker=str(marker))]  # one run: one task, not split
    reference = ResultStore(tmp_path / "reference")
    reference.runs(toy(ray_tasks.toy), "smoke", configs, range(1), executor=LocalExecutor())
    store = ResultStore(tmp_path / "killed")

    killer = _kill_when_started(marker, wait=60)
    [[run]] = store.runs(toy(ray_tasks.dies_once, checkpointed=True), "smoke", configs, range(1),
                         executor=RayExecutor(retries=2))
    killer.join()
    assert run.record["resumed"]  # the retry found the killed try's checkpoint
    _assert_same(_stored(reference, "toy"), _stored(store, "toy"))
    assert not list(tmp_path.rglob("*.pt"))  # the checkpoint, dropped once the batch is stored


def test_a_batch_that_always_fails_ends_with_an_error_naming_it(ray_cluster, tmp_path):
    store = ResultStore(tmp_path)
    with pytest.raises(BatchFailed, match=r"(?s)toy batch of 1 run \(configurations a; "
                                          r"runs \[0\]\) failed on 2 tries.*ValueError: no "
                                          r"numbers for 1 runs"):
        store.runs(toy(ray_tasks.always_fails), "smoke", CONFIGS[:1], range(1),
                   executor=RayExecutor(retries=1))
    assert not list(tmp_path.rglob("run_*.json"))


@pytest.mark.parametrize("address, says", [
    ("127.0.0.1:1", "nothing answers at port 1"), ("nohost.invalid:6379", "does not resolve"),
    ("not-a-host", "is not host:port")])
def test_a_bad_or_dead_cluster_address_is_one_error_line_in_seconds(address, says, capsys):
    import time

    from devrl.commands.cli import main
    started = time.monotonic()
    assert main(["regenerate", "--executor", "ray", "--address", address, "--dry-run"]) == 2
    assert time.monotonic() - started < 30  # Ray itself retries a dead address for minutes
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: address=") and says in err[0]


def test_an_address_with_the_local_executor_is_an_error_not_ignored(capsys):
    from devrl.commands.cli import main
    assert main(["regenerate", "--address", "127.0.0.1:6379", "--dry-run"]) == 2
    assert "is for the ray executor" in capsys.readouterr().err


def _task(name, runs, steps=100, cost=1.0, memory=0.0):
    pairs = tuple(({"name": name, "steps": steps}, r) for r in range(runs))
    return BatchTask("toy", "smoke", 1, None, pairs, tuple(f"{name}{r}" for r in range(runs)), "cpu",
                     cost=cost, memory=memory)


def test_batches_are_cut_so_that_the_workers_share_the_agent_steps_evenly():
    """Chapter 4's shape: a batch of 170 runs beside four of 33, 33, 33, 32. Two
    workers share 301 runs' steps, 150.5 runs each: the 170 are cut into 150 and
    20, and the largest goes first, so one worker trains the 150 while the other
    trains the rest (151), instead of 170 against 131."""
    tasks = [_task("main", 170)] + [_task(f"s{i}", n) for i, n in enumerate((33, 33, 33, 32))]
    cut = split_for(tasks, 2)
    assert [len(t.pairs) for t in cut] == [150, 33, 33, 33, 32, 20]
    main = [t for t in cut if t.pairs[0][0]["name"] == "main"]
    assert [k for t in main for k in t.keys] == [f"main{r}" for r in range(170)]
    assert [len(t.pairs) for t in split_for([_task("one", 170)], 2)] == [85, 85]
    assert [len(t.pairs) for t in split_for([_task("one", 3)], 8)] == [1, 1, 1]
    # a dearer batch (more steps per run) weighs more: 10 runs of 300 steps against 20 of 100
    shares = split_for([_task("long", 10, steps=300), _task("short", 20)], 2)
    assert [(t.pairs[0][0]["name"], len(t.pairs)) for t in shares] == [
        ("long", 8), ("short", 20), ("long", 2)]


def test_the_split_plays_the_pools_schedule_ahead_and_cuts_where_a_share_ends():
    """A shape like Chapter 2's paper batches, scaled: batches of 18 runs × 28 steps
    (504), 57 × 8 (456), 6 × 28 (168), 1 × 8 (8) and a dearer one of 8 × 8 at cost 6.7
    (428.8): 1,564.8 in all, 782.4 a worker. The first worker takes the 504, the
    second the 456 and then 6 of the UCT trials (321.6: the room left, 326.4, holds 6
    of 53.6); the first takes the 168 and the last 2 UCT trials (107.2), the second
    the last run: 779.2 and 785.6. Handing the batches out whole, largest first,
    would give the second 456 + 428.8 = 884.8 while the first idled at 680."""
    tasks = [_task("a", 18, 28), _task("b", 57, 8), _task("u", 8, 8, cost=6.7),
             _task("c", 6, 28), _task("d", 1, 8)]
    handed = split_for(tasks, 2)
    assert [(t.pairs[0][0]["name"], len(t.pairs)) for t in handed] == [
        ("a", 18), ("b", 57), ("u", 6), ("c", 6), ("u", 2), ("d", 1)]
    assert [k for t in handed if t.pairs[0][0]["name"] == "u" for k in t.keys] == [
        f"u{r}" for r in range(8)]


def test_a_batch_of_dearer_agent_steps_weighs_its_cost_in_the_split():
    """Chapter 4's paper shape: 170 runs at 32 × 32 beside 21 at 400 × 300, whose
    agent-step costs 20. The work is 170 + 21 × 20 = 590 run-units, 295 a worker:
    the wide batch (420) is cut at 14 runs (280), so one worker trains those while
    the other trains the 170 and then the last 7 wide runs (170 + 140 = 310);
    counted in agent-steps alone the 21 wide runs would ride along with a full share."""
    cut = split_for([_task("main", 170), _task("wide", 21, cost=20.0)], 2)
    assert [(t.pairs[0][0]["name"], len(t.pairs)) for t in cut] == [
        ("wide", 14), ("main", 170), ("wide", 7)]
    assert all(t.cost == 20.0 for t in cut if t.pairs[0][0]["name"] == "wide")
    unweighted = split_for([_task("main", 170), _task("wide", 21)], 2)
    assert [len(t.pairs) for t in unweighted] == [95, 75, 21]


def test_a_batch_too_large_for_a_workers_memory_is_cut_where_its_part_ends():
    """Chapter 2's shape on a 16 GB laptop with 2 workers: 570 trials of 25 MB
    (14.25 GB) and 60 of them; the runs may hold 2 × 5 GB, so no batch holds more
    than 200 trials. The schedule cuts the 570 at 200 (its share, 315, would not
    fit), twice, then the 170 left where the first worker's share ends: 200 + 115
    against 200 + 60 + 55. Batches that fit are cut as without a limit."""
    tasks = [_task("vi", 570, memory=25e6), _task("long", 60, memory=25e6)]
    cut = split_for(tasks, 2, memory=10e9)
    assert [(t.pairs[0][0]["name"], len(t.pairs)) for t in cut] == [
        ("vi", 200), ("vi", 200), ("vi", 115), ("long", 60), ("vi", 55)]
    assert [k for t in cut if t.pairs[0][0]["name"] == "vi" for k in t.keys] == [
        f"vi{r}" for r in range(570)]
    unbounded = [len(t.pairs) for t in split_for(tasks, 2)]
    assert unbounded == [315, 255, 60]
    assert [len(t.pairs) for t in split_for(tasks, 2, memory=20e9)] == unbounded
    assert [len(t.pairs) for t in split_for(tasks, 2, memory=math.inf)] == unbounded


def test_a_batch_is_cut_into_as_few_even_pieces_as_fit():
    assert [len(t.pairs) for t in fitting(_task("vi", 10, memory=1e9), 3e9)] == [3, 3, 2, 2]
    assert [len(t.pairs) for t in fitting(_task("vi", 5, memory=25e6), 1e6)] == [1] * 5
    assert fitting(_task("vi", 5), 1e6)[0].pairs == _task("vi", 5).pairs  # memory unknown


def test_the_machines_memory_is_its_total_or_its_containers_limit(tmp_path):
    meminfo, limit = tmp_path / "meminfo", tmp_path / "memory.max"
    meminfo.write_text("MemTotal:       16000000 kB\nMemAvailable:   12500000 kB\n")
    assert machine_memory(meminfo, ()) == 16_000_000 * 1024
    limit.write_text("max\n")
    assert machine_memory(meminfo, (limit,)) == 16_000_000 * 1024
    limit.write_text("8000000000\n")
    assert machine_memory(meminfo, (tmp_path / "absent", limit)) == 8e9
    assert machine_memory(tmp_path / "absent", ()) > 0  # the physical pages instead
    assert memory_for_runs(2, 10e9) == pytest.approx(MEMORY_SHARE * 10e9 - 2 * WORKER_MEMORY)
    assert memory_for_runs(100, 10e9) == 0.0 and memory_for_runs(2, None) is None


def test_the_workers_are_as_many_as_the_memory_holds_and_say_so(capsys):
    """4 jobs asked on a 2 GB machine for runs of 0.5 GB: 1.5 GB for the runs and
    their workers holds one worker (0.4 + 0.5 GB), whose 1.1 GB holds 2 runs a batch."""
    workers, handed = ProcessExecutor(jobs=4, total_memory=2e9).plan([_task("a", 8, memory=0.5e9)])
    assert workers == 1 and [len(t.pairs) for t in handed] == [2, 2, 2, 2]
    assert "memory: 1 of 4 workers" in capsys.readouterr().err
    workers, handed = ProcessExecutor(jobs=2, total_memory=4e9).plan([_task("a", 8, memory=0.5e9)])
    assert workers == 2 and [len(t.pairs) for t in handed] == [2, 2, 2, 2]  # 1.1 GB a worker
    said = capsys.readouterr().err
    assert said.startswith("memory: a batch's runs held to ≈ 1.1 GB") and "cut to fit" in said
    workers, handed = ProcessExecutor(jobs=2, total_memory=64e9).plan([_task("a", 8, memory=1e6)])
    assert workers == 2 and [len(t.pairs) for t in handed] == [4, 4]
    assert capsys.readouterr().err == ""


def test_the_local_executor_cuts_a_batch_that_would_not_fit_and_keeps_its_numbers(tmp_path):
    """Three smoke trials of Chapter 2, their batch told each holds more than half
    of the memory: three batches of one, the numbers of the batch of three."""
    from devrl.runs.precompute import book_tasks

    [task] = [t for t in book_tasks([2], "smoke", ResultStore(tmp_path))
              if len(t.pairs) >= 3 and t.pairs[0][0]["planner"] == "vi"][:1]
    task = task.cut(3)[0]
    whole = list(LocalExecutor(memory=math.inf).run([task]))
    pieces = list(LocalExecutor(memory=1.5 * task.memory).run([task]))
    assert [len(done.task.pairs) for done in pieces] == [1, 1, 1]
    for a, b in zip(whole[0].curves, [c for done in pieces for c in done.curves]):
        for name in a:
            np.testing.assert_array_equal(a[name], b[name])


@pytest.mark.parametrize("chapter", [2, 3, 4])
def test_the_books_batches_carry_their_experiments_cost_of_an_agent_step(tmp_path, chapter):
    """Each batch of the book's missing runs weighs its agent-steps by its
    experiment's cost of one (Chapter 4's 400 × 300 runs are the dearest) and
    carries the memory a run of it holds."""
    from devrl.chapters import chapter as chapter_spec
    from devrl.runs.precompute import book_tasks

    experiment = chapter_spec(chapter).experiment
    tasks = book_tasks([chapter], "smoke", ResultStore(tmp_path))
    weights = experiment.weights
    assert tasks and all(t.cost == pytest.approx(weights.step_cost(t.pairs[0][0])) for t in tasks)
    assert all(t.memory == weights.run_memory(t.pairs[0][0]) > 0 for t in tasks)
    if chapter == 2:  # UCT trials cost more than value-iteration ones of their length
        uct = {t.pairs[0][0]["steps"]: t.cost for t in tasks if t.pairs[0][0]["planner"] == "uct"}
        vi = {t.pairs[0][0]["steps"]: t.cost for t in tasks if t.pairs[0][0]["planner"] == "vi"}
        assert uct and all(cost > 3 * vi[steps] for steps, cost in uct.items())
    if chapter == 4:
        wide = [t for t in tasks if t.pairs[0][0].get("hidden") == [400, 300]]
        assert wide and all(t.cost > 20 for t in wide)
        assert all(t.cost == 1.0 for t in tasks if t not in wide)
