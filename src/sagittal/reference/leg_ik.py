"""Stance-leg inverse kinematics and nominal torques of the concentrated-mass reference (§2.2.2).

The paper drives the robot's centre of mass (COM) along the trajectory of the mass-spring
inverted pendulum (MSIP, eq. 1): a point mass at polar position (r, θ) from the foot contact
point P. This module turns that position into the stance-leg angles (eqs. 14–15, Fig. 12), the
MSIP's radial force into nominal ankle and knee torques (eqs. 16–17), and adds the hip-torque
policy the paper only describes in words ("the hip joint nominal torque is calculated to maintain
the angle").

Conventions, and how they map to the paper's
--------------------------------------------
Project frame (``docs/conventions.md``): x forward (the walking direction), y up, every angle
CCW positive. §2.2.2 of the paper uses its own symbols (ERRATA 21): there l2 is the shank and l3
the thigh (§2.1: l1 and l2). Here they are ``l_shank`` and ``l_thigh``.

* **θ is the paper's**: the angle of P→COM from the upward vertical, positive towards +x, i.e.
  ``x = r sin θ, y = r cos θ`` (the COM relative to P). In the project's CCW sense that is a
  *clockwise* angle: θ = −(CCW angle of P→COM). The paper's X axis, along which x = r sin θ and
  along which l_P is measured, is taken to be the walking direction (the paper does not say,
  ERRATA §5.2; this choice is what makes the paper's θ "positive forward").
* **φ is the project's and the reduced model's**: with that X, eq. (14) writes every segment's
  horizontal extent as −l sin φ, which is the CCW convention of :class:`sagittal.ReducedModel`
  (knee = ankle + l_shank (−sin φ1, cos φ1), hip = knee + l_thigh (−sin φ2, cos φ2)). So the
  paper's φ1, φ2 of (14) *are* the reduced model's φ1 (stance shank) and φ2 (stance thigh), both
  from the upward vertical, and θ and φ have opposite positive senses (ERRATA 21).
* **l_P** is the horizontal distance from the ankle to P, positive when P lies *ahead* of the
  ankle (x_P = x_ankle + l_P, from the second line of (14)). P is taken at the ankle's height, as
  in (14): the height of the ankle above the sole is not part of the reduced model.
* The COM of the MSIP is identified with the **hip**: in (14) the chain ankle → knee → hip ends at
  the COM. The paper chooses the hip trajectory so that the COM stays at a nearly constant place
  relative to the hip; a constant offset can be added to (r, θ) by the caller.
* **Torques** are in the reduced model's convention (:class:`~sagittal.conventions.ReducedJoint`):
  τ1 (ankle) acts + on the stance shank and − on the foot; τ2 (knee) + on the shank and − on the
  thigh; τ4 (stance hip) + on the trunk and − on the stance thigh. The full model's ankle torque
  is −τ1; the knees agree.

Corrections to the printed equations (``../shared/paper/ERRATA.md`` items 20–21 and §5)
------------------------------------------------------------------------------------------
1. (15) gives only cos φ1 and cos φ2, whose sign pattern varies over the workspace. The angles
   here come from an unambiguous atan2 form of the same triangle: with √Δ the paper's own
   discriminant (Δ = (a+b+ρ)(−a+b+ρ)(a−b+ρ)(a+b−ρ) = 16 × area², a, b the shank and thigh,
   ρ the ankle–hip distance), the triangle's angles at the ankle and at the hip are
   α = atan2(√Δ, ρ² + a² − b²) and β = atan2(√Δ, ρ² + b² − a²).
2. The printed root of (15) puts the knee *behind* the ankle–hip line (a backward-bending knee
   when X is the walking direction, ERRATA §5.2). Here the knee is on the **anatomical** branch,
   ahead of that line: φ1 = ψ − α, φ2 = ψ + β with ψ the CCW angle of ankle→hip from the upward
   vertical. The relative knee angle is then φ1 − φ2 = −(α + β) ≤ 0, which is knee *flexion* in
   the project convention (shank minus thigh; − = flexion, as for the full model's knee).
3. (15) holds only for l_P = 0. For l_P ≠ 0 it is applied to the ankle→COM vector
   (r sin θ + l_P, r cos θ) instead of P→COM (ERRATA §5.3).
4. (17) knee: the printed F_r l3 sin(θ + φ1 + φ2) is right only if its φ2 is the *relative*
   knee angle; with the absolute angles of (15) it is wrong by hundreds of N·m at 1200 N
   (ERRATA 20: up to 570 N·m; ~700 N·m for the 1.75 m adult over r ∈ [0.6, 0.85] m, |θ| ≤ 0.7 on
   the anatomical branch). Corrected: τ2 = F_r l_thigh sin(θ + φ2), φ2 the absolute thigh angle.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from sagittal.conventions import FloatArray
from sagittal.errors import ParameterError

__all__ = [
    "NominalTorques",
    "PolarPosition",
    "StanceLegAngles",
    "cartesian_from_polar",
    "nominal_stance_torques",
    "polar_from_cartesian",
    "radial_force",
    "reachable_interval",
    "stance_leg_fk",
    "stance_leg_fk_xy",
    "stance_leg_ik",
    "stance_leg_ik_xy",
    "upright_trunk_gains",
    "upright_trunk_hip_torque",
]

#: Relative slack on the reachable interval for rounding only: an ankle–hip distance at most this
#: fraction beyond ``l_shank + l_thigh`` (or short of ``|l_shank − l_thigh|``) is treated as being
#: on the boundary (straight or fully folded knee), so that IK(FK(φ, φ)) works for a straight leg.
_REACH_RTOL = 1e-12


class StanceLegAngles(NamedTuple):
    """Absolute stance-leg angles, the reduced model's φ1 and φ2 (CCW from the upward vertical).

    Attributes
    ----------
    phi1 : ndarray
        Stance shank angle [rad] (:attr:`~sagittal.conventions.ReducedCoordinate.PHI1`).
    phi2 : ndarray
        Stance thigh angle [rad] (:attr:`~sagittal.conventions.ReducedCoordinate.PHI2`).
    """

    phi1: FloatArray
    phi2: FloatArray


class PolarPosition(NamedTuple):
    """The COM (or hip) relative to the foot contact point P, in the paper's polar coordinates.

    Attributes
    ----------
    r : ndarray
        Distance |P→COM| [m].
    theta : ndarray
        Angle of P→COM from the upward vertical, positive towards +x (forward) [rad], so that
        ``x = r sin θ``, ``y = r cos θ``; in (−π, π].
    """

    r: FloatArray
    theta: FloatArray


class NominalTorques(NamedTuple):
    """Nominal stance-leg joint torques in the reduced model's convention (eq. 17, corrected).

    Attributes
    ----------
    ankle : ndarray
        τ1 [N·m], + on the stance shank, − on the foot
        (:attr:`~sagittal.conventions.ReducedJoint.STANCE_ANKLE`; the full model's ankle torque is −τ1).
    knee : ndarray
        τ2 [N·m], + on the stance shank, − on the stance thigh
        (:attr:`~sagittal.conventions.ReducedJoint.STANCE_KNEE`).
    """

    ankle: FloatArray
    knee: FloatArray


# ------------------------------------------------------------------------------------------------
# validation helpers
# ------------------------------------------------------------------------------------------------
def _positive_length(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer) \
            or not math.isfinite(value) or value <= 0:
        raise ParameterError(name, value, "a finite length > 0 (m)")
    return float(value)


def _finite_scalar(name: str, value: float, expected: str, minimum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer) \
            or not math.isfinite(value) or (minimum is not None and value < minimum):
        raise ParameterError(name, value, expected)
    return float(value)


def _finite_array(name: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)].flat[0]
        raise ParameterError(name, float(bad), "finite numbers")
    return arr


def reachable_interval(l_shank: float, l_thigh: float) -> tuple[float, float]:
    """The reachable ankle–hip distances of a two-link leg, ``(|l_shank − l_thigh|, l_shank + l_thigh)``.

    Parameters
    ----------
    l_shank, l_thigh : float
        Shank (ankle–knee) and thigh (knee–hip) lengths [m]; the paper's l2, l3 in §2.2.2 and l1, l2
        in §2.1.

    Returns
    -------
    (float, float)
        Closed interval of r_ankle = |hip − ankle| [m]. When the two lengths are equal the lower end
        0 itself is excluded (a fully folded leg leaves the leg's direction undefined).
    """
    a = _positive_length("l_shank", l_shank)
    b = _positive_length("l_thigh", l_thigh)
    return abs(a - b), a + b


# ------------------------------------------------------------------------------------------------
# coordinates
# ------------------------------------------------------------------------------------------------
def cartesian_from_polar(r: ArrayLike, theta: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Project-frame (x, y) of a point at the paper's polar (r, θ) about P: ``x = r sin θ, y = r cos θ``.

    Parameters
    ----------
    r : array_like
        Distance from P [m].
    theta : array_like
        Angle from the upward vertical, positive towards +x (forward) [rad].

    Returns
    -------
    x, y : ndarray
        Forward and upward components [m], broadcast shape of the inputs.
    """
    r_, th = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(theta, dtype=float))
    return r_ * np.sin(th), r_ * np.cos(th)


def polar_from_cartesian(x: ArrayLike, y: ArrayLike) -> PolarPosition:
    """The paper's polar (r, θ) of a project-frame vector (x forward, y up): r = |(x, y)|, θ = atan2(x, y).

    Parameters
    ----------
    x, y : array_like
        Forward and upward components of P→COM [m].

    Returns
    -------
    PolarPosition
        ``r`` [m] and ``theta`` [rad] in (−π, π], broadcast shape of the inputs.
    """
    x_, y_ = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    return PolarPosition(np.hypot(x_, y_), np.arctan2(x_, y_))


# ------------------------------------------------------------------------------------------------
# inverse and forward kinematics, eqs. (14)-(15)
# ------------------------------------------------------------------------------------------------
def stance_leg_ik(r: ArrayLike, theta: ArrayLike, l_shank: float, l_thigh: float,
                  l_P: ArrayLike = 0.0) -> StanceLegAngles:
    """Stance shank and thigh angles putting the hip (MSIP COM) at (r, θ) from P: eqs. (14)–(15), corrected.

    Solves eq. (14),

        r cos θ = l_shank cos φ1 + l_thigh cos φ2,
        r sin θ = −l_P − l_shank sin φ1 − l_thigh sin φ2,

    in closed form. Corrected with respect to the printed (15) (see the module docstring and
    ERRATA §5): the angles, not only their cosines; the anatomical knee branch instead of the
    printed root; and l_P ≠ 0 handled by applying the triangle solution to the ankle→COM vector
    (r sin θ + l_P, r cos θ). For l_P = 0 the cosines of the result equal (15) with the sign of
    its square root reversed (the printed root is the mirrored knee).

    **Branch.** The knee lies ahead (+x side, the walking direction) of the line from the ankle
    to the hip: φ1 = ψ − α, φ2 = ψ + β, where ψ is the CCW angle of ankle→hip from the upward
    vertical and α, β ∈ [0, π] are the leg triangle's angles at the ankle and at the hip. The
    relative knee angle φ1 − φ2 = −(α + β) is then ≤ 0: knee flexion in the project convention
    (relative angle = shank − thigh, − = flexion; the reduced model's knee coordinate
    θ_knee = φ1 − φ2 of eq. 8/12). With the leg upright, φ1 < 0 (shank tilted forward) and
    φ2 > 0 (thigh tilted back). Angles are not wrapped: ψ ∈ (−π, π].

    Parameters
    ----------
    r : array_like
        Distance from P to the COM (hip) [m], ≥ 0.
    theta : array_like
        The paper's θ: angle of P→COM from the upward vertical, positive towards +x (forward),
        i.e. x = r sin θ [rad]. This is the *opposite* sense to the project's CCW angles.
    l_shank, l_thigh : float
        Shank (ankle–knee) and thigh (knee–hip) lengths [m]: the reduced model's l1 and l2
        (``ReducedModel.paper_parameters()``), §2.2.2's l2 and l3.
    l_P : array_like, optional
        Horizontal distance from the ankle to P [m], positive when P is ahead of the ankle
        (x_P = x_ankle + l_P); default 0. P is at the ankle's height.

    Returns
    -------
    StanceLegAngles
        ``phi1``, ``phi2`` [rad], CCW from the upward vertical (the reduced model's φ1, φ2),
        broadcast shape of ``r``, ``theta`` and ``l_P`` (NumPy scalars for scalar inputs).

    Raises
    ------
    ParameterError
        If a point is out of reach: field ``"r"``, naming the reachable interval
        |l_shank − l_thigh| ≤ r_ankle ≤ l_shank + l_thigh of the ankle–hip distance
        r_ankle = |(r sin θ + l_P, r cos θ)|; or if an input is not finite, or r < 0.
    """
    a = _positive_length("l_shank", l_shank)
    b = _positive_length("l_thigh", l_thigh)
    r_, th, lp = np.broadcast_arrays(_finite_array("r", r), _finite_array("theta", theta),
                                     _finite_array("l_P", l_P))
    if np.any(r_ < 0):
        raise ParameterError("r", float(r_[r_ < 0].flat[0]), "a distance >= 0 (m)")
    x, y = r_ * np.sin(th), r_ * np.cos(th)
    return _solve(x + lp, y, a, b, "r", (r_,), {"θ": (th, "rad"), "l_P": (lp, "m")})


def stance_leg_ik_xy(x: ArrayLike, y: ArrayLike, l_shank: float, l_thigh: float,
                     l_P: ArrayLike = 0.0) -> StanceLegAngles:
    """Stance-leg angles for the hip (COM) at project-frame (x, y) from P: eqs. (14)–(15), corrected.

    The Cartesian entry point of :func:`stance_leg_ik`: (x, y) = COM − P with x forward and y up
    (x = r sin θ, y = r cos θ). Same branch, corrections and errors (the field is ``"(x, y)"``).

    Parameters
    ----------
    x, y : array_like
        Forward and upward position of the COM (hip) relative to P [m].
    l_shank, l_thigh : float
        Shank and thigh lengths [m].
    l_P : array_like, optional
        Ankle→P horizontal distance [m], + when P is ahead of the ankle; default 0. With l_P = 0,
        (x, y) is the hip relative to the ankle, i.e. ``hip − stance_ankle`` of
        ``ReducedModel.point_positions``.

    Returns
    -------
    StanceLegAngles
        ``phi1``, ``phi2`` [rad], broadcast shape of the inputs.
    """
    a = _positive_length("l_shank", l_shank)
    b = _positive_length("l_thigh", l_thigh)
    x_, y_, lp = np.broadcast_arrays(_finite_array("x", x), _finite_array("y", y),
                                     _finite_array("l_P", l_P))
    return _solve(x_ + lp, y_, a, b, "(x, y)", (x_, y_), {"l_P": (lp, "m")})


def _solve(dx: FloatArray, dy: FloatArray, a: float, b: float, field: str,
           values: tuple[FloatArray, ...], context: dict[str, tuple[FloatArray, str]]) -> StanceLegAngles:
    """Anatomical-branch angles for the hip at (dx, dy) from the ankle (project frame).

    ``field``, ``values`` (the caller's input arrays named by ``field``) and ``context`` (other
    inputs: name → (array, unit)) only serve the error message, which quotes the caller's input.
    """
    rho = np.hypot(dx, dy)
    lo, hi = abs(a - b), a + b
    slack = _REACH_RTOL * hi
    bad = (rho > hi + slack) | (rho < lo - slack) | (rho == 0.0)
    if np.any(bad):
        i = int(np.flatnonzero(bad.ravel())[0])
        picked = tuple(float(v.ravel()[i]) for v in values)
        value: object = picked[0] if len(picked) == 1 else picked
        given = ", ".join(f"{name} = {float(arr.ravel()[i]):.6g} {unit}"
                          for name, (arr, unit) in context.items())
        where = f", at flat index {i}" if rho.ndim else ""
        zero = " and r_ankle > 0" if lo == 0.0 else ""
        raise ParameterError(
            field, value,
            f"a point whose distance r_ankle from the ankle lies in the reachable interval "
            f"[{lo:.6g}, {hi:.6g}] m, i.e. |l_shank - l_thigh| <= r_ankle <= l_shank + l_thigh{zero} "
            f"(l_shank = {a:.6g} m, l_thigh = {b:.6g} m); here r_ankle = {float(rho.ravel()[i]):.6g} m "
            f"({given}{where})")
    # Heron's product is the paper's discriminant of (15), = 16 * (area of the leg triangle)^2.
    disc = (a + b + rho) * (rho + b - a) * (rho + a - b) * (a + b - rho)
    root = np.sqrt(np.maximum(disc, 0.0))
    alpha = np.arctan2(root, rho * rho + (a - b) * (a + b))  # triangle angle at the ankle
    beta = np.arctan2(root, rho * rho - (a - b) * (a + b))  # triangle angle at the hip
    psi = np.arctan2(-dx, dy)  # CCW angle of ankle->hip from the upward vertical
    return StanceLegAngles(psi - alpha, psi + beta)


def stance_leg_fk_xy(phi1: ArrayLike, phi2: ArrayLike, l_shank: float, l_thigh: float,
                     l_P: ArrayLike = 0.0) -> tuple[FloatArray, FloatArray]:
    """Project-frame position of the hip (COM) relative to P for given stance-leg angles: eq. (14).

    x = −l_P − l_shank sin φ1 − l_thigh sin φ2,  y = l_shank cos φ1 + l_thigh cos φ2.
    With l_P = 0 this is ``hip − stance_ankle`` of ``ReducedModel.point_positions``.

    Parameters
    ----------
    phi1, phi2 : array_like
        Stance shank and thigh angles, CCW from the upward vertical [rad].
    l_shank, l_thigh : float
        Shank and thigh lengths [m].
    l_P : array_like, optional
        Ankle→P horizontal distance [m], + when P is ahead of the ankle; default 0.

    Returns
    -------
    x, y : ndarray
        Forward and upward components of P→hip [m], broadcast shape of the inputs.
    """
    a = _positive_length("l_shank", l_shank)
    b = _positive_length("l_thigh", l_thigh)
    p1, p2, lp = np.broadcast_arrays(np.asarray(phi1, dtype=float), np.asarray(phi2, dtype=float),
                                     np.asarray(l_P, dtype=float))
    return -lp - a * np.sin(p1) - b * np.sin(p2), a * np.cos(p1) + b * np.cos(p2)


def stance_leg_fk(phi1: ArrayLike, phi2: ArrayLike, l_shank: float, l_thigh: float,
                  l_P: ArrayLike = 0.0) -> PolarPosition:
    """The paper's polar (r, θ) of the hip (COM) about P for given stance-leg angles: eq. (14).

    The round-trip check of :func:`stance_leg_ik`: ``stance_leg_fk(*stance_leg_ik(r, θ, …), …)``
    returns (r, θ).

    Parameters
    ----------
    phi1, phi2 : array_like
        Stance shank and thigh angles, CCW from the upward vertical [rad].
    l_shank, l_thigh : float
        Shank and thigh lengths [m].
    l_P : array_like, optional
        Ankle→P horizontal distance [m], + when P is ahead of the ankle; default 0.

    Returns
    -------
    PolarPosition
        ``r`` [m] and ``theta`` [rad] (from the upward vertical, + forward, in (−π, π]).
    """
    return polar_from_cartesian(*stance_leg_fk_xy(phi1, phi2, l_shank, l_thigh, l_P))


# ------------------------------------------------------------------------------------------------
# radial force and nominal torques, eqs. (16)-(17)
# ------------------------------------------------------------------------------------------------
def radial_force(r: ArrayLike, r_dot: ArrayLike, k: float, l0: float, b: float) -> FloatArray:
    """The MSIP's radial spring–damper force: F_r = k (l0 − r) − b ṙ (eq. 16).

    Positive when the leg pushes the mass away from P (compression). It is m times the
    spring–damper part of the radial row of eq. (1) (checked in ERRATA §5).

    Parameters
    ----------
    r, r_dot : array_like
        Leg length |P→COM| [m] and its rate [m/s].
    k : float
        Leg stiffness [N/m], ≥ 0.
    l0 : float
        Rest length of the leg spring [m], > 0.
    b : float
        Leg damping [N·s/m], ≥ 0.

    Returns
    -------
    ndarray
        F_r [N], broadcast shape of ``r`` and ``r_dot``.
    """
    k_ = _finite_scalar("k", k, "a finite stiffness >= 0 (N/m)", 0.0)
    l0_ = _positive_length("l0", l0)
    b_ = _finite_scalar("b", b, "a finite damping >= 0 (N·s/m)", 0.0)
    r_, rd = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(r_dot, dtype=float))
    return k_ * (l0_ - r_) - b_ * rd


