"""Chapter 2's fingerprint (:mod:`devrl.fingerprint`): value iteration on ANY and
SWITCH, with and without the environment reward, and UCT, two trials each:
every trial's per-step actions, rewards, placements and Q-value terms. The
``early`` block is their first 10 steps.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from devrl.gaze.experiments import _by_schedule, make_config, train
from devrl.profiles import PROFILES, GazeSizes

TRIALS, EARLY_STEPS = 2, 10
SIZES = GazeSizes(trials=TRIALS, steps=40, switch_steps=20, planner_trials=TRIALS)
CONFIGS = [("ANY/R100/mu1/nu10", "vi"), ("ANY/R0/mu0/nu1", "vi"), ("SWITCH/R0/mu1/nu5", "vi"),
           ("SWITCH/R100/mu1/nu1", "vi"), ("ANY/R100/mu0/nu5", "uct"), ("ANY/R100/mu1/nu0", "uct")]


def compute() -> dict[str, dict[str, np.ndarray]]:
    profile = dataclasses.replace(PROFILES["smoke"], name="fingerprint", gaze=SIZES)
    configs = [make_config(name, profile, planner=planner) for name, planner in CONFIGS]
    full, early = {}, {}
    for group in _by_schedule(configs):
        curves = train([(c, trial) for c in group for trial in range(TRIALS)], None)
        for i, config in enumerate(group):
            for name in curves[0]:
                key = f"{config['name']}/{config['planner']}/{name}"
                full[key] = np.stack([c[name] for c in curves[i * TRIALS:(i + 1) * TRIALS]])
                early[key] = full[key][:, :EARLY_STEPS]
    return {"early": early, "full": full}
