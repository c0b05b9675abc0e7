"""Reacher with the accuracy in the goal (thesis §3.3.1, eq. 3.4), on MuJoCo.

The physics is gymnasium's ``Reacher-v5`` model (the XML of the gym Reacher the
thesis used): a two-joint arm whose fingertip must reach a target drawn
uniformly on the disk of radius 0.2. The goal adds the accuracy ε: the reward
is 0 when the fingertip is strictly within ε of the target (success, terminal)
and −1 otherwise; episodes are truncated after 50 steps.

Two faces of the same dynamics:

- :class:`ReacherAccuracyEnv`, a registered gymnasium environment
  (``devrl/ReacherAccuracy-v0``);
- :class:`BatchedReacher`, many simulations of the same model stepped by
  ``mujoco.batch.Batch`` (MuJoCo's own thread pool, no Python loop over
  simulations), used for training.
"""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.envs.mujoco.reacher_v5 import ReacherEnv
from mujoco.batch import Batch

from devrl.runs.validation import check_float, check_int

#: The accuracies of the thesis (§3.3.2).
EPSILONS = (0.02, 0.03, 0.04, 0.05)
TARGET_RADIUS = 0.2
EPISODE_STEPS = 50
QPOS_NOISE, QVEL_NOISE = 0.1, 0.005
OBS_SIZE = 11


def sample_initial_state(rng: np.random.Generator, init_qpos, init_qvel):
    """A draw (qpos, qvel) of Reacher-v5's reset distribution, drawn in its order.

    Arm qpos U(±0.1), a target uniform on the disk of radius 0.2 (rejection from the square),
    arm qvel U(±0.005), target at rest."""
    qpos = rng.uniform(-QPOS_NOISE, QPOS_NOISE, size=len(init_qpos)) + init_qpos
    while True:
        goal = rng.uniform(-TARGET_RADIUS, TARGET_RADIUS, size=2)
        if np.linalg.norm(goal) < TARGET_RADIUS:
            break
    qpos[-2:] = goal
    qvel = init_qvel + rng.uniform(-QVEL_NOISE, QVEL_NOISE, size=len(init_qvel))
    qvel[-2:] = 0
    return qpos, qvel


def initial_states(rng: np.random.Generator, count: int, init_qpos, init_qvel):
    """``count`` draws (qpos, qvel), each (count, 4), of :func:`sample_initial_state`'s distribution.

    Vectorised: the same distribution, drawn in another order."""
    qpos = rng.uniform(-QPOS_NOISE, QPOS_NOISE, size=(count, len(init_qpos))) + init_qpos
    goals = np.empty((0, 2))
    while len(goals) < count:
        candidates = rng.uniform(-TARGET_RADIUS, TARGET_RADIUS, size=(2 * count, 2))
        goals = np.vstack([goals, candidates[np.linalg.norm(candidates, axis=1) < TARGET_RADIUS]])
    qpos[:, -2:] = goals[:count]
    qvel = init_qvel + rng.uniform(-QVEL_NOISE, QVEL_NOISE, size=(count, len(init_qvel)))
    qvel[:, -2:] = 0
    return qpos, qvel


def agent_input(qpos, qvel, fingertip, epsilon) -> np.ndarray:
    """The 11 raw inputs of the original code, along the last axis.

    In order: cos θ1, cos θ2, sin θ1, sin θ2, θ̇1, θ̇2, fingertip x, y, target x, y, ε."""
    qpos, qvel, fingertip = np.asarray(qpos), np.asarray(qvel), np.asarray(fingertip)
    theta = qpos[..., :2]
    epsilon = np.broadcast_to(np.asarray(epsilon, dtype=float), theta.shape[:-1])
    return np.concatenate([np.cos(theta), np.sin(theta), qvel[..., :2], fingertip[..., :2],
                           qpos[..., 2:4], epsilon[..., None]], -1)


def reward_and_success(fingertip, target, epsilon):
    """Eq. 3.4: reward 0 and success when ‖fingertip − target‖ < ε (strict), else −1."""
    distance = np.linalg.norm(np.asarray(fingertip)[..., :2] - np.asarray(target)[..., :2], axis=-1)
    success = distance < epsilon
    return np.where(success, 0.0, -1.0), success


