"""DDPG with an accuracy curriculum (thesis §3.3.2) for many runs at once.

Runs may differ in strategy (baseline, RANDOM-ε, ACTIVE-ε) and curriculum
parameters; they share shapes and schedule. Each run draws every random number
from its own generator in an order fixed by the step count, and its optimisers
keep their own step counts, so batching changes speed, never results.
"""

from __future__ import annotations

import numpy as np
import torch

from devrl.abcl.agent import BatchedActor, BatchedCritic, clipped_target, invert_gradients, soft_update
from devrl.abcl.curriculum import competence_progress, strategy_probabilities
from devrl.abcl.environment import BatchedReacher, initial_states, reward_and_success
from devrl.abcl.settings import AbclSettings
from devrl.learning.batching import shared_settings
from devrl.learning.nets import BatchedAdam, FlatParameters, copy_where, flush_subnormals
from devrl.learning.replay import GroupedRing
from devrl.learning.settings import defaults
from devrl.learning.settings import late_setting as late_value
from devrl.runs.runner import Batch
from devrl.runs.seeding import run_generators, torch_seed

SHARED = ("steps", "log_every", "warmup", "batch", "replay", "episode_steps", "epsilons",
          "test_targets", "fixed_test_targets", "eval_episodes", "eval_epsilon", "actor_lr",
          "critic_lr", "actor_eps", "critic_eps", "tau", "n_cp", "gamma", "test_arms",
          "last_step_success")
BLOCK = 1000
#: The original code's Ornstein-Uhlenbeck noise (off by default): time step 0.01,
#: never reset between episodes.
OU_THETA, OU_SIGMA, OU_DT = 0.15, 0.3, 0.01
OBS, ACTIONS = 11, 2
#: The settings added after the committed runs (late), with their defaults
#: (:class:`devrl.abcl.settings.AbclSettings`).
LATE_SETTINGS = defaults(AbclSettings, late=True)


def late_setting(config: dict, key: str):
    """``config``'s value of a setting of :data:`LATE_SETTINGS`, its default if unnamed."""
    return late_value(config, AbclSettings, key)


