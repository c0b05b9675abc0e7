"""A batch's progress on disk, so that a killed computation resumes where it saved.

A checkpoint is one file, written to a temporary name and renamed into place
(:func:`devrl.runs.files.atomic_write`): a process killed while saving leaves the
previous checkpoint intact. It holds everything the batch's remaining steps
depend on (:meth:`devrl.runs.runner.Batch.state_dict`), pickled by ``torch.save``
(tensors, arrays, random generators), so that the resumed batch continues bit
for bit.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import torch

from devrl.runs.files import atomic_write

#: Seconds between two checkpoints of a computing batch.
SAVE_EVERY = 300.0


class Checkpointer:
    """Resumes a batch from its checkpoint at ``path``, and saves it there when due.

    It resumes from ``path`` if that holds a checkpoint, and saves there when
    asked once ``every`` seconds have passed since the last save (or the start).
    With no ``path`` it does nothing.

    A checkpoint resumes only on the device type it was saved from: the same
    runs on another device give other numbers, which must not be mixed into one run.
    """

    def __init__(self, path: Path | None, every: float = SAVE_EVERY):
        self.path, self.every = path, every
        self.last = self.began = time.monotonic()
        self.before = elapsed_before(path)

    def resume(self, batch) -> None:
        if self.path is not None and self.path.exists():
            # our own file, holding numpy generators and arrays besides tensors
            saved = torch.load(self.path, weights_only=False)
            if saved["device"] != _device_type(batch):
                raise RuntimeError(f"{self.path} was saved on {saved['device']}, not "
                                   f"{_device_type(batch)}: remove it to start the batch afresh")
            batch.load_state_dict(saved["state"])

    def save_if_due(self, batch) -> None:
        if self.path is not None and time.monotonic() - self.last >= self.every:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            saved = {"device": _device_type(batch), "state": batch.state_dict()}
            atomic_write(self.path, lambda handle: torch.save(saved, handle))
            self.last = time.monotonic()
            spent = json.dumps({"elapsed_s": self.before + self.last - self.began,
                                "agent_steps": batch.done_steps * batch.R}).encode()
            atomic_write(elapsed_path(self.path), lambda handle: handle.write(spent))


def elapsed_path(path: Path) -> Path:
    """Where a checkpoint keeps the compute time its batch had spent and the agent-steps it had trained.

    Both as of when it was saved; the file lies beside it, small, so that they are
    read without loading the checkpoint."""
    return Path(path).with_suffix(".elapsed.json")


def _saved_progress(path: Path | None) -> dict:
    if path is None or not Path(path).exists() or not elapsed_path(path).exists():
        return {}
    return json.loads(elapsed_path(path).read_text())


def elapsed_before(path: Path | None) -> float:
    """Seconds a batch had computed up to its checkpoint at ``path`` (0 without one)."""
    return float(_saved_progress(path).get("elapsed_s", 0.0))


def trained_before(path: Path | None) -> int:
    """Agent-steps (steps × runs) a batch had trained up to its checkpoint at ``path``.

    0 without one, or for one saved before the count was kept."""
    return int(_saved_progress(path).get("agent_steps", 0))


def _device_type(batch) -> str:
    return torch.device(batch.device).type
