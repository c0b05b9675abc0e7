"""The store's toy experiment: one configuration's runs through
:meth:`devrl.runs.store.ResultStore.get_or_compute_many`, with a compute function of
``(config, runs, device)``."""


def get_or_compute(store, experiment, profile, config, runs, compute, **kwargs):
    """Every run in ``runs`` of ``config``, loaded if stored, else computed by
    ``compute(config, runs, device)`` (None: only load) and stored."""
    def many(specs, device):
        return compute(config, [run for _, run in specs], device)

    return store.get_or_compute_many(experiment, profile, [config], runs,
                                     None if compute is None else many, **kwargs)[0]
