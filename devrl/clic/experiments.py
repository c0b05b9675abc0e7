"""The runs behind Figures 4.2-4.7 (thesis §4.5), their settings and their results.

Every configuration of the chapter is named ``<environment>/<agent>/<Bob>``;
:data:`FIGURES` says which ones each figure plots. All configurations of a
profile share their shapes and schedule, so every missing run of the chapter
trains in one batched program.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from devrl.book.animation import watched
from devrl.clic.agent import HIDDEN
from devrl.clic.environment import N_ACTIONS
from devrl.clic.layouts import get_layout
from devrl.clic.settings import ClicSettings
from devrl.clic.training import SHARED, ClicBatch
from devrl.learning.settings import resolve
from devrl.runs.experiment import ClaimRuns, Experiment, RunSizes
from devrl.runs.profiles import Profile
from devrl.runs.store import ResultStore
from devrl.runs.validation import check_choice, check_int
from devrl.runs.weights import RunWeights
from devrl.verdicts.sensitivity import deviation_runs

#: The numerics version: part of every stored run's key. Bump it when a change
#: moves the numbers (the fingerprint test says so), then re-record the
#: fingerprint (``python -m devrl fingerprint --record clic``).
NUMERICS = 2
ROOT_SEED = 20190606
#: ε' of the curriculum (§4.4.4): proportional to LP for CLIC, uniform for CLIC-RND.
AGENTS = {"CLIC": 0.2, "CLIC-RND": 1.0}

#: Bob's behaviour per condition: (mode, objects acted on; empty = all).
BOBS = {"none": ("none", ()), "all": ("random", ()), "123": ("random", (0, 1, 2)),
        "4": ("random", (3,)), "56": ("random", (4, 5)), "teaching": ("teaching", ())}

FIGURES = {
    "4.2A": ["E6/CLIC/none", "E6/CLIC/123", "E6/CLIC/all"],
    "4.2B": ["Eh/CLIC/none", "Eh/CLIC/4", "Eh/CLIC/56"],
    "4.3": ["E6/CLIC-RND/teaching", "E6/CLIC/teaching"],
    "4.4": ["E6/CLIC-RND/all", "E6/CLIC/all", "E3/CLIC-RND/all", "E3/CLIC/all",
            "E1/CLIC-RND/all", "E1/CLIC/all"],
    "4.5": ["E1/CLIC-RND/all", "E1/CLIC/all"],
    "4.6": ["Eh/CLIC-RND/all", "Eh/CLIC/all", "Eh/CLIC-RND/teaching", "Eh/CLIC/teaching"],
    "4.7": ["Eh/CLIC-RND/teaching", "Eh/CLIC/teaching"],
}
CONFIG_NAMES = list(dict.fromkeys(name for names in FIGURES.values() for name in names))


@dataclass(frozen=True)
class ClicSizes(RunSizes):
    """Chapter 4's run sizes (§4.5): seeds per configuration and learner steps."""

    log_every: int  # 2000 in the code
    warmup: int  # transitions stored before the first update (10,000 in the code)
    demo_every: int  # F_demo, Bob's demonstration period (5000)


#: ``paper`` is the thesis protocol (its seeds, the code's steps).
SIZES = {"smoke": ClicSizes(runs=2, steps=2_000, log_every=500, warmup=256, demo_every=1_000),
         "small": ClicSizes(runs=10, steps=150_000, log_every=2_000, warmup=10_000,
                            demo_every=5_000),
         "paper": ClicSizes(runs=10, steps=500_000, log_every=2_000, warmup=10_000,
                            demo_every=5_000)}


def make_config(name: str, profile: Profile, /, **overrides) -> dict:
    """The full settings of configuration ``name`` at ``profile``.

    ``overrides`` set any agent setting (e.g. ``lp="code"``), checked before any compute."""
    environment, agent, bob = name.split("/")
    get_layout(environment)
    check_choice("agent", agent, AGENTS)
    mode, objects = BOBS[check_choice("bob", bob, BOBS)]
    settings = resolve(ClicSettings, overrides, "CLIC")
    sizes = EXPERIMENT.sizes_at(profile)
    return {"name": name, "environment": environment, "agent": agent,
            "epsilon": AGENTS[agent], "bob": mode, "bob_objects": list(objects),
            "steps": sizes.steps, "log_every": sizes.log_every, "warmup": sizes.warmup,
            "demo_every": sizes.demo_every, "root_seed": ROOT_SEED, **settings}


