"""An animated stick figure of a recorded walk, written as a GIF.

The figure is drawn from the plant's own forward kinematics
(:meth:`~sagittal.model.planar.FullModel.point_positions` of ``record.body``): the trunk (hip →
shoulder), both legs (hip → knee → ankle and the foot triangle ankle → heel → toe), both arms
(shoulder → elbow → hand), the far (left) side lighter, with a cosmetic head above the shoulder.
The trunk is a wide grey bar drawn first; the arms, which hang beside it, are orange with a dot
at each joint and drawn after it, so they show in front of it (the far arm wider, so it shows
around the near one where they coincide). Also drawn:
the ground line with a marker every 0.25 m, and the ZMP on the ground. The camera follows the
hip. The two captions (time, cycle, hip x and phase; the controller) are drawn by Pillow onto each
frame: matplotlib's text layout was most of a frame's drawing time (measured on the default
walk's 247 frames: 1.46 of 2.02 s). Frames are taken from the record at ``fps`` frames per
second of simulated time (nearest sample), at most ``max_frames`` of them (then evenly spread
over the walk), so a long walk renders in bounded time; the GIF plays in real time either way
(its frame delay is the simulated time between frames, at most 50 frames per second). Writing is
atomic.
"""

from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # library figures are written, never shown
import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from matplotlib import font_manager
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from PIL import Image, ImageDraw, ImageFont

from sagittal.conventions import FloatArray, FullCoordinate
from sagittal.errors import ParameterError
from sagittal.model.planar import FullModel
from sagittal.sim.walk_record import PHASE_NAMES, WalkRecord

__all__ = ["ARM_COLOURS", "LEG_COLOURS", "TRUNK_COLOUR", "frame_indices", "stick_points", "write_walk_gif"]

#: The trunk: a wide mid-grey bar drawn first, so the arms that hang beside it show in front.
TRUNK_COLOUR = "#8c8c8c"
#: The legs: blue, the far (left) side lighter.
LEG_COLOURS = {"right": "#08519c", "left": "#9ecae1"}
#: The arms: orange, a colour no other part has, with dots at shoulder, elbow and hand; the far
#: (left) side lighter and wider, so where the two arms coincide its edge shows around the near one.
ARM_COLOURS = {"right": "#d94801", "left": "#fdae6b"}

#: Point chains drawn as polylines, in drawing order (each above the ones before): (names,
#: colour, line width, marker or "").
_CHAINS = (
    (("hip", "shoulder"), TRUNK_COLOUR, 7.0, ""),
    (("hip", "l_knee", "l_ankle", "l_heel", "l_toe", "l_ankle"), LEG_COLOURS["left"], 3.0, ""),
    (("shoulder", "l_elbow", "l_hand"), ARM_COLOURS["left"], 4.5, "o"),
    (("hip", "r_knee", "r_ankle", "r_heel", "r_toe", "r_ankle"), LEG_COLOURS["right"], 3.0, ""),
    (("shoulder", "r_elbow", "r_hand"), ARM_COLOURS["right"], 2.0, "o"),
)


@dataclass
class _Captions:
    """The frame's captions, painted by Pillow (module docstring): ``label`` at the top left (the
    frame drawer sets it per frame), ``status`` at the top right, in matplotlib's own DejaVu fonts
    at ``size_px``."""

    status: str
    status_colour: str
    size_px: int
    label: str = ""

    def __post_init__(self) -> None:
        def font(family: str) -> Any:
            path = font_manager.findfont(font_manager.FontProperties(family=family))
            return ImageFont.truetype(path, self.size_px)

        self._mono, self._sans = font("DejaVu Sans Mono"), font("DejaVu Sans")

    def paint(self, image: Image.Image) -> None:
        """Draw both captions onto ``image`` (RGB), 2 % in from its top corners."""
        draw = ImageDraw.Draw(image)
        width, height = image.size
        top = round(0.01 * height)
        draw.multiline_text((round(0.02 * width), top), self.label, fill=(0, 0, 0), font=self._mono,
                            spacing=2)
        draw.multiline_text((round(0.98 * width), top), self.status, fill=self.status_colour,
                            font=self._sans, anchor="ra", align="right", spacing=2)


