"""TEXPLORE-VANIR guided by gaze following (thesis Algorithm 3), many trials at once.

At each real step every trial plans on its own learnt model with the reward of
eq. 2.8, R = r_pred + ν N(s, a, V) + μ J(s, σ_obs), takes the greedy action
(ties at random), observes the next state, the environment reward and the
tutor's new gaze σ, trains its predictors, adds (s, a) to V and sets
σ_obs ← σ. Reward-free trials (§2.4) train no reward model (r_pred = 0); the
environment reward is still recorded for evaluation. The trials share the
state space and the planner; models, tutors and generators are per trial.
"""

from __future__ import annotations

import numpy as np

from devrl.gaze.environment import HIGH, LOW, N_ACTIONS, REWARD, Tutor, initial_state, step
from devrl.gaze.model import VARIABLE, FactoredModel, StateSpace
from devrl.gaze.planning import TERMS, UCT, ValueIteration, greedy
from devrl.learning.batching import shared_settings
from devrl.runs import progress
from devrl.runs.seeding import run_generators

SHARED = ("steps", "planner", "rollouts", "depth", "gamma", "lam", "tolerance", "sweeps",
          "trees", "share", "skip")
PLACEMENT_NONE, PLACEMENT_CORRECT, PLACEMENT_WRONG = 0, 1, 2


def novelty_update(novelty: np.ndarray, space: StateSpace, state, action: int) -> None:
    """Update N(·, action, V) in place on the (pairs,) table after adding (state, action) to V.

    N is the min over visited states of the range-scaled L1 distance / 14 (the object features
    never differ, so only the variable ones count)."""
    span = (HIGH - LOW).astype(float)
    variable = list(VARIABLE)
    distance = (np.abs(space.states[:, variable] - np.asarray(state)[variable]) / span[variable]).sum(1)
    rows = slice(action, None, N_ACTIONS)
    novelty[rows] = np.minimum(novelty[rows], distance / len(span))


class Rewards:
    """The reward of eq. 2.8, R = r_pred + ν N(s, a, V) + μ J(s, σ_obs), term by term.

    The terms are computed only for the pairs a planner asks about."""

    def __init__(self, predicted, novelty, nu, mu, gaze_obs, pair_gaze):
        self.predicted, self.novelty, self.nu, self.mu = predicted, novelty, nu, mu
        self.gaze_obs, self.pair_gaze = gaze_obs, pair_gaze

    def of(self, t: int, pairs) -> np.ndarray:
        """(pairs, terms) for trial t."""
        looking = (self.pair_gaze[pairs] == self.gaze_obs[t]).all(-1)
        return np.stack([self.predicted[t][pairs], self.nu[t] * self.novelty[t, pairs],
                         self.mu[t] * looking], -1)

    def at(self, pairs) -> np.ndarray:
        """(trials, terms): trial t's terms at its pair ``pairs[t]``."""
        trials = np.arange(len(pairs))
        looking = (self.pair_gaze[pairs] == self.gaze_obs).all(-1)
        predicted = np.array([p[pair] for p, pair in zip(self.predicted, pairs)])
        return np.stack([predicted, self.nu * self.novelty[trials, pairs], self.mu * looking], -1)


