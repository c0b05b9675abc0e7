"""The chapters' animations: GIF and poster written exactly as drawn, refused
over the size limit, and Chapter 2's replay faithful to the stored trial."""


import numpy as np
import pytest
from PIL import Image

from devrl.book import animation
from devrl.chapters import CHAPTERS
from devrl.gaze.agent import GazeTrials
from devrl.gaze.environment import initial_state, step
from devrl.gaze.experiments import NUMERICS, WATCHED, WATCHED_RUN, make_config, watch_config
from devrl.gaze.watch import frames, watched_run
from devrl.runs.profiles import PROFILES
from devrl.runs.store import ResultStore, RunResult

COLOURS = [(255, 0, 0), (0, 0, 255), (255, 255, 255)]


def _frames():
    """Three 8 × 6 frames: a red, a blue and a white square moving right."""
    out = []
    for k, colour in enumerate(COLOURS):
        frame = np.zeros((8, 6, 3), np.uint8)
        frame[2:4, k:k + 2] = colour
        out.append(frame)
    return out


def test_the_gif_holds_every_frame_as_drawn_and_the_poster_is_the_first(tmp_path):
    gif, poster = animation.save_animation(_frames(), tmp_path, 9, fps=4)
    assert (gif.name, poster.name) == ("anim9.gif", "anim9.png")
    image = Image.open(gif)
    assert image.n_frames == 3 and image.info["duration"] == 250 and image.info["loop"] == 0
    for k, frame in enumerate(_frames()):
        image.seek(k)
        np.testing.assert_array_equal(np.asarray(image.convert("RGB")), frame)
    np.testing.assert_array_equal(np.asarray(Image.open(poster).convert("RGB")), _frames()[0])
    first = gif.read_bytes()
    animation.save_animation(_frames(), tmp_path, 9, fps=4)
    assert gif.read_bytes() == first  # a rebuild rewrites the same bytes


def test_an_animation_over_the_limit_is_refused_before_anything_is_written(tmp_path, monkeypatch):
    monkeypatch.setattr(animation, "MAX_BYTES", 100)
    with pytest.raises(animation.AnimationTooLarge, match=r"chapter 9's animation is .* over 100"):
        animation.save_animation(_frames(), tmp_path, 9, fps=4)
    assert not list(tmp_path.iterdir())


SMOKE = CHAPTERS[2].experiment.resized(PROFILES["smoke"], steps=30)


def test_the_replay_takes_the_stored_trials_actions_and_records_the_states_it_visits():
    config = make_config(WATCHED, SMOKE)
    [plain] = GazeTrials([(config, WATCHED_RUN)]).run()
    [watched] = GazeTrials([(watched_config := {**config, "watch": True}, WATCHED_RUN)]).run()
    for name, values in plain.items():
        np.testing.assert_array_equal(watched[name], values)
    state = initial_state()
    for k, action in enumerate(watched["action"]):
        assert tuple(watched["state"][k]) == state
        state = step(state, int(action))[0]
    shown = frames(watched)  # a profile shorter than the shown window shows every step
    assert len(shown) == 30 and shown[0].shape[-1] == 3


def test_a_replay_that_differs_from_the_stored_trial_is_refused(tmp_path):
    store = ResultStore(tmp_path)
    config = make_config(WATCHED, SMOKE)
    [book] = GazeTrials([(config, WATCHED_RUN)]).run()
    assert watched_run(SMOKE, store, RunResult(book, {}))["state"].shape == (30, 14)
    assert store.load("gaze", "smoke", watch_config(SMOKE), NUMERICS, WATCHED_RUN) is not None
    book["action"] = (book["action"] + 1) % 10
    with pytest.raises(RuntimeError, match="differs from its stored run in .action."):
        watched_run(SMOKE, store, RunResult(book, {}))


CLIC_TINY = CHAPTERS[4].experiment.resized(PROFILES["smoke"], steps=1000, log_every=250, warmup=200,
                                            demo_every=500)


def test_clic_is_watched_greedily_from_the_start_on_each_object_in_turn():
    from devrl.clic import watch
    from devrl.clic.experiments import WATCHED, make_config
    from devrl.clic.layouts import START
    from devrl.clic.training import ClicBatch
    [run] = ClicBatch([(dict(make_config(WATCHED, CLIC_TINY), watch=True), 0)]).run()
    pursuits = watch.rollouts(run["online"])
    assert [goal for goal, _, _ in pursuits] == list(range(6))
    for goal, seen, reached in pursuits:
        assert tuple(seen[0][:2]) == START and not seen[0][2:].any()
        assert len(seen) <= watch.MAX_STEPS + 1
        assert reached == (seen[-1][2 + goal] == [2, 3, 4, 5, 6, 7][goal])  # Eh's lengths
    # greedy: the same network gives the same pursuits
    assert [len(s) for _, s, _ in watch.rollouts(run["online"])] == [len(s) for _, s, _ in pursuits]


def test_a_watched_clic_run_that_differs_from_the_book_run_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("DEVRL_DEVICE", "cpu")  # where the book run below is computed
    from devrl.clic import watch
    from devrl.clic.experiments import WATCHED, make_config
    from devrl.clic.training import ClicBatch
    [book] = ClicBatch([(make_config(WATCHED, CLIC_TINY), 0)]).run()
    store = ResultStore(tmp_path)
    assert "online" in watch.watched_run(CLIC_TINY, store, RunResult(book, {}))
    book["competence"] = book["competence"] + 0.5
    with pytest.raises(RuntimeError, match="differs from its stored run in 'competence'"):
        watch.watched_run(CLIC_TINY, store, RunResult(book, {}))


