"""Work shared, never doubled: a run another live process is computing is waited
for, not computed again (its lease, :mod:`devrl.runs.leases`); a lease whose holder
is gone is taken over, its batch resumed from its checkpoint; the status says who
computes what."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from toy import toy

from devrl.runs import leases
from devrl.runs.store import ResultStore

HERE = Path(__file__).parent
CONFIGS = [{"root_seed": 1, "steps": 50}, {"root_seed": 2, "steps": 50}]


def _worker(root, counter, mode):
    env = {**os.environ, "PYTHONPATH": str(HERE), "TQDM_DISABLE": "1"}
    return subprocess.Popen([sys.executable, str(HERE / "lease_worker.py"), str(root),
                             str(counter), mode], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def test_two_processes_on_one_store_compute_each_run_once(tmp_path):
    counter = tmp_path / "counter"
    first = _worker(tmp_path / "store", counter, "slow")
    time.sleep(1.5)  # the first holds its leases; the second finds them held
    second = _worker(tmp_path / "store", counter, "slow")
    outputs = [p.communicate(timeout=120) for p in (first, second)]
    assert [p.returncode for p in (first, second)] == [0, 0], outputs
    assert [out.strip() for out, _ in outputs] == ["6 runs", "6 runs"]
    assert sorted(counter.read_text().splitlines()) == sorted(
        f"{seed} {run}" for seed in (1, 2) for run in range(3))  # each run trained once
    assert "waiting for 6 runs process" in outputs[1][1]
    assert not list((tmp_path / "store").rglob("*.lease"))  # released once stored


def test_a_lease_whose_holder_was_killed_is_taken_over_and_its_batch_resumed(tmp_path):
    counter = tmp_path / "counter"
    holder = _worker(tmp_path / "store", counter, "dies")
    deadline = time.monotonic() + 60
    while not counter.with_suffix(".pid").exists() and time.monotonic() < deadline:
        time.sleep(0.2)  # it saved its checkpoint and waits
    os.kill(holder.pid, signal.SIGKILL)
    holder.wait(timeout=30)
    assert len(list((tmp_path / "store").rglob("*.lease"))) == 6  # left by the dead holder
    taker = _worker(tmp_path / "store", counter, "dies")
    out, err = taker.communicate(timeout=120)
    assert taker.returncode == 0 and out.strip() == "6 runs", err
    records = [json.loads(p.read_text()) for p in (tmp_path / "store").rglob("run_*.json")]
    assert len(records) == 6 and all(r["resumed"] for r in records)  # from its checkpoint


def test_a_run_leased_by_a_live_process_is_neither_planned_nor_swept_and_the_status_says_who(
        tmp_path):
    from devrl.runs.status import ChapterStatus

    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        store = ResultStore(tmp_path)
        experiment = toy(lambda pairs, device: [{"curve": [1.0]} for _ in pairs])
        directory = store.config_dir("toy", "smoke", CONFIGS[0], 1)
        directory.mkdir(parents=True)
        lease = leases.Lease("someone", os.uname().nodename, sleeper.pid, time.time())
        (directory / "run_0.lease").write_text(json.dumps(lease.__dict__))
        (directory / "run_0.npz").write_bytes(b"its write in progress")
        _, tasks = store.plan(experiment, "smoke", CONFIGS[:1], [0, 1])
        assert [task.pairs for task in tasks] == [((CONFIGS[0], 1),)]
        assert (directory / "run_0.npz").exists()  # not swept: the other process writes it
        assert store.computing(experiment, "smoke", CONFIGS[:1], [0, 1]) == (
            f"1 runs process {sleeper.pid} of someone on {os.uname().nodename} is computing")
        status = ChapterStatus(4, "toy", "smoke", runs=2, stored=1,
                               computing={lease.describe(): 1})
        assert f"; 1 being computed by process {sleeper.pid} of someone" in status.summary()
    finally:
        sleeper.kill()
        sleeper.wait()
    assert leases.holder(directory / "run_0.lease") is None  # its holder gone: free to take
