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

    ``step(active)`` updates only the runs where ``active`` is true and advances
    only their step counts, so a run's updates (bias correction included) are
    the same whether it trains alone or beside runs that started earlier.
    The default ε = 1e-7 is Keras', the framework of the original code.
    """

    def __init__(self, params, runs: int, lr: float, betas=(0.9, 0.999), eps: float = 1e-7):
        self.params = list(params)
        self.lr, (self.beta1, self.beta2), self.eps = lr, betas, eps
        size = sum(p[0].numel() for p in self.params)
        self.m = torch.zeros((runs, size), device=self.params[0].device)
        self.v = torch.zeros_like(self.m)
        self.t = torch.zeros((runs, 1), device=self.params[0].device)

    @torch.no_grad()
    def step(self, active: torch.Tensor) -> None:
        # One flat (runs, parameters) tensor, so each Adam operation is one kernel.
        on = active[:, None]
        grad = torch.cat([p.grad.reshape(len(p), -1) for p in self.params], 1)
        self.t += on
        self.m = torch.where(on, self.beta1 * self.m + (1 - self.beta1) * grad, self.m)
        self.v = torch.where(on, self.beta2 * self.v + (1 - self.beta2) * grad * grad, self.v)
        t = self.t.clamp(min=1)
        m_hat = self.m / (1 - self.beta1 ** t)
        v_hat = self.v / (1 - self.beta2 ** t)
        update = torch.where(on, self.lr * m_hat / (v_hat.sqrt() + self.eps), 0.0)
        offset = 0
        for p in self.params:
            size = p[0].numel()
            p.sub_(update[:, offset:offset + size].view_as(p))
            offset += size


def copy_where(target: nn.Module, source: nn.Module, runs: torch.Tensor) -> None:
    """Copy ``source``'s parameters into ``target`` for the runs where ``runs`` is true."""
    with torch.no_grad():
        for t, s in zip(target.parameters(), source.parameters()):
            t.copy_(torch.where(runs.view((-1,) + (1,) * (t.dim() - 1)), s, t))
