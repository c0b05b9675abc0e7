"""The run loop of the batched trainers (Chapters 3 and 4), and the state their checkpoints save.

A :class:`Batch` trains R runs as one program: :meth:`Batch.step` advances every
run by one step, :meth:`Batch.log` records their curves every ``log_every``
steps, and :meth:`Batch.run` drives both, resuming from and saving to a
checkpoint (:mod:`devrl.runs.checkpoint`). The order (step, count, log, save) is the
same for every trainer, so a checkpoint always falls just after a log.
"""

from __future__ import annotations

from devrl.runs import progress
from devrl.runs.checkpoint import SAVE_EVERY, Checkpointer
from devrl.runs.validation import ParameterError


class Batch:
    """R runs trained together.

    Subclasses set ``s`` (their shared settings, with ``steps`` and
    ``log_every``), ``R``, ``device`` and ``done_steps``, and name in ``SAVED``
    every attribute a resumed batch needs besides what its constructor rebuilds
    from the same specs and its :meth:`parts`."""

    #: The shared settings (``steps``, ``log_every`` among them).
    s: dict
    #: Runs in the batch.
    R: int
    #: Training steps done so far.
    done_steps: int
    #: Attributes saved as they are (pickled) in a checkpoint.
    SAVED: tuple[str, ...] = ()
    #: What the progress bar calls the batch.
    NAME = "batch"

    def step(self, k: int) -> None:
        """Advance every run by training step ``k``."""
        raise NotImplementedError

    def log(self) -> None:
        """Record every run's curves at the current step."""
        raise NotImplementedError

    def curves(self) -> list[dict]:
        """Each run's logged curves."""
        raise NotImplementedError

    def parts(self) -> dict:
        """The objects saved through their own ``state_dict``/``load_state_dict``.

        Networks as their flat buffers, optimisers, simulators."""
        return {}

    def run(self, checkpoint=None, save_every: float = SAVE_EVERY) -> list[dict]:
        """Train to the last step and return :meth:`curves`.

        With a ``checkpoint`` path, resume from it and save there after a log every
        ``save_every`` s. Its progress is shown and reported by
        :func:`devrl.runs.progress.steps`."""
        steps = self.s["steps"]
        if steps < self.s["log_every"]:  # no log: nothing to return, found before training
            raise ParameterError(f"{self.NAME}: steps={steps} is below log_every="
                                 f"{self.s['log_every']}: a run would log nothing")
        checkpointer = Checkpointer(checkpoint, save_every)
        checkpointer.resume(self)
        for k in progress.steps(self.done_steps, steps, self.R, f"{self.NAME} ×{self.R}"):
            self.step(k)
            self.done_steps = k + 1
            if self.done_steps % self.s["log_every"] == 0:
                self.log()
                checkpointer.save_if_due(self)
        return self.curves()

    def state_dict(self) -> dict:
        return {"saved": {name: getattr(self, name) for name in self.SAVED},
                "parts": {name: part.state_dict() for name, part in self.parts().items()}}

    def load_state_dict(self, state: dict) -> None:
        """Continue from ``state``, saved by a batch built from the same specs."""
        parts = self.parts()
        for name, part_state in state["parts"].items():
            parts[name].load_state_dict(part_state)
        vars(self).update(state["saved"])
