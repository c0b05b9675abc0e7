"""Runs trained in one batched program must agree on shapes and schedule."""

from __future__ import annotations


def shared_settings(configs, keys, defaults=None) -> dict:
    """The values of ``keys`` that all ``configs`` share.

    A key a config does not name takes its value in ``defaults``; raises if a
    batch mixes them."""
    values = [{key: config[key] if defaults is None or key in config else defaults[key]
               for key in keys} for config in configs]
    for other in values[1:]:
        different = [key for key in keys if other[key] != values[0][key]]
        if different:
            raise ValueError(f"configs cannot train in one batch: they differ in {different}")
    return values[0]
