"""Ring buffers with a leading group axis (one group per run, or per run and object).

Each group is an independent FIFO of ``capacity`` entries; writes for many
groups at once keep each group's order, sampling is uniform over each group's
filled entries from explicit uniforms.
"""

from __future__ import annotations

import torch

from devrl.learning.sampling import uniform_index


class GroupedRing:
    """``groups`` FIFO buffers of ``capacity`` entries with the given fields."""

    def __init__(self, groups: int, capacity: int, fields: dict, device="cpu"):
        self.capacity = capacity
        self.data = {name: torch.zeros((groups, capacity, *shape), dtype=dtype, device=device)
                     for name, (shape, dtype) in fields.items()}
        self.next = torch.zeros(groups, dtype=torch.long, device=device)
        self.size = torch.zeros(groups, dtype=torch.long, device=device)

    def add_all(self, values: dict) -> None:
        """Append one entry to every group (``values[name]``: (groups, ...))."""
        groups = torch.arange(len(self.next), device=self.next.device)
        for name, value in values.items():
            self.data[name][groups, self.next] = value.to(self.data[name].dtype)
        self.next = (self.next + 1) % self.capacity
        self.size = (self.size + 1).clamp(max=self.capacity)

    def extend(self, group: torch.Tensor, values: dict) -> None:
        """Append entries to the groups ``group`` (M,), in the order given.

        A group receiving more than ``capacity`` entries keeps its last ``capacity``."""
        if group.numel() == 0:
            return
        order = torch.sort(group, stable=True).indices
        group = group[order]
        counts = torch.bincount(group, minlength=len(self.next))
        first = counts.cumsum(0) - counts
        rank = torch.arange(len(group), device=group.device) - first[group]
        keep = rank >= counts[group] - self.capacity
        position = (self.next[group] + rank) % self.capacity
        for name, value in values.items():
            self.data[name][group[keep], position[keep]] = value[order][keep].to(
                self.data[name].dtype)
        self.next = (self.next + counts) % self.capacity
        self.size = (self.size + counts).clamp(max=self.capacity)

    def clear(self, group: torch.Tensor) -> None:
        """Empty the groups ``group``."""
        self.next[group] = 0
        self.size[group] = 0

    def sample(self, group: torch.Tensor, u: torch.Tensor,
               ends_excluded: torch.Tensor | None = None) -> dict:
        """Entries drawn uniformly from groups ``group`` (G,), one per uniform in ``u`` (G, K).

        Returns fields of shape (G, K, ...). Where ``ends_excluded`` (G,) is true,
        never a group's oldest nor its newest entry (with fewer than 3, the newest)."""
        size = self.size[group][:, None]
        index = uniform_index(size, u)
        if ends_excluded is not None and ends_excluded.any():
            # the i-th oldest entry, i uniform in [1, size - 2], is at next - size + i
            inner = torch.minimum(1 + uniform_index((size - 2).clamp(min=1), u), size - 1)
            inner = (self.next[group][:, None] - size + inner) % self.capacity
            index = torch.where(ends_excluded[:, None], inner, index)
        # one row copy per sample from the flattened buffer (advanced indexing
        # on two axes copies element by element)
        flat = (group[:, None] * self.capacity + index).reshape(-1)
        return {name: data.view(-1, *data.shape[2:]).index_select(0, flat).view(*index.shape, *data.shape[2:])
                for name, data in self.data.items()}
