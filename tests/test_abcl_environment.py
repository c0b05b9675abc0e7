import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from devrl.abcl.environment import (
    BatchedReacher,
    ReacherAccuracyEnv,
    initial_states,
    reward_and_success,
    sample_initial_state,
)


def test_targets_stay_on_the_disk_and_cover_it():
    rng = np.random.default_rng(0)
    goals = np.array([sample_initial_state(rng, np.zeros(4), np.zeros(4))[0][2:]
                      for _ in range(4000)])
    radius = np.linalg.norm(goals, axis=1)
    assert radius.max() < 0.2
    # Uniform on the disk: P(r < 0.1) = 1/4, and every quadrant gets a quarter.
    assert abs((radius < 0.1).mean() - 0.25) < 0.03
    quadrants = np.bincount(2 * (goals[:, 0] > 0) + (goals[:, 1] > 0), minlength=4) / len(goals)
    np.testing.assert_allclose(quadrants, 0.25, atol=0.03)


def test_vectorised_initial_states_have_the_same_distribution():
    qpos, qvel = initial_states(np.random.default_rng(0), 4000, np.zeros(4), np.zeros(4))
    radius = np.linalg.norm(qpos[:, 2:], axis=1)
    assert radius.max() < 0.2 and abs((radius < 0.1).mean() - 0.25) < 0.03
    assert np.abs(qpos[:, :2]).max() <= 0.1 and np.all(qvel[:, 2:] == 0)


def test_initial_state_noise_and_resting_target():
    qpos, qvel = sample_initial_state(np.random.default_rng(1), np.zeros(4), np.zeros(4))
    assert np.all(np.abs(qpos[:2]) <= 0.1) and np.all(np.abs(qvel[:2]) <= 0.005)
    assert np.all(qvel[2:] == 0)


def test_inputs_match_the_mujoco_state_on_a_hand_set_configuration():
    env = ReacherAccuracyEnv(epsilon=0.03)
    env.reset(seed=0)
    env.set_state(np.array([np.pi / 2, 0.0, 0.1, -0.05]), np.array([0.3, -0.2, 0.0, 0.0]))
    obs = env._get_obs()
    # Arm along +y: both links (0.1 + 0.11 to the fingertip) point up from the origin.
    np.testing.assert_allclose(obs[:4], [0, 1, 1, 0], atol=1e-12)
    np.testing.assert_allclose(obs[4:6], [0.3, -0.2])
    np.testing.assert_allclose(obs[6:8], env.data.body("fingertip").xpos[:2])
    np.testing.assert_allclose(obs[6:8], [0.0, 0.21], atol=1e-9)
    np.testing.assert_allclose(obs[8:], [0.1, -0.05, 0.03])
    np.testing.assert_allclose(env.data.body("target").xpos[:2], [0.1, -0.05])


@pytest.mark.parametrize("distance, expected", [(0.0199, (0.0, True)), (0.02, (-1.0, False)),
                                                (0.0201, (-1.0, False))])
def test_reward_just_inside_on_and_outside_epsilon(distance, expected):
    reward, success = reward_and_success(np.array([distance, 0.0]), np.zeros(2), 0.02)
    assert (float(reward), bool(success)) == expected


def test_success_is_terminal_and_timeout_truncates():
    env = gym.make("devrl/ReacherAccuracy-v0", epsilon=1.0)  # every position succeeds
    env.reset(seed=0)
    assert env.step(np.zeros(2))[1:3] == (0.0, True)
    env = gym.make("devrl/ReacherAccuracy-v0", epsilon=0.0)  # none does
    env.reset(seed=0)
    for _ in range(50):
        _, reward, terminated, truncated, _ = env.step(np.zeros(2))
    assert (reward, terminated, truncated) == (-1.0, False, True)


# Reacher-v5's observations are unbounded (its joint velocities among them), as gymnasium declares
@pytest.mark.filterwarnings("ignore:.*A Box observation space m..imum value is .*infinity")
def test_gym_face_passes_the_checker_and_epsilon_is_an_option():
    check_env(ReacherAccuracyEnv(), skip_render_check=True)
    env = ReacherAccuracyEnv()
    obs, _ = env.reset(seed=0, options={"epsilon": 0.05})
    assert obs[-1] == 0.05
    with pytest.raises(ValueError, match="epsilon"):
        env.reset(options={"epsilon": "wide"})


def test_batched_and_gym_faces_give_the_same_transitions():
    seeds = [3, 4, 5]
    envs = [ReacherAccuracyEnv(epsilon=0.05) for _ in seeds]
    observations = [env.reset(seed=s)[0] for env, s in zip(envs, seeds)]
    batched = BatchedReacher(len(seeds))
    starts = [sample_initial_state(gym.utils.seeding.np_random(s)[0], batched.init_qpos,
                                   batched.init_qvel) for s in seeds]
    batched.reset(range(len(seeds)), *map(np.array, zip(*starts)))
    np.testing.assert_array_equal(batched.observe(0.05), np.array(observations))
    actions = np.random.default_rng(0).uniform(-1.5, 1.5, size=(60, len(seeds), 2))
    for step_actions in actions:
        results = [env.step(a) for env, a in zip(envs, step_actions)]
        batched.step(step_actions)
        np.testing.assert_array_equal(batched.observe(0.05), np.array([r[0] for r in results]))
        reward, success = reward_and_success(batched.fingertip, batched.target, 0.05)
        assert reward.tolist() == [r[1] for r in results]
        assert success.tolist() == [r[2] for r in results]


def test_restored_simulations_continue_bit_for_bit():
    """A snapshot taken after a step in which some simulations were reset gives,
    in a fresh batch, the same observations and next states as the original."""
    rng = np.random.default_rng(5)
    original = BatchedReacher(3)
    qpos, qvel = initial_states(rng, 4, original.init_qpos, original.init_qvel)
    original.reset(np.arange(3), qpos[:3], qvel[:3])
    for _ in range(4):
        original.step(rng.uniform(-1, 1, (3, 2)))
    original.reset([1], qpos[3:], qvel[3:])
    restored = BatchedReacher(3)
    restored.load_state_dict(original.state_dict())
    actions = rng.uniform(-1, 1, (3, 3, 2))
    for step in range(3):
        np.testing.assert_array_equal(restored.observe(0.02), original.observe(0.02))
        original.step(actions[step])
        restored.step(actions[step])
    np.testing.assert_array_equal(restored.batch.state, original.batch.state)
