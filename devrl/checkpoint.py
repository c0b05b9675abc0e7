"""A batch's progress on disk, so that a killed computation resumes where it saved.

A checkpoint is one file, written to a temporary name and renamed into place
(:func:`devrl.store.atomic_write`): a process killed while saving leaves the
previous checkpoint intact. It holds everything the batch's remaining steps
depend on, pickled by ``torch.save`` (tensors, arrays, random generators), so
that the resumed batch continues bit for bit.
"""

from __future__ import annotations

import time
from pathlib import Path

import torch

from devrl.store import atomic_write


class Resumable:
    """A batch whose state :meth:`state_dict` saves and :meth:`load_state_dict` restores.

    Its attributes are saved as they are, except those named in ``REBUILT``
    (rebuilt by the constructor from the same specs) and the :meth:`parts`, which
    are saved through their own ``state_dict`` (networks as their flat buffers,
    optimisers, simulators).
    """

    REBUILT: tuple[str, ...] = ()

    def parts(self) -> dict:
        """The objects saved through their own ``state_dict``/``load_state_dict``."""
        return {}

    def state_dict(self) -> dict:
        parts = self.parts()
        state = {name: value for name, value in vars(self).items() if name not in self.REBUILT}
        state["parts"] = {name: part.state_dict() for name, part in parts.items()}
        return state

    def load_state_dict(self, state: dict) -> None:
        """Continue from ``state``, saved by a batch built from the same specs."""
        state, parts = dict(state), self.parts()
        for name, part_state in state.pop("parts").items():
            parts[name].load_state_dict(part_state)
        vars(self).update(state)


class Checkpointer:
    """Resumes a batch from ``path`` if it holds a checkpoint, and saves it there
    when asked once ``every`` seconds have passed since the last save (or the
    start). With no ``path`` it does nothing.

    A checkpoint resumes only on the device type it was saved from: the same
    runs on another device give other numbers, which must not be mixed into one run.
    """

    def __init__(self, path: Path | None, every: float = 300.0):
        self.path, self.every = path, every
        self.last = time.monotonic()

    def resume(self, batch: Resumable) -> None:
        if self.path is not None and self.path.exists():
            # our own file, holding numpy generators and arrays besides tensors
            saved = torch.load(self.path, weights_only=False)
            if saved["device"] != _device_type(batch):
                raise RuntimeError(f"{self.path} was saved on {saved['device']}, not "
                                   f"{_device_type(batch)}: remove it to start the batch afresh")
            batch.load_state_dict(saved["state"])

    def save_if_due(self, batch: Resumable) -> None:
        if self.path is not None and time.monotonic() - self.last >= self.every:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            saved = {"device": _device_type(batch), "state": batch.state_dict()}
            atomic_write(self.path, lambda handle: torch.save(saved, handle))
            self.last = time.monotonic()


def _device_type(batch) -> str:
    return torch.device(batch.device).type
