"""Bob, the second agent, and the demonstrations CLIC draws from him (§4.3.2, §4.4.3).

Bob walks to the next cell of his chosen object's list, choosing at random
between the x and y moves that reduce the distance, and ACTs there, until the
object reaches its last state (original code). Sticky actions apply to him
too; the action CLIC observes is Bob's intended one. Each transition of a
trajectory is labelled, in hindsight, with every object that reaches its last
state at or after that step in the same trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from devrl.clic.environment import ACT, DOWN, LEFT, RIGHT, UP, BatchedGrid
from devrl.learning.sampling import categorical

#: Competence below which a teaching Bob keeps demonstrating an object (§4.5.2).
TEACHING_THRESHOLD = 0.9


def bob_actions(grid: BatchedGrid, target: torch.Tensor, u_move: torch.Tensor) -> torch.Tensor:
    """Bob's intended action in every copy of ``grid``, aiming at object ``target``."""
    rows = torch.arange(grid.batch, device=grid.device)
    cell = grid.cells[rows, target, grid.objects[rows, target]]
    dx, dy = (cell - grid.position).unbind(-1)
    x_move = torch.where(dx > 0, RIGHT, LEFT)
    y_move = torch.where(dy > 0, UP, DOWN)
    choose_x = (dx != 0) & ((dy == 0) | (u_move < 0.5))
    move = torch.where(choose_x, x_move, y_move)
    return torch.where((dx == 0) & (dy == 0), torch.full_like(move, ACT), move)


def choose_objects(mode: torch.Tensor, allowed: torch.Tensor, competence: torch.Tensor,
                   u: torch.Tensor) -> torch.Tensor:
    """The object each run's Bob demonstrates this phase.

    ``mode`` per run: 0 random over ``allowed`` objects; 1 teaching: the first
    object (in order) whose learner competence is ≤ 0.9, random once all exceed it.
    """
    random_choice = categorical(allowed.float(), u)
    below = competence <= TEACHING_THRESHOLD
    first_below = below.float().argmax(-1)
    teaching = torch.where(below.any(-1), first_below, random_choice)
    return torch.where(mode == 1, teaching, random_choice)


@dataclass
class Demonstrations:
    """Labelled demonstration transitions, one row per (transition, object) pair."""

    run: torch.Tensor  # (M,) run each transition belongs to
    state: torch.Tensor  # (M, 2 + n) raw (x, y, o_1..o_n) before
    action: torch.Tensor  # (M,) Bob's intended action
    next_state: torch.Tensor  # (M, 2 + n)
    goal: torch.Tensor  # (M,) object the transition is labelled with


def demonstrate(layouts, target: torch.Tensor, active: torch.Tensor, u: torch.Tensor,
                device) -> Demonstrations:
    """Bob's trajectories on fresh copies of each run's environment.

    ``target`` (R,): the object of each run; ``active`` (R,): runs with a Bob;
    ``u`` (R, D, T, 2): uniforms for sticky actions and move choices of D
    trajectories of at most T steps each.
    """
    runs, demos, horizon = u.shape[:3]
    grid = BatchedGrid([layout for layout in layouts for _ in range(demos)], "bob", device)
    goal = target.repeat_interleave(demos)
    alive = active.repeat_interleave(demos).clone()
    rows = torch.arange(grid.batch, device=device)
    u = u.reshape(grid.batch, horizon, 2)
    states, actions, alives = [], [], []
    for t in range(horizon):
        states.append(torch.cat([grid.position, grid.objects], 1))
        action = bob_actions(grid, goal, u[:, t, 1])
        grid.step(action, u[:, t, 0])
        actions.append(action)
        alives.append(alive.clone())
        alive &= grid.objects[rows, goal] < grid.lengths[rows, goal]
        if not alive.any():
            break
    states.append(torch.cat([grid.position, grid.objects], 1))
    return _label(torch.stack(states), torch.stack(actions), torch.stack(alives),
                  grid.lengths, demos)


def _label(states, actions, alive, lengths, demos) -> Demonstrations:
    """Hindsight labels: transition t gets object j if j completes at some t_j ≥ t."""
    before, after = states[:-1, :, 2:], states[1:, :, 2:]
    completes = (after == lengths) & (before < lengths) & alive[..., None]
    steps = len(actions)
    time = torch.arange(steps, device=states.device)[:, None, None]
    completion = torch.where(completes, time, steps).amin(0)  # (B, n), steps if never
    label = alive[..., None] & (time <= completion) & completes.any(0)
    t, b, j = label.nonzero(as_tuple=True)
    return Demonstrations(run=torch.div(b, demos, rounding_mode="floor"), state=states[t, b],
                          action=actions[t, b], next_state=states[t + 1, b], goal=j)
