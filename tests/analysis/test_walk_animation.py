"""The stick figure's arms are visible: drawn in their own colour, after the trunk, and present
in the GIF's pixels (on the synthetic record of test_walk_report, no simulation)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import to_rgb
from PIL import Image

from sagittal.analysis import walk_animation
from tests.analysis.test_walk_report import RECORD


def _rgb(colour: str) -> np.ndarray:
    return 255.0 * np.asarray(to_rgb(colour))


def _near(frame: np.ndarray, colour: str, tol: float = 30.0) -> np.ndarray:
    return np.linalg.norm(frame - _rgb(colour), axis=-1) < tol


def test_arm_colours_are_their_own() -> None:
    arms = [_rgb(c) for c in walk_animation.ARM_COLOURS.values()]
    others = [_rgb(walk_animation.TRUNK_COLOUR), *(_rgb(c) for c in walk_animation.LEG_COLOURS.values())]
    for arm in arms:
        assert min(float(np.linalg.norm(arm - o)) for o in others) > 80.0


def test_arms_drawn_after_the_trunk() -> None:
    order = [names for names, *_ in walk_animation._CHAINS]
    trunk = order.index(("hip", "shoulder"))
    for side in ("r", "l"):
        assert order.index(("shoulder", f"{side}_elbow", f"{side}_hand")) > trunk


def test_arms_show_in_the_gif(tmp_path: Path) -> None:
    path = walk_animation.write_walk_gif(RECORD, tmp_path / "walk.gif", max_frames=3)
    with Image.open(path) as gif:
        for k in range(gif.n_frames):
            gif.seek(k)
            frame = np.asarray(gif.convert("RGB"), dtype=float)
            near = _near(frame, walk_animation.ARM_COLOURS["right"])
            far = _near(frame, walk_animation.ARM_COLOURS["left"])
            trunk = _near(frame, walk_animation.TRUNK_COLOUR)
            # an arm is ~0.55 m long, ~60 px at 80 dpi: a visible stroke in either arm colour
            assert near.sum() >= 60, k
            assert far.sum() >= 30, k  # the far arm shows too (around the near one where they meet)
            assert trunk.sum() >= 60, k  # and the trunk is not hidden by them
            # the arms hang beside the trunk: arm pixels share the trunk's columns
            columns = np.flatnonzero(trunk.any(axis=0))
            assert near[:, columns.min():columns.max() + 1].sum() > 0, k


def test_each_frame_carries_its_captions(tmp_path: Path) -> None:
    """Pillow paints the frame's time caption (top left, black) and the controller's (top right);
    the time caption changes from frame to frame, the controller's does not."""
    path = walk_animation.write_walk_gif(RECORD, tmp_path / "walk.gif", max_frames=3)
    lefts, rights = [], []
    with Image.open(path) as gif:
        for k in range(gif.n_frames):
            gif.seek(k)
            frame = np.asarray(gif.convert("RGB"), dtype=float)
            height, width, _ = frame.shape
            band = frame[: height // 10]
            dark = band.sum(axis=-1) < 200.0
            assert dark[:, : width // 3].sum() > 50, k  # "t = …  cycle …  hip x = …"
            lefts.append(dark[:, : width // 2])
            rights.append(band[:, 2 * width // 3:])
            assert (band[:, 2 * width // 3:].sum(axis=-1) < 400.0).sum() > 30, k  # "… controller"
    assert any((lefts[0] != other).any() for other in lefts[1:])
    assert all(np.array_equal(rights[0], other) for other in rights[1:])
