"""Agents you can watch: a chapter's animation, drawn frame by frame from a stored run.

The animation is saved as a looping GIF with a poster frame (its first frame, PNG)
beside the chapter's figures, and embedded in the chapter page.

A chapter writes ``anim<chapter>.gif`` and ``anim<chapter>.png``; both are
byte-for-byte the same when the run is (frames drawn without clocks, GIF
written by Pillow), so a rebuild leaves them unchanged. A drawing made on
another machine may differ by a few pixels (Chapter 3's MuJoCo frames: the
actor's float products and the software renderer depend on the CPU); such a
redrawing keeps the files already there (:data:`REDRAWN_PIXELS`).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from devrl.runs.files import atomic_write

#: The largest animation the book accepts (bytes).
MAX_BYTES = 2_000_000
#: Colours of each GIF frame (the drawings use a handful).
COLOURS = 32
#: A redrawing whose every frame differs from the saved one in at most this
#: share of its pixels is the same picture: the saved file is kept (measured:
#: Chapter 3's frames drawn from the same run on two machines differ in at most
#: 14 of their 25,600 pixels).
REDRAWN_PIXELS = 1e-3


class RenderingUnavailable(RuntimeError):
    """The machine cannot draw the animation's frames (e.g. no offscreen GL for MuJoCo)."""


class AnimationTooLarge(RuntimeError):
    """An animation would exceed :data:`MAX_BYTES`."""


def watched(config: dict) -> dict:
    """A book configuration marked as its chapter's watched run.

    The watched run is stored apart (its run also keeps what the animation replays) while
    its curves are the book run's."""
    return {**config, "watch": True}


def watched_run(experiment, profile, store, book_run) -> dict:
    """The curves of the watched run of ``experiment`` at ``profile``, computed if missing.

    ``experiment`` is a :class:`devrl.runs.experiment.Experiment`; the run is computed if
    missing like every run, and refused if any curve of ``book_run``, the stored run it
    repeats, differs: the animation shows the agent behind the figures."""
    index = experiment.watched_run
    [[run]] = store.runs(experiment, profile.name, [experiment.watch_config(profile)], [index])
    for name in book_run.curves:
        if not np.array_equal(run.curves[name], book_run.curves[name]):
            raise RuntimeError(f"the watched run ({experiment.watched}, run {index}) differs from "
                               f"its stored run in {name!r}: recompute the stored runs (their "
                               "numerics changed)")
    return run.curves


def figure_frame(fig) -> np.ndarray:
    """The RGB pixels of a drawn matplotlib figure."""
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def gif_bytes(frames: list[np.ndarray], fps: float) -> bytes:
    """``frames`` (RGB arrays of one shape) as a looping GIF at ``fps``.

    Every frame is on the palette of all of them (so that Pillow stores only what changes)."""
    from PIL import Image

    stacked = Image.fromarray(np.concatenate(frames[::max(1, len(frames) // 16)], 0))
    palette = stacked.quantize(colors=COLOURS, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE)
              for f in frames]
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:],
                   duration=round(1000 / fps), loop=0)
    return buffer.getvalue()


def save_animation(frames: list[np.ndarray], directory: str | Path, chapter: int,
                   fps: float) -> tuple[Path, Path]:
    """Write ``anim<chapter>.gif`` and its poster ``anim<chapter>.png``; return their paths.

    The poster is the first frame; a GIF over :data:`MAX_BYTES` is refused before writing."""
    from PIL import Image

    if not frames:
        raise ValueError("an animation needs at least one frame")
    data = gif_bytes(frames, fps)
    if len(data) > MAX_BYTES:
        raise AnimationTooLarge(f"chapter {chapter}'s animation is {len(data):,} bytes, over "
                                f"{MAX_BYTES:,}: fewer or smaller frames")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    gif, poster = directory / f"anim{chapter}.gif", directory / f"anim{chapter}.png"
    buffer = io.BytesIO()
    Image.fromarray(frames[0]).save(buffer, format="PNG")
    for path, content in ((gif, data), (poster, buffer.getvalue())):
        if not (path.exists() and _same_picture(path.read_bytes(), content)):
            atomic_write(path, lambda handle, content=content: handle.write(content))
    return gif, poster


def _same_picture(saved: bytes, drawn: bytes) -> bool:
    """Whether two images (GIF or PNG) have the same frames, timing and size, near enough.

    Each frame may differ in at most :data:`REDRAWN_PIXELS` of its pixels."""
    from PIL import Image, ImageSequence

    a, b = Image.open(io.BytesIO(saved)), Image.open(io.BytesIO(drawn))
    if (a.format, a.size, getattr(a, "n_frames", 1), a.info.get("duration")) != \
            (b.format, b.size, getattr(b, "n_frames", 1), b.info.get("duration")):
        return False
    for x, y in zip(ImageSequence.Iterator(a), ImageSequence.Iterator(b)):
        changed = np.any(np.asarray(x.convert("RGB")) != np.asarray(y.convert("RGB")), -1)
        if changed.mean() > REDRAWN_PIXELS:
            return False
    return True
