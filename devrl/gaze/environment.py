"""The pick-and-place grid with gaze of Chapter 2 (thesis §2.3, §2.4.1).

A 5×5 grid with an infinite red block source at (4,4), a blue one at (0,0), a red
box at (0,4) and a blue box at (4,0) (original code, ``InfiniteBlocks``). The
agent must coordinate attention and action: it moves only towards where it
looks, and it picks or puts only where it looks (its own cell). Everything is
deterministic (the thesis; the code's 0.8 success probability is not used).
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from devrl.runs.validation import check_choice, check_int

SIZE = 5
START = (2, 2)
RED_BOX, BLUE_BOX, RED_SOURCE, BLUE_SOURCE = (0, 4), (4, 0), (4, 4), (0, 0)
OBJECTS = (RED_BOX, BLUE_BOX, RED_SOURCE, BLUE_SOURCE)
(NORTH, SOUTH, EAST, WEST, LOOK_RED_BOX, LOOK_BLUE_BOX, LOOK_BLUE_SOURCE, LOOK_RED_SOURCE,
 PICK, PUT) = range(10)
N_ACTIONS = 10
LOOK_TARGETS = {LOOK_RED_BOX: RED_BOX, LOOK_BLUE_BOX: BLUE_BOX,
                LOOK_BLUE_SOURCE: BLUE_SOURCE, LOOK_RED_SOURCE: RED_SOURCE}
TASKS = ("ANY", "MATCHING", "OPPOSITE")
REWARD = 100.0
#: The 14 state features (original code): agent, hand, gaze, then the four objects.
FEATURES = ("agent_x", "agent_y", "red_held", "blue_held", "gaze_x", "gaze_y",
            "red_box_x", "red_box_y", "blue_box_x", "blue_box_y",
            "red_source_x", "red_source_y", "blue_source_x", "blue_source_y")
LOW = np.zeros(len(FEATURES), dtype=np.int64)
HIGH = np.array([SIZE - 1, SIZE - 1, 1, 1, SIZE - 1, SIZE - 1] + [SIZE - 1] * 8, dtype=np.int64)


def initial_state() -> tuple[int, ...]:
    """Agent at the centre looking at its own cell, empty hand (code, ``newExplore``)."""
    return (*START, 0, 0, *START, *RED_BOX, *BLUE_BOX, *RED_SOURCE, *BLUE_SOURCE)


@dataclass(frozen=True)
class Placement:
    """What a successful PUT did: the block's and the box's colours."""

    block: str
    box: str

    def counts_for(self, task: str) -> bool:
        """Whether the placement is correct (rewarded) under ``task``."""
        if task == "ANY":
            return True
        return (self.block == self.box) == (task == "MATCHING")


def step(state: tuple[int, ...], action: int) -> tuple[tuple[int, ...], Placement | None]:
    """The deterministic transition: the next state and the placement a PUT made.

    A move succeeds only towards the gaze (NORTH needs gaze y > agent y, ...) and
    not into a wall; LOOK always succeeds; PICK needs an empty hand, a source
    under the agent and the gaze on the agent's cell; PUT needs a held block, a
    box under the agent and the gaze on it. A failed action changes nothing.
    """
    x, y, red, blue, gx, gy = state[:6]
    rest = state[6:]
    here, gaze = (x, y), (gx, gy)
    if action in (NORTH, SOUTH, EAST, WEST):
        dx, dy = {NORTH: (0, 1), SOUTH: (0, -1), EAST: (1, 0), WEST: (-1, 0)}[action]
        towards = (dx and np.sign(gx - x) == dx) or (dy and np.sign(gy - y) == dy)
        if towards and 0 <= x + dx < SIZE and 0 <= y + dy < SIZE:
            return (x + dx, y + dy, red, blue, gx, gy, *rest), None
        return state, None
    if action in LOOK_TARGETS:
        return (x, y, red, blue, *LOOK_TARGETS[action], *rest), None
    if gaze != here:
        return state, None
    if action == PICK and not (red or blue) and here in (RED_SOURCE, BLUE_SOURCE):
        return (x, y, int(here == RED_SOURCE), int(here == BLUE_SOURCE), gx, gy, *rest), None
    if action == PUT and (red or blue) and here in (RED_BOX, BLUE_BOX):
        placement = Placement("red" if red else "blue", "red" if here == RED_BOX else "blue")
        return (x, y, 0, 0, gx, gy, *rest), placement
    return state, None


class Tutor:
    """The tutor's gaze (§2.3): a random source until the agent picks a block, then a box.

    The box is random for ANY, the rewarded colour otherwise, until the agent puts the block.

    ``retarget``: when the task changes while the agent holds a block (Figure
    2.7's switch), the tutor looks at the box the new task rewards (§2.4.3: "the
    policy of the tutor is adapted to each task at hand, so that it picks boxes
    of the right color to look at"); ``False`` keeps the old task's box until the
    block is put (the original code's tutor is not used, see the spec).
    """

    def __init__(self, rng: np.random.Generator, retarget: bool = True):
        self.rng, self.retarget = rng, retarget
        self.gaze: tuple[int, int] | None = None
        self.holding: str | None = None
        self.task: str | None = None

    def look(self, state, task: str) -> tuple[int, int]:
        """The tutor's gaze for the agent's current state."""
        red, blue = state[2], state[3]
        holding = "red" if red else "blue" if blue else None
        new_task = self.retarget and holding is not None and task != self.task
        if holding != self.holding or self.gaze is None or new_task:
            self.holding, self.task = holding, task
            self.gaze = self._choose(holding, task)
        assert self.gaze is not None, "chosen above when None"
        return self.gaze

    def _choose(self, holding, task):
        if holding is None:
            return (RED_SOURCE, BLUE_SOURCE)[self.rng.integers(2)]
        if task == "ANY":
            return (RED_BOX, BLUE_BOX)[self.rng.integers(2)]
        same = RED_BOX if holding == "red" else BLUE_BOX
        other = BLUE_BOX if holding == "red" else RED_BOX
        return same if task == "MATCHING" else other


class GazeEnv(gym.Env):
    """The grid as a gymnasium environment (non-episodic: it never terminates).

    ``task`` is rewarded (100 per correct PUT) until step ``switch_step``, then
    ``second_task`` (Figure 2.7's MATCHING → OPPOSITE). ``info`` carries the
    tutor's gaze, the placement and the running counts of correct and wrong
    placements.
    """

    metadata = {"render_modes": []}

    def __init__(self, task: str = "ANY", second_task: str | None = None,
                 switch_step: int | None = None, tutor_retarget: bool = True):
        self.task = check_choice("task", task, TASKS)
        self.second_task = None if second_task is None else check_choice(
            "second_task", second_task, TASKS)
        self.switch_step = None if switch_step is None else check_int("switch_step", switch_step,
                                                                      low=0)
        self.tutor_retarget = bool(tutor_retarget)
        self.observation_space = gym.spaces.MultiDiscrete(HIGH + 1)
        self.action_space = gym.spaces.Discrete(N_ACTIONS)

    def current_task(self) -> str:
        if self.switch_step is not None and self.steps >= self.switch_step:
            return self.second_task or self.task
        return self.task

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state, self.steps = initial_state(), 0
        self.tutor = Tutor(self.np_random, self.tutor_retarget)
        self.correct = self.wrong = 0
        return np.array(self.state), {"tutor_gaze": self.tutor.look(self.state, self.task)}

    def step(self, action):
        task = self.current_task()
        self.state, placement = step(self.state, int(action))
        reward = 0.0
        if placement is not None:
            if placement.counts_for(task):
                self.correct += 1
                reward = REWARD
            else:
                self.wrong += 1
        self.steps += 1
        info = {"tutor_gaze": self.tutor.look(self.state, self.current_task()),
                "placement": placement, "correct": self.correct, "wrong": self.wrong}
        return np.array(self.state), reward, False, False, info


gym.register(id="devrl/Gaze-v0", entry_point="devrl.gaze.environment:GazeEnv")
