"""A batch's shared settings: the values all its configs agree on, defaults included."""

import pytest

from devrl.learning.batching import shared_settings


def test_shared_settings_are_the_common_values_and_a_mixed_batch_is_refused():
    configs = [{"lr": 0.1, "gamma": 0.9, "seed": 0}, {"lr": 0.1, "gamma": 0.9, "seed": 1}]
    assert shared_settings(configs, ["lr", "gamma"]) == {"lr": 0.1, "gamma": 0.9}
    with pytest.raises(ValueError, match=r"differ in \['seed'\]"):
        shared_settings(configs, ["lr", "seed"])


def test_an_unnamed_setting_takes_its_default_before_the_comparison():
    named, unnamed = {"precision": "fp32"}, {}
    defaults = {"precision": "fp32"}
    assert shared_settings([named, unnamed], ["precision"], defaults) == {"precision": "fp32"}
    with pytest.raises(ValueError, match=r"differ in \['precision'\]"):
        shared_settings([{"precision": "bf16"}, unnamed], ["precision"], defaults)
    with pytest.raises(KeyError):
        shared_settings([unnamed], ["precision"])  # without defaults a setting must be named
