"""Chapter 2's fingerprint (:mod:`devrl.runs.fingerprint`): a few trials' per-step curves.

They are every trial's per-step actions, rewards, placements and Q-value terms,
for value iteration on ANY with and without the environment reward and on
SWITCH, and for UCT. The ``early`` block is their first 10 steps.

The trials are chosen from the committed paper runs so that the code paths of
the events come early: trials 24 and 3 of ``ANY/R100/mu1/nu10`` place a block
correctly at steps 51 and 55 (the reward), and trial 15 of
``SWITCH/R100/mu1/nu5`` places one at step 34, where the fingerprint switches
MATCHING to OPPOSITE (the task on the step of the switch).
"""

from __future__ import annotations

import numpy as np

from devrl.gaze.experiments import EXPERIMENT, GazeSizes, make_config, train
from devrl.runs.profiles import PROFILES
from devrl.runs.store import schedule_key

EARLY_STEPS = 10
#: (configuration, planner, trials, real steps before the switch, steps after it)
RUNS = [("ANY/R100/mu1/nu10", "vi", (24, 3), 60, 1), ("ANY/R0/mu0/nu1", "vi", (0, 1), 60, 1),
        ("SWITCH/R100/mu1/nu5", "vi", (15, 1), 34, 16),
        ("ANY/R100/mu0/nu5", "uct", (0, 1), 30, 1), ("ANY/R100/mu1/nu0", "uct", (0, 1), 30, 1)]


def _config(name, planner, steps, switch_steps):
    sizes = GazeSizes(runs=2, steps=steps, switch_steps=switch_steps, planner_runs=2)
    return make_config(name, PROFILES["smoke"].with_sizes("gaze", sizes, name="fingerprint"),
                       planner=planner)


def compute() -> dict[str, dict[str, np.ndarray]]:
    configs = [_config(name, planner, steps, switch_steps)
               for name, planner, _, steps, switch_steps in RUNS]
    trials = {(c["name"], c["planner"]): run[2] for c, run in zip(configs, RUNS)}
    full, early = {}, {}
    groups: dict[str, list[dict]] = {}
    for config in configs:  # one batch per schedule, as the store batches them
        groups.setdefault(schedule_key(EXPERIMENT.schedule, config), []).append(config)
    for group in groups.values():
        specs = [(c, t) for c in group for t in trials[c["name"], c["planner"]]]
        for (config, trial), curves in zip(specs, train(specs, None)):
            for name, values in curves.items():
                key = f"{config['name']}/{config['planner']}/trial{trial}/{name}"
                full[key], early[key] = values, values[:EARLY_STEPS]
    return {"early": early, "full": full}
