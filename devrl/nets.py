"""Neural networks with a leading run axis: R independent networks in one tensor.

Layer weights have shape (R, fan_in, fan_out) and inputs (R, N, fan_in), so a
forward pass of all runs is one batched matrix product per layer. Adam is
elementwise, so one ``torch.optim.Adam`` over these stacked tensors, minimising
the *sum* over runs of each run's loss, is exactly R independent Adams.
"""

from __future__ import annotations

import math

import torch
from torch import nn


def lecun_uniform_(weight: torch.Tensor, generators) -> None:
    """LeCun-uniform U(±sqrt(3 / fan_in)) per run, from each run's generator."""
    bound = math.sqrt(3.0 / weight.shape[1])
    uniform_(weight, -bound, bound, generators)


def uniform_(weight: torch.Tensor, low: float, high: float, generators) -> None:
    """Fill ``weight[r]`` from U(low, high) drawn with ``generators[r]``."""
    with torch.no_grad():
        for r, generator in enumerate(generators):
            sample = torch.rand(weight.shape[1:], generator=generator, dtype=weight.dtype)
            weight[r].copy_(low + (high - low) * sample)


class BatchedMLP(nn.Module):
    """R multilayer perceptrons with ReLU hidden layers and a linear output.

    ``sizes`` = (input, hidden..., output). Hidden weights are LeCun-uniform,
    output weights U(±``out_scale``), biases zero (the original Keras code of
    Chapter 4; Chapter 3 passes its own ``init``).
    """

    def __init__(self, runs: int, sizes, generators, out_scale: float = 3e-4):
        super().__init__()
        if len(generators) != runs:
            raise ValueError(f"{len(generators)} generators for {runs} runs")
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            self.weights.append(nn.Parameter(torch.empty(runs, fan_in, fan_out)))
            self.biases.append(nn.Parameter(torch.zeros(runs, 1, fan_out)))
        for weight in self.weights[:-1]:
            lecun_uniform_(weight, generators)
        uniform_(self.weights[-1], -out_scale, out_scale, generators)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(R, N, input) -> (R, N, output)."""
        last = len(self.weights) - 1
        for i, (weight, bias) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(bias, x, weight)
            if i < last:
                x = torch.relu(x)
        return x


class BatchedAdam:
    """Adam (Kingma & Ba 2015) over stacked parameters with a step count per run.

    torch's fused Adam sees each run's slice of each stacked parameter as a
    parameter of its own, so every run has its own moments and step count.
    ``step(active)`` hides the gradients of the idle runs: Adam skips them,
    step count included, so a run's updates (bias correction included) are the
    same whether it trains alone or beside runs that started earlier. Callers
    zero gradients in place (``zero_grad(set_to_none=False)``), which keeps the
    slices' gradients views of the stacked ones. The default ε = 1e-7 is
    Keras', the framework of the original code.
    """

    def __init__(self, params, runs: int, lr: float, betas=(0.9, 0.999), eps: float = 1e-7):
        self.params = list(params)
        for p in self.params:
            if p.grad is None:
                p.grad = torch.zeros_like(p)
        self.slices = [[p.detach()[r] for p in self.params] for r in range(runs)]
        self._link_gradients()
        fused = self.params[0].device.type in ("cpu", "cuda")
        self.adam = torch.optim.Adam([s for run in self.slices for s in run], lr=lr, betas=betas,
                                     eps=eps, fused=fused)

    def _link_gradients(self, runs=None) -> None:
        self.grads = [p.grad for p in self.params]
        for r in range(len(self.slices)) if runs is None else runs:
            for p, s in zip(self.params, self.slices[r]):
                s.grad = p.grad[r]

    @torch.no_grad()
    def step(self, active: torch.Tensor) -> None:
        if any(p.grad is not g for p, g in zip(self.params, self.grads)):
            self._link_gradients()
        idle = torch.nonzero(~active).flatten().tolist()
        for r in idle:
            for s in self.slices[r]:
                s.grad = None
        self.adam.step()
        self._link_gradients(idle)


def flush_subnormals() -> None:
    """Flush subnormal floats to zero in this process's CPU arithmetic.

    Adam's moments of parameters whose gradient is zero (dead ReLU units) decay
    geometrically through the subnormal range, where x86 arithmetic is 10-20×
    slower; rounding them to zero changes no result beyond 1e-38.
    """
    torch.set_flush_denormal(True)


def copy_where(target: nn.Module, source: nn.Module, runs: torch.Tensor) -> None:
    """Copy ``source``'s parameters into ``target`` for the runs where ``runs`` is true."""
    with torch.no_grad():
        for t, s in zip(target.parameters(), source.parameters()):
            t.copy_(torch.where(runs.view((-1,) + (1,) * (t.dim() - 1)), s, t))
