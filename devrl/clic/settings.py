"""CLIC's settings: what :func:`devrl.clic.experiments.make_config` accepts as overrides.

They are the thesis' (§4.4.5), and the original code's (psFournier/clic) where the
thesis is silent, checked by :func:`devrl.learning.settings.resolve`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from devrl.clic.agent import HIDDEN
from devrl.learning.settings import setting


@dataclass(frozen=True)
class ClicSettings:
    gamma: float = setting(0.99, low=0.0, high=0.999)
    """Discount of the Q-learning target (§4.4.5)."""
    lr: float = setting(1e-3, low=0.0)
    """Adam's learning rate (§4.4.5)."""
    batch: int = setting(64, low=1)
    """Transitions per update (§4.4.5)."""
    replay: int = setting(100_000, low=1)
    """Capacity of the learner's replay buffer, in transitions (the code's)."""
    target_every: int = setting(1000, low=1)
    """Updates between hard copies of the online network into the target (the code's)."""
    timeout: int = setting(200, low=1)
    """Steps before an episode without success ends (the code's)."""
    window: int = setting(100, low=1)
    """l: the outcomes of each object's competence and learning progress (§4.4.4)."""
    demos: int = setting(25, low=1)
    """Bob's demonstrations per demonstration phase, every F_demo steps (the code's)."""
    n_imit: int = setting(100, low=1)
    """Imitation updates after each demonstration phase (the code's)."""
    demo_capacity: int = setting(1000, low=1)
    """Capacity of each object's demonstration buffer, in transitions (the code's)."""
    margin: float = setting(1.0)
    """The large-margin loss's margin on non-expert actions (eq. 4.3)."""
    min_demos: int = setting(64, low=1)
    """Demonstration transitions an object needs before it is imitated (the code's)."""
    temperature: float = setting(1.0)
    """Of the softmax over Q-values that chooses the learner's actions (the code's)."""
    bob_horizon: int = setting(200, low=1)
    """Steps Bob may take in one demonstration (the code's)."""
    lp: Literal["thesis", "code"] = "thesis"
    """The learning progress: eq. 4.4's |C_k − C_{k−l}|, or the code's (a lagged
    difference with a dead zone)."""
    early_lp: Literal["competence", "zero"] = "competence"
    """LP before an object has 2l outcomes: C_{k−l} taken as 0 (LP = C_k), or no
    progress yet; the thesis is silent."""
    reward: Literal["thesis", "code"] = "thesis"
    """Eq. 4.1's 0 on success, −1 otherwise, with Q-values starting at ≈ 0; or the
    code's 0 / +100, the same reward with every Q-value started at −100."""
    target_after_imitation: bool = True
    """Whether imitation ends with a hard target copy (the code's)."""
    empty_demos: bool = False
    """Whether each object's demonstration buffer is emptied after its phase."""
    hidden: list[int] = setting(list(HIDDEN), late=True)
    """The Q-network's hidden layers: the thesis' 32 × 32 (§4.4.5), the code's 400 × 300."""
    output_bias: Literal["zero", "code"] = setting("zero", late=True)
    """The output layer's biases start at 0, or (the code's Keras layers) U(±3e-4)."""
    learner_storage: Literal["step", "episode"] = setting("step", late=True)
    """The learner's transitions enter the replay at every step, or (the code's
    ``playroomGM.py``) all at once when their episode ends."""
    target_start: Literal["copied", "code"] = setting("copied", late=True)
    """The target network starts as a copy of the online one, or (the code's
    ``critic.py``, whose first copy is commented out) from its own initialisation."""
