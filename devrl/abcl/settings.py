"""DDPG's and the accuracy curriculum's settings, from thesis §3.3.2 and the original code.

The original code (pifouuu/deep-rl, branch ``dev_pf``) is followed where the thesis is
silent. They are what :func:`devrl.abcl.experiments.make_config` accepts as overrides,
checked by :func:`devrl.learning.settings.resolve`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from devrl.abcl.environment import EPISODE_STEPS, EPSILONS
from devrl.learning.settings import setting


@dataclass(frozen=True)
class AbclSettings:
    gamma: float = setting(0.99, low=0.0, high=0.999)
    """Discount of the critic's target (Algorithm 5)."""
    actor_lr: float = setting(1e-4, low=0.0)
    """The actor's Adam learning rate (the code's)."""
    critic_lr: float = setting(1e-3, low=0.0)
    """The critic's Adam learning rate (the code's)."""
    actor_eps: float = setting(1e-8, low=0.0)
    """The actor's Adam ε (the code's)."""
    critic_eps: float = setting(1e-7, low=0.0)
    """The critic's Adam ε (the code's Keras default)."""
    actor_grad: Literal["sum", "mean"] = "sum"
    """The actor's gradient over a minibatch: summed (the code) or averaged."""
    batch: int = setting(64, low=1)
    """Transitions per update."""
    replay: int = setting(1_000_000, low=1)
    """Capacity of the replay buffer, in transitions."""
    tau: float = setting(1e-3, low=0.0, high=1.0)
    """Rate of the target networks' soft updates."""
    epsilons: list[float] = setting(list(EPSILONS))
    """The accuracies ε a strategy chooses among (§3.3.2)."""
    beta: float = setting(4.0, low=0.0)
    """β of eq. 3.6: P(ε_i) ∝ cp_i^β (the code's default: 1)."""
    mixing: float = setting(0.0, low=0.0, high=1.0)
    """Probability of a uniform draw instead of eq. 3.6 (the code's ``alpha``, default 1)."""
    n_cp: int = setting(3, low=1)
    """N of eq. 3.5: tests per half-window of the competence progress (the code's default: 10)."""
    test_targets: int = setting(10, low=1)
    """Targets of each competence test, shared by the four ε."""
    fixed_test_targets: bool = False
    """Whether every test reuses the same targets (the code redraws them)."""
    test_arms: Literal["fresh", "shared"] = "fresh"
    """The arm's start in a competence test: redrawn for each episode (the code) or
    the same for the four ε."""
    last_step_success: bool = False
    """Whether a success on an episode's last step counts (the code's does not)."""
    eval_episodes: int = setting(10, low=1)
    """Episodes of each evaluation of the online actor (Figure 3.3)."""
    eval_epsilon: float = setting(0.02, low=0.0)
    """The accuracy the evaluations and Figure 3.3 measure success at."""
    noise: Literal["none", "ou"] = "none"
    """Exploration noise: none (§3.3.2), or the code's Ornstein-Uhlenbeck noise."""
    episode_steps: int = setting(EPISODE_STEPS, low=1)
    """Steps of an episode (Reacher's 50)."""
    target_start: Literal["copied", "code"] = setting("copied", late=True)
    """The target networks start as copies of the online ones, or (the code) from
    their own initialisation."""
    replay_sampling: Literal["uniform", "code"] = setting("uniform", late=True)
    """Minibatches uniform over every stored transition, or (the code's
    ``random_integers(n − 2)``) never the oldest nor the newest."""
    precision: Literal["fp32", "bf16"] = setting("fp32", late=True)
    """The update's products in fp32, or in bf16 under autocast (the parameters,
    Adam, the soft updates, acting and the tests stay fp32); shared by a batch."""
