"""Runs trained in one batched program must agree on shapes and schedule."""

from __future__ import annotations


def shared_settings(configs, keys) -> dict:
    """The values of ``keys`` that all ``configs`` share; raises if a batch mixes them."""
    first = {key: configs[0][key] for key in keys}
    for config in configs[1:]:
        different = [key for key in keys if config[key] != first[key]]
        if different:
            raise ValueError(f"configs cannot train in one batch: they differ in {different}")
    return first
