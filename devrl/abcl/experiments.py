"""The runs behind Figures 3.3-3.5 (thesis §3.3.3): three strategies over ε."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from devrl.abcl.curriculum import STRATEGIES
from devrl.abcl.settings import AbclSettings
from devrl.abcl.training import SHARED, AbclBatch
from devrl.book.animation import watched
from devrl.learning.settings import resolve
from devrl.runs.experiment import ClaimRuns, Experiment, RunSizes
from devrl.runs.profiles import Profile
from devrl.runs.store import ResultStore
from devrl.runs.validation import check_choice, check_int
from devrl.runs.weights import RunWeights
from devrl.verdicts.sensitivity import deviation_runs

#: The numerics version: part of every stored run's key. Bump it when a change
#: moves the numbers (the fingerprint test says so), then re-record the
#: fingerprint (``python -m devrl fingerprint --record abcl``).
NUMERICS = 2
ROOT_SEED = 20180423


@dataclass(frozen=True)
class AbclSizes(RunSizes):
    """Chapter 3's run sizes (§3.3): independent runs per strategy and DDPG training steps."""

    log_every: int  # evaluation / curriculum test period (1000 in the thesis)
    warmup: int  # updates start once more than this many transitions are stored (192)


#: ``paper`` is the thesis protocol; ``small``'s runs end before the thesis' time
#: points (its claims are not testable there).
SIZES = {"smoke": AbclSizes(runs=2, steps=600, log_every=200, warmup=64),
         "small": AbclSizes(runs=4, steps=100_000, log_every=1_000, warmup=192),
         "paper": AbclSizes(runs=10, steps=500_000, log_every=1_000, warmup=192)}


def make_config(strategy: str, profile: Profile, /, **overrides) -> dict:
    """The full settings of one strategy at ``profile``, checked before any compute."""
    check_choice("strategy", strategy, STRATEGIES)
    settings = resolve(AbclSettings, overrides, "ABCL")
    sizes = EXPERIMENT.sizes_at(profile)
    return {"strategy": strategy, "steps": sizes.steps, "log_every": sizes.log_every,
            "warmup": sizes.warmup, "root_seed": ROOT_SEED, **settings}


def train(specs, device, checkpoint=None):
    """Each run's curves, the (config, run) pairs ``specs`` trained as one batch (the store's compute).

    The batch resumes from and saves to ``checkpoint`` (on the one thread that
    :func:`devrl.runs.executors.execute` gives every batch)."""
    return AbclBatch(specs, device or "cpu").run(checkpoint=checkpoint)


#: Bytes a run holds while its batch trains (its replay, networks and optimiser
#: states), measured as the growth of a one-thread process's peak memory with the
#: runs of a batch at the paper's settings: 58 MB a run (2 against 6 runs).
RUN_MEMORY = 60e6


def run_memory(config: dict) -> float:
    """The bytes one run holds while it trains (:data:`RUN_MEMORY`).

    The executors cut a batch too large for a worker's memory by it."""
    return RUN_MEMORY


def step_cost(config: dict) -> float:
    """The cost of one agent-step of ``config`` relative to the chapter's other runs: 1.

    The executors weigh batches by it; it is 1 because every run trains the same networks on the
    same batch and update schedule."""
    return 1.0


#: The strategies each figure plots, and its claims compare.
FIGURES = {"3.3": list(STRATEGIES), "3.4": ["active"], "3.5": ["active"]}


def results(profile: Profile, store: ResultStore | None = None, names=None,
            runs: int | None = None, **overrides) -> dict[str, list]:
    """The runs of every strategy in ``names`` (all by default) at ``profile``, computed if missing.

    ``runs`` of them are returned, the profile's number by default."""
    names = list(STRATEGIES) if names is None else list(names)
    store = store or ResultStore()
    runs = EXPERIMENT.runs_at(profile) if runs is None else check_int("runs", runs, low=1)
    configs = [make_config(s, profile, **overrides) for s in names]
    return dict(zip(names, store.runs(EXPERIMENT, profile.name, configs, range(runs))))