def nominal_stance_torques(F_r: ArrayLike, r: ArrayLike, theta: ArrayLike, l_shank: float,
                           l_thigh: float, l_P: ArrayLike = 0.0) -> NominalTorques:
    """Nominal ankle and knee torques that make the stance leg push with F_r along P→COM: eq. (17), corrected.

    Model (as ERRATA §5): quasi-static, massless leg and foot, the COM at the hip, and the ground
    force F_r û on the foot at P, û the unit vector P→COM, û = (sin θ, cos θ) in the project frame.
    The force passes unchanged through the massless chain, and the leg pushes the body at the hip
    with F_r û. Moment balance of

    * the foot about the ankle: (P − ankle) × F_r û − τ1 = 0, so **τ1 = F_r l_P cos θ** (as
      printed);
    * the thigh about the knee, with the hip torque τ4 = 0 (û passes through the hip, so no hip
      torque is needed): (hip − knee) × (−F_r û) − τ2 = 0, so **τ2 = F_r l_thigh sin(θ + φ2)**,
      with φ2 the *absolute* thigh angle from :func:`stance_leg_ik`. The printed
      F_r l3 sin(θ + φ1 + φ2) holds only with a relative φ2 (ERRATA 20). Equivalently, from the
      shank: τ2 = −F_r [l_P cos θ + l_shank sin(θ + φ1)].

    The same torques follow from virtual work on :class:`sagittal.ReducedModel`:
    D τ = J_hip(q)ᵀ F_r û with τ = [τ1, τ2, 0, 0, 0] (``tests/reference/test_leg_ik.py``).
    Leg mass and inertia, and the MSIP's tangential force τ_MSIP/r, are neglected, as in the
    paper.

    Parameters
    ----------
    F_r : array_like
        Radial force [N], + = compression (:func:`radial_force`, eq. 16).
    r, theta : array_like
        The paper's polar position of the COM (hip) about P [m, rad] (θ + forward).
    l_shank, l_thigh : float
        Shank and thigh lengths [m].
    l_P : array_like, optional
        Ankle→P horizontal distance [m], + when P is ahead of the ankle; default 0.

    Returns
    -------
    NominalTorques
        ``ankle`` = τ1 and ``knee`` = τ2 [N·m] in the :class:`~sagittal.conventions.ReducedJoint`
        convention, broadcast shape of the inputs. The nominal stance-hip torque of this model is 0;
        the trunk is held by :func:`upright_trunk_hip_torque`.

    Raises
    ------
    ParameterError
        As :func:`stance_leg_ik`, for an unreachable (r, θ).
    """
    angles = stance_leg_ik(r, theta, l_shank, l_thigh, l_P)
    f, th, lp, p2 = np.broadcast_arrays(_finite_array("F_r", F_r), np.asarray(theta, dtype=float),
                                        np.asarray(l_P, dtype=float), angles.phi2)
    return NominalTorques(f * lp * np.cos(th), f * float(l_thigh) * np.sin(th + p2))


