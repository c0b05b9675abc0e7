"""Chapter 2: real steps per second per trial of TEXPLORE-VANIR (model update +
planning) at the paper sizes, for both planners, the time the whole paper
profile takes at the measured rates, and the time it took, summed from the
committed paper runs' provenance.

    .venv/bin/python benchmarks/gaze_steps.py [--trials 4] [--steps 200]

The rate falls as the model settles (fewer rebuilds), so the first steps of a
trial are the slowest: measure at least 200 steps.
"""

import argparse
import time

import host

from devrl.gaze.agent import GazeTrials
from devrl.gaze.experiments import EXPERIMENT, NUMERICS, book_configs, make_config
from devrl.gaze.model import StateSpace
from devrl.runs.profiles import PROFILES
from devrl.runs.store import ResultStore


def seconds_per_trial_step(planner: str, trials: int, steps: int) -> float:
    config = dict(make_config("ANY/R100/mu1/nu10", PROFILES["paper"], planner=planner), steps=steps)
    batch = GazeTrials([(config, t) for t in range(trials)], StateSpace())
    began = time.perf_counter()
    batch.run()
    return (time.perf_counter() - began) / (trials * steps)


def paper_trial_steps(planner: str) -> int:
    return sum(trials * config["steps"] for config, trials in book_configs(PROFILES["paper"])
               if config["planner"] == planner)


def committed_core_seconds(store: ResultStore) -> tuple[dict[str, float], int]:
    """Each planner's core-seconds in the committed paper runs (each run's share of
    its batch's wall time), and how many of the profile's runs are missing."""
    paper = PROFILES["paper"]
    seconds, missing = {"vi": 0.0, "uct": 0.0}, 0
    for config, trials in book_configs(paper):
        for trial in range(trials):
            run = store.load(EXPERIMENT, paper.name, config, NUMERICS, trial)
            if run is None:
                missing += 1
            else:
                seconds[config["planner"]] += run.record["wall_time_s"]
    return seconds, missing


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=4)
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    print(host.describe())
    with host.StolenShare() as stolen:
        rates = {p: seconds_per_trial_step(p, args.trials, args.steps) for p in ("vi", "uct")}
    for planner, seconds in rates.items():
        print(f"{planner}: {1 / seconds:7.1f} real steps/s per trial "
              f"({args.trials} trials × {args.steps} steps)")
    print(stolen)
    total = sum(paper_trial_steps(p) * s for p, s in rates.items())
    print(f"paper profile at these rates: {total / 3600:.1f} h on one core "
          f"({paper_trial_steps('vi'):,} value-iteration and {paper_trial_steps('uct'):,} "
          f"UCT trial-steps)")
    measured, missing = committed_core_seconds(ResultStore())
    print("paper profile as committed: " + ", ".join(
        f"{p} {s / 60:.0f} core-min" for p, s in measured.items())
        + f"; total {sum(measured.values()) / 3600:.2f} h on one core"
        + (f" ({missing} runs not computed yet)" if missing else ""))


if __name__ == "__main__":
    main()