ABCL_TINY = CHAPTERS[3].experiment.resized(PROFILES["smoke"], steps=300, log_every=100, warmup=64)
ABCL_SETTINGS = dict(batch=16, test_targets=2, eval_episodes=2, n_cp=1)


@pytest.fixture(scope="module")
def abcl_watched():
    from devrl.abcl.experiments import WATCHED, make_config
    from devrl.abcl.training import AbclBatch
    config = make_config(WATCHED, ABCL_TINY, **ABCL_SETTINGS)
    plain = AbclBatch([(config, 0)])
    [book] = plain.run()
    [watched] = AbclBatch([(dict(config, watch=True), 0)]).run()
    return plain, book, watched


def test_a_watched_reacher_run_is_its_book_run_and_keeps_its_final_actor(abcl_watched):
    plain, book, watched = abcl_watched
    assert watched.keys() == book.keys() | {"actor"}
    for name in book:
        np.testing.assert_array_equal(watched[name], book[name])
    np.testing.assert_array_equal(watched["actor"], plain.flat["actor"].data[0].numpy())


def test_the_reacher_is_watched_on_each_epsilon_and_rendered_offscreen(abcl_watched):
    from devrl.abcl import watch
    _, _, watched = abcl_watched
    shown = watch.episodes(watched["actor"], render=False)
    assert [e for e, _, _, _ in shown] == [0.05] * 3 + [0.02] * 3
    assert all(1 <= steps <= 50 and (success or steps == 50) for _, _, success, steps in shown)
    try:
        pictures = watch.frames(watched)
    except animation.RenderingUnavailable as error:
        pytest.skip(str(error))
    assert pictures[0].shape == (watch.SIZE, watch.SIZE, 3) and pictures[0].std() > 5


def test_a_watched_reacher_run_that_differs_from_the_book_run_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("DEVRL_DEVICE", "cpu")  # where the book run below is computed
    from devrl.abcl import watch
    from devrl.abcl.experiments import WATCHED, make_config, train
    from devrl.runs.executors import execute
    [book], _ = execute(train, [(make_config(WATCHED, ABCL_TINY), 0)], "cpu", None)  # as stored
    store = ResultStore(tmp_path)
    assert watch.watched_run(ABCL_TINY, store, RunResult(book, {}))["actor"].ndim == 1
    book["cp"] = book["cp"] + 0.5
    with pytest.raises(RuntimeError, match="differs from its stored run in 'cp'"):
        watch.watched_run(ABCL_TINY, store, RunResult(book, {}))


def test_the_reacher_animation_is_summed_up_from_its_episodes(monkeypatch):
    from devrl.abcl import watch
    shown = [(0.05, None, True, 9), (0.05, None, False, 50), (0.05, None, True, 4),
             (0.02, None, False, 50), (0.02, None, False, 50), (0.02, None, False, 50)]
    monkeypatch.setattr(watch, "episodes", lambda actor, render: shown)
    assert watch.outcome({"actor": None}) == (
        "Its final actor: at ε = 0.05 it reaches 2 of 3 targets (in 9, 4 steps); "
        "at ε = 0.02 it reaches 0 of 3 targets within 50 steps.")


def test_the_clic_animation_is_summed_up_from_its_rollouts(monkeypatch):
    from devrl.clic import watch
    shown = [(0, [0] * 15, True), (1, [0] * 41, False), (2, [0] * 3, True)]
    monkeypatch.setattr(watch, "rollouts", lambda online, layout: shown)
    assert watch.outcome({"online": None}) == (
        "Its final network completes 2 of 3 objects (O1 in 14 steps, O3 in 2 steps); "
        "O2 not within 40 steps.")
    monkeypatch.setattr(watch, "rollouts", lambda online, layout: shown[:1])
    assert watch.outcome({"online": None}) == (
        "Its final network completes 1 of 1 objects (O1 in 14 steps).")


def _big_frames(dot=None):
    """Two 40 × 40 frames (1,600 pixels) of a moving square, with one more pixel
    lit at ``dot``."""
    out = []
    for k in range(2):
        frame = np.zeros((40, 40, 3), np.uint8)
        frame[10:20, 10 + k:20 + k] = (255, 0, 0)
        if dot is not None:
            frame[dot] = (255, 255, 255)
        out.append(frame)
    return out


def test_a_redrawing_a_pixel_off_keeps_the_saved_files_and_a_changed_one_replaces_them(
        tmp_path, monkeypatch):
    gif, poster = animation.save_animation(_big_frames(), tmp_path, 9, fps=4)
    saved = gif.read_bytes(), poster.read_bytes()
    # one pixel of 1,600 (0.06%) is within REDRAWN_PIXELS (0.1%): the same picture
    animation.save_animation(_big_frames(dot=(30, 30)), tmp_path, 9, fps=4)
    assert (gif.read_bytes(), poster.read_bytes()) == saved
    # at 0.05% it is another picture: both files are written as drawn
    monkeypatch.setattr(animation, "REDRAWN_PIXELS", 5e-4)
    animation.save_animation(_big_frames(dot=(30, 30)), tmp_path, 9, fps=4)
    assert gif.read_bytes() != saved[0] and poster.read_bytes() != saved[1]
    assert np.asarray(Image.open(poster).convert("RGB"))[30, 30].tolist() == [255, 255, 255]
    # another timing is another animation, whatever its frames
    monkeypatch.undo()
    animation.save_animation(_big_frames(dot=(30, 30)), tmp_path, 9, fps=5)
    assert Image.open(gif).info["duration"] == 200
