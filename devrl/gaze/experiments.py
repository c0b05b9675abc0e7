"""The trials behind Figures 2.3-2.7 (thesis §2.4), their settings and their results.

A configuration is named ``<task>/R<reward>/mu<μ>/nu<ν>``: task ``ANY`` for 800
steps, or ``SWITCH`` (MATCHING, then OPPOSITE after the switch, Figure 2.7);
``R100`` learns the environment reward, ``R0`` is reward-free (§2.4.2).
:data:`FIGURES` says which configurations each figure plots; Figure 2.3's
configurations also run with the UCT planner for the planner comparison.
"""

from __future__ import annotations

from devrl.animation import watched
from devrl.device import default_device
from devrl.gaze.agent import SHARED, GazeTrials
from devrl.gaze.model import StateSpace
from devrl.gaze.settings import GazeSettings
from devrl.profiles import Profile
from devrl.settings import choices, resolve
from devrl.store import ResultStore
from devrl.validation import ParameterError, check_choice, check_float, check_int

EXPERIMENT = "gaze"
#: The numerics version: part of every stored run's key. Bump it when a change
#: moves the numbers (the fingerprint test says so), then re-record the
#: fingerprint (``python -m devrl fingerprint --record gaze``).
NUMERICS = 2
ROOT_SEED = 20170901
PLANNERS = choices(GazeSettings, "planner")
TASKS = {"ANY": ("ANY", None), "SWITCH": ("MATCHING", "OPPOSITE")}

def _names(task, rewards, mus, nus):
    return [f"{task}/R{r}/mu{mu:g}/nu{nu:g}" for r in rewards for mu in mus for nu in nus]


FIGURES = {
    "2.3": _names("ANY", [100], [0, 1], [0, 1, 5, 10]),
    "2.4": _names("ANY", [100], [1], [0, 0.1, 0.5, 1, 2, 5, 10, 15, 20]),
    "2.5": _names("ANY", [100], [1], [0.1, 10]),
    "2.6": _names("ANY", [0], [0, 1], [1, 5, 10]),
    "2.7": _names("SWITCH", [0, 100], [1], [1, 5, 10]),
}
CONFIG_NAMES = list(dict.fromkeys(name for names in FIGURES.values() for name in names))
#: The configurations each figure's claims compare: Figure 2.6's also compare with
#: the rewarded runs of the same ν (of Figure 2.3).
CLAIM_CONFIGS = {**FIGURES, "2.6": FIGURES["2.6"] + _names("ANY", [100], [1], [1, 5, 10])}


def parse_name(name: str) -> dict:
    """``ANY/R100/mu1/nu10`` -> task, learn_reward, mu, nu (checked)."""
    try:
        task, reward, mu, nu = name.split("/")
        values = dict(task=task, reward=int(reward.removeprefix("R")),
                      mu=float(mu.removeprefix("mu")), nu=float(nu.removeprefix("nu")))
    except ValueError:
        raise ParameterError(f"configuration {name!r} is not of the form "
                             "'<ANY|SWITCH>/R<0|100>/mu<μ>/nu<ν>'") from None
    check_choice("task", values["task"], TASKS)
    check_choice("reward", values["reward"], (0, 100))
    check_float("mu", values["mu"], low=0.0)
    check_float("nu", values["nu"], low=0.0)
    return values


def make_config(name: str, profile: Profile, **overrides) -> dict:
    """The full settings of configuration ``name`` at ``profile``; ``overrides``
    set any agent setting (e.g. ``planner="uct"``), checked before any compute."""
    parsed = parse_name(name)
    settings = resolve(GazeSettings, overrides, "gaze")
    sizes = profile.gaze
    first, second = TASKS[parsed["task"]]
    switched = second is not None
    return {"name": name, "task": first, "second_task": second,
            "switch_step": sizes.steps if switched else None,
            "steps": sizes.steps + (sizes.switch_steps if switched else 0),
            "learn_reward": parsed["reward"] > 0, "mu": parsed["mu"], "nu": parsed["nu"],
            "root_seed": ROOT_SEED, **settings}


def train(specs, device):
    """Store-compatible compute: the (config, trial) pairs as one batch of trials."""
    return GazeTrials(specs, StateSpace()).run()


#: How the book's missing runs are batched (:mod:`devrl.precompute`): the
#: settings a batch shares, whether it keeps checkpoints, its device.
SCHEDULE, CHECKPOINTED, DEVICE = SHARED, False, "cpu"