class GazeTrials:
    """The state of R trials of TEXPLORE-VANIR with the gaze bonus."""

    def __init__(self, specs, space: StateSpace | None = None):
        self.configs = [config for config, _ in specs]
        self.s = shared_settings(self.configs, SHARED)
        self.space = space or StateSpace()
        self.R = len(specs)
        self.rngs = [run_generators(c["root_seed"], [trial])[0] for c, trial in specs]
        self.models = [FactoredModel(self.space, g, c["learn_reward"], c["trees"], c["share"], c["skip"])
                       for c, g in zip(self.configs, self.rngs)]
        self.tutors = [Tutor(g, c["tutor_retarget"]) for c, g in zip(self.configs, self.rngs)]
        self.nu = np.array([c["nu"] for c in self.configs], dtype=float)
        self.mu = np.array([c["mu"] for c in self.configs], dtype=float)
        self.novelty = np.ones((self.R, self.space.n * N_ACTIONS))
        self.states = [initial_state()] * self.R
        self.gaze_obs = np.array([tutor.look(s, self._task(r, 0))
                                  for r, (tutor, s) in enumerate(zip(self.tutors, self.states))])
        self.planner = self._planner()
        self.pair_gaze = self.space.states[self.space.pair_state][:, 4:6]

    def _planner(self):
        s = self.s
        if s["planner"] == "vi":
            return ValueIteration(self.R, self.space, s["gamma"], s["tolerance"], s["sweeps"])
        # The environment's reward range, as TEXPLORE gives its planner: the same
        # for every trial, so a trial's plans do not depend on its batch.
        return UCT(self.R, self.space, self.rngs, s["rollouts"], s["depth"], s["gamma"], s["lam"],
                   reward_range=REWARD)

    def _task(self, r: int, k: int) -> str:
        c = self.configs[r]
        switched = c["switch_step"] is not None and k >= c["switch_step"]
        return c["second_task"] if switched else c["task"]

    def rewards(self) -> Rewards:
        """The three terms of eq. 2.8 at the current step, for every trial."""
        return Rewards([m.reward for m in self.models], self.novelty, self.nu, self.mu,
                       self.gaze_obs, self.pair_gaze)

    def run(self) -> list[dict[str, np.ndarray]]:
        """Each trial's per-step curves, every trial run to its last step.

        The progress is shown and reported by :func:`devrl.runs.progress.steps`. A watched
        trial's curves (config ``watch``, the animation's) also hold, per step, the state and
        the tutor's gaze it acts on: recording draws nothing, so its other curves are those
        of the same trial unwatched."""
        steps = self.s["steps"]
        logs = {"action": np.zeros((self.R, steps), np.int8),
                "reward": np.zeros((self.R, steps), np.float32),
                "placement": np.zeros((self.R, steps), np.int8),
                "q_terms": np.zeros((self.R, steps, len(TERMS)), np.float32)}
        watched = [r for r, c in enumerate(self.configs) if c.get("watch")]
        seen = {"state": np.zeros((self.R, steps, len(self.states[0])), np.int8),
                "tutor_gaze": np.zeros((self.R, steps, 2), np.int8)} if watched else {}
        for k in progress.steps(0, steps, self.R, f"TEXPLORE-VANIR ×{self.R}"):
            indices = [self.space.index(s) for s in self.states]
            q = self.planner.plan(self.models, self.rewards(), indices)
            for r in watched:
                seen["state"][r, k], seen["tutor_gaze"][r, k] = self.states[r], self.gaze_obs[r]
            for r in range(self.R):
                action = greedy(q[r].sum(-1), self.rngs[r])
                logs["action"][r, k] = action
                logs["q_terms"][r, k] = q[r, action]
                reward, placement = self._real_step(r, k, action)
                logs["reward"][r, k] = reward
                logs["placement"][r, k] = placement
        return [{name: values[r] for name, values in
                 (logs | seen if r in watched else logs).items()} for r in range(self.R)]

    def _real_step(self, r: int, k: int, action: int) -> tuple[float, int]:
        state, task = self.states[r], self._task(r, k)
        next_state, placement = step(state, action)
        correct = placement is not None and placement.counts_for(task)
        reward = REWARD if correct else 0.0
        self.gaze_obs[r] = self.tutors[r].look(next_state, self._task(r, k + 1))
        self.models[r].add(state, action, next_state, reward)
        novelty_update(self.novelty[r], self.space, state, action)
        self.states[r] = next_state
        if placement is None:
            return reward, PLACEMENT_NONE
        return reward, PLACEMENT_CORRECT if correct else PLACEMENT_WRONG
