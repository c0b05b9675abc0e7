"""A batch killed after its second checkpoint, then resumed in a new process's stead."""

import pytest
import torch


class Killed(Exception):
    """Stands for the process being killed."""


def killed_then_resumed(make_batch, path, monkeypatch):
    """Run ``make_batch()`` saving at every log and kill it at its third log (so
    after two checkpoints); then run a fresh ``make_batch()`` from the checkpoint.
    Returns the steps the checkpoint held and the resumed batch's curves."""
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
            make_batch().run(progress=False, checkpoint=path, save_every=0.0)
    saved_steps = torch.load(path, weights_only=False)["state"]["done_steps"]
    return saved_steps, make_batch().run(progress=False, checkpoint=path)