#: A real step planned by UCT against one planned by value iteration: the
#: committed paper trials took 40 core-minutes for 64,000 UCT steps and 105 for
#: 1,128,800 value-iteration ones (6.7 times); `benchmarks/gaze_steps.py`, 4
#: trials × 200 steps: 14.1 against 87.7 steps/s (6.2 times).
UCT_COST = 6.7


def step_cost(config: dict) -> float:
    """The cost of one real step of ``config`` in value-iteration steps, which the
    executors weigh batches by (a batch shares its planner)."""
    return UCT_COST if config["planner"] == "uct" else 1.0


def by_schedule(configs):
    """Configurations grouped so that each group can train as one batch."""
    groups: dict[tuple, list] = {}
    for config in configs:
        groups.setdefault((config["steps"], config["planner"]), []).append(config)
    return list(groups.values())


def results(profile: Profile, store: ResultStore | None = None, names=CONFIG_NAMES,
            runs: int | None = None, batch_size: int | None = None,
            **overrides) -> dict[str, list]:
    """The trials of every configuration in ``names`` at ``profile`` (``runs``
    of them, the profile's by default), computed if missing, ``batch_size``
    trials at a time (a killed computation loses only its unfinished batch).

    Returns ``{name: [RunResult per trial]}``.
    """
    store = store or ResultStore()
    trials = profile.gaze.runs if runs is None else check_int("runs", runs, low=1)
    configs = {name: make_config(name, profile, **overrides) for name in names}
    # The trials are numpy programs: they run on the CPU whatever device is present.
    device = default_device("cpu")
    loaded = {}
    for group in by_schedule(list(configs.values())):
        runs = store.get_or_compute_many(EXPERIMENT, profile.name, group, range(trials), train,
                                         NUMERICS, device, batch_size, step_cost=step_cost)
        loaded.update({config["name"]: r for config, r in zip(group, runs)})
    return {name: loaded[name] for name in names}


#: Trials per configuration behind the sensitivity table's tutor row (Figure 2.7's).
SENSITIVITY_RUNS = 10


#: The trial the chapter's animation replays (:mod:`devrl.gaze.watch`).
WATCHED, WATCHED_RUN = "ANY/R100/mu1/nu10", 0


def watch_config(profile: Profile) -> dict:
    """The watched trial's configuration: the book's, marked so that its replay
    (which also records the states and the tutor's gaze) is stored apart."""
    return watched(make_config(WATCHED, profile))


def book_configs(profile: Profile) -> list[tuple[dict, int]]:
    """Every configuration the chapter shows at ``profile``, with its number of
    trials: the 25 with value iteration, Figure 2.3's with UCT for the planner
    comparison (its value-iteration half is the first trials of the 25),
    Figure 2.7's with the tutor that keeps the old task's box for the
    sensitivity table, and the animation's replayed trial."""
    return ([(make_config(name, profile), profile.gaze.runs) for name in CONFIG_NAMES]
            + [(watch_config(profile), WATCHED_RUN + 1)]
            + [(make_config(name, profile, planner="uct"), profile.gaze.planner_runs)
               for name in FIGURES["2.3"]]
            + [(make_config(name, profile, tutor_retarget=False), _sensitivity_runs(profile))
               for name in FIGURES["2.7"]])


def _sensitivity_runs(profile: Profile) -> int:
    return min(SENSITIVITY_RUNS, profile.gaze.runs)


def tutor_comparison(profile: Profile, store: ResultStore | None = None) -> dict[bool, dict]:
    """Figure 2.7's configurations with each tutor (re-targeting at the switch or
    not), the sensitivity table's trials each: ``{retarget: {name: runs}}``."""
    trials = _sensitivity_runs(profile)
    return {retarget: results(profile, store, FIGURES["2.7"], trials, tutor_retarget=retarget)
            for retarget in (True, False)}


def planner_comparison(profile: Profile, store: ResultStore | None = None) -> dict[str, dict]:
    """Figure 2.3's configurations with each planner, ``planner_runs`` trials each:
    ``{planner: {name: runs}}``."""
    trials = profile.gaze.planner_runs
    return {planner: results(profile, store, FIGURES["2.3"], trials, planner=planner)
            for planner in PLANNERS}


__all__ = ["CONFIG_NAMES", "FIGURES", "PLANNERS", "book_configs", "by_schedule", "make_config",
           "planner_comparison", "results", "tutor_comparison"]
