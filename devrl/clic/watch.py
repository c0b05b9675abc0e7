"""Chapter 4's animation: CLIC taught by Bob in Eh, pursuing each object in turn from the start.

The run is seed 0, the book's run, trained again with its final network kept; it
pursues the objects greedily, in the environment's gymnasium face.

The watched run is trained beside the book's runs (same numbers: its curves
must equal the book run's, or it is refused), so this is the agent behind the
figures at the end of its training.
"""

from __future__ import annotations

import numpy as np
import torch

from devrl.book import animation
from devrl.book.animation import figure_frame
from devrl.clic import experiments
from devrl.clic.agent import agent_inputs, head_values, q_network
from devrl.clic.environment import ClicEnv
from devrl.clic.layouts import get_layout
from devrl.learning.nets import FlatParameters
from devrl.runs.profiles import Profile
from devrl.runs.store import ResultStore

FPS = 5
#: Steps shown per object before giving up (the training episodes' timeout is 200).
MAX_STEPS = 40
ENV_SEED = 0  # the sticky actions' draws


def watched_run(profile: Profile, store: ResultStore, book_run) -> dict[str, np.ndarray]:
    """The watched run's curves (computed if missing).

    They are refused if they differ from ``book_run``'s, the stored run it repeats."""
    return animation.watched_run(experiments.EXPERIMENT, profile, store, book_run)


def greedy_policy(online: np.ndarray, layout):
    """The learner's greedy policy: its action for (observation, object pursued).

    The policy is built from the learner's final network's flat parameters."""
    n = len(layout.objects)
    net = q_network(1, n, [torch.Generator().manual_seed(0)])
    FlatParameters(net).load_state_dict({"data": torch.as_tensor(online)[None]})
    lengths = torch.tensor([layout.lengths])

    def act(obs: np.ndarray, goal: int) -> int:
        with torch.no_grad():
            q = net(agent_inputs(torch.as_tensor(obs)[None, None], lengths))
            return int(head_values(q, torch.tensor([[goal]]))[0, 0].argmax())
    return act


def rollouts(online: np.ndarray, layout_name: str = "Eh") -> list[tuple[int, list, bool]]:
    """For each object in order: (object, observations from the start, reached)."""
    layout = get_layout(layout_name)
    act = greedy_policy(online, layout)
    out = []
    for goal in range(len(layout.objects)):
        env = ClicEnv(layout_name, goal=goal)
        obs, _ = env.reset(seed=ENV_SEED + goal)
        seen, done = [obs], False
        while not done and len(seen) <= MAX_STEPS:
            obs, _, done, _, _ = env.step(act(obs, goal))
            seen.append(obs)
        out.append((goal, seen, bool(done)))
    return out


def outcome(curves: dict[str, np.ndarray], layout_name: str = "Eh") -> str:
    """What the animation shows, in a sentence.

    The sentence gives the objects reached, in how many steps, and those not reached
    within :data:`MAX_STEPS`."""
    shown = rollouts(curves["online"], layout_name)
    reached = [f"O{goal + 1} in {len(seen) - 1} steps" for goal, seen, done in shown if done]
    missed = [f"O{goal + 1}" for goal, _, done in shown if not done]
    return (f"Its final network completes {len(reached)} of {len(shown)} objects"
            + (f" ({', '.join(reached)})" if reached else "")
            + (f"; {', '.join(missed)} not within {MAX_STEPS} steps." if missed else "."))


def frames(curves: dict[str, np.ndarray], layout_name: str = "Eh") -> list[np.ndarray]:
    """The animation's frames: the grid of Figure 4.1 with the learner and the objects' states.

    There is one frame per step of each pursuit (the last one held a moment)."""
    import matplotlib.pyplot as plt

    from devrl.clic.figures import draw_layout

    layout = get_layout(layout_name)
    fig, ax = plt.subplots(figsize=(3.4, 3.9), dpi=120)  # the cells' numbers legible
    draw_layout(ax, layout)  # drawn once: only the learner and the texts change
    learner = ax.scatter([0.5], [0.5], s=160, c="black", marker="D", zorder=5)
    title = ax.set_title("", fontsize=9)
    out = []
    for goal, seen, reached in rollouts(curves["online"], layout_name):
        for k, obs in enumerate(seen):
            learner.set_offsets([[obs[0] + 0.5, obs[1] + 0.5]])
            end = ("" if k < len(seen) - 1 else ": reached" if reached
                   else f": not reached in {MAX_STEPS} steps")
            title.set_text(f"{layout_name}, pursuing O{goal + 1}, step {k}{end}")
            ax.set_xlabel("  ".join(f"O{i + 1} {s}/{n}" for i, (s, n) in
                                    enumerate(zip(obs[2:], layout.lengths))), fontsize=7)
            frame = figure_frame(fig)
            out += [frame] * (1 if k < len(seen) - 1 else 3)
    plt.close(fig)
    return out
