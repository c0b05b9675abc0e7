"""What the executors weigh an experiment's runs by (:class:`RunWeights`)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class RunWeights:
    """What the executors weigh an experiment's runs by, from its configuration.

    ``step_cost``, an agent-step's cost in agent-steps of the chapter's default
    runs, which the work is shared by, and ``run_memory``, the bytes a run holds,
    which a batch is cut to fit by (:class:`devrl.chapters.Experiment`). Unknown
    (None): 1 and 0."""

    step_cost: Callable[[dict], float] | None = None
    run_memory: Callable[[dict], float] | None = None

    def cost(self, configs: Sequence[dict]) -> float:
        """The mean cost of an agent-step over a batch's runs' ``configs``.

        A batch's configurations share what it depends on (the experiment's
        ``SCHEDULE``), so the mean is each one's."""
        if self.step_cost is None:
            return 1.0
        return sum(map(self.step_cost, configs)) / len(configs)

    def memory(self, configs: Sequence[dict]) -> float:
        """The most bytes a run of a batch holds: it is cut by its dearest run."""
        if self.run_memory is None:
            return 0.0
        return max(map(self.run_memory, configs))



#: Runs weighed alike, their memory unknown.
UNWEIGHTED = RunWeights()