class AbclBatch(Batch):
    """The state of R DDPG runs trained together on Reacher with ε-goals."""

    # Besides these, the networks are saved as their flat buffers and the training
    # simulations through their own state (parts); the test and evaluation
    # simulations are reset at every use.
    SAVED = ("rng", "replay", "ou", "tests", "test_states", "cp", "episode_counts", "logs",
             "t_episode", "eps_index", "done_steps", "u", "u_eps", "normal", "pool_qpos",
             "pool_qvel", "pool_next", "k_block")
    NAME = "DDPG"

    def __init__(self, specs, device="cpu"):
        self.configs = [config for config, _ in specs]
        self.s = shared_settings(self.configs, SHARED)
        self.bf16 = shared_settings(self.configs, ["precision"], LATE_SETTINGS)["precision"] == "bf16"
        flush_subnormals()
        self.device = torch.device(device)
        self.R = len(specs)
        self.rng = [run_generators(c["root_seed"], [run])[0] for c, run in specs]
        gens = [torch.Generator().manual_seed(torch_seed(c["root_seed"], run)) for c, run in specs]
        self.actor, self.critic = (BatchedActor(self.R, gens).to(self.device),
                                   BatchedCritic(self.R, gens).to(self.device))
        self.target_actor, self.target_critic = (BatchedActor(self.R, gens).to(self.device),
                                                 BatchedCritic(self.R, gens).to(self.device))
        self.flat = {name: FlatParameters(net) for name, net in (
            ("actor", self.actor), ("critic", self.critic), ("target_actor", self.target_actor),
            ("target_critic", self.target_critic))}
        copied = torch.tensor([late_setting(c, "target_start") == "copied" for c in self.configs],
                              device=self.device)
        for name in ("actor", "critic"):
            copy_where(self.flat[f"target_{name}"], self.flat[name], copied)
        self.replay_ends_excluded = torch.tensor(
            [late_setting(c, "replay_sampling") == "code" for c in self.configs], device=self.device)
        self.actor_adam = BatchedAdam(self.flat["actor"], self.s["actor_lr"], eps=self.s["actor_eps"])
        self.critic_adam = BatchedAdam(self.flat["critic"], self.s["critic_lr"],
                                       eps=self.s["critic_eps"])
        fields = {"obs": ((OBS,), torch.float32), "action": ((ACTIONS,), torch.float32),
                  "reward": ((), torch.float32), "next_obs": ((OBS,), torch.float32),
                  "terminal": ((), torch.bool)}
        self.replay = GroupedRing(self.R, min(self.s["replay"], self.s["steps"]), fields,
                                  self.device)
        self.eps_values = np.array(self.s["epsilons"])
        self.env = BatchedReacher(self.R)
        n_test, n_eval = self.s["test_targets"] * len(self.eps_values), self.s["eval_episodes"]
        self.test_env, self.eval_env = BatchedReacher(self.R * n_test), BatchedReacher(self.R * n_eval)
        self.noise = np.array([c["noise"] == "ou" for c in self.configs])
        self.actor_sums = torch.tensor([c["actor_grad"] == "sum" for c in self.configs],
                                       device=self.device)
        self.ou = np.zeros((self.R, ACTIONS))
        self.tests: list[np.ndarray] = []  # (R, 4) competences, one per test
        self.test_states = None  # the test's start states and targets, kept if fixed
        self.cp = competence_progress(np.zeros((self.R, 0, len(self.eps_values))), self.s["n_cp"])
        self.episode_counts = np.zeros((self.R, len(self.eps_values)))
        self.logs = {k: [] for k in ("success", "competence", "cp", "episodes")}
        self.t_episode = np.zeros(self.R, dtype=int)
        self.eps_index = np.zeros(self.R, dtype=int)
        self.done_steps = 0
        self._refill(0)
        self._start_episodes(np.arange(self.R), row=0)

    def _refill(self, k: int) -> None:
        """Each run's random numbers for the next block of steps, from its own generator."""
        steps = min(BLOCK, self.s["steps"] - k)
        blocks = [(g.random((steps, self.s["batch"]), dtype=np.float32),
                   g.random(steps + 1),
                   g.standard_normal((steps, ACTIONS)),
                   initial_states(g, steps + 1, self.env.init_qpos, self.env.init_qvel))
                  for g in self.rng]
        self.u = torch.from_numpy(np.stack([b[0] for b in blocks])).to(self.device)
        self.u_eps = np.stack([b[1] for b in blocks])  # row j: episode starts in step j - 1
        self.normal = np.stack([b[2] for b in blocks])
        self.pool_qpos = np.stack([b[3][0] for b in blocks])
        self.pool_qvel = np.stack([b[3][1] for b in blocks])
        self.pool_next = np.zeros(self.R, dtype=int)
        self.k_block = k

    def _start_episodes(self, ids: np.ndarray, row: int) -> None:
        """Draw ε by each run's strategy and reset the runs ``ids`` to their next pooled start state.

        Each run's ε is drawn with the uniform ``row`` of the block."""
        pool = self.pool_next[ids]
        self.env.reset(ids, self.pool_qpos[ids, pool], self.pool_qvel[ids, pool])
        self.pool_next[ids] += 1
        for run, u_run in zip(ids, self.u_eps[ids, row]):  # a few runs end an episode per step
            c = self.configs[run]
            p = strategy_probabilities(c["strategy"], self.cp[run], len(self.eps_values),
                                       c["beta"], c["mixing"])
            self.eps_index[run] = min(int(np.searchsorted(np.cumsum(p), u_run * p.sum(),
                                                         side="right")), len(p) - 1)
        self.episode_counts[ids, self.eps_index[ids]] += 1
        self.t_episode[ids] = 0

    def step(self, k: int) -> None:
        """Training step ``k``: act, then update once more than ``warmup`` transitions are stored."""
        if k > 0 and k % BLOCK == 0:
            self._refill(k)
        self.act(k - self.k_block)
        if self.replay.size[0] > self.s["warmup"]:  # the code: once more than 192 are stored
            self.update(self.u[:, k - self.k_block])

    def parts(self) -> dict:
        flat = {f"flat_{name}": part for name, part in self.flat.items()}
        return {**flat, "actor_adam": self.actor_adam, "critic_adam": self.critic_adam,
                "env": self.env}

    def _policy(self, actor, obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            x = torch.as_tensor(obs, dtype=torch.float32, device=self.device)
            return actor(x.view(self.R, -1, OBS)).view(obs.shape[:-1] + (ACTIONS,)).cpu().numpy()

    def act(self, j: int) -> None:
        """One environment step of every run (no exploration noise unless OU is on)."""
        epsilon = self.eps_values[self.eps_index]
        obs = self.env.observe(epsilon)
        action = self._policy(self.actor, obs)
        self.ou += OU_THETA * -self.ou * OU_DT + OU_SIGMA * np.sqrt(OU_DT) * self.normal[:, j]
        action = np.where(self.noise[:, None], np.clip(action + self.ou, -1, 1), action)
        self.env.step(action)
        reward, success = reward_and_success(self.env.fingertip, self.env.target, epsilon)
        next_obs = self.env.observe(epsilon)
        as_tensor = lambda x, dtype=torch.float32: torch.as_tensor(x, dtype=dtype, device=self.device)  # noqa: E731
        self.replay.add_all({"obs": as_tensor(obs), "action": as_tensor(action),
                             "reward": as_tensor(reward), "next_obs": as_tensor(next_obs),
                             "terminal": as_tensor(success, torch.bool)})
        self.t_episode += 1
        done = success | (self.t_episode >= self.s["episode_steps"])
        if done.any():
            self._start_episodes(np.flatnonzero(done), row=j + 1)

    def update(self, u: torch.Tensor) -> None:
        """One DDPG update per run: critic, actor, soft targets.

        The actor's gradients are inverted, and summed over the minibatch as the code does, or
        averaged (``actor_grad``)."""
        with torch.autocast(self.device.type, dtype=torch.bfloat16, enabled=self.bf16):
            self._update(u)

    def _update(self, u: torch.Tensor) -> None:
        b = self.replay.sample(torch.arange(self.R, device=self.device), u,
                               self.replay_ends_excluded)
        gamma = self.s["gamma"]
        with torch.no_grad():
            q_next = self.target_critic(b["next_obs"], self.target_actor(b["next_obs"]))
            y = clipped_target(b["reward"], b["terminal"], q_next, gamma, -1.0 / (1.0 - gamma))
        active = torch.ones(self.R, dtype=torch.bool, device=self.device)
        critic_loss = ((self.critic(b["obs"], b["action"]) - y) ** 2).mean(-1).sum()
        self.flat["critic"].zero_grad()
        critic_loss.backward()
        self.critic_adam.step(active)
        action = self.actor(b["obs"])
        dq_da, = torch.autograd.grad(self.critic(b["obs"], action).sum(), action)
        inverted = invert_gradients(dq_da, action.detach())
        self.flat["actor"].zero_grad()
        # The code's gradient is summed over the minibatch; "mean" averages it
        per_sample = -(action * inverted).sum(-1)
        torch.where(self.actor_sums, per_sample.sum(-1), per_sample.mean(-1)).sum().backward()
        self.actor_adam.step(active)
        soft_update(self.flat["target_actor"], self.flat["actor"], self.s["tau"])
        soft_update(self.flat["target_critic"], self.flat["critic"], self.s["tau"])

    def _episodes(self, env: BatchedReacher, actor, epsilon: np.ndarray, per_run: int,
                  qpos, qvel) -> np.ndarray:
        """The success (R, per_run) of deterministic 50-step episodes, ``per_run`` per run.

        A success on the last step counts only with ``last_step_success`` (the code's
        test loop stops at the step limit before it looks at the success)."""
        env.reset(np.arange(env.n), qpos.reshape(env.n, -1), qvel.reshape(env.n, -1))
        epsilon = np.broadcast_to(np.asarray(epsilon, dtype=float), env.n)
        success = np.zeros(env.n, dtype=bool)
        for _ in range(self.s["episode_steps"] - (not self.s["last_step_success"])):
            action = self._policy(actor, env.observe(epsilon).reshape(self.R, per_run, OBS))
            env.step(action.reshape(env.n, ACTIONS))
            success |= reward_and_success(env.fingertip, env.target, epsilon)[1]
        return success.reshape(self.R, per_run)

    def _draw_states(self, count: int):
        states = [initial_states(g, count, self.env.init_qpos, self.env.init_qvel) for g in self.rng]
        return np.stack([q for q, _ in states]), np.stack([v for _, v in states])

    def log(self) -> None:
        """Log the online actor's evaluation, the target actor's test and the new competence progress.

        Every ``log_every`` steps: the evaluation of the online actor at ε = 0.02
        and the test of the target actor on the same targets with every ε (the
        competences: ACTIVE-ε's, and at ε = 0.02 the code's measure of Figure 3.3;
        new targets at each test unless ``fixed_test_targets``; the arm's start
        redrawn for each episode, or shared by the four ε: ``test_arms``), then the
        new competence progress."""
        n_eps, targets = len(self.eps_values), self.s["test_targets"]
        qpos, qvel = self._draw_states(self.s["eval_episodes"])
        evaluation = self._episodes(self.eval_env, self.actor, self.s["eval_epsilon"],
                                    self.s["eval_episodes"], qpos, qvel)
        if self.test_states is None or not self.s["fixed_test_targets"]:
            self.test_states = self._draw_states(targets)
        qpos, qvel = (np.repeat(x[:, None], n_eps, 1) for x in self.test_states)  # every ε
        if self.s["test_arms"] == "fresh":  # the same targets, the arm reset for each episode
            arm_qpos, qvel = (x.reshape(qpos.shape) for x in self._draw_states(n_eps * targets))
            qpos = np.concatenate([arm_qpos[..., :-2], qpos[..., -2:]], -1)
        epsilon = np.repeat(self.eps_values, targets)[None].repeat(self.R, 0).reshape(-1)
        test = self._episodes(self.test_env, self.target_actor, epsilon, n_eps * targets,
                              qpos, qvel)
        self.tests.append(test.reshape(self.R, n_eps, targets).mean(-1))
        self.cp = competence_progress(np.stack(self.tests, 1), self.s["n_cp"])
        for name, value in (("success", evaluation.mean(-1)), ("competence", self.tests[-1]),
                            ("cp", self.cp), ("episodes", self.episode_counts.copy())):
            self.logs[name].append(np.asarray(value, dtype=np.float32))
        self.episode_counts[:] = 0

    def curves(self) -> list[dict[str, np.ndarray]]:
        """Each run's logged curves: success (logs,), the others (logs, ε).

        A watched run's curves (config ``watch``) also hold its final online actor, flat (the
        animation's agent)."""
        stacked = {name: np.stack(values, 1) for name, values in self.logs.items()}
        out = [{name: values[r] for name, values in stacked.items()} for r in range(self.R)]
        for r, config in enumerate(self.configs):
            if config.get("watch"):
                out[r]["actor"] = self.flat["actor"].data[r].detach().cpu().numpy().copy()
        return out
