"""TEXPLORE-VANIR's settings (thesis §2.1.2, §2.2, and the original code where the thesis is silent).

They are what :func:`devrl.gaze.experiments.make_config` accepts as overrides,
checked by :func:`devrl.learning.settings.resolve`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from devrl.learning.settings import setting


@dataclass(frozen=True)
class GazeSettings:
    planner: Literal["vi", "uct"] = "vi"
    """Value iteration on the learnt model (the book's), or TEXPLORE's UCT(λ) (§2.1.2)."""
    gamma: float = setting(0.9, low=0.0, high=0.999)
    """Discount of the planner (§2.2)."""
    lam: float = setting(0.1, low=0.0, high=1.0)
    """UCT(λ)'s mix of rollout returns and bootstrapped values (eq. 2.5)."""
    depth: int = setting(100, low=1)
    """UCT's rollout depth."""
    rollouts: int = setting(20, low=1)
    """UCT's rollouts per real step."""
    sweeps: int = setting(20, low=1)
    """Value iteration's most sweeps per real step, warm-started from the last step's values."""
    tolerance: float = setting(1e-3, low=0.0)
    """Value iteration stops once no value moves by more than this."""
    trees: int = setting(5, low=1)
    """C4.5 trees in each random forest of the factored model (§2.1.2)."""
    share: float = setting(0.55, low=0.0, high=1.0)
    """Probability that an experience trains each tree."""
    skip: float = setting(0.2, low=0.0, high=1.0)
    """Probability that a candidate split is skipped."""
    tutor_retarget: bool = True
    """At the switch of Figure 2.7 the tutor looks at the new task's box, or keeps the old one."""
