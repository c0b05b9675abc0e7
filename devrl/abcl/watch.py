"""Chapter 3's animation: ACTIVE-ε's Reacher arm reaching random targets at ε = 0.05, then 0.02.

The arm is run 0's, at the end of its training, with deterministic actions of its
final online actor, rendered by MuJoCo's own renderer offscreen (``MUJOCO_GL=egl``
unless set; where no OpenGL context can be made the animation is skipped with a
message saying why).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import torch

from devrl.abcl import experiments
from devrl.abcl.agent import BatchedActor
from devrl.abcl.environment import EPISODE_STEPS
from devrl.book import animation
from devrl.learning.nets import FlatParameters
from devrl.runs.profiles import Profile
from devrl.runs.store import ResultStore

EPSILONS = (0.05, 0.02)
TARGETS = 3  # episodes per ε
SIZE = 320  # pixels: the arm and the target visible on the page
FPS = 12
ENV_SEED = 0
#: Seen from above, the arena filling the frame.
CAMERA = {"trackbodyid": 0, "distance": 0.75, "elevation": -90.0, "azimuth": 90.0,
          "lookat": np.array([0.0, 0.0, 0.0])}


def watched_run(profile: Profile, store: ResultStore, book_run) -> dict[str, np.ndarray]:
    """The watched run's curves (computed if missing), refused if they differ from ``book_run``'s.

    ``book_run`` is the stored run it repeats."""
    return animation.watched_run(experiments.EXPERIMENT, profile, store, book_run)


def greedy_actor(actor: np.ndarray):
    """π(s) of the final online actor, from its flat parameters."""
    net = BatchedActor(1, [torch.Generator().manual_seed(0)])
    FlatParameters(net).load_state_dict({"data": torch.as_tensor(actor)[None]})

    def act(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return net(torch.as_tensor(obs, dtype=torch.float32)[None, None])[0, 0].numpy()
    return act


def episodes(actor: np.ndarray, render: bool = True):
    """Each episode's ε, its frames (or None), whether it succeeded, and its steps."""
    import gymnasium as gym

    import devrl.abcl.environment  # noqa: F401  (registers devrl/ReacherAccuracy-v0)

    os.environ.setdefault("MUJOCO_GL", "egl")
    act = greedy_actor(actor)
    kwargs: dict[str, Any] = dict(render_mode="rgb_array", width=SIZE, height=SIZE,
                  default_camera_config=CAMERA) if render else {}
    env = gym.make("devrl/ReacherAccuracy-v0", **kwargs)
    out = []
    try:
        for k, epsilon in enumerate(np.repeat(EPSILONS, TARGETS)):
            obs, _ = env.reset(seed=ENV_SEED + k, options={"epsilon": float(epsilon)})
            frames, done, steps = [_render(env)] if render else [], False, 0
            while not done and steps < EPISODE_STEPS:
                obs, _, done, _, _ = env.step(act(obs))
                steps += 1
                if render:
                    frames.append(_render(env))
            out.append((float(epsilon), frames if render else None, bool(done), steps))
    finally:
        env.close()
    return out


def outcome(curves: dict[str, np.ndarray]) -> str:
    """What the animation shows, in a sentence: per ε, the targets reached and in how many steps."""
    shown = episodes(curves["actor"], render=False)
    parts = []
    for epsilon in EPSILONS:
        steps = [n for e, _, success, n in shown if e == epsilon and success]
        parts.append(f"at ε = {epsilon:g} it reaches {len(steps)} of {TARGETS} targets"
                     + (f" (in {', '.join(map(str, steps))} steps)" if steps else
                        f" within {EPISODE_STEPS} steps"))
    return "Its final actor: " + "; ".join(parts) + "."


def _render(env) -> np.ndarray:
    try:
        return env.render()
    except Exception as error:  # MuJoCo's GL backends raise many kinds
        raise animation.RenderingUnavailable(f"MuJoCo cannot render offscreen here "
                                   f"(MUJOCO_GL={os.environ.get('MUJOCO_GL')}): {error}") from None


def frames(curves: dict[str, np.ndarray]) -> list[np.ndarray]:
    """The episodes' frames, each labelled with its ε and, at its end, its outcome."""
    from matplotlib import font_manager
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.truetype(font_manager.findfont("DejaVu Sans"), 11)
    out = []
    for epsilon, shown, success, _steps in episodes(curves["actor"]):
        for k, frame in enumerate(shown):
            image = Image.fromarray(frame)
            draw = ImageDraw.Draw(image)
            label = f"ε = {epsilon:g}   step {k}"
            if k == len(shown) - 1:
                label += "   reached" if success else "   not reached"
            # inside the arena, on a light box: the border is dark and a label on it is lost
            box = draw.textbbox((18, 16), label, font=font)
            draw.rectangle((box[0] - 3, box[1] - 2, box[2] + 3, box[3] + 2), fill=(235, 235, 235))
            draw.text((18, 16), label, fill=(0, 0, 0), font=font)
            out += [np.asarray(image)] * (1 if k < len(shown) - 1 else 6)
    return out
