"""A batch killed after its second checkpoint, then resumed in a new process's stead."""

import numpy as np
import pytest
import torch


class Killed(Exception):
    """Stands for the process being killed."""


def resumes_bit_for_bit(make_batch, uninterrupted, path, monkeypatch) -> int:
    """Run ``make_batch()`` saving at every log and kill it at its third log (so
    after two checkpoints); then run a fresh ``make_batch()`` from the checkpoint
    and check its curves equal the ``uninterrupted`` run's, bit for bit.
    Returns the steps the checkpoint held."""
    batch_class, calls = type(make_batch()), []
    log = batch_class.log

    def log_then_die_at_the_third(self):
        calls.append(1)
        if len(calls) == 3:
            raise Killed
        log(self)

    with monkeypatch.context() as patch:
        patch.setattr(batch_class, "log", log_then_die_at_the_third)
        with pytest.raises(Killed):
            make_batch().run(checkpoint=path, save_every=0.0)
    saved_steps = torch.load(path, weights_only=False)["state"]["saved"]["done_steps"]
    resumed = make_batch().run(checkpoint=path)
    for run, (together, after) in enumerate(zip(uninterrupted, resumed, strict=True)):
        for name in together:
            np.testing.assert_array_equal(after[name], together[name], err_msg=f"{run}: {name}")
    return saved_steps
