"""DDPG (thesis Algorithm 5) with the additions of §3.3.2, for R runs at once.

Actor 11 → 400 → 300 → 2 (tanh); critic: state → 400, action joined at the
second layer, → 300 → 1. Hidden layers He-uniform, output layers U(±3e-3),
biases 0 (original code). Gradient inverting (Hausknecht & Stone 2015) bounds
the actions; target clipping (Andrychowicz et al. 2017) bounds the critic's
targets to [−1/(1−γ), 0].
"""

from __future__ import annotations

import math

import torch
from torch import nn

from devrl.learning.nets import FlatParameters, uniform_

OUT_SCALE = 3e-3


def _layer(runs, fan_in, fan_out, generators, bound):
    weight = nn.Parameter(torch.empty(runs, fan_in, fan_out))
    uniform_(weight, -bound, bound, generators)
    return weight, nn.Parameter(torch.zeros(runs, 1, fan_out))


def _he(fan_in: int) -> float:
    return math.sqrt(6.0 / fan_in)


class BatchedActor(nn.Module):
    """R deterministic policies π(s) ∈ [-1, 1]^2."""

    def __init__(self, runs, generators, obs=11, hidden=(400, 300), actions=2):
        super().__init__()
        sizes = (obs, *hidden, actions)
        layers = [_layer(runs, i, o, generators, _he(i) if k < len(hidden) else OUT_SCALE)
                  for k, (i, o) in enumerate(zip(sizes[:-1], sizes[1:]))]
        self.weights = nn.ParameterList(w for w, _ in layers)
        self.biases = nn.ParameterList(b for _, b in layers)

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        """(R, N, obs) -> (R, N, actions)."""
        x = state
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(b, x, w)
            x = torch.relu(x) if k < len(self.weights) - 1 else torch.tanh(x)
        return x


class BatchedCritic(nn.Module):
    """R critics Q(s, a), the action entering at the second layer."""

    def __init__(self, runs, generators, obs=11, hidden=(400, 300), actions=2):
        super().__init__()
        first, second = hidden
        self.w1, self.b1 = _layer(runs, obs, first, generators, _he(obs))
        w2, self.b2 = _layer(runs, first + actions, second, generators, _he(first + actions))
        # The second layer's (first + actions) rows, kept as two matrices: the product
        # with [h, a] is then two products without a concatenated copy of h, and the
        # weight gradient's transposed input stays 400 wide (faster by
        # benchmarks/abcl_ddpg.py; same function and initialisation).
        self.w2_hidden = nn.Parameter(w2.detach()[:, :first].clone())
        self.w2_action = nn.Parameter(w2.detach()[:, first:].clone())
        self.w3, self.b3 = _layer(runs, second, 1, generators, OUT_SCALE)

    def forward(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """(R, N, obs), (R, N, actions) -> (R, N)."""
        h = torch.relu(torch.baddbmm(self.b1, state, self.w1))
        joined = torch.baddbmm(self.b2, action, self.w2_action)
        h = torch.relu(torch.baddbmm(joined, h, self.w2_hidden))
        # A one-column matrix product takes a batch-size-dependent kernel; a product
        # and sum per run gives the same bits whether a run is batched or alone.
        return (h * self.w3[:, None, :, 0]).sum(-1) + self.b3[:, :, 0]


def invert_gradients(grad: torch.Tensor, action: torch.Tensor, low=-1.0, high=1.0):
    """The gradient dQ/da inverted at the action bounds (Hausknecht & Stone's inverting gradients).

    It is scaled by (high − a)/(high − low) where it pushes a up (≥ 0), by (a − low)/(high − low)
    where it pushes a down, so actions approach the bounds ever more slowly."""
    width = high - low
    return torch.where(grad >= 0, grad * (high - action) / width, grad * (action - low) / width)


def clipped_target(reward, terminal, q_next, gamma: float, low: float, high: float = 0.0):
    """y = r + γ · clip(Q'(s', π'(s')), low, high), and y = r on terminal transitions."""
    return reward + gamma * (~terminal) * q_next.clamp(low, high)


def soft_update(target: FlatParameters, source: FlatParameters, tau: float) -> None:
    """θ' ← τ θ + (1 − τ) θ'."""
    with torch.no_grad():
        target.data.lerp_(source.data, tau)