def train(specs, device, checkpoint=None):
    """Store-compatible compute: the results of training the (config, run) pairs as one batch.

    The batch resumes from and saves to ``checkpoint``."""
    return ClicBatch(specs, device or "cpu").run(checkpoint=checkpoint)


#: The share of an agent-step at the default width that grows with the networks'
#: parameters (the products; the environments, the replay and the element-wise
#: kernels do not), solved from one measurement on one thread at the batch sizes
#: the executors give each width (so it also holds the wide batches' lesser
#: batching): 170 runs at 32 × 32 trained 8,348 agent-steps/s, 16 at 400 × 300
#: (57 times the parameters) 405, 20.6 times dearer = 1 + 0.35 × (57 − 1). At
#: equal batches of 16: 10,136 against 405 (25 times); the committed paper
#: batches: 9,200 agent-steps/s in batches of 90 against 295–590 in batches of 3.
PRODUCTS_SHARE = 0.35


#: Bytes a run holds while its batch trains: its replay and demonstrations, and
#: per parameter its networks' and optimiser's copies, measured as the growth of
#: a one-thread process's peak memory with the runs of a batch at the paper's
#: settings: 2.8 MB a run at 32 × 32 (16 against 48 runs), 7.3 MB at 400 × 300
#: (2 against 6): 4.5 MB for 130,596 more parameters.
RUN_BYTES, PARAMETER_BYTES = 2.7e6, 34


def _parameters(config: dict, hidden=None) -> int:
    """The parameters of ``config``'s Q-network (its ``hidden`` widths, or ``hidden``)."""
    n = len(get_layout(config["environment"]).objects)
    sizes = (2 + n, *(hidden or config.get("hidden", HIDDEN)), n * N_ACTIONS)
    return sum((a + 1) * b for a, b in zip(sizes, sizes[1:]))


def run_memory(config: dict) -> float:
    """The bytes one run of ``config`` holds while it trains.

    The executors cut a batch too large for a worker's memory by these bytes."""
    return RUN_BYTES + PARAMETER_BYTES * _parameters(config)


def step_cost(config: dict) -> float:
    """The cost of one agent-step of ``config`` in agent-steps at the default width (32 × 32).

    The executors weigh batches by it: a worker given the 400 × 300 runs is not also
    given as many agent-steps as the others."""
    ratio = _parameters(config) / _parameters(config, HIDDEN)
    return 1 + PRODUCTS_SHARE * (ratio - 1)


def results(profile: Profile, store: ResultStore | None = None, names=None,
            runs: int | None = None, **overrides) -> dict[str, list]:
    """``{name: [RunResult per seed]}``: the runs of every configuration in ``names`` at ``profile``.

    ``names`` are all configurations by default; each has ``runs`` seeds (the profile's by
    default), computed if missing."""
    names = CONFIG_NAMES if names is None else list(names)
    store = store or ResultStore()
    runs = EXPERIMENT.runs_at(profile) if runs is None else check_int("runs", runs, low=1)
    configs = [make_config(name, profile, **overrides) for name in names]
    return dict(zip(names, store.runs(EXPERIMENT, profile.name, configs, range(runs))))


#: Seeds per configuration behind the sensitivity table.
SENSITIVITY_RUNS = 5
_CLIC_OF = lambda *figures: [n for f in figures for n in FIGURES[f] if "/CLIC/" in n]  # noqa: E731
#: The deviations that could move a verdict: the other value of each, and the
#: configurations behind the claims it could move. CLIC-RND draws objects
#: uniformly (ε' = 1), so the LP variants leave its runs unchanged and only
#: CLIC's are recomputed.
SENSITIVITY: dict[str, tuple[dict, Sequence[str]]] = {
    "reward": ({"reward": "code"}, list(dict.fromkeys(FIGURES["4.2A"] + FIGURES["4.4"]))),
    "empty_demos": ({"empty_demos": True}, FIGURES["4.3"] + FIGURES["4.5"]),
    "target_after_imitation": ({"target_after_imitation": False},
                               FIGURES["4.3"] + FIGURES["4.5"]),
    "lp": ({"lp": "code"}, _CLIC_OF("4.4", "4.6")),
    "early_lp": ({"early_lp": "zero"}, _CLIC_OF("4.4", "4.6")),
    "hidden": ({"hidden": [400, 300]}, FIGURES["4.2A"] + FIGURES["4.3"] + FIGURES["4.5"]),
}
#: Deviations run on fewer seeds: a run at the code's width 400 × 300 costs ≈ 0.4
#: core-hours here, ≈ 25 times one at 32 × 32.
DEVIATION_RUNS = {"hidden": 3}
#: Deviations run at some profiles only: the width at the thesis protocol (and at
#: smoke, which runs every path of the page), not at the laptop-sized `small`.
DEVIATION_PROFILES = {"hidden": ("smoke", "paper")}


