import numpy as np
import torch

from devrl.abcl.agent import BatchedActor, BatchedCritic, clipped_target, invert_gradients, soft_update
from devrl.learning.nets import FlatParameters


def _generators(n, seed=0):
    return [torch.Generator().manual_seed(seed + i) for i in range(n)]


def test_inverting_gradients_by_hand():
    grad = torch.tensor([2.0, 2.0, 2.0, -2.0, -2.0, -2.0])
    action = torch.tensor([-1.0, 0.0, 1.0, -1.0, 0.0, 1.0])
    # up: (1 - a)/2 = 1, 0.5, 0; down: (a + 1)/2 = 0, 0.5, 1
    np.testing.assert_allclose(invert_gradients(grad, action).numpy(),
                               [2.0, 1.0, 0.0, 0.0, -1.0, -2.0])


def test_target_clipping_by_hand():
    reward = torch.tensor([-1.0, -1.0, -1.0, 0.0])
    terminal = torch.tensor([False, False, False, True])
    q_next = torch.tensor([-150.0, 5.0, -10.0, -50.0])
    y = clipped_target(reward, terminal, q_next, gamma=0.99, low=-100.0)
    np.testing.assert_allclose(y.numpy(), [-1 - 99.0, -1.0, -1 - 9.9, 0.0], rtol=1e-6)


def test_networks_shapes_bounds_and_initialisation():
    actor, critic = BatchedActor(3, _generators(3)), BatchedCritic(3, _generators(3, 10))
    state = torch.randn(3, 5, 11)
    action = actor(state)
    assert action.shape == (3, 5, 2) and action.abs().max() <= 1
    assert critic(state, action).shape == (3, 5)
    # the action joins at the second layer, initialised as one 402-row layer
    assert critic.w2_hidden.shape == (3, 400, 300) and critic.w2_action.shape == (3, 2, 300)
    bound = np.sqrt(6 / 402)
    assert max(critic.w2_hidden.abs().max(), critic.w2_action.abs().max()) <= bound
    bound = np.sqrt(6 / 11)
    assert 0.9 * bound < actor.weights[0].abs().max() <= bound
    assert actor.weights[-1].abs().max() <= 3e-3 and critic.w3.abs().max() <= 3e-3
    assert all(b.abs().sum() == 0 for b in actor.biases)


def test_each_run_is_initialised_from_its_own_generator():
    together = BatchedActor(2, _generators(2))
    alone = BatchedActor(1, _generators(1, seed=1))
    torch.testing.assert_close(together.weights[0][1], alone.weights[0][0])


def test_soft_update():
    a, b = BatchedCritic(1, _generators(1)), BatchedCritic(1, _generators(1, 5))
    before = b.w3.detach().clone()
    soft_update(FlatParameters(b), FlatParameters(a), tau=0.25)
    torch.testing.assert_close(b.w3, 0.25 * a.w3.detach() + 0.75 * before)
