import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from devrl.gaze.environment import (
    BLUE_BOX,
    EAST,
    LOOK_BLUE_BOX,
    LOOK_BLUE_SOURCE,
    LOOK_RED_BOX,
    LOOK_RED_SOURCE,
    NORTH,
    PICK,
    PUT,
    RED_BOX,
    RED_SOURCE,
    SOUTH,
    WEST,
    GazeEnv,
    Placement,
    Tutor,
    initial_state,
    step,
)


def _state(agent=(2, 2), gaze=None, red=0, blue=0):
    s = list(initial_state())
    s[0:2], s[2], s[3] = agent, red, blue
    s[4:6] = gaze if gaze is not None else agent
    return tuple(s)


def test_moves_only_towards_the_gaze():
    looking_north = _state(gaze=(2, 4))
    assert step(looking_north, NORTH)[0][:2] == (2, 3)
    assert step(looking_north, SOUTH)[0] == looking_north  # against the gaze
    assert step(looking_north, EAST)[0] == looking_north  # gaze not to the east
    looking_west = _state(gaze=(0, 0))
    assert step(looking_west, WEST)[0][:2] == (1, 2)
    assert step(looking_west, SOUTH)[0][:2] == (2, 1)


def test_no_move_through_the_wall_or_onto_own_gaze():
    assert step(_state(agent=(4, 4), gaze=(4, 4)), NORTH)[0][:2] == (4, 4)
    at_wall = _state(agent=(2, 4), gaze=(2, 4))
    assert step(at_wall, NORTH)[0] == at_wall


def test_look_always_succeeds():
    s = _state(red=1)
    for action, target in ((LOOK_RED_BOX, RED_BOX), (LOOK_BLUE_BOX, BLUE_BOX),
                           (LOOK_RED_SOURCE, RED_SOURCE), (LOOK_BLUE_SOURCE, (0, 0))):
        assert step(s, action)[0][4:6] == target


def test_pick_needs_the_gaze_on_the_agent_and_an_empty_hand():
    on_source = _state(agent=RED_SOURCE, gaze=RED_SOURCE)
    assert step(on_source, PICK)[0][2:4] == (1, 0)
    looking_away = _state(agent=RED_SOURCE, gaze=(0, 0))
    assert step(looking_away, PICK)[0] == looking_away
    full_hand = _state(agent=RED_SOURCE, gaze=RED_SOURCE, blue=1)
    assert step(full_hand, PICK)[0] == full_hand
    off_source = _state(agent=(3, 3), gaze=(3, 3))
    assert step(off_source, PICK)[0] == off_source


@pytest.mark.parametrize("block, box, any_, matching, opposite", [
    ("red", RED_BOX, True, True, False), ("red", BLUE_BOX, True, False, True),
    ("blue", BLUE_BOX, True, True, False), ("blue", RED_BOX, True, False, True)])
def test_put_in_the_right_and_wrong_box_for_each_task(block, box, any_, matching, opposite):
    s = _state(agent=box, gaze=box, red=int(block == "red"), blue=int(block == "blue"))
    after, placement = step(s, PUT)
    assert after[2:4] == (0, 0)
    assert [placement.counts_for(t) for t in ("ANY", "MATCHING", "OPPOSITE")] == \
        [any_, matching, opposite]
    looking_away = _state(agent=box, gaze=(2, 2), red=1)
    assert step(looking_away, PUT) == (looking_away, None)


@pytest.mark.parametrize("retarget, after_switch", [(True, BLUE_BOX), (False, RED_BOX)])
def test_tutor_gaze_over_a_scripted_episode(retarget, after_switch):
    tutor = Tutor(np.random.default_rng(0), retarget)
    empty = _state()
    first = tutor.look(empty, "MATCHING")
    assert first in (RED_SOURCE, (0, 0)) and tutor.look(empty, "MATCHING") == first
    assert tutor.look(_state(red=1), "MATCHING") == RED_BOX
    # The switch while the agent holds the red block: the new task's box, or the old one's.
    assert tutor.look(_state(red=1), "OPPOSITE") == after_switch
    assert tutor.look(_state(red=1), "OPPOSITE") == after_switch
    assert tutor.look(empty, "OPPOSITE") in (RED_SOURCE, (0, 0))
    assert tutor.look(_state(blue=1), "OPPOSITE") == RED_BOX
    sources = {Tutor(np.random.default_rng(s)).look(empty, "ANY") for s in range(20)}
    assert sources == {RED_SOURCE, (0, 0)}


def test_env_counts_and_rewards_with_a_task_switch():
    env = GazeEnv("MATCHING", second_task="OPPOSITE", switch_step=14)
    check_env(GazeEnv(), skip_render_check=True)  # it has no render modes
    env.reset(seed=0)
    script = [LOOK_RED_SOURCE, NORTH, NORTH, EAST, EAST, LOOK_RED_SOURCE, PICK]
    script += [LOOK_RED_BOX] + [WEST] * 4 + [LOOK_RED_BOX, PUT]  # 14 steps: red into red box
    rewards = [env.step(a)[1] for a in script]
    assert rewards[-1] == 100.0 and sum(rewards) == 100.0
    _, _, _, _, info = env.step(PICK)  # step 15, OPPOSITE: no source here, nothing happens
    assert (info["correct"], info["wrong"]) == (1, 0)
    assert env.current_task() == "OPPOSITE"
    assert Placement("red", "red").counts_for("OPPOSITE") is False
