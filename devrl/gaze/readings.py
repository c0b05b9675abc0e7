"""What Chapter 2's figures show where they go against the thesis, in words written from the trials.

They say why the tutor does not help at a low ν (Figure 2.3), and what the planner
changes (the planner comparison)."""

from __future__ import annotations

from devrl.book.numbers import bracket, readable
from devrl.gaze.analysis import accumulated_reward, discovered
from devrl.gaze.experiments import FIGURES, parse_name


def tutor_rows(results) -> list[dict]:
    """Per ν of Figure 2.3, with the tutor (μ = 1) and without (μ = 0): the trials that find the task.

    Each row also holds the mean reward at the last step of those that do and over all
    trials: whether the tutor changes how often the task is found, or what is collected
    once it is (eq. 2.8's gaze term competes with novelty for the agent's attention, §2.4)."""
    rows: dict = {}
    for name in FIGURES["2.3"]:
        parsed, runs = parse_name(name), results[name]
        found, final = discovered(runs), accumulated_reward(runs)[:, -1]
        row = rows.setdefault(parsed["nu"], {"ν": f"{parsed['nu']:g}"})
        who = "with the tutor" if parsed["mu"] else "without"
        row[f"found the task, {who}"] = f"{found.sum()} of {len(runs)}"
        row[f"reward of those, {who}"] = f"{final[found].mean():,.0f}" if found.any() else "—"
        row[f"_mean {who}"], row[f"_found {who}"] = final.mean(), found.mean()
    return list(rows.values())


def tutor_reading(rows: list[dict]) -> str:
    """The sentence under Figure 2.3 for the ν where the tutor lowers the mean accumulated reward.

    It says whether it is fewer trials finding the task, or less reward once found."""
    worse = [r for r in rows if r["_mean with the tutor"] < r["_mean without"]]
    if not worse:
        return "With the tutor the mean accumulated reward is higher at every ν, as the thesis says."
    parts = [f"at ν = {r['ν']}, {r['found the task, with the tutor']} trials find the task with "
             f"the tutor against {r['found the task, without']} without, and those that do "
             f"collect {r['reward of those, with the tutor']} against {r['reward of those, without']}"
             for r in worse]
    fewer = all(r["_found with the tutor"] < r["_found without"] for r in worse)
    cause = ("The deficit is in discovery, and a trial that never finds the task collects "
             "nothing (the all-or-nothing outcomes of Figure 2.4). A likely mechanism, not "
             "measured here: with little curiosity, the gaze bonus holds the agent's attention "
             "where the tutor looks rather than on untried actions." if fewer else
             "The deficit is not only in how often the task is found.")
    return (f"Against the thesis' caption, the mean accumulated reward is lower with the "
            f"tutor at ν = {', '.join(r['ν'] for r in worse)}: {'; '.join(parts)}. {cause}")


def planner_reading(comparison, claims_of) -> str:
    """What the planner changes on Figure 2.3's configurations, in words.

    It gives the mean reward at the last step under each planner (its range over the
    configurations) and the verdicts of Figure 2.3's claims computed on each planner's
    trials (``claims_of(results)``)."""
    finals = {planner: {name: accumulated_reward(runs)[:, -1].mean() for name, runs in results.items()}
              for planner, results in comparison.items()}
    lower = sum(finals["uct"][n] < finals["vi"][n] for n in finals["vi"])
    verdicts = {planner: claims_of(results) for planner, results in comparison.items()}
    changed = [f"“{a.thesis}” ({a.verdict} → {b.verdict})"
               for a, b in zip(verdicts["vi"], verdicts["uct"]) if a.verdict != b.verdict]
    trials = len(next(iter(comparison["vi"].values())))
    span = {p: bracket(*(readable(float(round(v))) for v in (min(f.values()), max(f.values()))))
            for p, f in finals.items()}
    levels = (f"On the comparison's {trials} trials per configuration, UCT accumulates less "
              f"than value iteration in {lower} of {len(finals['vi'])} configurations (mean "
              f"reward at the last step over the configurations: value iteration {span['vi']}, "
              f"UCT {span['uct']})")
    if not changed:
        return (f"{levels}; Figure 2.3's {len(verdicts['vi'])} claims keep their verdicts under "
                f"UCT. The planner moves the levels, not the verdicts.")
    return (f"{levels}; {len(changed)} of Figure 2.3's {len(verdicts['vi'])} claims change "
            f"verdict under UCT: {'; '.join(changed)}. Those verdicts depend on the planner; "
            f"the page's are value iteration's (a deviation, in the Deviations table).")