#: How the sensitivity table names each deviation: in words, then the setting that
#: reruns it (the code's rewards 0 / +100 are eq. 4.1's with every Q-value started at −100).
SENSITIVITY_LABELS = {
    "reward": "Q-values start at −100 (the code's initq; reward = 'code')",
    "empty_demos": "D emptied after each imitation phase, as Algorithm 7 says (empty_demos = True)",
    "target_after_imitation": "no target copy after imitation (target_after_imitation = False)",
    "lp": "the code's learning progress, over competence snapshots (lp = 'code')",
    "early_lp": "no learning progress before 2l outcomes (early_lp = 'zero')",
    "hidden": "the code's width, 400 × 300 (hidden = [400, 300])",
}


def sensitivity_configs(profile: Profile) -> list[tuple[str, dict]]:
    """(deviation, config) of every run behind the sensitivity table."""
    return [(deviation, make_config(name, profile, **override))
            for deviation, (override, names) in SENSITIVITY.items()
            if profile.name in DEVIATION_PROFILES.get(deviation, (profile.name,))
            for name in names]


def sensitivity_runs(profile: Profile, deviation: str | None = None) -> int:
    """Seeds per configuration behind ``deviation``'s rows (any deviation's by default)."""
    runs = SENSITIVITY_RUNS if deviation is None else DEVIATION_RUNS.get(deviation, SENSITIVITY_RUNS)
    return min(runs, EXPERIMENT.runs_at(profile))


def sensitivity_results(profile: Profile,
                        store: ResultStore | None = None) -> dict[str, dict[str, list]]:
    """``{deviation: {name: runs}}`` for the sensitivity table.

    Each deviation's configurations run with its other value (computed if missing, in one batch)."""
    return deviation_runs(EXPERIMENT, profile, sensitivity_configs(profile),
                          lambda deviation: sensitivity_runs(profile, deviation), "name", store)


#: The run the chapter's animation shows (:mod:`devrl.clic.watch`): CLIC taught in Eh.
WATCHED, WATCHED_RUN = "Eh/CLIC/teaching", 0


def watch_config(profile: Profile) -> dict:
    """The watched run's configuration: the book's, marked so that its run is stored apart.

    That run also keeps its final network; its curves are the book run's."""
    return watched(make_config(WATCHED, profile))


def claim_runs(profile: Profile) -> list[ClaimRuns]:
    """The runs the chapter's claims read: every configuration's seeds."""
    return [ClaimRuns(tuple(CONFIG_NAMES), EXPERIMENT.runs_at(profile))]


def book_configs(profile: Profile) -> list[tuple[dict, int]]:
    """Every configuration the chapter shows at ``profile``, with its number of seeds.

    They are the chapter's configurations, those behind its sensitivity table, and the
    animation's run."""
    return ([(make_config(name, profile), EXPERIMENT.runs_at(profile)) for name in CONFIG_NAMES]
            + [(config, sensitivity_runs(profile, deviation))
               for deviation, config in sensitivity_configs(profile)]
            + [(watch_config(profile), WATCHED_RUN + 1)])


EXPERIMENT = Experiment(
    name="clic", numerics=NUMERICS, train=train, schedule=SHARED + ("hidden",), checkpointed=True,
    device=None, weights=RunWeights(step_cost, run_memory), settings=ClicSettings, sizes=SIZES,
    figures=FIGURES, claim_configs=FIGURES, make_config=make_config, results=results,
    book_configs=book_configs, claim_runs=claim_runs, watch_config=watch_config,
    watched=WATCHED, watched_run=WATCHED_RUN)


__all__ = ["AGENTS", "BOBS", "CONFIG_NAMES", "EXPERIMENT", "SIZES", "ClicSizes", "FIGURES",
           "SENSITIVITY", "WATCHED", "WATCHED_RUN",
           "watch_config", "book_configs", "claim_runs", "make_config",
           "results", "sensitivity_results"]
