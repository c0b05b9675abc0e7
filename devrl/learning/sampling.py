"""Sampling from explicit uniforms, each run's draws from its own generator.

Every random draw of a batched run thus comes from that run's own generator
(see :mod:`devrl.runs.seeding`)."""

from __future__ import annotations

import torch


def categorical(probabilities: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
    """The index drawn by inverse CDF along the last axis, one per uniform of ``u``.

    It is the first index whose cumulative probability exceeds ``u`` times the
    total (``u`` in [0, 1), shape = batch)."""
    cumulative = probabilities.cumsum(-1)
    threshold = u[..., None] * cumulative[..., -1:]
    index = (cumulative <= threshold).sum(-1)
    return index.clamp(max=probabilities.shape[-1] - 1)


def uniform_index(size: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
    """Uniform integers in [0, size) from uniforms ``u`` (``size`` broadcasts)."""
    return torch.minimum((u * size).long(), (size - 1).clamp(min=0))
