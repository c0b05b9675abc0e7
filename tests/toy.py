"""The store's toy experiment: a :class:`devrl.runs.experiment.Computation` named
``toy`` around a test's compute function, and one configuration's runs through
:meth:`devrl.runs.store.ResultStore.runs` with a compute function of
``(config, runs, device)``."""

from devrl.runs.experiment import Computation


def toy(train, name: str = "toy", numerics: int = 1, **fields) -> Computation:
    """The toy experiment computing its batches by ``train(pairs, device)``."""
    return Computation(name=name, numerics=numerics, train=train, **fields)


def get_or_compute(store, experiment, profile, config, runs, compute, numerics=1,
                   batch_size=None, checkpoints=False, executor=None):
    """Every run in ``runs`` of ``config``, loaded if stored, else computed by
    ``compute(config, runs, device)`` (None: only load) and stored."""
    def many(specs, device):
        return compute(config, [run for _, run in specs], device)

    computation = toy(None if compute is None else many, experiment, numerics,
                      checkpointed=checkpoints)
    return store.runs(computation, profile, [config], runs, batch_size, executor)[0]
