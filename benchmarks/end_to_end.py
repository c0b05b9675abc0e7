"""Chapters 3 and 4 end to end (environment, updates, tests) against
Stable-Baselines3 learning with the same networks, batch and update schedule,
on the same threads in this process: agent-steps per second, best of
interleaved rounds, ratio printed last.

    .venv/bin/pip install -r benchmarks/requirements.txt   # once
    .venv/bin/python benchmarks/end_to_end.py --chapter 3 [--threads 2] [--rounds 2]
    .venv/bin/python benchmarks/end_to_end.py --chapter 4

Chapter 3: the paper's 30 DDPG runs (3 strategies × 10) batched, competence
tests and evaluations every 1000 steps included, against SB3's DDPG on Reacher-v5
(which tests nothing). Chapter 4: the paper's 170 CLIC runs (17 configurations ×
10 seeds) batched, Bob's demonstrations and imitation included, against SB3's
DQN on CartPole-v1. Goals: ≥ 5× and ≥ 25×.
"""

from __future__ import annotations

import argparse
import time

import host
import sb3_reference
import torch
from paper_runs import abcl_runs, clic_runs

from devrl.abcl.training import AbclBatch
from devrl.clic.training import ClicBatch


def abcl_batch(warm: int, timed: int) -> AbclBatch:
    return AbclBatch(abcl_runs(warm + timed))


def clic_batch(warm: int, timed: int) -> ClicBatch:
    # a warm-up short enough that every timed step updates
    return ClicBatch(clic_runs(warm + timed, warmup=warm // 2))


def ours(batch, warm: int, timed: int) -> float:
    """Agent-steps per second of ``timed`` steps after ``warm`` untimed ones, with
    the logs (tests) that fall in them at the paper's period."""
    log_every = batch.s["log_every"]
    for k in range(warm):
        batch.step(k)
    began = time.perf_counter()
    for k in range(warm, warm + timed):
        batch.step(k)
        if (k + 1) % log_every == 0:
            batch.log()
    return batch.R * timed / (time.perf_counter() - began)


CHAPTERS = {
    3: dict(ours=abcl_batch, reference=sb3_reference.ddpg, warm=500, timed=1000,
            label="DDPG, 30 runs, tests every 1000 steps", sb3="SB3 DDPG, Reacher-v5"),
    4: dict(ours=clic_batch, reference=sb3_reference.dqn, warm=1000, timed=5000,
            label="CLIC, 170 runs, demonstrations every 5000 steps", sb3="SB3 DQN, CartPole-v1"),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chapter", type=int, choices=sorted(CHAPTERS), required=True)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    c = CHAPTERS[args.chapter]
    print(f"{host.describe()}, {torch.get_num_threads()} threads; best of {args.rounds} "
          f"interleaved rounds")
    best_ours = best_sb3 = 0.0
    with host.StolenShare() as stolen:
        for _ in range(args.rounds):
            best_ours = max(best_ours, ours(c["ours"](c["warm"], c["timed"]), c["warm"],
                                            c["timed"]))
            model = c["reference"](warmup=c["warm"])
            best_sb3 = max(best_sb3, sb3_reference.steps_per_second(model, c["timed"]))
    print(f"devrl {c['label']}: {best_ours:9.0f} agent-steps/s")
    print(f"{c['sb3']}: {best_sb3:9.0f} agent-steps/s")
    print(stolen)
    print(f"ratio devrl / SB3: {best_ours / best_sb3:.1f}")


if __name__ == "__main__":
    main()
