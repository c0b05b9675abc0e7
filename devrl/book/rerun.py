"""One thesis figure again with other settings, and its claims judged on those runs.

For example:

    python -m devrl figure 4.3 --set '{"hidden": [400, 300]}' --runs 3 --out /tmp/wide

The figure's configurations (those its claims compare) are computed with the
settings changed (``--set``: a JSON object of the chapter's settings, validated
before any compute), stored beside the book's runs (a changed setting is a
different configuration, so nothing of the book's is replaced), drawn as the
page draws them into ``--out`` (PNG, SVG, CSV) and their claims printed with
their verdicts. The cost is estimated first from the stored records
(:func:`devrl.runs.status.estimate`); ``--dry-run`` stops there.
"""

from __future__ import annotations

import importlib
import json
from pathlib import Path

from devrl import chapters
from devrl.book import plotting
from devrl.book.reporting import interval_text
from devrl.runs.profiles import get_profile
from devrl.runs.progress import duration
from devrl.runs.status import estimate
from devrl.runs.store import ResultStore, RunResult
from devrl.runs.validation import ParameterError, check_choice


def figure_names(spec, figure: str) -> list[str]:
    """The configurations behind ``figure`` and its claims, in the chapter's order.

    ``figure`` is e.g. "4.2" (Figures 4.2A and 4.2B)."""
    experiment = spec.experiment
    keys = [k for k in {**experiment.figures, **experiment.claim_configs}
            if k.rstrip("ABCD") == figure]
    return list(dict.fromkeys(n for k in keys for n in experiment.claim_configs.get(
        k, experiment.figures.get(k, ()))))


def rerunnable(spec, figure: str) -> bool:
    """Whether ``figure`` ("4.3") is one the `figure` command reruns.

    Those are the numbered figures of ``spec``'s chapter with configurations behind them."""
    return figure.split(".", 1)[1].isdigit() and bool(figure_names(spec, figure))


def _chapter_of(figure: str):
    number = figure.split(".", 1)[0]
    spec = chapters.chapter(int(number) if number.isdigit() else number)
    check_choice("figure", figure, [f"{number}.{f}" for f in spec.figures
                                    if rerunnable(spec, f"{number}.{f}")])
    return spec


def overrides_of(text: str) -> dict:
    """``--set``'s JSON object; a clear error naming the option otherwise."""
    try:
        value = json.loads(text)
    except ValueError as error:
        raise ParameterError(f"--set must be a JSON object of settings: {error}") from None
    if not isinstance(value, dict):
        raise ParameterError(f"--set must be a JSON object of settings, got {text!r}")
    return value


def command(figure: str, overrides: dict | None = None, runs: int | None = None) -> str:
    """The command line that reruns ``figure`` with ``overrides``."""
    settings = f" --set '{json.dumps(overrides)}'" if overrides else ""
    return f"python -m devrl figure {figure}{settings}" + (f" --runs {runs}" if runs else "")


def _missing(store: ResultStore, spec, profile, config: dict, runs: int) -> int:
    """The runs of ``config`` the store cannot serve (absent or corrupt).

    They are read as :func:`devrl.runs.status.survey` reads them: without the side effects of
    planning."""
    return sum(not isinstance(store.stored(spec.experiment, profile.name, config, r), RunResult)
               for r in range(runs))


def cost(figure: str, profile_name: str, store: ResultStore | None = None,
         overrides: dict | None = None, runs: int | None = None) -> str:
    """What computing ``figure``'s runs with ``overrides`` would take here, in words.

    It gives the runs not stored yet, and their time from the stored records, as one batch
    of them."""
    spec, profile = _chapter_of(figure), get_profile(profile_name)
    store = store or ResultStore()
    runs = runs or spec.runs(profile)
    configs = [spec.experiment.make_config(n, profile, **(overrides or {}))
               for n in figure_names(spec, figure)]
    missing = [_missing(store, spec, profile, c, runs) for c in configs]
    if not any(missing):
        return f"all {len(configs)} × {runs} runs stored: nothing to compute"
    totals, basis = estimate(store, spec.experiment, profile.name,
                             [c for c, k in zip(configs, missing) for _ in range(k)])[:2]
    todo = f"{sum(missing)} of {len(configs)} × {runs} runs to compute"
    if not totals:
        return f"{todo}, time unknown (no stored run to estimate from)"
    device, seconds = min(totals.items(), key=lambda item: item[1])
    return f"{todo}, ≈ {duration(seconds)} of one {device} worker ({basis})"


