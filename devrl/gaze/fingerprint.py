"""Chapter 2's fingerprint (:mod:`devrl.runs.fingerprint`): a few trials' per-step curves.

They are every trial's per-step actions, rewards, placements and Q-value terms,
for value iteration on ANY with and without the environment reward and on
SWITCH, and for UCT. The ``early`` block is their first 10 steps.

The trials are chosen from the committed paper runs so that the code paths of
the events come early: trials 24 and 3 of ``ANY/R100/mu1/nu10`` place a block
correctly at steps 51 and 55 (the reward), and trial 15 of
``SWITCH/R100/mu1/nu5`` places one at step 34, where the fingerprint switches
MATCHING to OPPOSITE (the task on the step of the switch). The switch's trials are
run again with the tutor who keeps his target while the agent holds a block
(``tutor_retarget = False``, which Figure 2.7's sensitivity runs use), in a batch
of their own: both of them act otherwise from the switch on.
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
#: Settings other than the book's defaults, each a batch of its own: (label, settings, run).
VARIANTS = [("tutor-keeps-target", {"tutor_retarget": False}, RUNS[2])]


def _config(name, planner, steps, switch_steps, **settings):
    sizes = GazeSizes(runs=2, steps=steps, switch_steps=switch_steps, planner_runs=2)
    return make_config(name, PROFILES["smoke"].with_sizes("gaze", sizes, name="fingerprint"),
                       planner=planner, **settings)


def _curves(specs, prefix, blocks) -> None:
    """Train ``specs`` in one batch and file each trial's curves under ``prefix`` in both blocks."""
    early, full = blocks
    for (config, trial), curves in zip(specs, train(specs, None)):
        for name, values in curves.items():
            key = f"{prefix}{config['name']}/{config['planner']}/trial{trial}/{name}"
            full[key], early[key] = values, values[:EARLY_STEPS]


def compute() -> dict[str, dict[str, np.ndarray]]:
    configs = [_config(name, planner, steps, switch_steps)
               for name, planner, _, steps, switch_steps in RUNS]
    trials = {(c["name"], c["planner"]): run[2] for c, run in zip(configs, RUNS)}
    blocks: tuple[dict, dict] = ({}, {})
    groups: dict[str, list[dict]] = {}
    for config in configs:  # one batch per schedule, as the store batches them
        groups.setdefault(schedule_key(EXPERIMENT.schedule, config), []).append(config)
    for group in groups.values():
        _curves([(c, t) for c in group for t in trials[c["name"], c["planner"]]], "", blocks)
    for label, settings, (name, planner, runs, steps, switch_steps) in VARIANTS:
        config = _config(name, planner, steps, switch_steps, **settings)
        _curves([(config, t) for t in runs], f"{label}/", blocks)
    return {"early": blocks[0], "full": blocks[1]}
