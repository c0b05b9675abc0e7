import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

from devrl.clic.agent import agent_inputs
from devrl.clic.environment import ACT, DOWN, LEFT, RIGHT, UP, BatchedGrid, ClicEnv
from devrl.clic.layouts import LAYOUTS


def _grid(layout="E6", actor="learner", position=(5, 5), objects=None, previous=-1):
    grid = BatchedGrid([layout], actor)
    grid.position[0] = torch.tensor(position)
    if objects is not None:
        grid.objects[0] = torch.tensor(objects)
    grid.previous[0] = previous
    return grid


def _step(grid, action, u=1.0):
    return grid.step(torch.tensor([action]), torch.tensor([u]))


def test_moves_and_borders():
    grid = _grid(position=(0, 10))
    _step(grid, UP)
    _step(grid, LEFT)
    assert grid.position[0].tolist() == [0, 10]
    _step(grid, RIGHT)
    _step(grid, DOWN)
    assert grid.position[0].tolist() == [1, 9]


def test_act_on_the_right_and_wrong_cell():
    grid = _grid(position=(8, 7))
    _step(grid, ACT)  # O1's first cell is (8, 8): nothing happens at (8, 7)
    assert grid.objects[0].tolist() == [0] * 6
    _step(grid, UP)
    _step(grid, ACT)
    assert grid.objects[0].tolist() == [1, 0, 0, 0, 0, 0]
    _step(grid, ACT)  # O1's next cell is (2, 8): a second ACT here does nothing
    assert grid.objects[0].tolist() == [1, 0, 0, 0, 0, 0]


def test_one_act_advances_two_objects_sharing_a_cell():
    # (8, 8) is O1's first cell and O4's second cell in E6.
    grid = _grid(position=(8, 8), objects=[0, 0, 0, 1, 0, 0])
    _step(grid, ACT)
    assert grid.objects[0].tolist() == [1, 0, 0, 2, 0, 0]


def test_complete_object_stays_complete():
    grid = _grid(position=(8, 8), objects=[2, 0, 0, 2, 0, 0])
    _step(grid, ACT)
    assert grid.objects[0].tolist() == [2, 0, 0, 2, 0, 0]


def test_learner_cannot_advance_uncontrollable_objects_in_e1_but_bob_can():
    for actor, expected in (("learner", [0, 0, 0, 0, 0, 0]), ("bob", [0, 1, 0, 0, 0, 0])):
        grid = _grid("E1", actor, position=(2, 2))  # O2's first cell
        _step(grid, ACT)
        assert grid.objects[0].tolist() == expected
    grid = _grid("E1", "learner", position=(8, 8))
    _step(grid, ACT)
    assert grid.objects[0].tolist() == [1, 0, 0, 0, 0, 0]  # O1 is controllable; O4 not


def test_sticky_action_repeats_previous_intended_action_never_first():
    grid = _grid()
    assert _step(grid, UP, u=0.0).item() == UP  # first step after reset: never sticky
    assert _step(grid, RIGHT, u=0.1).item() == UP  # u < 0.25: previous intended action
    assert grid.position[0].tolist() == [5, 7]
    assert _step(grid, LEFT, u=0.1).item() == RIGHT  # previous *intended*, not executed
    assert _step(grid, LEFT, u=0.3).item() == LEFT
    grid.reset(torch.tensor([True]))
    assert _step(grid, DOWN, u=0.0).item() == DOWN


def test_agent_inputs_scale_as_the_original_code():
    lengths = torch.tensor([LAYOUTS["Eh"].lengths])
    raw = torch.tensor([[[10, 0, 1, 0, 0, 0, 0, 7]]])
    np.testing.assert_allclose(agent_inputs(raw, lengths)[0, 0].numpy(), [1, -1, 0.5, 0, 0, 0, 0, 1])


def test_gym_env_passes_checker_and_is_registered():
    check_env(ClicEnv("Eh", goal=2), skip_render_check=True)  # it has no render modes
    env = gym.make("devrl/Clic-v0", layout="E3")
    assert env.spec.max_episode_steps == 200
    with pytest.raises(ValueError, match="actor='alice'"):
        ClicEnv("E6", actor="alice")


def test_goal_reward_and_termination():
    env = ClicEnv("E6", goal=0, sticky=0.0)
    env.reset(seed=0)
    rewards = []
    for action in [UP, UP, UP, RIGHT, RIGHT, RIGHT, ACT] + [LEFT] * 6 + [ACT]:
        _, reward, terminated, _, _ = env.step(action)
        rewards.append((reward, terminated))
    assert rewards[-1] == (0.0, True) and set(rewards[:-1]) == {(-1.0, False)}


def _towards(obs, layout):
    """A greedy walk to the next cell of the first incomplete object, then ACT."""
    x, y, *objects = obs
    for cells, state in zip(layout.objects, objects):
        if state < len(cells):
            cx, cy = cells[state]
            if (cx, cy) == (x, y):
                return ACT
            if cx != x:
                return RIGHT if cx > x else LEFT
            return UP if cy > y else DOWN
    return ACT


@pytest.mark.parametrize("layout, actor", [("E6", "learner"), ("E1", "learner"), ("Eh", "bob")])
def test_gym_and_batched_faces_give_the_same_trajectories(layout, actor):
    rng = np.random.default_rng(5)
    env = ClicEnv(layout, actor=actor)
    observations, actions = [env.reset(seed=11)[0]], []
    for _ in range(300):
        noisy = rng.random() < 0.2
        actions.append(int(rng.integers(5)) if noisy else _towards(observations[-1], env.layout))
        observations.append(env.step(actions[-1])[0])
    # The gym face draws its sticky uniform from np_random only after the first step.
    u_stream = gym.utils.seeding.np_random(11)[0]
    grid = BatchedGrid([layout], actor)
    batched = [np.concatenate([grid.position[0], grid.objects[0]])]
    for t, action in enumerate(actions):
        u = u_stream.random() if t > 0 else 1.0
        grid.step(torch.tensor([int(action)]), torch.tensor([u]))
        batched.append(np.concatenate([grid.position[0], grid.objects[0]]))
    np.testing.assert_array_equal(np.array(observations), np.array(batched))
    assert np.array(batched)[:, 2:].max() >= 1  # objects did advance along the way


def test_batched_grid_steps_different_layouts_together():
    grid = BatchedGrid([LAYOUTS["E6"], LAYOUTS["Eh"]], "learner")
    grid.position[:] = torch.tensor([8, 8])
    grid.step(torch.tensor([ACT, ACT]), torch.tensor([1.0, 1.0]))
    assert grid.objects.tolist() == [[1, 0, 0, 0, 0, 0], [1, 1, 1, 1, 1, 1]]
