"""The built-in reference gait: a periodic fit to Winter's (2009) stride (paper §2.2.1, Figs. 9–11).

:func:`builtin_gait` gives the desired motion of both legs at any time — clinical angles and the
full model's joint coordinates, with exact velocities and accelerations — **without the data
files**: the Fourier coefficients are committed in :mod:`sagittal.reference._winter_fourier`,
written by ``scripts/fit_builtin_gait.py`` from ``../shared/data/winter2009`` with
:func:`fit_winter_stride`; a test checks they equal a fresh fit.

The data and the fit
--------------------
* Winter (2009), *Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley, Appendix A,
  Table A.4: hip flexion, knee flexion and ankle dorsiflexion of the **right** leg of one subject
  (56.7 kg), one stride from right heel contact (HCR) at frame 28 to the next at frame 97, i.e. 69
  frames of 0.0143 s: **period T = 0.9867 s** (PROVENANCE's 0.987 s). Right toe off (TOR) is
  frame 70, at 42/69 = 60.9 % of the cycle. t = 0 of the reference is the right heel contact.
* Frames 28 … 96 (one period, frame 97 is the next cycle's first) are fitted by least squares
  with **H = 9 harmonics** (up to 9 × 6.37 = 57 rad/s). Measured over those 69 frames against
  Table A.4 (angles, ω, α), RMS per joint (hip, knee, ankle):

  =====  =====================  =====================  =======================
  H      angles [deg]           ω [rad/s]              α [rad/s²]
  =====  =====================  =====================  =======================
  4      0.53, 0.51, 0.94       0.31, 0.31, 0.58       10.3, 10.7, 20.5
  7      0.08, 0.13, 0.18       0.07, 0.11, 0.15       3.2, 4.9, 6.9
  **9**  **0.04, 0.05, 0.11**   **0.04, 0.05, 0.11**   **1.8, 2.7, 4.6**
  12     0.04, 0.04, 0.09       0.05, 0.05, 0.12       2.3, 3.2, 6.0
  =====  =====================  =====================  =======================

  H = 4 is the smallest with every angle within 1° RMS, but its accelerations are wrong by
  30–60 % of their RMS (17.7, 45.3, 34.5 rad/s²). The acceleration error falls until **H = 9 and
  rises after it** (the fit starts following the 0.1° rounding of the table and the 1.4° ankle
  gap between frames 28 and 97), so 9 is the smallest H that reproduces the tabulated α as well
  as any series can: angles within 0.11°, ω within 0.11 rad/s, α within 4.6 rad/s² RMS. The
  paper's 30 rad/s filter would remove harmonics 5–9; :meth:`GaitReference.lowpassed` applies it
  exactly when the paper's setting is wanted.
* The left leg is the right one half a cycle later (``left_phase_shift`` = 0.5): **the data hold
  the right side only**, so the left side is an assumption of symmetry, not a measurement.
* Speed 1.41 m/s and stride length 1.414 m: PROVENANCE.md §3 (trochanter, rib cage and ½HAT
  COM agree within 0.006 m/s; heel marker from HCR to HCR).
* Model joint coordinates: hip = hip flexion, knee = −knee flexion, ankle = dorsiflexion + 3.6°
  (:mod:`sagittal.reference.joint_mapping`, ``WINTER_ANKLE_OFFSET_RAD``: Winter's heel → MT5 foot
  line points 3.6° below the sole, so with the offset the model's foot is flat in mid-stance).
"""

from __future__ import annotations

import math
import os
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sagittal.conventions import FullCoordinate
from sagittal.errors import DataFileError, ParameterError
from sagittal.reference.filtering import DEFAULT_ORDER, PAPER_CUTOFF_RAD_S, zero_phase_gain
from sagittal.reference.gait import (
    JOINT_NAMES,
    WINTER_FRAME_INTERVAL_S,
    default_winter_dir,
    load_winter_angles,
)
from sagittal.reference.joint_mapping import CLINICAL_TO_MODEL_SIGNS, WINTER_ANKLE_OFFSET_RAD
from sagittal.reference.periodic import FourierSeries, Trajectory

__all__ = [
    "BUILTIN_HARMONICS",
    "FULL_JOINT_ROWS",
    "WINTER_SPEED_M_S",
    "WINTER_STRIDE_FRAMES",
    "WINTER_STRIDE_LENGTH_M",
    "GaitReference",
    "builtin_gait",
    "fit_winter_stride",
    "generate_coefficient_module",
]

