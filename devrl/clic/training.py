"""Algorithm 7 (CLIC) for many runs at once: one batched program over a leading run axis.

The axis runs through the environments, replay and demo buffers, networks, optimisers
and curricula. Runs may differ in environment, Bob, ε' and progress measure.

Every random draw of run r comes from r's own generator, in an order fixed by
the step count alone, and the optimiser keeps a step count per run: a run
gives the same numbers whether it is trained alone or in a batch.
"""

from __future__ import annotations

import numpy as np
import torch

from devrl.clic.agent import (
    agent_inputs,
    double_dqn_target,
    head_values,
    margin_loss,
    object_reward,
    q_network,
)
from devrl.clic.bob import choose_objects, demonstrate
from devrl.clic.curriculum import Outcomes, code_progress, object_probabilities
from devrl.clic.environment import N_ACTIONS, BatchedGrid
from devrl.clic.layouts import START, get_layout
from devrl.clic.settings import ClicSettings
from devrl.learning.batching import shared_settings
from devrl.learning.nets import BatchedAdam, FlatParameters, copy_where, flush_subnormals
from devrl.learning.replay import GroupedRing
from devrl.learning.sampling import categorical
from devrl.learning.settings import defaults
from devrl.learning.settings import late_setting as late_value
from devrl.runs.runner import Batch
from devrl.runs.seeding import run_generators, torch_seed

#: Settings that every run of one batch must share (they fix shapes or the schedule).
SHARED = ("steps", "log_every", "warmup", "demo_every", "lr", "batch", "replay", "target_every",
          "timeout", "window", "demos", "n_imit", "demo_capacity", "margin", "min_demos",
          "temperature", "bob_horizon")
#: Steps between refills of each run's block of uniforms.
BLOCK = 1000
BOB_MODES = {"random": 0, "teaching": 1, "none": 2}
#: Per-step uniforms: sticky, action, next goal, then one per replay sample.
U_STICKY, U_ACTION, U_GOAL, U_REPLAY = 0, 1, 2, 3
CODE_SNAPSHOTS = 10
#: (success, otherwise). The code's 0 / +100 are eq. 4.1's 0 / −1 shifted by
#: +100 (its ``initq = −100`` offset at γ = 0.99), and so is its target clip:
#: since every loss and the softmax see only differences of Q-values, "code" is
#: the thesis' reward with every Q-value started at −100 instead of ≈ 0.
REWARDS = {"thesis": (0.0, -1.0), "code": (100.0, 0.0)}
#: The settings added after the committed runs (late), with their defaults
#: (:class:`devrl.clic.settings.ClicSettings`).
LATE_SETTINGS = defaults(ClicSettings, late=True)


def late_setting(config: dict, key: str):
    """``config``'s value of a setting of :data:`LATE_SETTINGS`, its default if unnamed."""
    return late_value(config, ClicSettings, key)


