"""The grid of objects (thesis §4.3.1, §4.3.3), in two faces with the same dynamics.

- :class:`ClicEnv`: a gymnasium environment, one actor, plain Python; the
  readable reference and the face for people who want to use the environment.
- :class:`BatchedGrid`: the same rules on tensors with a leading run axis, used
  for training every run of every configuration at once.

Rules (from the original code where the thesis is silent): five actions, moves
off the grid do nothing, one ACT advances every object whose next cell is the
actor's cell and which the actor may advance (the learner only controllable
objects, Bob all of them). With probability 0.25 the previous *intended* action
is executed instead of the new one, never on the first step after a reset
(sticky actions, Machado et al. 2018).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch

from devrl.clic.layouts import GRID_SIZE, START, get_layout
from devrl.runs.validation import check_choice, check_float, check_int

UP, DOWN, LEFT, RIGHT, ACT = range(5)
N_ACTIONS = 5
MOVES = ((0, 1), (0, -1), (-1, 0), (1, 0), (0, 0))  # (dx, dy) of each action
STICKY = 0.25
ACTORS = ("learner", "bob")


class ClicEnv(gym.Env):
    """One actor in an environment instance of Chapter 4.

    Observation: ``(x, y, o_1, ..., o_n)`` as integers. Without a ``goal`` the
    environment is reward-free (reward 0, never terminates), as the thesis'
    setting; with ``goal=i`` it gives the reward of eq. 4.1 for object i
    (0 when ``o_i = l_i``, terminal, else -1).
    """

    metadata = {"render_modes": []}

    def __init__(self, layout: str = "E6", actor: str = "learner", goal: int | None = None,
                 sticky: float = STICKY):
        self.layout = get_layout(layout)
        self.actor = check_choice("actor", actor, ACTORS)
        self.sticky = check_float("sticky", sticky, low=0.0, high=1.0)
        n = len(self.layout.objects)
        self.goal = None if goal is None else check_int("goal", goal, low=0, high=n - 1)
        self.can_advance = (np.ones(n, bool) if actor == "bob"
                            else np.array(self.layout.controllable))
        self.observation_space = gym.spaces.MultiDiscrete(
            [GRID_SIZE, GRID_SIZE] + [length + 1 for length in self.layout.lengths])
        self.action_space = gym.spaces.Discrete(N_ACTIONS)

    def _obs(self):
        return np.array([*self.position, *self.objects], dtype=np.int64)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.position = list(START)
        self.objects = [0] * len(self.layout.objects)
        self.previous = None
        return self._obs(), {}

    def step(self, action):
        intended = int(action)
        executed = intended
        if self.previous is not None and self.np_random.random() < self.sticky:
            executed = self.previous
        self.previous = intended
        self._apply(executed)
        if self.goal is None:
            return self._obs(), 0.0, False, False, {"executed": executed}
        done = self.objects[self.goal] == self.layout.lengths[self.goal]
        return self._obs(), 0.0 if done else -1.0, done, False, {"executed": executed}

    def _apply(self, action):
        dx, dy = MOVES[action]
        self.position = [min(max(self.position[0] + dx, 0), GRID_SIZE - 1),
                         min(max(self.position[1] + dy, 0), GRID_SIZE - 1)]
        if action != ACT:
            return
        for i, cells in enumerate(self.layout.objects):
            state = self.objects[i]
            if (self.can_advance[i] and state < len(cells)
                    and tuple(self.position) == cells[state]):
                self.objects[i] = state + 1


gym.register(id="devrl/Clic-v0", entry_point="devrl.clic.environment:ClicEnv",
             max_episode_steps=200)


class BatchedGrid:
    """Many independent copies of environment instances, stepped as tensors.

    Every copy ``b`` has its own object lists (padded), lengths and
    advanceable-object mask, so copies of E6, E1 and Eh step together.
    State: ``position`` (B, 2), ``objects`` (B, n), ``previous`` (B,) intended
    action (-1 right after a reset).
    """

    def __init__(self, layouts, actor: str, device="cpu"):
        check_choice("actor", actor, ACTORS)
        layouts = [get_layout(name) if isinstance(name, str) else name for name in layouts]
        n = len(layouts[0].objects)
        max_len = max(max(layout.lengths) for layout in layouts)
        cells = torch.full((len(layouts), n, max_len + 1, 2), -1, dtype=torch.long)
        for b, layout in enumerate(layouts):
            for i, object_cells in enumerate(layout.objects):
                cells[b, i, :len(object_cells)] = torch.tensor(object_cells)
        self.device = torch.device(device)
        self.cells = cells.to(self.device)  # (B, n, max_len + 1, 2), -1 past the end
        self.lengths = torch.tensor([layout.lengths for layout in layouts], device=self.device)
        self.can_advance = (torch.ones_like(self.lengths, dtype=torch.bool) if actor == "bob"
                            else torch.tensor([layout.controllable for layout in layouts],
                                              device=self.device))
        self.moves = torch.tensor(MOVES, device=self.device)
        self.batch, self.n_objects = len(layouts), n
        self.position = torch.empty((self.batch, 2), dtype=torch.long, device=self.device)
        self.objects = torch.empty((self.batch, n), dtype=torch.long, device=self.device)
        self.previous = torch.empty(self.batch, dtype=torch.long, device=self.device)
        self.reset(torch.ones(self.batch, dtype=torch.bool, device=self.device))

    def reset(self, mask: torch.Tensor) -> None:
        """Put the copies where ``mask`` is true back in the start state."""
        self.position[mask] = torch.tensor(START, device=self.device)
        self.objects[mask] = 0
        self.previous[mask] = -1

    def step(self, intended: torch.Tensor, u_sticky: torch.Tensor) -> torch.Tensor:
        """The executed actions, after stepping every copy with its intended action.

        ``u_sticky`` (B,) uniforms decide sticky repeats."""
        sticky = (self.previous >= 0) & (u_sticky < STICKY)
        executed = torch.where(sticky, self.previous, intended)
        self.previous = intended.clone()
        self.position = (self.position + self.moves[executed]).clamp(0, GRID_SIZE - 1)
        next_cell = self.cells.gather(2, self.objects[:, :, None, None].expand(-1, -1, 1, 2))
        on_next = (next_cell[:, :, 0] == self.position[:, None]).all(-1)
        advance = on_next & self.can_advance & (executed == ACT)[:, None]
        self.objects = self.objects + advance.long()
        return executed