# ------------------------------------------------------------------------------------------------
# hip torque: keep the trunk upright
# ------------------------------------------------------------------------------------------------
def upright_trunk_hip_torque(phi6: ArrayLike, phi6_dot: ArrayLike, m4: float, l3d: float, g: float,
                             k_p: float, k_d: float, phi6_ref: ArrayLike = 0.0,
                             tau_swing_hip: ArrayLike = 0.0) -> FloatArray:
    """Stance-hip torque τ4 that holds the trunk at φ6_ref: PD plus trunk gravity compensation.

    The paper says only that the hip torque "is calculated to maintain the angle" (§2.2.2). This
    policy makes that explicit::

        τ4 + τ6 = −m4 g l3d sin φ6 − k_p (φ6 − φ6_ref) − k_d φ̇6

    The first term cancels the trunk's gravity torque about the hip: the trunk row (φ6) of the
    corrected equations (ERRATA §2, ``G6 = −g m4 l3d sin φ6`` on the left) carries
    +g m4 l3d sin φ6 on the right — a trunk leaning back (φ6 > 0, CCW) is pulled further back.
    With the hip at rest (stance leg and swing thigh still) the trunk then obeys
    (m4 l3d² + I4) ë + (k_d + 2 b3) ė + k_p e = 0, e = φ6 − φ6_ref, exponentially stable for
    k_p > 0, k_d + 2 b3 > 0. Hip accelerations (the φ̈1, φ̈2 coupling terms m4 l1 l3d c61 φ̈1 …) are
    not compensated; they act as a disturbance.

    Parameters
    ----------
    phi6, phi6_dot : array_like
        Trunk angle, CCW from the upward vertical (+ = leaning back) [rad], and its rate [rad/s].
    m4 : float
        Trunk (head, arms and trunk) mass [kg].
    l3d : float
        Hip-to-trunk-COM distance [m].
    g : float
        Gravitational acceleration [m/s²]; 0 turns the compensation off (PD only).
    k_p : float
        Proportional gain [N·m/rad], ≥ 0 (see :func:`upright_trunk_gains`).
    k_d : float
        Derivative gain [N·m·s/rad], ≥ 0.
    phi6_ref : array_like, optional
        Desired trunk angle [rad]; default 0 (upright). Its rate is taken as 0.
    tau_swing_hip : array_like, optional
        The swing-hip torque τ6 [N·m] applied at the same time (it also acts + on the trunk); it is
        subtracted so that the total hip torque on the trunk is the policy's. Default 0.

    Returns
    -------
    ndarray
        τ4 [N·m], :attr:`~sagittal.conventions.ReducedJoint.STANCE_HIP` (+ on the trunk, − on the
        stance thigh; the full model's stance hip torque is −τ4), broadcast shape of the inputs.
    """
    m = _finite_scalar("m4", m4, "a finite mass >= 0 (kg)", 0.0)
    l = _finite_scalar("l3d", l3d, "a finite length >= 0 (m)", 0.0)
    g_ = _finite_scalar("g", g, "a finite acceleration >= 0 (m/s^2)", 0.0)
    kp = _finite_scalar("k_p", k_p, "a finite gain >= 0 (N·m/rad)", 0.0)
    kd = _finite_scalar("k_d", k_d, "a finite gain >= 0 (N·m·s/rad)", 0.0)
    p6, w6, ref, t6 = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                            for v in (phi6, phi6_dot, phi6_ref, tau_swing_hip)))
    return -m * g_ * l * np.sin(p6) - kp * (p6 - ref) - kd * w6 - t6