def rerun_line(figure: str, profile_name: str, store: ResultStore | None = None) -> str:
    """What a figure's section says of rerunning it.

    It gives the command with the chapter's example setting, and what that command's runs
    cost at this profile from scratch: priced from the stored runs of that setting where
    every configuration has some, otherwise from the chapter's other runs scaled by its
    model of an agent-step's cost (:func:`devrl.runs.status.estimate`), and the line says
    which."""
    spec, profile = _chapter_of(figure), get_profile(profile_name)
    store = store or ResultStore()
    setting = dict(spec.example_setting)
    configs = [spec.experiment.make_config(n, profile, **setting)
               for n in figure_names(spec, figure)]
    runs = spec.runs(profile)
    # as one batch of all the runs, as the command computes them
    found = estimate(store, spec.experiment, profile.name,
                     [c for c in configs for _ in range(runs)])
    if not found.seconds:
        when = "time unknown (no stored run to price it from)"
    elif found.matched:
        when = (f"≈ {duration(min(found.seconds.values()))} of one core here, priced from the "
                f"{found.source} runs of this setting")
    else:
        when = (f"≈ {duration(min(found.seconds.values()))} of one core here, estimated from the "
                f"chapter's {found.source} runs at other settings and its model of what an "
                f"agent-step costs (no run of this setting with a measured time is stored)")
    plural = "s" if len(configs) != 1 else ""
    return (f"Rerun with another setting, e.g. `{command(figure, setting)}`: its "
            f"{len(configs)} configuration{plural} × {runs} {spec.run_word} at profile "
            f"{profile.name} take {when}. Any setting of the chapter can be given; "
            f"`--dry-run` prices it the same way before computing anything.")


def rerun(figure: str, profile_name: str, overrides: dict, runs: int | None, out: Path,
          store: ResultStore | None = None) -> tuple[list[Path], list]:
    """Compute (or load) ``figure``'s runs with ``overrides``; return its files and claims on them.

    The figure is saved into ``out``."""
    spec, profile = _chapter_of(figure), get_profile(profile_name)
    names = figure_names(spec, figure)
    results = spec.experiment.results(profile, store, names, runs=runs, **overrides)
    number = figure.split(".", 1)[1]
    draw = getattr(importlib.import_module(f"devrl.{spec.package}.figures"),
                   f"figure_{spec.number}_{number}")
    judge = getattr(importlib.import_module(f"devrl.{spec.package}.claims"),
                    f"claims_{spec.number}_{number}")
    plotting.use_style()
    paths = plotting.save_figure(draw(results), out, spec.number, number)
    return paths, judge(results, profile.name)


def main(figure: str, profile: str | None, overrides_text: str, runs: int | None,
         out: Path, results: Path | None, dry_run: bool) -> int:
    """The ``figure`` command: validate, say the cost, compute, draw, judge."""
    spec = _chapter_of(figure)
    profile = profile or spec.profile
    overrides = overrides_of(overrides_text)
    store = ResultStore(results)
    for name in figure_names(spec, figure):  # every setting checked before any compute
        spec.experiment.make_config(name, get_profile(profile), **overrides)
    print(f"Figure {figure} at {profile} with {overrides or 'the book settings'}: "
          f"{cost(figure, profile, store, overrides, runs)}", flush=True)
    if dry_run:
        return 0
    paths, claims = rerun(figure, profile, overrides, runs, out, store)
    print("saved " + ", ".join(str(p) for p in paths))
    for c in claims:
        print(f"{c.figure} “{c.thesis}”: {c.verdict} ({c.statistic} = {interval_text(c)}, "
              f"n = {c.n})")
    return 0