#: Harmonics of the built-in fit (module docstring: the smallest H that reproduces Table A.4's α).
BUILTIN_HARMONICS = 9
#: Winter's stride: right heel contact frame 28 to the next at frame 97.
WINTER_STRIDE_FRAMES = (28, 97)
#: Walking speed of Winter's trial [m/s] (PROVENANCE.md §3).
WINTER_SPEED_M_S = 1.41
#: Stride length of Winter's trial [m] (PROVENANCE.md §3, heel marker HCR → HCR).
WINTER_STRIDE_LENGTH_M = 1.414
#: The rows of :meth:`GaitReference.full_joints`: q[3:9] of the full model.
FULL_JOINT_ROWS = (FullCoordinate.RIGHT_HIP, FullCoordinate.RIGHT_KNEE, FullCoordinate.RIGHT_ANKLE,
                   FullCoordinate.LEFT_HIP, FullCoordinate.LEFT_KNEE, FullCoordinate.LEFT_ANKLE)

CITATION = ("Winter DA (2009). Biomechanics and Motor Control of Human Movement, 4th ed. Wiley. "
            "Appendix A, Table A.4: right hip, knee and ankle angles, stride HCR frame 28 to HCR "
            "frame 97; periodic least-squares fit by sagittal (scripts/fit_builtin_gait.py)")


