import pytest
import torch

from devrl.runs.checkpoint import Checkpointer
from devrl.runs.runner import Batch


class Counter(Batch):
    """A toy batch of one run: ``count`` is its state, ``device`` and ``label`` are
    rebuilt."""

    SAVED = ("count",)

    def __init__(self, label="fresh"):
        self.device, self.label, self.count = torch.device("cpu"), label, 0
        self.R, self.done_steps = 1, 0


def test_resume_restores_the_saved_state_and_nothing_else(tmp_path):
    path = tmp_path / "c.pt"
    saved = Counter("saved")
    saved.count = 7
    Checkpointer(path, every=0.0).save_if_due(saved)
    resumed = Counter()
    Checkpointer(path).resume(resumed)
    assert (resumed.count, resumed.label) == (7, "fresh")


def test_saves_wait_for_the_interval_and_no_path_saves_nothing(tmp_path):
    path = tmp_path / "c.pt"
    Checkpointer(path, every=3600.0).save_if_due(Counter())
    Checkpointer(None, every=0.0).save_if_due(Counter())
    assert not path.exists() and not list(tmp_path.iterdir())


def test_a_checkpoint_from_another_device_is_refused(tmp_path):
    path = tmp_path / "c.pt"
    Checkpointer(path, every=0.0).save_if_due(Counter())
    saved = torch.load(path, weights_only=False)
    torch.save(dict(saved, device="cuda"), path)
    with pytest.raises(RuntimeError, match="saved on cuda, not cpu"):
        Checkpointer(path).resume(Counter())
