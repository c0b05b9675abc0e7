"""Chapters 3 and 4: what `regenerate`'s worker processes gain over one process,
at the paper's sizes, in agent-steps per second of the whole machine.

    .venv/bin/python benchmarks/workers.py --chapter 3 [--jobs 2]
    .venv/bin/python benchmarks/workers.py --chapter 4

One process with one thread trains the chapter's main runs (Chapter 3: 3
strategies × 10 seeds, competence tests included; Chapter 4: 17 configurations
× 10 seeds) as one batch; then ``--jobs`` processes with one thread each train
an equal share of them side by side (the processes executor's split), timed
together after the same warm-up. Printed last: their combined rate over the one
process's (goal for Chapter 3: ≥ 1.8 on 2 cores).
"""

from __future__ import annotations

import argparse
import multiprocessing
import time

import host

#: (warm-up steps, timed steps) per chapter: every timed step updates.
STEPS = {3: (500, 300), 4: (600, 1000)}


def _specs(chapter: int):
    from paper_runs import abcl_runs, clic_runs
    warm, timed = STEPS[chapter]
    return abcl_runs(warm + timed) if chapter == 3 else clic_runs(warm + timed, warm // 2)


def _batch(chapter: int, specs):
    if chapter == 3:
        from devrl.abcl.training import AbclBatch
        return AbclBatch(specs)
    from devrl.clic.training import ClicBatch
    return ClicBatch(specs)


def rate(chapter: int, share: int, shares: int, barrier=None) -> float:
    """Agent-steps/s of one thread training the ``share``-th of ``shares`` parts
    of the chapter's runs, timed after its warm-up (and after ``barrier``)."""
    import torch
    torch.set_num_threads(1)
    specs = _specs(chapter)[share::shares]
    batch = _batch(chapter, specs)
    warm, timed = STEPS[chapter]
    log_every = batch.s["log_every"]
    for k in range(warm):
        batch.step(k)
    if barrier is not None:
        barrier.wait()
    began = time.perf_counter()
    for k in range(warm, warm + timed):
        batch.step(k)
        if (k + 1) % log_every == 0:
            batch.log()
    return len(specs) * timed / (time.perf_counter() - began)


def _worker(chapter, share, shares, barrier, results):
    results.put(rate(chapter, share, shares, barrier))


def side_by_side(chapter: int, jobs: int) -> float:
    """The combined rate of ``jobs`` processes started together."""
    context = multiprocessing.get_context("spawn")
    barrier, results = context.Barrier(jobs), context.Queue()
    workers = [context.Process(target=_worker, args=(chapter, share, jobs, barrier, results))
               for share in range(jobs)]
    for worker in workers:
        worker.start()
    rates = [results.get() for _ in workers]
    for worker in workers:
        worker.join()
    return sum(rates)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chapter", type=int, choices=sorted(STEPS), required=True)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    runs = len(_specs(args.chapter))
    print(f"{host.describe()}; one thread a process")
    with host.StolenShare() as stolen:
        one = rate(args.chapter, 0, 1)
        print(f"Chapter {args.chapter}, {runs} runs: one process, one thread: "
              f"{one:9.0f} agent-steps/s")
        many = side_by_side(args.chapter, args.jobs)
    print(f"{args.jobs} processes, one thread each: {many:9.0f} agent-steps/s")
    print(stolen)
    print(f"ratio {args.jobs} processes / one: {many / one:.2f}")


if __name__ == "__main__":
    main()
