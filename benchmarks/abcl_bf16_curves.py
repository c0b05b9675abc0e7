"""Chapter 3: do the learning curves survive ``precision="bf16"``? The three
strategies' runs at a profile in bf16 against the committed fp32 runs of the same
seeds (the option is offered only if the curves are indistinguishable).

    .venv/bin/python benchmarks/abcl_bf16_curves.py [--profile small]

Computes the bf16 runs if the store lacks them (at ``small``: 12 runs of 100,000
steps, ≈ 1 h of one core here), stores them with their provenance, then prints,
per strategy and measure, the mean over runs in fp32 and bf16 and the paired
Student-t interval of bf16 − fp32 (run r of both shares its seed), and saves the
curves beside each other as ``benchmarks/abcl_bf16_<profile>.png``.
"""

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from devrl.abcl import experiments as ex
from devrl.abcl.analysis import episode_shares, steps_of, success
from devrl.abcl.claims import all_claims, window_mean
from devrl.abcl.figures import STRATEGY_LABELS
from devrl.book.plotting import band_plot, use_style
from devrl.runs.profiles import get_profile
from devrl.verdicts.stats import area_under_curve, paired_t_interval

#: The last fifth of a run: its "end" at any profile (a benchmark, not a claim).
FINAL = 0.2


def measures(runs, strategy: str) -> dict[str, np.ndarray]:
    """Per run: mean success at ε = 0.02 over the run and over its last fifth,
    and (ACTIVE-ε) its share of episodes at ε ≥ 0.04 over the run."""
    steps, rate = steps_of(runs), success(runs)
    values = {"success, whole run (area)": area_under_curve(rate, steps),
              "success, last fifth": window_mean(rate, steps, int(steps[-1] * (1 - FINAL)),
                                                 int(steps[-1]))}
    if strategy == "active":
        shares = episode_shares(runs, cumulative=True)[:, -1]
        values["share of ε ≥ 0.04, whole run"] = shares[:, 2:].sum(-1)
    return values


def wall(runs) -> float:
    return max(r.record["batch_wall_time_s"] for r in runs)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="small")
    args = parser.parse_args()
    profile = get_profile(args.profile)
    fp32, bf16 = ex.results(profile), ex.results(profile, precision="bf16")
    sizes = ex.EXPERIMENT.sizes_at(profile)
    print(f"profile {profile.name}: {sizes.runs} runs per strategy × "
          f"{sizes.steps:,} steps; batch walls fp32 {wall(fp32['active']):,.0f} s, "
          f"bf16 {wall(bf16['active']):,.0f} s (different loads: not a speed measurement)")
    print("| strategy | measure | fp32 | bf16 | bf16 − fp32 [95% paired t] |\n|---|---|---|---|---|")
    for strategy in ex.STRATEGIES:
        ours, theirs = measures(fp32[strategy], strategy), measures(bf16[strategy], strategy)
        for name, a in ours.items():
            mean, low, high = paired_t_interval(theirs[name], a)
            print(f"| {STRATEGY_LABELS[strategy]} | {name} | {a.mean():.3f} | "
                  f"{theirs[name].mean():.3f} | {mean:+.3f} [{low:+.3f}, {high:+.3f}] |")
    pairs = list(zip(all_claims(fp32, profile.name), all_claims(bf16, profile.name)))
    print(f"claims with the same verdict: {sum(a.verdict == b.verdict for a, b in pairs)} of "
          f"{len(pairs)}; fp32's verdicts: {sorted({a.verdict for a, _ in pairs})}")
    use_style()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4), sharey=True)
    for ax, strategy in zip(axes, ex.STRATEGIES):
        for runs, label, style in ((fp32, "fp32", "-"), (bf16, "bf16", "--")):
            band_plot(ax, steps_of(runs[strategy]) / 1000, success(runs[strategy]), label,
                      center="mean", linestyle=style)
        ax.set(title=STRATEGY_LABELS[strategy], xlabel="steps (×1000)", ylim=(-0.02, 1.02))
    axes[0].set_ylabel("success rate at ε = 0.02")
    axes[0].legend(loc="upper left")
    path = Path(__file__).parent / f"abcl_bf16_{profile.name}.png"
    fig.savefig(path, dpi=110, bbox_inches="tight", metadata={"Software": None})
    print(f"curves: {path}")


if __name__ == "__main__":
    main()
