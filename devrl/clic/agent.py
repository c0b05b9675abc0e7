"""CLIC's learner: a gated multi-head double DQN with large-margin imitation, for R runs at once.

It follows thesis §4.4.1-4.4.3 (eqs. 4.1-4.3).

The Q-network has two hidden layers of ReLU (32 × 32 in the thesis, §4.4.5;
400 × 300 in the original code's ``--layers``) and one head of 5 actions per
object; the pursued object selects the head (the gated architecture of §4.4.2).
"""

from __future__ import annotations

import torch

from devrl.clic.environment import N_ACTIONS
from devrl.clic.layouts import GRID_SIZE
from devrl.learning.nets import BatchedMLP, uniform_

#: The thesis' hidden layers (§4.4.5).
HIDDEN = (32, 32)


#: The bound of the original code's output biases, U(±3e-4) (its Keras layers).
CODE_BIAS = 3e-4


def q_network(runs: int, n_objects: int, generators, hidden=HIDDEN, biased=None) -> BatchedMLP:
    """R Q-networks: 2 + n inputs -> ``hidden`` ReLU layers -> n heads × 5 actions.

    Output biases start at 0, or U(±3e-4) for the runs ``biased`` names (drawn
    after the weights, from each run's generator)."""
    network = BatchedMLP(runs, (2 + n_objects, *hidden, n_objects * N_ACTIONS), generators)
    for r, generator in enumerate(generators):
        if biased is not None and biased[r]:
            uniform_(network.biases[-1][r:r + 1], -CODE_BIAS, CODE_BIAS, [generator])
    return network


def agent_inputs(raw: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
    """The agent's 2 + n inputs (original code) from raw states (R, N, 2 + n).

    The inputs are (x − 5) / 5, (y − 5) / 5 and o_i / l_i, with ``lengths`` (R, n)."""
    centre = (GRID_SIZE - 1) / 2
    raw = raw.float()
    return torch.cat([(raw[..., :2] - centre) / centre, raw[..., 2:] / lengths[:, None, :]], -1)


def head_values(q: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
    """Q-values of each input's pursued head: (R, N, n·5) and goal (R, N) -> (R, N, 5)."""
    q = q.view(*q.shape[:-1], -1, N_ACTIONS)
    return q.gather(-2, goal[..., None, None].expand(*goal.shape, 1, N_ACTIONS)).squeeze(-2)


def object_reward(next_objects: torch.Tensor, lengths: torch.Tensor, goal: torch.Tensor,
                  reward_success: torch.Tensor, reward_failure: torch.Tensor):
    """Eq. 4.1 with one-hot w^i and g = l_i: success when o_i' = l_i (terminal).

    ``next_objects`` (R, N, n), ``lengths`` (R, n), ``goal`` (R, N); rewards per
    run (0 / -1 in the thesis). Returns (reward, terminal), each (R, N).
    """
    state = next_objects.gather(-1, goal[..., None]).squeeze(-1)
    length = lengths.gather(-1, goal)
    success = state >= length
    reward = torch.where(success, reward_success[:, None], reward_failure[:, None])
    return reward, success


def double_dqn_target(reward, terminal, q_next_online, q_next_target, gamma, low, high):
    """Eq. 4.2's double-DQN target r + γ Q̃(s', argmax_a Q(s', a)), clipped to [low, high].

    The target is bootstrapped unless terminal; the clip is [-1/(1-γ), 0] in the original code.

    ``q_next_*``: (R, N, A); ``reward``, ``terminal``: (R, N); ``gamma``,
    ``low``, ``high``: per run (R,).
    """
    best = q_next_online.argmax(-1, keepdim=True)
    bootstrap = q_next_target.gather(-1, best).squeeze(-1)
    target = reward + gamma[:, None] * (~terminal) * bootstrap
    return torch.minimum(torch.maximum(target, low[:, None]), high[:, None])


def margin_loss(q: torch.Tensor, expert_action: torch.Tensor, margin: float) -> torch.Tensor:
    """Eq. 4.3's large-margin loss max_a [Q(s_B, a) + l(a_B, a)] − Q(s_B, a_B).

    Here l = margin for a ≠ a_B and 0 for a = a_B. ``q``: (..., A), ``expert_action``: (...)."""
    penalty = torch.full_like(q, margin).scatter(-1, expert_action[..., None], 0.0)
    expert = q.gather(-1, expert_action[..., None]).squeeze(-1)
    return (q + penalty).amax(-1) - expert