class ClicBatch(Batch):
    """The state of R CLIC runs trained together."""

    # Besides these, the networks are saved as their flat buffers, the optimisers
    # through their own state (parts).
    SAVED = ("generators", "env", "replay", "demo_buffer", "outcomes", "snapshots", "train_steps",
             "episode_steps", "window", "logs", "bob_counts", "u", "done_steps", "goal",
             "pending", "pending_count")
    NAME = "CLIC"

    def __init__(self, specs, device="cpu"):
        self.configs = [config for config, _ in specs]
        self.s = shared_settings(self.configs, SHARED)
        flush_subnormals()
        self.device = device = torch.device(device)
        self.generators = [run_generators(c["root_seed"], [run])[0] for c, run in specs]
        torch_generators = [torch.Generator().manual_seed(torch_seed(c["root_seed"], run))
                            for c, run in specs]
        self.layouts = [get_layout(c["environment"]) for c in self.configs]
        self.R, self.n = len(specs), len(self.layouts[0].objects)
        self.rows = torch.arange(self.R, device=device)
        self._per_run_settings()
        self.env = BatchedGrid(self.layouts, "learner", device)
        self.lengths = self.env.lengths
        hidden = shared_settings(self.configs, ["hidden"], LATE_SETTINGS)["hidden"]
        biased = [late_setting(c, "output_bias") == "code" for c in self.configs]
        self.online = q_network(self.R, self.n, torch_generators, hidden, biased).to(device)
        self.target = q_network(self.R, self.n, torch_generators, hidden, biased).to(device)
        self.flat_online, self.flat_target = FlatParameters(self.online), FlatParameters(self.target)
        copied = [late_setting(c, "target_start") == "copied" for c in self.configs]
        copy_where(self.flat_target, self.flat_online, torch.tensor(copied, device=device))
        self.adam = BatchedAdam(self.flat_online, self.s["lr"])
        self.imitation_adam = BatchedAdam(self.flat_online, self.s["lr"])
        # One int8 row per transition: state, action, next state, goal (one gather per sample).
        packed = {"transition": ((2 * (2 + self.n) + 2,), torch.int8)}
        self.replay = GroupedRing(self.R, self.s["replay"], packed, device)
        # the current episode's transitions of the runs that store them at its end
        self.pending = torch.zeros((self.R, self.s["timeout"], *packed["transition"][0]),
                                   dtype=torch.int8, device=device)
        self.pending_count = torch.zeros(self.R, dtype=torch.long, device=device)
        self.demo_buffer = GroupedRing(self.R * self.n, self.s["demo_capacity"], packed, device)
        self.outcomes = Outcomes(self.R, self.n, self.s["window"], device)
        self.snapshots = torch.zeros((self.R, self.n, CODE_SNAPSHOTS), device=device)
        self.train_steps = torch.zeros(self.R, dtype=torch.long, device=device)
        self.episode_steps = torch.zeros(self.R, dtype=torch.long, device=device)
        self.window = {k: torch.zeros((self.R, self.n), device=device)
                       for k in ("imitation", "pursuit")}
        self.logs = {k: [] for k in ("competence", "progress", "imitation", "pursuit",
                                     "q_start", "bob_object")}
        self.bob_counts = torch.zeros((self.R, self.n), device=device)
        self.u = None
        self.done_steps = 0
        self.goal = categorical(self._probabilities(), self._uniforms((1,))[:, 0])

    def _per_run_settings(self):
        c, d = self.configs, self.device
        self.epsilon = torch.tensor([x["epsilon"] for x in c], device=d)
        self.gamma = torch.tensor([x["gamma"] for x in c], device=d)
        success, failure = zip(*(REWARDS[x["reward"]] for x in c))
        self.r_success, self.r_failure = torch.tensor(success, device=d), torch.tensor(failure, device=d)
        # Q lies between failing forever, r_fail / (1 - γ), and succeeding now, r_success.
        self.q_low = self.r_failure / (1 - self.gamma)
        self.q_high = self.r_success
        self.code_lp = torch.tensor([x["lp"] == "code" for x in c], device=d)
        self.store_at_end = torch.tensor(
            [late_setting(x, "learner_storage") == "episode" for x in c], device=d)
        self.copy_after_imitation = torch.tensor([x["target_after_imitation"] for x in c], device=d)
        self.empty_demos = torch.tensor([x["empty_demos"] for x in c], device=d)
        self.lp_wait_full = torch.tensor([x["early_lp"] == "zero" for x in c], device=d)
        self.bob_mode = torch.tensor([BOB_MODES[x["bob"]] for x in c], device=d)
        allowed = torch.zeros((len(c), len(self.layouts[0].objects)), dtype=torch.bool)
        for r, x in enumerate(c):
            allowed[r, list(x["bob_objects"]) or slice(None)] = True
        self.bob_allowed = allowed.to(d)

    def _uniforms(self, shape) -> torch.Tensor:
        """One block of uniforms of ``shape`` per run, each from its own generator."""
        block = np.stack([g.random(shape, dtype=np.float32) for g in self.generators])
        return torch.from_numpy(block).to(self.device)

    def features(self, raw: torch.Tensor) -> torch.Tensor:
        return agent_inputs(raw, self.lengths)

    def _progress(self) -> torch.Tensor:
        return torch.where(self.code_lp[:, None], code_progress(self.snapshots),
                           self.outcomes.thesis_progress(self.lp_wait_full))

    def _probabilities(self, available=None) -> torch.Tensor:
        return object_probabilities(self._progress(), self.epsilon, available)

    def step(self, k: int) -> None:
        """Training step ``k``: one learner step and one update, after a demonstration phase if due.

        A demonstration phase comes every ``demo_every`` steps."""
        if k % BLOCK == 0:
            self.u = self._uniforms((min(BLOCK, self.s["steps"] - k), U_REPLAY + self.s["batch"]))
        if k % self.s["demo_every"] == 0:
            self.demo_phase()
        self.act(self.u[:, k % BLOCK])
        self.update(self.u[:, k % BLOCK, U_REPLAY:])

    def parts(self) -> dict:
        return {"flat_online": self.flat_online, "flat_target": self.flat_target,
                "adam": self.adam, "imitation_adam": self.imitation_adam}

    def _raw_state(self) -> torch.Tensor:
        return torch.cat([self.env.position, self.env.objects], 1)

    def act(self, u: torch.Tensor) -> None:
        """One learner step of every run (Algorithm 7, lines 3-9)."""
        state = self._raw_state()
        with torch.no_grad():
            q = head_values(self.online(self.features(state[:, None])), self.goal[:, None])[:, 0]
        action = categorical(torch.softmax(q / self.s["temperature"], -1), u[:, U_ACTION])
        self.env.step(action, u[:, U_STICKY])
        transition = self._pack(state, action, self._raw_state(), self.goal)
        self.window["pursuit"][self.rows, self.goal] += 1
        self.episode_steps += 1
        success = self.env.objects[self.rows, self.goal] >= self.lengths[self.rows, self.goal]
        done = success | (self.episode_steps >= self.s["timeout"])
        self._store(transition, done)
        if done.any():
            self.outcomes.add(self.rows[done], self.goal[done], success[done])
            self.env.reset(done)
            self.episode_steps[done] = 0
            new_goal = categorical(self._probabilities(), u[:, U_GOAL])
            self.goal = torch.where(done, new_goal, self.goal)

    def _store(self, transition: torch.Tensor, done: torch.Tensor) -> None:
        """Put each run's new transition in its replay, now or at the end of its episode.

        The runs that store at episode end put it there with the rest of its episode once
        ``done``."""
        if not self.store_at_end.any():
            self.replay.add_all({"transition": transition})
            return
        now = ~self.store_at_end
        self.replay.extend(self.rows[now], {"transition": transition[now]})
        later = self.rows[self.store_at_end]
        self.pending[later, self.pending_count[later]] = transition[later].to(torch.int8)
        self.pending_count[later] += 1
        flush = self.store_at_end & done
        if flush.any():
            held = (torch.arange(self.s["timeout"], device=self.device)[None]
                    < self.pending_count[:, None]) & flush[:, None]
            runs = self.rows[:, None].expand_as(held)[held]
            self.replay.extend(runs, {"transition": self.pending[held]})
            self.pending_count[flush] = 0

    @staticmethod
    def _pack(state, action, next_state, goal) -> torch.Tensor:
        return torch.cat([state, action[..., None], next_state, goal[..., None]], -1)

    def _unpack(self, packed: torch.Tensor):
        width = 2 + self.n
        packed = packed.long()
        return (packed[..., :width], packed[..., width], packed[..., width + 1:2 * width + 1],
                packed[..., -1])

    def _inputs(self, packed):
        """A minibatch's inputs, actions, next states, goals and K, in that order.

        The inputs are its states' and next states' (R, 2K, ·)."""
        state, action, next_state, goal = self._unpack(packed)
        inputs = torch.cat([self.features(state), self.features(next_state)], 1)
        return inputs, action, next_state, goal, goal.shape[1]

    @torch.no_grad()
    def _target(self, q_both, inputs, next_state, goal, k):
        """Eq. 4.2's double-DQN target y (R, K) of a minibatch.

        It is computed from the online Q-values of the states and next states ``q_both``
        (R, 2K, n·5)."""
        q_next_online = head_values(q_both[:, k:], goal)
        q_next_target = head_values(self.target(inputs[:, k:]), goal)
        reward, terminal = object_reward(next_state[..., 2:], self.lengths,
                                         goal, self.r_success, self.r_failure)
        return double_dqn_target(reward, terminal, q_next_online, q_next_target, self.gamma,
                                 self.q_low, self.q_high)

    def _td(self, packed):
        """Per-run double-DQN loss on a minibatch (R, K), with the Q-values of its heads and its actions."""
        inputs, action, next_state, goal, k = self._inputs(packed)
        q_both = self.online(inputs)
        q = head_values(q_both[:, :k], goal)
        y = self._target(q_both.detach(), inputs, next_state, goal, k)
        taken = q.gather(-1, action[..., None]).squeeze(-1)
        return ((taken - y) ** 2).mean(-1), q, action

    @torch.no_grad()
    def update(self, u: torch.Tensor) -> None:
        """One double-DQN minibatch per run once ``warmup`` transitions are stored.

        The gradient of Σ_r ready_r · mean_k (Q(s_k, a_k) − y_k)² is written by
        hand, nonzero only at each sample's pursued head and action and rounded
        as autograd rounds it ((Q − y) · 2/K), and carried back by the network's
        own backward: autograd's numbers without its graph. The next states'
        K rows carry no loss, so the backward skips them where that leaves
        the numbers of one over all 2K rows bit for bit on this machine
        (:meth:`BatchedMLP.backward_rows`), halving its products."""
        ready = self.replay.size >= self.s["warmup"]
        if not ready.any():
            return
        inputs, action, next_state, goal, k = self._inputs(
            self.replay.sample(self.rows, u)["transition"])
        layers = self.online.activations(inputs)
        y = self._target(layers[-1], inputs, next_state, goal, k)
        chosen = (goal * N_ACTIONS + action)[..., None]
        taken = layers[-1][:, :k].gather(-1, chosen).squeeze(-1)
        grad = torch.zeros_like(layers[-1])
        grad[:, :k].scatter_(-1, chosen, ((taken - y) * (ready[:, None] * (2.0 / k)))[..., None])
        self.flat_online.link_gradients()
        self.online.backward(layers, grad[:, :self.online.backward_rows(2 * k, k)])
        self.adam.step(ready)
        self.train_steps += ready
        copy_where(self.flat_target, self.flat_online,
                   ready & (self.train_steps % self.s["target_every"] == 0))

    def demo_phase(self) -> None:
        """Bob's d trajectories, their storage, then N_imit imitation minibatches.

        This is Algorithm 7, lines 11-22; the per-object demonstration rings are kept across
        phases (the code) or emptied after each (``empty_demos``, line 22)."""
        s = self.s
        u_object = self._uniforms((1,))[:, 0]
        u_bob = self._uniforms((s["demos"], s["bob_horizon"], 2))
        u_imit = self._uniforms((s["n_imit"], 1 + s["batch"]))
        with_bob = self.bob_mode != BOB_MODES["none"]
        target = choose_objects(self.bob_mode, self.bob_allowed, self.outcomes.competence(),
                                u_object)
        self.bob_counts[self.rows[with_bob], target[with_bob]] += 1
        demos = demonstrate(self.layouts, target, with_bob, u_bob, self.device)
        values = {"transition": self._pack(demos.state, demos.action, demos.next_state,
                                           demos.goal)}
        self.replay.extend(demos.run, values)
        self.demo_buffer.extend(demos.run * self.n + demos.goal, values)
        for m in range(s["n_imit"]):
            self.imitate(u_imit[:, m])
        if self.empty_demos.any():  # Algorithm 7, line 22: D ← ∅
            objects = torch.arange(self.n, device=self.device)
            self.demo_buffer.clear((self.rows[self.empty_demos, None] * self.n + objects).reshape(-1))

    def imitate(self, u: torch.Tensor) -> None:
        """One imitation minibatch: J_DQ + J_I (eqs. 4.2, 4.3), then a hard target copy.

        The minibatch is of the demos of an object drawn by the curriculum among those with
        enough demos; the target copy follows as in the code, unless ``target_after_imitation``
        is off."""
        available = self.demo_buffer.size.view(self.R, self.n) > self.s["min_demos"]
        active = available.any(-1)
        if not active.any():
            return
        goal = categorical(self._probabilities(available), u[:, 0])
        batch = self.demo_buffer.sample(self.rows * self.n + goal, u[:, 1:])["transition"]
        td, q, action = self._td(batch)
        loss = td + margin_loss(q, action, self.s["margin"]).mean(-1)
        self.flat_online.zero_grad()
        (loss * active).sum().backward()
        self.imitation_adam.step(active)
        # the original code's imit() ends with a hard target copy
        copy_where(self.flat_target, self.flat_online, active & self.copy_after_imitation)
        self.window["imitation"][self.rows[active], goal[active]] += 1

    def log(self) -> None:
        competence = self.outcomes.competence()
        self.snapshots = torch.cat([self.snapshots[..., 1:], competence[..., None]], -1)
        start = torch.tensor([*START] + [0] * self.n, device=self.device).expand(self.R, 1, -1)
        with torch.no_grad():
            q_start = self.online(self.features(start)).view(self.R, self.n, -1).amax(-1)
        for name, value in (("competence", competence), ("progress", self._progress()),
                            ("imitation", self.window["imitation"]),
                            ("pursuit", self.window["pursuit"]), ("q_start", q_start),
                            ("bob_object", self.bob_counts)):
            self.logs[name].append(value.detach().cpu().numpy().copy())
        for value in (*self.window.values(), self.bob_counts):
            value.zero_()

    def curves(self) -> list[dict[str, np.ndarray]]:
        """Each run's logged curves, each of shape (logs, objects).

        A watched run's (config ``watch``) also hold its final online network, flat (the
        animation's agent)."""
        stacked = {name: np.stack(values, 1) for name, values in self.logs.items()}
        out = [{name: values[r] for name, values in stacked.items()} for r in range(self.R)]
        for r, config in enumerate(self.configs):
            if config.get("watch"):
                out[r]["online"] = self.flat_online.data[r].detach().cpu().numpy().copy()
        return out

