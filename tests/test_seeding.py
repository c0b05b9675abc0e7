import numpy as np
import pytest

from devrl.runs.seeding import run_generators, run_seed_sequence, torch_seed
from devrl.runs.validation import ParameterError


def test_same_root_seed_gives_identical_numbers():
    a = [g.random(5) for g in run_generators(7, [0, 1, 2])]
    b = [g.random(5) for g in run_generators(7, [0, 1, 2])]
    np.testing.assert_array_equal(a, b)


def test_runs_and_roots_differ():
    r0, r1 = (g.random(5) for g in run_generators(7, [0, 1]))
    other = run_generators(8, [0])[0].random(5)
    assert not np.allclose(r0, r1) and not np.allclose(r0, other)


def test_run_i_is_the_ith_spawned_child_whatever_the_number_of_runs():
    spawned = np.random.SeedSequence(7).spawn(10)
    for i in (0, 3, 9):
        assert run_seed_sequence(7, i).generate_state(4).tolist() == \
            spawned[i].generate_state(4).tolist()


def test_torch_seed_is_deterministic_and_per_run():
    assert torch_seed(1, 0) == torch_seed(1, 0) != torch_seed(1, 1)
    assert 0 <= torch_seed(1, 0) < 2**63


def test_negative_seed_rejected():
    with pytest.raises(ParameterError, match="root_seed"):
        run_seed_sequence(-1, 0)