class _CanvasPillowWriter(PillowWriter):
    """A PillowWriter that keeps the frame FuncAnimation has just drawn on the Agg canvas instead of
    drawing the figure a second time (``savefig`` per frame), which halves the render time, and
    maps every frame onto one shared palette (taken from a few frames) instead of quantizing
    each frame on its own, which is three times faster to encode.

    Parameters
    ----------
    delay_ms : int
        Display time of each frame [ms] (GIF keeps 10 ms steps).
    captions : _Captions, optional
        Painted onto each grabbed frame (module docstring).
    """

    def __init__(self, delay_ms: int, captions: _Captions | None = None):
        super().__init__(fps=max(1, round(1000.0 / delay_ms)))
        self.delay_ms = int(delay_ms)
        self.captions = captions
        self.images: list[Image.Image] = []

    def setup(self, fig: Figure, outfile: str | Path, dpi: float | None = None) -> None:
        super().setup(fig, outfile, dpi=dpi)
        self.images = []

    def grab_frame(self, **savefig_kwargs: Any) -> None:
        canvas = self.fig.canvas
        if isinstance(canvas, FigureCanvasAgg):
            width, height = canvas.get_width_height(physical=True)
            frame = Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        else:  # another backend: draw it again, the ordinary way
            buf = io.BytesIO()
            self.fig.savefig(buf, format="rgba", dpi=self.dpi)
            frame = Image.frombuffer("RGBA", self.frame_size, buf.getvalue(), "raw", "RGBA", 0, 1)
        image = frame.convert("RGB")  # a copy: the canvas buffer is reused
        if self.captions is not None:
            self.captions.paint(image)
        self.images.append(image)

    def finish(self) -> None:
        frames = self.images
        samples = [frames[k] for k in sorted({0, len(frames) // 2, len(frames) - 1})]
        width, height = samples[0].size
        strip = Image.new("RGB", (width * len(samples), height))
        for k, frame in enumerate(samples):
            strip.paste(frame, (k * width, 0))
        palette = strip.quantize(colors=128, method=Image.Quantize.MEDIANCUT)
        mapped = [f.quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
        mapped[0].save(self.outfile, save_all=True, append_images=mapped[1:], duration=self.delay_ms,
                       loop=0)


def frame_indices(record: WalkRecord, fps: float = 25.0, max_frames: int = 300) -> npt.NDArray[np.int_]:
    """Samples of ``record`` shown as frames: ``fps`` per second of simulated time, at most
    ``max_frames`` (evenly spread over the walk), nearest sample, increasing and distinct.

    Returns
    -------
    ndarray of int, shape (m,)
        m = min(floor(duration · fps) + 1, max_frames) when the record is sampled finer than
        1/fps; 0 < m ≤ n for a non-empty record, m = 0 for an empty one.
    """
    if not fps > 0.0:
        raise ParameterError("fps", fps, "a positive frame rate [1/s]")
    if int(max_frames) < 1:
        raise ParameterError("max_frames", max_frames, "at least 1")
    t = np.asarray(record.time_s, dtype=float)
    if t.size == 0:
        return np.zeros(0, dtype=int)
    duration = float(t[-1] - t[0])
    count = int(np.floor(duration * fps + 1e-9)) + 1
    if count <= max_frames:
        wanted = t[0] + np.arange(count) / fps
    else:
        wanted = np.linspace(t[0], t[-1], int(max_frames))
    right = np.clip(np.searchsorted(t, wanted), 0, t.size - 1)
    left = np.clip(right - 1, 0, t.size - 1)
    nearest = np.where(np.abs(t[right] - wanted) < np.abs(t[left] - wanted), right, left)
    return np.unique(nearest)


def stick_points(record: WalkRecord, indices: npt.ArrayLike) -> tuple[tuple[str, ...], FloatArray]:
    """Named points of the plant at the given samples.

    Returns
    -------
    names : tuple of str
        :attr:`~sagittal.model.planar.FullModel.point_names`.
    points : ndarray, shape (m, npoints, 2)
        (x, y) of each point at each sample [m].
    """
    if record.body is None:
        raise ParameterError("record.body", None, "the plant's BodyParameters (for the stick figure)")
    model = FullModel(record.body)
    idx = np.asarray(indices, dtype=int)
    out = np.empty((idx.size, len(model.point_names), 2))
    for k, i in enumerate(idx):
        out[k] = model.point_positions(np.ascontiguousarray(record.q[:, i], dtype=float))
    return model.point_names, out


def write_walk_gif(record: WalkRecord, path: str | os.PathLike[str], fps: float = 25.0,
                   max_frames: int = 300, window_m: float = 2.4, dpi: int = 80) -> Path:
    """Render the walk as an animated GIF at ``path`` (atomically: complete or absent).

    Parameters
    ----------
    record : WalkRecord
    path : path-like
        The GIF to write; its folder is created if needed.
    fps : float
        Frames per second of simulated time [1/s].
    max_frames : int
        Upper bound on the frame count (:func:`frame_indices`).
    window_m : float
        Width of the view that follows the hip [m].
    dpi : int
        Pixels per inch of the 6 × 4 in frame.

    Returns
    -------
    Path
        ``path``.
    """
    target = Path(path)
    idx = frame_indices(record, fps, max_frames)
    names, pts = stick_points(record, idx)
    t = np.asarray(record.time_s, dtype=float)

    fig, ax = plt.subplots(figsize=(6.0, 4.0), dpi=dpi)
    try:
        _set_up_view(fig, ax, record, idx, window_m)
        status = _status_suffix(record)
        captions = _Captions(f"{record.controller} controller{status}\nred dot: ZMP",
                             "#d62728" if status else "#333333", round(8.0 * dpi / 72.0))
        draw = _frame_drawer(ax, record, idx, names, pts, window_m, captions)
        frames = max(int(idx.size), 1)
        duration = float(t[idx[-1]] - t[idx[0]]) if idx.size > 1 else 0.0
        playback = (idx.size - 1) / duration if duration > 0.0 else fps  # per simulated second
        anim = FuncAnimation(fig, draw, frames=frames, blit=False, cache_frame_data=False, repeat=False)
        _save_gif(anim, target, playback, dpi, captions)
    finally:
        plt.close(fig)
    return target


def _status_suffix(record: WalkRecord) -> str:
    """The captions' mark of a walk that did not complete (``"  [FALLEN]"``); empty if it did."""
    return "" if record.status == "COMPLETED" else f"  [{record.status}]"


def _set_up_view(fig: Figure, ax: Any, record: WalkRecord, idx: npt.NDArray[np.int_],
                 window_m: float) -> None:
    """The frame without axes: the ground carries a tick every 0.25 m, a longer one every metre,
    and the label states the hip x (tick labels would be the most of the drawing time)."""
    ax.set_axis_off()
    ax.set_aspect("equal")
    ax.set_ylim(-0.15, 1.85)
    fig.subplots_adjust(left=0.01, right=0.99, bottom=0.01, top=0.99)
    _draw_ground(ax, record.q[FullCoordinate.HIP_X, idx] if idx.size else np.zeros(1), window_m)


def _frame_drawer(ax: Any, record: WalkRecord, idx: npt.NDArray[np.int_], names: tuple[str, ...],
                  pts: FloatArray, window_m: float, captions: _Captions) -> Callable[[int], list[Artist]]:
    """The stick figure's artists and the ZMP dot, and the function that moves them to frame k
    (sample ``idx[k]``), sets ``captions.label`` for it and returns them."""
    where = {n: k for k, n in enumerate(names)}
    t = np.asarray(record.time_s, dtype=float)
    lines = [ax.plot([], [], "-", color=colour, lw=width, marker=marker or None, ms=3.5,
                     solid_capstyle="round", zorder=2.0 + 0.1 * k)[0]
             for k, (_, colour, width, marker) in enumerate(_CHAINS)]
    chains = [[where[n] for n in chain] for chain, _, _, _ in _CHAINS]
    head = Circle((0.0, 0.0), 0.1, fc="white", ec=TRUNK_COLOUR, lw=2.0, zorder=2.0)
    ax.add_patch(head)
    zmp_dot, = ax.plot([], [], "o", color="tab:red", ms=5)
    status = _status_suffix(record)

    def draw(k: int) -> list[Artist]:
        if idx.size == 0:
            captions.label = "no samples recorded"
            return []
        p = pts[k]
        for line, chain in zip(lines, chains, strict=True):
            line.set_data(p[chain, 0], p[chain, 1])
        up = p[where["shoulder"]] - p[where["hip"]]
        up = up / max(float(np.hypot(*up)), 1e-9)
        head.center = (float(p[where["shoulder"], 0] + 0.13 * up[0]),
                       float(p[where["shoulder"], 1] + 0.13 * up[1]))
        i = int(idx[k])
        zmp_dot.set_data([record.zmp_x_m[i]], [0.0])
        x = float(record.q[FullCoordinate.HIP_X, i])
        ax.set_xlim(x - window_m / 2.0, x + window_m / 2.0)
        phase = int(record.phase[i])
        phase_name = PHASE_NAMES[phase] if 0 <= phase < len(PHASE_NAMES) else str(phase)
        cycle = int(np.floor(t[i] / record.period_s)) + 1
        captions.label = f"t = {t[i]:6.3f} s  cycle {cycle}  hip x = {x:5.2f} m\n{phase_name}{status}"
        return [*lines, head, zmp_dot]

    return draw


def _draw_ground(ax: Any, hip_x: FloatArray, window_m: float) -> None:
    """The ground line under the hip's range, a tick every 0.25 m and a longer one every metre."""
    lo, hi = float(np.min(hip_x)) - window_m, float(np.max(hip_x)) + window_m
    ax.axhline(0.0, color="0.3", lw=1.2)
    ticks = np.arange(np.floor(lo * 4.0) / 4.0, hi + 0.25, 0.25)
    depth = np.where(np.isclose(np.mod(ticks + 1e-9, 1.0), 0.0, atol=1e-6), -0.1, -0.04)
    ax.plot(np.repeat(ticks, 3), np.column_stack([np.zeros_like(ticks), depth,
                                                   np.full_like(ticks, np.nan)]).ravel(),
            color="0.5", lw=0.8)


def _save_gif(anim: FuncAnimation, target: Path, playback: float, dpi: int, captions: _Captions) -> None:
    """Write the animation to ``target`` atomically (complete or absent), ``playback`` frames per
    second [1/s], ``captions`` painted on each frame."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".gif", dir=target.parent)
    os.close(fd)
    try:
        delay = max(20, round(1000.0 / playback))  # GIF: 10 ms steps; most viewers floor at 20 ms
        anim.save(tmp, writer=_CanvasPillowWriter(delay, captions), dpi=dpi)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
