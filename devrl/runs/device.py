"""The compute device: the GPU when one is present, the CPU otherwise."""

from __future__ import annotations

import os
from contextlib import contextmanager

from devrl.runs.validation import check_choice

#: Environment variable forcing the device (``cpu`` or ``cuda``).
DEVICE_ENV = "DEVRL_DEVICE"


def default_device(name: str | None = None):
    """``torch.device`` to train on: ``name``, else ``$DEVRL_DEVICE``, else CUDA if available."""
    import torch

    name = name or os.environ.get(DEVICE_ENV)
    if name is None:
        name = "cuda" if torch.cuda.is_available() else "cpu"
    check_choice("device", name, ("cpu", "cuda"))
    return torch.device(name)


def describe_device(device) -> dict:
    """A JSON-ready description of ``device`` for a run's provenance."""
    import torch

    device = torch.device(device)
    if device.type == "cuda":
        return {"type": "cuda", "name": torch.cuda.get_device_name(device)}
    return {"type": "cpu", "threads": torch.get_num_threads()}


@contextmanager
def one_thread():
    """Torch on one CPU thread inside the block, the caller's count restored after.

    Every committed run and fingerprint is computed so: on several threads the
    batched products split their work by the batch's size, so a run's numbers
    would depend on its batch-mates (Chapter 3's did, at two threads)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)
