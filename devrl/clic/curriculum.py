"""Competence, learning progress and the curriculum over objects (thesis §4.4.4).

Competence C_k(O_i) is the mean success of the last l = 100 training episodes
that pursued O_i; learning progress LP_k(O_i) = |C_k(O_i) − C_{k−l}(O_i)|,
where C_{k−l} is the competence l episodes earlier. Objects are drawn with
p(O_i) = ε'/N + (1 − ε') LP_i / Σ_j LP_j (uniform when Σ LP = 0).
"""

from __future__ import annotations

import torch

from devrl.runs.validation import check_int

#: Dead zone of the original code's progress measure.
CODE_DEAD_ZONE = 0.05
#: Competence snapshots between the two ends of the code's progress (≈ 18,000 steps).
CODE_LAG = 9


class Outcomes:
    """The last 2l episode outcomes (success 1, failure 0) of each run and object."""

    def __init__(self, runs: int, objects: int, window: int = 100, device="cpu"):
        self.window = check_int("window", window, low=1)
        self.history = torch.zeros((runs, objects, 2 * window), device=device)
        self.count = torch.zeros((runs, objects), dtype=torch.long, device=device)

    def add(self, runs: torch.Tensor, objects: torch.Tensor, success: torch.Tensor) -> None:
        """Record one finished episode for each (run, object) pair given."""
        slot = self.count[runs, objects] % self.history.shape[-1]
        self.history[runs, objects, slot] = success.float()
        self.count[runs, objects] += 1

    def _window_mean(self, first_age: int) -> torch.Tensor:
        size = self.history.shape[-1]
        slots = torch.arange(size, device=self.history.device)
        age = (self.count[..., None] - 1 - slots) % size  # episodes since each slot's outcome
        inside = (age >= first_age) & (age < first_age + self.window) & (age < self.count[..., None])
        total = (self.history * inside).sum(-1)
        return total / inside.sum(-1).clamp(min=1)

    def competence(self) -> torch.Tensor:
        """C_k: mean of the last (up to) l outcomes; 0 before any episode."""
        return self._window_mean(0)

    def thesis_progress(self, wait_full: torch.Tensor | bool = False) -> torch.Tensor:
        """LP_k = |C_k − C_{k−l}|, with C_{k−l} the mean of the (up to) l outcomes before the last l.

        The thesis is silent on the first 2l episodes: C_{k−l}
        is 0 while there are at most l outcomes (so LP = C_k), then the mean of the
        partial older window; for the runs where ``wait_full`` is true, LP = 0
        until 2l outcomes exist."""
        progress = (self.competence() - self._window_mean(self.window)).abs()
        early = torch.as_tensor(wait_full, device=progress.device).reshape(-1, 1)
        return torch.where(early & (self.count < 2 * self.window), 0.0, progress)


def code_progress(snapshots: torch.Tensor) -> torch.Tensor:
    """The original code's progress from competence snapshots (runs, objects, T), oldest first.

    The snapshots are taken every 2000 steps; the progress is the change over the last
    ``CODE_LAG`` snapshots through the dead zone max(|CP + 0.05| − 0.05, 0)."""
    lag = min(CODE_LAG, snapshots.shape[-1] - 1)
    change = snapshots[..., -1] - snapshots[..., -1 - lag]
    return ((change + CODE_DEAD_ZONE).abs() - CODE_DEAD_ZONE).clamp(min=0)


def object_probabilities(progress: torch.Tensor, epsilon: torch.Tensor,
                         available: torch.Tensor | None = None) -> torch.Tensor:
    """p(O_i) = ε'/N + (1 − ε') LP_i / Σ LP over the available objects, uniform where Σ LP = 0.

    ``epsilon`` is per run (0.2 for CLIC, 1 for CLIC-RND)."""
    if available is None:
        available = torch.ones_like(progress, dtype=torch.bool)
    progress = progress * available
    n = available.sum(-1, keepdim=True).clamp(min=1)
    uniform = available / n
    total = progress.sum(-1, keepdim=True)
    proportional = torch.where(total > 0, progress / total.clamp(min=1e-12), uniform)
    eps = epsilon[:, None]
    return eps * uniform + (1 - eps) * proportional
