"""Chapter 3: DDPG update throughput of the batched runner (the paper's 30 agents:
3 strategies × 10 runs) against one agent at a time, and the FLOP/s it achieves
against a large matrix product, all measured in this run.

    .venv/bin/python benchmarks/abcl_ddpg.py [--updates 50]

Goals on the 2-core machine: ratio ≥ 2.5 and ≥ 60% of the matrix-product peak.
"""

import argparse
import time

import torch

from devrl.abcl.curriculum import STRATEGIES
from devrl.abcl.experiments import make_config
from devrl.abcl.training import OBS, AbclBatch
from devrl.profiles import PROFILES


def update_flops(batch: int, hidden=(400, 300), obs=OBS, actions=2) -> float:
    """Multiply-adds ×2 of one DDPG update of one agent, as autograd computes it:
    forwards of the target actor and critic, the critic, the actor and the critic on
    its action (2 actor + 3 critic); the critic's weight gradients and the input
    gradients of its upper two layers (its inputs need none); the critic's input
    gradients down to the action; the actor's weight gradients and the input
    gradients of its upper two layers."""
    first, second = hidden
    actor = obs * first + first * second + second * actions
    critic = obs * first + (first + actions) * second + second
    critic_upper, actor_upper = critic - obs * first, actor - obs * first
    forwards = 2 * actor + 3 * critic
    backwards = (critic + critic_upper) + critic_upper + (actor + actor_upper)
    return 2 * batch * (forwards + backwards)


def filled(runs: int) -> AbclBatch:
    paper = PROFILES["paper"]
    specs = [(make_config(s, paper), r) for s in STRATEGIES for r in range(paper.abcl.runs)]
    agent = AbclBatch(specs[:runs])
    transitions = 2000
    for _ in range(transitions):  # random transitions: only the update is timed
        agent.replay.add_all({"obs": torch.randn(runs, OBS), "action": torch.rand(runs, 2) * 2 - 1,
                              "reward": -torch.ones(runs), "next_obs": torch.randn(runs, OBS),
                              "terminal": torch.zeros(runs, dtype=torch.bool)})
    return agent


def updates_per_second(runs: int, updates: int) -> float:
    agent = filled(runs)
    u = torch.rand(runs, agent.s["batch"])
    agent.update(u)  # warm-up
    began = time.perf_counter()
    for _ in range(updates):
        agent.update(u)
    return runs * updates / (time.perf_counter() - began)


def matmul_peak(n: int = 2048, repeats: int = 10) -> float:
    a, b = torch.randn(n, n), torch.randn(n, n)
    a @ b
    began = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2 * n ** 3 * repeats / (time.perf_counter() - began)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=50)
    args = parser.parse_args()
    runs = len(STRATEGIES) * PROFILES["paper"].abcl.runs
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads")
    single = updates_per_second(1, args.updates)
    batched = updates_per_second(runs, args.updates)
    peak = matmul_peak()
    flops = update_flops(64) * batched
    print(f"one agent at a time: {single:8.1f} agent-updates/s")
    print(f"batched ({runs} agents): {batched:8.1f} agent-updates/s, {flops / 1e9:.1f} GFLOP/s")
    print(f"matrix product peak: {peak / 1e9:.1f} GFLOP/s")
    print(f"ratio batched / one at a time: {batched / single:.2f}")
    print(f"share of the matrix-product peak: {flops / peak:.0%}")


if __name__ == "__main__":
    main()
