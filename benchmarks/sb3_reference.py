"""Stable-Baselines3 as the reference of the end-to-end benchmarks: agent-steps
per second of its DQN and DDPG, learning as our runners do (one update per step,
batch 64), measured after their warm-up.

Installed by ``.venv/bin/pip install -r benchmarks/requirements.txt``.
"""

from __future__ import annotations

import time


def _sb3():
    try:
        import stable_baselines3
    except ImportError as error:  # a benchmark-only dependency
        raise SystemExit("Stable-Baselines3 is missing: .venv/bin/pip install -r "
                         "benchmarks/requirements.txt") from error
    return stable_baselines3


def _quiet(model):
    """``model`` logging nowhere: SB3's default logger makes a folder in the temporary
    directory for every model, even when it writes nothing."""
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


def steps_per_second(model, steps: int) -> float:
    """Agent-steps per second of ``model.learn`` over ``steps`` more steps."""
    began = time.perf_counter()
    model.learn(total_timesteps=steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - began)


def dqn(warmup: int = 1000, hidden=(32, 32), target_every: int = 1000):
    """SB3's DQN on CartPole-v1 with Chapter 4's learner sizes: 2 × 32 network,
    batch 64, one update per step, target copy every ``target_every`` steps."""
    model = _sb3().DQN("MlpPolicy", "CartPole-v1", policy_kwargs=dict(net_arch=list(hidden)),
                       batch_size=64, train_freq=1, gradient_steps=1, learning_starts=warmup // 2,
                       target_update_interval=target_every, buffer_size=100_000, device="cpu",
                       seed=0)
    _quiet(model).learn(total_timesteps=warmup)
    return model


def ddpg(warmup: int = 500, hidden=(400, 300)):
    """SB3's DDPG on Reacher-v5 with Chapter 3's sizes: 400-300 actor and critic,
    batch 64, one update per step once 192 transitions are stored, no noise."""
    model = _sb3().DDPG("MlpPolicy", "Reacher-v5", policy_kwargs=dict(net_arch=list(hidden)),
                        batch_size=64, train_freq=1, gradient_steps=1, learning_starts=192,
                        buffer_size=1_000_000, device="cpu", seed=0)
    _quiet(model).learn(total_timesteps=warmup)
    return model
