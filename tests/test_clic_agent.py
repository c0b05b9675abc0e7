import numpy as np
import pytest
import torch

from devrl.clic.agent import double_dqn_target, head_values, margin_loss, object_reward
from devrl.clic.bob import _label, choose_objects, demonstrate
from devrl.clic.curriculum import Outcomes, code_progress, object_probabilities
from devrl.clic.layouts import LAYOUTS


def _bob_lengths(layout, u_sticky=1.0, trajectories=3):
    n = len(LAYOUTS[layout].objects)
    lengths = []
    for target in range(n):
        u = torch.full((1, trajectories, 200, 2), u_sticky)
        u[..., 1] = torch.rand(1, trajectories, 200, generator=torch.Generator().manual_seed(target))
        demos = demonstrate([LAYOUTS[layout]], torch.tensor([target]), torch.tensor([True]), u, "cpu")
        on_target = demos.goal == target
        lengths.append(int(on_target.sum()) // trajectories)
    return lengths


def test_bob_shortest_paths_without_sticky_actions():
    assert _bob_lengths("E6") == [14] * 6
    assert _bob_lengths("Eh") == [14, 21, 30, 35, 40, 49]


def test_trajectories_that_never_complete_label_nothing():
    lengths = _bob_lengths("E6", u_sticky=0.0)  # every step after the first repeats the first
    assert lengths == [0] * 6


def test_hindsight_labels_on_a_hand_built_trajectory():
    # Two objects of lengths (1, 2); the trajectory completes O1 at t=1 and O2 at t=3.
    objects = [[0, 0], [0, 0], [1, 1], [1, 1], [1, 2], [1, 2]]
    states = torch.tensor([[[0, 0, *o]] for o in objects])  # (T+1, B=1, 2+n)
    actions = torch.tensor([[0], [4], [0], [4], [0]])
    alive = torch.tensor([[True], [True], [True], [True], [False]])
    demos = _label(states, actions, alive, torch.tensor([[1, 2]]), demos=1)
    labelled = sorted(zip(demos.state[:, 2:].tolist(), demos.goal.tolist()))
    # O1 labels transitions 0-1; O2 labels 0-3; nothing after Bob stopped (t=4).
    assert sorted(g for _, g in labelled) == [0, 0, 1, 1, 1, 1]
    assert [s for s, g in labelled if g == 0] == [[0, 0], [0, 0]]
    assert demos.run.tolist() == [0] * 6


def test_bob_object_choice_random_and_teaching():
    allowed = torch.tensor([[True, True, True, False, False, False]] * 2 + [[True] * 6] * 2)
    competence = torch.tensor([[0.0] * 6, [0.0] * 6, [0.95, 0.95, 0.5, 0, 0, 0], [1.0] * 6])
    mode = torch.tensor([0, 0, 1, 1])
    chosen = choose_objects(mode, allowed, competence, torch.tensor([0.1, 0.9, 0.5, 0.99]))
    assert chosen.tolist() == [0, 2, 2, 5]  # random among O1-O3; teaching: first ≤ 0.9; all > 0.9: random


def test_double_dqn_target_with_clipping_by_hand():
    gamma = torch.tensor([0.9, 0.9])
    q_next_online = torch.tensor([[[1.0, 5.0, 2.0]], [[3.0, 0.0, 1.0]]])
    q_next_target = torch.tensor([[[-7.0, -3.0, -1.0]], [[-50.0, 0.0, 0.0]]])
    reward = torch.tensor([[-1.0], [-1.0]])
    terminal = torch.tensor([[False], [False]])
    low, high = torch.tensor([-10.0, -10.0]), torch.tensor([0.0, 0.0])
    target = double_dqn_target(reward, terminal, q_next_online, q_next_target, gamma, low, high)
    # online argmax picks action 1 (run 0) and 0 (run 1): -1 + 0.9 * -3 = -3.7;
    # -1 + 0.9 * -50 = -46, clipped to -10.
    np.testing.assert_allclose(target.numpy(), [[-3.7], [-10.0]], rtol=1e-6)
    terminal_target = double_dqn_target(torch.tensor([[0.0], [0.0]]), torch.tensor([[True], [True]]),
                                        q_next_online, q_next_target, gamma, low, high)
    np.testing.assert_array_equal(terminal_target.numpy(), [[0.0], [0.0]])
    positive = double_dqn_target(torch.tensor([[3.0], [0.0]]), terminal, q_next_online,
                                 -q_next_target, gamma, low, high)
    assert positive.max().item() == 0.0  # clipped above at 0


def test_margin_loss_by_hand():
    q = torch.tensor([[1.0, 2.0, 0.5], [1.0, 2.0, 0.5], [3.0, 2.0, 2.5]])
    loss = margin_loss(q, torch.tensor([1, 0, 0]), margin=1.0)
    # l adds the margin to every a != a_B:
    # expert 1: max(1+1, 2, 0.5+1) - 2 = 0; expert 0: max(1, 2+1, 0.5+1) - 1 = 2;
    # expert 0 with Q (3, 2, 2.5): max(3, 3, 3.5) - 3 = 0.5
    np.testing.assert_allclose(loss.numpy(), [0.0, 2.0, 0.5])


def test_object_reward_and_head_selection():
    next_objects = torch.tensor([[[2, 0], [1, 1]]])
    reward, terminal = object_reward(next_objects, torch.tensor([[2, 1]]), torch.tensor([[0, 0]]),
                                     torch.tensor([0.0]), torch.tensor([-1.0]))
    assert reward.tolist() == [[0.0, -1.0]] and terminal.tolist() == [[True, False]]
    q = torch.arange(10.0).view(1, 1, 10)  # 2 heads × 5 actions
    assert head_values(q, torch.tensor([[1]])).tolist() == [[[5.0, 6.0, 7.0, 8.0, 9.0]]]


def test_competence_and_thesis_progress_on_hand_built_sequences():
    outcomes = Outcomes(runs=1, objects=2, window=4)
    for success in [0, 0, 0, 0, 1, 1, 1, 0]:
        outcomes.add(torch.tensor([0]), torch.tensor([0]), torch.tensor([success]))
    for success in [1, 1]:
        outcomes.add(torch.tensor([0]), torch.tensor([1]), torch.tensor([success]))
    # O1: last 4 = (1,1,1,0) -> 0.75, previous 4 = 0 -> LP 0.75. O2: 2 episodes -> 1.0, LP 1.0.
    np.testing.assert_allclose(outcomes.competence().numpy(), [[0.75, 1.0]])
    np.testing.assert_allclose(outcomes.thesis_progress().numpy(), [[0.75, 1.0]])
    # Waiting for two full windows: O1 has 8 = 2l outcomes, O2 only 2 -> no progress yet.
    np.testing.assert_allclose(outcomes.thesis_progress(wait_full=True).numpy(), [[0.75, 0.0]])
    for success in [1, 1, 1, 1]:
        outcomes.add(torch.tensor([0]), torch.tensor([0]), torch.tensor([success]))
    # O1: last 4 = 1.0, the 4 before = 0.75 -> LP 0.25 (outcomes 9+ overwrite the ring).
    np.testing.assert_allclose(outcomes.competence()[0, 0].item(), 1.0)
    np.testing.assert_allclose(outcomes.thesis_progress()[0, 0].item(), 0.25)


def test_code_progress_dead_zone():
    snapshots = torch.zeros((1, 4, 10))
    snapshots[0, :, -1] = torch.tensor([0.04, 0.3, -0.08, -0.3])
    # change + 0.05 in abs, minus 0.05, floored at 0
    np.testing.assert_allclose(code_progress(snapshots)[0].numpy(), [0.04, 0.3, 0.0, 0.2],
                               atol=1e-6)


def test_curriculum_probabilities():
    lp = torch.tensor([[0.3, 0.1, 0.0, 0.0], [0.0] * 4, [0.3, 0.1, 0.0, 0.0]])
    eps = torch.tensor([0.2, 0.2, 1.0])
    p = object_probabilities(lp, eps)
    np.testing.assert_allclose(p[0].numpy(), [0.05 + 0.6, 0.05 + 0.2, 0.05, 0.05], rtol=1e-6)
    np.testing.assert_allclose(p[1].numpy(), [0.25] * 4)  # Σ LP = 0: uniform
    np.testing.assert_allclose(p[2].numpy(), [0.25] * 4)  # CLIC-RND
    available = torch.tensor([[False, True, True, True]] * 3)
    masked = object_probabilities(lp, eps, available)
    np.testing.assert_allclose(masked[0].numpy(), [0, 0.2 / 3 + 0.8, 0.2 / 3, 0.2 / 3], rtol=1e-6)


def test_an_agent_step_at_400_by_300_costs_what_its_products_add_to_one_at_32_by_32():
    """E1's 6 objects: 8 inputs, 30 outputs. Parameters at 32 × 32: 9·32 + 33·32 +
    33·30 = 2,334; at 400 × 300: 9·400 + 401·300 + 301·30 = 132,930 (56.95 times).
    The products (``PRODUCTS_SHARE`` of a default agent-step) scale with them, the
    rest does not."""
    from devrl.clic.experiments import PRODUCTS_SHARE, make_config, step_cost
    from devrl.runs.profiles import PROFILES

    paper = PROFILES["paper"]
    assert step_cost(make_config("E1/CLIC/all", paper)) == 1.0
    wide = step_cost(make_config("E1/CLIC/all", paper, hidden=[400, 300]))
    assert wide == pytest.approx(1 + PRODUCTS_SHARE * (132_930 / 2_334 - 1))


def test_a_run_holds_its_replay_and_34_bytes_a_parameter():
    """The same parameters as above: 2.7 MB + 34 × 2,334 at 32 × 32, + 34 × 132,930
    at 400 × 300, the two measured sizes (2.8 and 7.3 MB) to within 2%."""
    from devrl.clic.experiments import make_config, run_memory
    from devrl.runs.profiles import PROFILES

    paper = PROFILES["paper"]
    assert run_memory(make_config("E1/CLIC/all", paper)) == 2.7e6 + 34 * 2_334
    wide = run_memory(make_config("E1/CLIC/all", paper, hidden=[400, 300]))
    assert wide == 2.7e6 + 34 * 132_930 == pytest.approx(7.3e6, rel=0.02)