def upright_trunk_gains(m4: float, l3d: float, I4: float, omega: float,
                        zeta: float = 1.0) -> tuple[float, float]:
    """Gains of :func:`upright_trunk_hip_torque` for a chosen closed-loop trunk response.

    With the gravity compensation exact and the hip at rest, the trunk error obeys
    J ë + k_d ė + k_p e = 0 (joint friction 2 b3 adds to k_d), J = m4 l3d² + I4 the trunk's inertia
    about the hip (the reduced model's a66). So k_p = J ω², k_d = 2 ζ ω J.

    Parameters
    ----------
    m4 : float
        Trunk mass [kg].
    l3d : float
        Hip-to-trunk-COM distance [m].
    I4 : float
        Trunk centroidal inertia [kg·m²].
    omega : float
        Closed-loop natural frequency [rad/s], > 0.
    zeta : float, optional
        Damping ratio [-], ≥ 0; default 1 (critical).

    Returns
    -------
    (float, float)
        k_p [N·m/rad] and k_d [N·m·s/rad].
    """
    m = _finite_scalar("m4", m4, "a finite mass >= 0 (kg)", 0.0)
    l = _finite_scalar("l3d", l3d, "a finite length >= 0 (m)", 0.0)
    inertia = _finite_scalar("I4", I4, "a finite inertia >= 0 (kg·m^2)", 0.0)
    w = _finite_scalar("omega", omega, "a finite frequency > 0 (rad/s)", 0.0)
    if w == 0.0:
        raise ParameterError("omega", omega, "a finite frequency > 0 (rad/s)")
    z = _finite_scalar("zeta", zeta, "a finite damping ratio >= 0", 0.0)
    J = m * l * l + inertia
    return J * w * w, 2.0 * z * w * J