#: Runs per strategy behind the sensitivity table (as Chapter 4's seeds).
SENSITIVITY_RUNS = 5
#: The departures from the original code that could move a verdict, each with the
#: code's value and the strategies whose runs it changes: those are recomputed with
#: it, the others' book runs stand for themselves (the window N of eq. 3.5 drives
#: ACTIVE-ε's choice of ε only; RANDOM-ε and the baseline merely log a cp with it).
#: (Others are not expected to move a verdict: the weight of the target networks'
#: initial values fades as (1 − τ)^k, below 1% after 5,000 of the 150,000 steps of
#: the first window; the replay's two excluded transitions are 2 of 10⁵–10⁶.)
SENSITIVITY: dict[str, tuple[dict, Sequence[str]]] = {"noise": ({"noise": "ou"}, STRATEGIES),
                                                     "n_cp": ({"n_cp": 10}, ("active",))}
#: How the sensitivity table names each deviation: in words, then the setting that reruns it.
SENSITIVITY_LABELS = {"noise": "the code's Ornstein–Uhlenbeck exploration noise (noise = 'ou')",
                      "n_cp": "the code's cp window N = 10 of eq. 3.5 (n_cp = 10)"}
#: Deviations run at some profiles only: the window N at the thesis protocol (and at
#: smoke, which runs every path of the page); `small`'s runs end before the thesis'
#: time points, where no claim is testable.
DEVIATION_PROFILES = {"n_cp": ("smoke", "paper")}


def sensitivity_configs(profile: Profile) -> list[tuple[str, dict]]:
    """(deviation, config) of every run behind the sensitivity table."""
    return [(deviation, make_config(s, profile, **override))
            for deviation, (override, strategies) in SENSITIVITY.items()
            if profile.name in DEVIATION_PROFILES.get(deviation, (profile.name,))
            for s in strategies]


def sensitivity_runs(profile: Profile) -> int:
    """Runs per strategy behind the sensitivity table at ``profile``."""
    return min(SENSITIVITY_RUNS, EXPERIMENT.runs_at(profile))


def sensitivity_results(profile: Profile,
                        store: ResultStore | None = None) -> dict[str, dict[str, list]]:
    """``{deviation: {strategy: runs}}`` for the sensitivity table, computed if missing.

    The book's runs of the same seeds stand for the strategies a deviation leaves unchanged."""
    changed = deviation_runs(EXPERIMENT, profile, sensitivity_configs(profile),
                             lambda deviation: sensitivity_runs(profile), "strategy", store)
    book = results(profile, store, runs=sensitivity_runs(profile))
    return {d: {s: found.get(s, book[s]) for s in STRATEGIES} for d, found in changed.items()}


#: The run the chapter's animation shows (:mod:`devrl.abcl.watch`): ACTIVE-ε, run 0.
WATCHED, WATCHED_RUN = "active", 0


def claim_runs(profile: Profile) -> list[ClaimRuns]:
    """The runs the chapter's claims read: every strategy's runs."""
    return [ClaimRuns(tuple(STRATEGIES), EXPERIMENT.runs_at(profile))]


def watch_config(profile: Profile) -> dict:
    """The watched run's configuration: the book's, marked so that its run is stored apart.

    Its run also keeps its final actor; its curves are the book run's."""
    return watched(make_config(WATCHED, profile))


def book_configs(profile: Profile) -> list[tuple[dict, int]]:
    """Every configuration the chapter shows at ``profile``, with its number of runs.

    They include those behind its sensitivity table, and the animation's run."""
    return ([(make_config(s, profile), EXPERIMENT.runs_at(profile)) for s in STRATEGIES]
            + [(config, sensitivity_runs(profile)) for _, config in sensitivity_configs(profile)]
            + [(watch_config(profile), WATCHED_RUN + 1)])


EXPERIMENT = Experiment(
    name="abcl", numerics=NUMERICS, train=train, schedule=SHARED, checkpointed=True,
    device=None, weights=RunWeights(step_cost, run_memory), settings=AbclSettings, sizes=SIZES,
    figures=FIGURES, claim_configs=FIGURES, make_config=make_config, results=results,
    book_configs=book_configs, claim_runs=claim_runs, watch_config=watch_config,
    watched=WATCHED, watched_run=WATCHED_RUN)
