"""Chapter 4: where the limit of a CLIC training step is, at the paper's sizes
(17 configurations × 10 seeds, batch 64, 32 × 32 hidden).

    .venv/bin/python benchmarks/clic_update.py [--threads 1] [--rounds 3]

Measured in this run, best of interleaved rounds, per step of all 170 runs:

- the training step as the book computes it (learner step and update), whose
  backward runs over the K states only where that gives, on this machine,
  the numbers of one over all 2K rows (the next states carry no loss);
- the same step with its backward over all 2K rows, autograd's shapes (what
  the book computes where the K-row sums would round differently);
- the floor: the products alone (online forward of 2K rows, target forward of
  K rows, the backward's five products over K rows), without anything else.

The ratio step / floor is what fusing everything but the products could gain.
"""

from __future__ import annotations

import argparse
import time

import host
import torch
from paper_runs import clic_runs

from devrl.clic.training import ClicBatch

WARM, TIMED = 600, 200


def over_all_rows(batch: ClicBatch) -> ClicBatch:
    """``batch`` with its backward over all 2K rows, whatever this machine allows."""
    batch.online.backward_rows = lambda total, rows: total
    return batch


def specs():
    # a short warm-up, so that every timed step updates
    return clic_runs(WARM + 10 * TIMED, warmup=WARM // 2)


def products(batch: ClicBatch):
    """A closure computing the step's products alone, on the batch's shapes."""
    online, target = batch.online, batch.target
    k, runs = batch.s["batch"], batch.R
    g = torch.Generator().manual_seed(0)
    x = torch.randn(runs, 2 * k, online.weights[0].shape[1], generator=g)
    hidden = [torch.randn(runs, k, w.shape[2], generator=g) for w in online.weights]

    def compute():
        with torch.no_grad():
            online(x), target(x[:, k:])
            for i, w in enumerate(online.weights):
                below = x[:, :k] if i == 0 else hidden[i - 1]
                torch.bmm(below.transpose(1, 2), hidden[i])
                if i > 0:
                    torch.bmm(hidden[i], w.transpose(1, 2))
    return compute


def seconds(work, count: int) -> float:
    began = time.perf_counter()
    for _ in range(count):
        work()
    return (time.perf_counter() - began) / count


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    batches = {"book": ClicBatch(specs()), "all_rows": over_all_rows(ClicBatch(specs()))}
    for batch in batches.values():
        for k in range(WARM):
            batch.step(k)
    floor = products(batches["book"])
    best = {"book": 1.0, "all_rows": 1.0, "floor": 1.0}
    position = WARM
    with host.StolenShare() as stolen:
        for _ in range(args.rounds):
            for name, batch in batches.items():
                steps = iter(range(position, position + TIMED))
                best[name] = min(best[name], seconds(lambda b=batch, s=steps: b.step(next(s)),
                                                     TIMED))
            best["floor"] = min(best["floor"], seconds(floor, TIMED))
            position += TIMED
    same = torch.equal(batches["book"].flat_online.data, batches["all_rows"].flat_online.data)
    book = batches["book"]
    runs, k = book.R, book.s["batch"]
    rows = book.online.backward_rows(2 * k, k)
    print(f"{host.describe()}, {torch.get_num_threads()} threads, {runs} runs; best of "
          f"{args.rounds} interleaved rounds of {TIMED} steps")
    for name, label in (("book", f"step, backward over {rows} rows"),
                        ("all_rows", f"step, backward over {2 * k} rows"),
                        ("floor", "products alone (floor)")):
        print(f"{label:28s} {best[name] * 1e3:6.2f} ms  {runs / best[name]:8.0f} agent-steps/s")
    print(f"the book's backward runs over {rows} of {2 * k} rows on this machine; "
          f"same parameters after both: {same}")
    print(stolen)
    print(f"step / floor: {best['book'] / best['floor']:.2f} (over all rows: "
          f"{best['all_rows'] / best['floor']:.2f})")


if __name__ == "__main__":
    main()
