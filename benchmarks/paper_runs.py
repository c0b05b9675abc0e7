"""The paper profile's main runs as the benchmarks train them: Chapter 3's 3
strategies × 10 seeds and Chapter 4's 17 configurations × 10 seeds, at the
paper's sizes with the run length (and Chapter 4's warm-up) each benchmark sets,
so that every timed step is an update like those of a paper run."""

from __future__ import annotations

from devrl.runs.profiles import PROFILES

PAPER = PROFILES["paper"]


def abcl_runs(steps: int | None = None) -> list[tuple[dict, int]]:
    """(config, seed) of Chapter 3's 30 main runs, each ``steps`` long (the paper's
    by default)."""
    from devrl.abcl.curriculum import STRATEGIES
    from devrl.abcl.experiments import make_config

    length = {} if steps is None else {"steps": steps}
    return [(dict(make_config(name, PAPER), **length), seed)
            for name in STRATEGIES for seed in range(PAPER.abcl.runs)]


def clic_runs(steps: int, warmup: int) -> list[tuple[dict, int]]:
    """(config, seed) of Chapter 4's 170 main runs, each ``steps`` long, updating
    from step ``warmup`` on (the paper's is 10,000)."""
    from devrl.clic.experiments import CONFIG_NAMES, make_config

    return [(dict(make_config(name, PAPER), steps=steps, warmup=warmup), seed)
            for name in CONFIG_NAMES for seed in range(PAPER.clic.runs)]