def _fraction(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= value < 1.0:
        raise ParameterError(name, value, "a fraction of the cycle in [0, 1)")
    return float(value)


class PeriodicLegReference:
    """Timing and checks shared by the periodic leg references (:class:`GaitReference`,
    :class:`~sagittal.reference.segment_reference.SegmentReference`).

    Subclasses are frozen dataclasses with the fields ``right`` (a 3-signal
    :class:`FourierSeries`), ``speed_m_s``, ``stride_length_m``, ``right_toe_off_fraction`` and
    ``left_phase_shift``; the left leg is the right one shifted by ``left_phase_shift`` cycles.
    """

    right: FourierSeries
    speed_m_s: float
    stride_length_m: float
    right_toe_off_fraction: float
    left_phase_shift: float

    def _check_timing(self, signals: str, offset_name: str) -> None:
        """Validate the shared fields and the finite angle offset ``offset_name``."""
        if not isinstance(self.right, FourierSeries) or self.right.n_signals != 3:
            raise ParameterError("right", self.right, f"a FourierSeries of 3 signals ({signals})")
        for name in ("speed_m_s", "stride_length_m"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) \
                    or value <= 0:
                raise ParameterError(name, value, "a finite number > 0")
        _fraction("right_toe_off_fraction", self.right_toe_off_fraction)
        _fraction("left_phase_shift", self.left_phase_shift)
        offset = getattr(self, offset_name)
        if not math.isfinite(offset):
            raise ParameterError(offset_name, offset, "a finite angle [rad]")

    @property
    def period_s(self) -> float:
        """Stride time T [s] (right heel contact to the next)."""
        return self.right.period_s

    def heel_strike_s(self, side: str = "right") -> float:
        """Heel contact of that foot within the cycle [s], in [0, T)."""
        return self._shift(side) * self.period_s

    def toe_off_s(self, side: str = "right") -> float:
        """Toe off of that foot within the cycle [s], in [0, T)."""
        return ((self.right_toe_off_fraction + self._shift(side)) % 1.0) * self.period_s

    def _shift(self, side: str) -> float:
        if side not in ("right", "left"):
            raise ParameterError("side", side, "'right' or 'left'")
        return self.left_phase_shift if side == "left" else 0.0


@dataclass(frozen=True)
class GaitReference(PeriodicLegReference):
    """A periodic desired motion of both legs (paper §2.2.1, Figs. 9–11).

    Parameters
    ----------
    right : FourierSeries
        The right leg's clinical angles [rad] (rows hip flexion, knee flexion, ankle
        dorsiflexion), t = 0 at right heel contact.
    speed_m_s : float
        Mean walking speed [m/s].
    stride_length_m : float
        Distance covered in one period [m].
    right_toe_off_fraction : float
        Right toe off as a fraction of the cycle (stance / stride).
    citation : str
        Where the motion comes from.
    ankle_offset_rad : float
        δ of the clinical → model ankle mapping (:func:`~sagittal.reference.joint_mapping.
        clinical_to_full_joints`) [rad].
    left_phase_shift : float
        Left heel contact as a fraction of the cycle: left(t) = right(t − shift·T).
    """

    right: FourierSeries
    speed_m_s: float
    stride_length_m: float
    right_toe_off_fraction: float
    citation: str
    ankle_offset_rad: float = 0.0
    left_phase_shift: float = 0.5

    def __post_init__(self) -> None:
        self._check_timing("hip, knee, ankle", "ankle_offset_rad")

    def clinical(self, t: npt.ArrayLike, side: str = "right") -> Trajectory:
        """Clinical angles of one leg at time(s) t.

        Parameters
        ----------
        t : float or array
            Time [s] from a right heel contact; any value (the motion repeats every T).
        side : {"right", "left"}

        Returns
        -------
        Trajectory
            q [rad], q̇ [rad/s], q̈ [rad/s²], each ``(3, *np.shape(t))``, rows hip flexion, knee
            flexion, ankle dorsiflexion (+ = flexion, flexion, dorsiflexion).
        """
        times = np.asarray(t, dtype=float) - self._shift(side) * self.period_s
        return self.right.evaluate(times)

    def joints(self, t: npt.ArrayLike, side: str = "right") -> Trajectory:
        """The full model's joint coordinates of one leg at time(s) t.

        Returns
        -------
        Trajectory
            Rows hip (+ flexion), knee (− flexion), ankle (+ dorsiflexion, foot flat at 0) [rad],
            their rates [rad/s] and accelerations [rad/s²], each ``(3, *np.shape(t))``.
        """
        q, qd, qdd = self.clinical(t, side)
        signs = np.asarray(CLINICAL_TO_MODEL_SIGNS).reshape((3,) + (1,) * (q.ndim - 1))
        offset = np.array([0.0, 0.0, self.ankle_offset_rad]).reshape(signs.shape)
        return Trajectory(signs * q + offset, signs * qd, signs * qdd)

    def full_joints(self, t: npt.ArrayLike) -> Trajectory:
        """Both legs' joint coordinates: rows :data:`FULL_JOINT_ROWS` = ``q[3:9]`` of the full model.

        Returns
        -------
        Trajectory
            Each ``(6, *np.shape(t))``: right hip, knee, ankle, left hip, knee, ankle [rad, rad/s,
            rad/s²].
        """
        right, left = self.joints(t, "right"), self.joints(t, "left")
        return Trajectory(*(np.concatenate([r, lft]) for r, lft in zip(right, left, strict=True)))

    def lowpassed(self, cutoff_rad_s: float = PAPER_CUTOFF_RAD_S, order: int = DEFAULT_ORDER,
                  sample_rate_hz: float = 1.0 / WINTER_FRAME_INTERVAL_S) -> GaitReference:
        """The reference after the paper's zero-phase low-pass filter (§2.2.1: 30 rad/s).

        Harmonic k is multiplied by the gain of :func:`~sagittal.reference.filtering.lowpass` at
        kω (:func:`~sagittal.reference.filtering.zero_phase_gain`), which is exactly what that
        filter does to the periodic motion in steady state. The filter acts once, on the angles,
        so q̇ and q̈ stay the exact derivatives of q.

        Parameters
        ----------
        cutoff_rad_s, order : as :func:`~sagittal.reference.filtering.lowpass`
        sample_rate_hz : float
            The digital filter's rate [Hz]; default Winter's 69.93 Hz.
        """
        w = self.right.fundamental_rad_s * np.arange(1, self.right.n_harmonics + 1)
        gains = zero_phase_gain(w, sample_rate_hz, cutoff_rad_s, order)
        return GaitReference(self.right.scaled(gains), self.speed_m_s, self.stride_length_m,
                             self.right_toe_off_fraction,
                             f"{self.citation}; zero-phase low-pass {cutoff_rad_s:g} rad/s, order {order}",
                             self.ankle_offset_rad, self.left_phase_shift)


def builtin_gait() -> GaitReference:
    """The built-in reference: Winter's (2009) stride as a 9-harmonic Fourier series.

    Needs no data files (the coefficients are committed). See the module docstring for the data,
    the fit and its accuracy.

    Returns
    -------
    GaitReference
        Period 0.9867 s, speed 1.41 m/s, stride length 1.414 m, right toe off at 60.9 %, left
        side shifted by half a cycle, Winter's ankle offset 3.6°.
    """
    from sagittal.reference import _winter_fourier as g  # generated; imported late so the script
    # that writes it runs even when it is missing or stale
    series = FourierSeries(g.PERIOD_S, np.array(g.OFFSET), np.array(g.COSINE), np.array(g.SINE),
                           tuple(g.SIGNALS))
    return GaitReference(series, WINTER_SPEED_M_S, WINTER_STRIDE_LENGTH_M, g.RIGHT_TOE_OFF_FRACTION,
                         g.CITATION, WINTER_ANKLE_OFFSET_RAD, 0.5)


def fit_winter_stride(data_dir: str | os.PathLike[str] | None = None,
                      harmonics: int = BUILTIN_HARMONICS) -> tuple[FourierSeries, float]:
    """Fit Winter's right-side stride (frames 28 … 96 of Table A.4) with a Fourier series.

    Parameters
    ----------
    data_dir : path, optional
        Winter's folder (:func:`~sagittal.reference.gait.load_winter_angles`).
    harmonics : int
        H (default :data:`BUILTIN_HARMONICS`).

    Returns
    -------
    series : FourierSeries
        Rows hip flexion, knee flexion, ankle dorsiflexion [rad]; t = 0 at HCR frame 28;
        T = 69 × 0.0143 s.
    right_toe_off_fraction : float
        (TOR frame − 28) / 69 from the events file.
    """
    winter = load_winter_angles(data_dir)
    folder = Path(data_dir) if data_dir is not None else default_winter_dir()
    events = str(folder / "winter2009_events.csv")
    first, last = WINTER_STRIDE_FRAMES
    if first not in winter.heel_strike_frames or last not in winter.heel_strike_frames:
        raise DataFileError(events, f"expected HCR events at frames {first} and {last}, found "
                            f"{winter.heel_strike_frames}", column="event")
    toe_offs = [f for f in winter.toe_off_frames if first < f < last]
    if len(toe_offs) != 1:
        raise DataFileError(events, f"expected one TOR event between frames {first} and {last}, found "
                            f"{winter.toe_off_frames}", column="event")
    stride = (winter.frames >= first) & (winter.frames < last)
    time_s = (winter.frames[stride] - first) * WINTER_FRAME_INTERVAL_S
    period_s = (last - first) * WINTER_FRAME_INTERVAL_S
    series = FourierSeries.fit(time_s, winter.angles.as_array()[:, stride], period_s, harmonics,
                               names=JOINT_NAMES)
    return series, (toe_offs[0] - first) / (last - first)


def _string_literal(text: str, width: int = 90) -> str:
    """A parenthesised concatenation of string literals, each at most ``width`` characters of
    text and broken after a space, that evaluates to ``text``."""
    chunks = []
    while len(text) > width:
        cut = text.rfind(" ", 0, width) + 1 or width
        chunks.append(text[:cut])
        text = text[cut:]
    chunks.append(text)
    return "(\n" + "".join(f"    {chunk!r}\n" for chunk in chunks) + ")"


def _tuple(values: npt.ArrayLike) -> str:
    return "(" + ", ".join(repr(float(v)) for v in np.ravel(values)) + ",)"


def generate_coefficient_module(series: FourierSeries, right_toe_off_fraction: float) -> str:
    """Source text of :mod:`sagittal.reference._winter_fourier` for these coefficients.

    Floats are written with ``repr`` (shortest round-trip form), so reading the module back gives
    the same numbers bit for bit.
    """
    rows = ",\n".join(f"    {_tuple(row)}" for row in np.asarray(series.cosine))
    sine_rows = ",\n".join(f"    {_tuple(row)}" for row in np.asarray(series.sine))
    source = textwrap.fill(f"Source: {CITATION}.", width=100, break_on_hyphens=False)
    return f'''"""GENERATED by scripts/fit_builtin_gait.py from ../shared/data/winter2009: do not edit.

{source}

q(t) = OFFSET + sum_k COSINE[k-1] cos(2 pi k t / PERIOD_S) + SINE[k-1] sin(2 pi k t / PERIOD_S),
k = 1 ... {series.n_harmonics}; t [s] from right heel contact; q [rad], columns as SIGNALS (clinical signs:
+ = hip flexion, knee flexion, ankle dorsiflexion). Right side only (the data hold no left leg).
"""

CITATION = {_string_literal(CITATION)}
SIGNALS = {tuple(series.names)!r}
FRAME_INTERVAL_S = {WINTER_FRAME_INTERVAL_S!r}
STRIDE_FRAMES = {WINTER_STRIDE_FRAMES!r}
PERIOD_S = {series.period_s!r}
RIGHT_TOE_OFF_FRACTION = {float(right_toe_off_fraction)!r}
HARMONICS = {series.n_harmonics}

OFFSET = {_tuple(series.offset)}

COSINE = (
{rows},
)

SINE = (
{sine_rows},
)
'''
