"""Chapter 3: DDPG update throughput of the batched runner (the paper's 30 agents:
3 strategies × 10 runs) against one agent at a time, and the FLOP/s it achieves
against a large matrix product, all measured in this run.

    .venv/bin/python benchmarks/abcl_ddpg.py [--updates 50] [--rounds 5]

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


def updates_per_second(agent: AbclBatch, u: torch.Tensor, updates: int) -> float:
    began = time.perf_counter()
    for _ in range(updates):
        agent.update(u)
    return agent.R * updates / (time.perf_counter() - began)


def matmul_peak(n: int = 2048, repeats: int = 10) -> float:
    a, b = torch.randn(n, n), torch.randn(n, n)
    a @ b
    began = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2 * n ** 3 * repeats / (time.perf_counter() - began)


def largest_layer_flops(runs: int, batch: int = 64, fan_in: int = 400, fan_out: int = 300,
                        repeats: int = 20) -> float:
    """FLOP/s of the forward and backward products of the networks' largest layer
    alone, for all runs: the ceiling for products of this shape here."""
    w = torch.randn(runs, fan_in, fan_out, requires_grad=True)
    x = torch.randn(runs, batch, fan_in, requires_grad=True)
    b, g = torch.zeros(runs, 1, fan_out), torch.randn(runs, batch, fan_out)
    torch.baddbmm(b, x, w).backward(g)
    began = time.perf_counter()
    for _ in range(repeats):
        torch.baddbmm(b, x, w).backward(g)
    return 3 * 2 * runs * batch * fan_in * fan_out * repeats / (time.perf_counter() - began)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=50)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    runs = len(STRATEGIES) * PROFILES["paper"].abcl.runs
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads; best of {args.rounds} "
          "interleaved rounds (this VM's speed drifts by up to 2× within minutes)")
    agents = {n: filled(n) for n in (1, runs)}
    u = {n: torch.rand(n, agent.s["batch"]) for n, agent in agents.items()}
    for n, agent in agents.items():
        agent.update(u[n])  # warm-up
    best = {"single": 0.0, "batched": 0.0, "peak": 0.0, "layer": 0.0}
    for _ in range(args.rounds):
        best["single"] = max(best["single"], updates_per_second(agents[1], u[1], args.updates))
        best["batched"] = max(best["batched"],
                              updates_per_second(agents[runs], u[runs], args.updates))
        best["peak"] = max(best["peak"], matmul_peak())
        best["layer"] = max(best["layer"], largest_layer_flops(runs))
    single, batched, peak, layer = best["single"], best["batched"], best["peak"], best["layer"]
    flops = update_flops(64) * batched
    print(f"one agent at a time: {single:8.1f} agent-updates/s")
    print(f"batched ({runs} agents): {batched:8.1f} agent-updates/s, {flops / 1e9:.1f} GFLOP/s")
    print(f"matrix product peak: {peak / 1e9:.1f} GFLOP/s")
    print(f"largest layer's forward + backward products alone ({runs} runs): "
          f"{layer / 1e9:.1f} GFLOP/s = {layer / peak:.0%} of the peak (the ceiling at this shape)")
    print(f"ratio batched / one at a time: {batched / single:.2f}")
    print(f"share of the matrix-product peak: {flops / peak:.0%}")


if __name__ == "__main__":
    main()
