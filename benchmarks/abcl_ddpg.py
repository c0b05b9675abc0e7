"""Chapter 3: DDPG update throughput of the batched runner (the paper's 30 agents:
3 strategies × 10 runs) against one agent at a time, and the FLOP/s it achieves
against a large matrix product, all measured in this run.

    .venv/bin/python benchmarks/abcl_ddpg.py [--updates 50] [--rounds 5]

Goals on the 2-core machine: ratio ≥ 2.5 and ≥ 60% of the matrix-product peak.
"""

import argparse
import time

import torch
from paper_runs import abcl_runs

from devrl.abcl.agent import soft_update
from devrl.abcl.training import OBS, AbclBatch


def update_flops(batch: int, hidden=(400, 300), obs=OBS, actions=2) -> float:
    """Multiply-adds ×2 of one DDPG update of one agent, as autograd computes it:
    forwards of the target actor and critic, the critic, the actor and the critic on
    the actor's action (2 actor + 3 critic); the critic loss' weight gradients and
    the input gradients of the critic's upper two layers (down to its hidden units:
    states and stored actions need none); dQ/da, through the top layer and the
    action's rows of the second; the actor's weight gradients and the input
    gradients of its upper two layers."""
    first, second = hidden
    actor = obs * first + first * second + second * actions
    critic = obs * first + (first + actions) * second + second
    critic_upper, actor_upper = first * second + second, first * second + second * actions
    dq_da = second + actions * second
    forwards = 2 * actor + 3 * critic
    backwards = (critic + critic_upper) + dq_da + (actor + actor_upper)
    return 2 * batch * (forwards + backwards)


def filled(runs: int) -> AbclBatch:
    agent = AbclBatch(abcl_runs()[:runs])
    transitions = 2000
    for _ in range(transitions):  # random transitions: only the update is timed
        agent.replay.add_all({"obs": torch.randn(runs, OBS), "action": torch.rand(runs, 2) * 2 - 1,
                              "reward": -torch.ones(runs), "next_obs": torch.randn(runs, OBS),
                              "terminal": torch.zeros(runs, dtype=torch.bool)})
    return agent


def updates_per_second(agent: AbclBatch, u: torch.Tensor, updates: int,
                       bf16: bool = False) -> float:
    """Agent-updates/s, in fp32 or with the setting ``precision="bf16"`` (products in
    bf16, which this CPU's AMX units run; parameters, Adam and the soft updates fp32)."""
    agent.bf16 = bf16  # what precision="bf16" sets; one filled replay serves both
    began = time.perf_counter()
    for _ in range(updates):
        agent.update(u)
    agent.bf16 = False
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
    """FLOP/s of the networks' largest layer's three products for all runs (forward,
    input gradient, weight gradient), alone: no autograd, outputs preallocated."""
    w, x = torch.randn(runs, fan_in, fan_out), torch.randn(runs, batch, fan_in)
    b, g = torch.zeros(runs, 1, fan_out), torch.randn(runs, batch, fan_out)
    y, gx, gw = torch.empty_like(g), torch.empty_like(x), torch.empty_like(w)

    def products():
        torch.baddbmm(b, x, w, out=y)
        torch.bmm(g, w.transpose(1, 2), out=gx)
        torch.bmm(x.transpose(1, 2), g, out=gw)

    products()
    began = time.perf_counter()
    for _ in range(repeats):
        products()
    return 3 * 2 * runs * batch * fan_in * fan_out * repeats / (time.perf_counter() - began)


def parameter_passes(agent: AbclBatch, repeats: int = 20) -> float:
    """Seconds per update of the passes over every parameter that DDPG makes
    besides the products: Adam on the critic and the actor, the two soft updates."""
    active = torch.ones(agent.R, dtype=torch.bool)
    began = time.perf_counter()
    for _ in range(repeats):
        agent.critic_adam.step(active)
        agent.actor_adam.step(active)
        soft_update(agent.flat["target_actor"], agent.flat["actor"], agent.s["tau"])
        soft_update(agent.flat["target_critic"], agent.flat["critic"], agent.s["tau"])
    return (time.perf_counter() - began) / repeats


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=50)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    runs = len(abcl_runs())
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads; best of {args.rounds} "
          "interleaved rounds (this VM's speed drifts by up to 2× within minutes)")
    agents = {n: filled(n) for n in (1, runs)}
    u = {n: torch.rand(n, agent.s["batch"]) for n, agent in agents.items()}
    for n, agent in agents.items():
        agent.update(u[n])  # warm-up
    best = {"single": 0.0, "batched": 0.0, "bf16": 0.0, "peak": 0.0, "layer": 0.0,
            "passes": float("inf")}
    for _ in range(args.rounds):
        best["single"] = max(best["single"], updates_per_second(agents[1], u[1], args.updates))
        best["batched"] = max(best["batched"],
                              updates_per_second(agents[runs], u[runs], args.updates))
        best["bf16"] = max(best["bf16"], updates_per_second(agents[runs], u[runs], args.updates,
                                                            bf16=True))
        best["peak"] = max(best["peak"], matmul_peak())
        best["layer"] = max(best["layer"], largest_layer_flops(runs))
        best["passes"] = min(best["passes"], parameter_passes(agents[runs]))
    single, batched, peak, layer = best["single"], best["batched"], best["peak"], best["layer"]
    flops = update_flops(64) * batched
    # The fastest a batched update could be: every product at the largest layer's
    # rate, plus the parameter passes, and nothing else.
    floor = update_flops(64) * runs / layer + best["passes"]
    print(f"one agent at a time: {single:8.1f} agent-updates/s")
    print(f"batched ({runs} agents): {batched:8.1f} agent-updates/s, {flops / 1e9:.1f} GFLOP/s, "
          f"{1e3 * runs / batched:.1f} ms per update")
    print(f"matrix product peak: {peak / 1e9:.1f} GFLOP/s")
    print(f"largest layer's three products alone ({runs} runs, no autograd): "
          f"{layer / 1e9:.1f} GFLOP/s = {layer / peak:.0%} of the peak")
    print(f"Adam + soft updates of actor and critic alone: {1e3 * best['passes']:.1f} ms per update")
    print(f"floor (all products at that rate + those passes, nothing else): {1e3 * floor:.1f} ms "
          f"per update: ratio at most {runs / floor / single:.2f}, share at most "
          f"{update_flops(64) * runs / floor / peak:.0%}")
    print(f"batched, precision=\"bf16\": {best['bf16']:8.1f} agent-updates/s, "
          f"{best['bf16'] / batched:.2f}× fp32 (not the committed numerics)")
    print(f"ratio batched / one at a time: {batched / single:.2f}")
    print(f"share of the matrix-product peak: {flops / peak:.0%}")

if __name__ == "__main__":
    main()
