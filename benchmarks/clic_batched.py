"""Chapter 4: agent-steps per second of the batched CLIC runner against the same
agent trained one seed at a time, at the paper configuration's sizes (17
configurations × 10 seeds, replay 1e5, batch 64), updates included.

    .venv/bin/python benchmarks/clic_batched.py [--steps 2000]

Both are measured in this run; the ratio is printed last (goal: ≥ 10).
"""

import argparse
import time

import torch
from paper_runs import clic_runs

from devrl.clic.training import ClicBatch


def rate(batch_specs) -> float:
    """Agent-steps per second of training ``batch_specs`` as one batch."""
    batch = ClicBatch(batch_specs)
    began = time.perf_counter()
    batch.run()
    return len(batch_specs) * batch_specs[0][0]["steps"] / (time.perf_counter() - began)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    all_specs = clic_runs(args.steps, warmup=256)  # every measured step updates
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, "
          f"{len(all_specs)} runs × {args.steps} steps")
    single = rate(all_specs[:1])
    print(f"one seed at a time: {single:9.0f} agent-steps/s")
    batched = rate(all_specs)
    print(f"batched ({len(all_specs)} runs): {batched:9.0f} agent-steps/s")
    print(f"ratio batched / one at a time: {batched / single:.1f}")


if __name__ == "__main__":
    main()