class ReacherAccuracyEnv(ReacherEnv):
    """Reacher-v5's arm and target with the ε-goal of §3.3.1.

    ``epsilon`` is fixed at construction or chosen per episode with
    ``reset(options={"epsilon": ε})``. Observation: :func:`agent_input`.
    """

    def __init__(self, epsilon: float = 0.02, **kwargs):
        super().__init__(**kwargs)
        self.epsilon = check_float("epsilon", epsilon, low=0.0)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_SIZE,), np.float64)

    def reset(self, *, seed=None, options=None):
        if options and "epsilon" in options:
            self.epsilon = check_float("epsilon", options["epsilon"], low=0.0)
        return super().reset(seed=seed, options=options)

    def reset_model(self):
        self.set_state(*sample_initial_state(self.np_random, self.init_qpos, self.init_qvel))
        return self._get_obs()

    def _get_obs(self):
        return agent_input(self.data.qpos, self.data.qvel, self.get_body_com("fingertip"),
                           self.epsilon)

    def step(self, action):
        self.do_simulation(action, self.frame_skip)
        fingertip, target = self.get_body_com("fingertip"), self.get_body_com("target")
        reward, success = reward_and_success(fingertip, target, self.epsilon)
        distance = float(np.linalg.norm((fingertip - target)[:2]))
        return self._get_obs(), float(reward), bool(success), False, {"distance": distance}


gym.register(id="devrl/ReacherAccuracy-v0",
             entry_point="devrl.abcl.environment:ReacherAccuracyEnv",
             max_episode_steps=EPISODE_STEPS)


class BatchedReacher:
    """``n`` Reacher simulations on one MuJoCo model, stepped together.

    ``nthread`` = 1 by default: a Reacher step is tiny, and MuJoCo's own
    threads (0 = all CPUs) would compete with PyTorch's for the same cores.
    ``reset(ids, qpos, qvel)`` puts the listed simulations in given states (e.g.
    from :func:`sample_initial_state` or :func:`initial_states`); ``step(actions)``
    applies (n, 2) controls for ``frame_skip`` substeps in every simulation.
    """

    def __init__(self, n: int, frame_skip: int = 2, nthread: int = 1):
        check_int("n", n, low=1)
        reference = ReacherEnv()  # the model and its initial state, from gymnasium's XML
        self.model = reference.model
        self.init_qpos, self.init_qvel = reference.init_qpos.copy(), reference.init_qvel.copy()
        self.frame_skip = check_int("frame_skip", frame_skip, low=1)
        self.batch = Batch(self.model, nsim=n, nthread=nthread)
        self.qpos, self.qvel = self.batch.bind("qpos"), self.batch.bind("qvel")
        self.ctrl = self.batch.bind("ctrl")
        self.xpos = self.batch.bind("xpos")
        self.fingertip_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "fingertip")
        self.target_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "target")
        self.n = n
        # What state_dict needs to rebuild the outputs of the last step (see there).
        self._before, self._actions = self.batch.state.copy(), np.zeros((n, 2))
        self._reset = np.ones(n, dtype=bool)

    @property
    def fingertip(self) -> np.ndarray:
        return self.xpos[:, self.fingertip_id, :2].copy()

    @property
    def target(self) -> np.ndarray:
        return self.xpos[:, self.target_id, :2].copy()

    def reset(self, ids, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Put simulations ``ids`` in the given states (rows of ``qpos``, ``qvel``)."""
        ids = np.asarray(ids, dtype=int)
        self.qpos[ids], self.qvel[ids] = qpos, qvel
        self.ctrl[ids] = 0.0
        self.batch.forward(ids)
        self._reset[ids] = True

    def step(self, actions: np.ndarray) -> None:
        """Apply (n, 2) controls (MuJoCo clamps them to [-1, 1]) for ``frame_skip`` substeps."""
        self._before[:], self._actions[:] = self.batch.state, actions
        self._reset[:] = False
        self.ctrl[:] = actions
        self.batch.step(nstep=self.frame_skip)

    def state_dict(self) -> dict:
        """Everything :meth:`load_state_dict` needs to continue these simulations bit for bit.

        The positions MuJoCo reports after a step are those of its last substep's
        start (as with gymnasium's ``get_body_com``), which the state alone does
        not give back: it keeps the state before the last step and its
        controls, to replay it, and the simulations reset since.
        """
        return {"before": self._before.copy(), "actions": self._actions.copy(),
                "state": self.batch.state.copy(), "reset": self._reset.copy()}

    def load_state_dict(self, snapshot: dict) -> None:
        """Put the simulations back where :meth:`state_dict` found them."""
        self.batch.state[:] = snapshot["before"]
        self.step(snapshot["actions"])
        ids = np.flatnonzero(snapshot["reset"])
        self.batch.state[ids] = snapshot["state"][ids]
        self.batch.forward(ids)
        self._reset[:] = snapshot["reset"]
        if not np.array_equal(self.batch.state, snapshot["state"]):
            raise RuntimeError("the restored simulations differ from the snapshot")

    def observe(self, epsilon) -> np.ndarray:
        """(n, 11) agent inputs for each simulation's ε."""
        return agent_input(self.qpos, self.qvel, self.fingertip, epsilon)
