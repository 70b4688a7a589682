"""The soles the synthesis offers: the body's own two arcs, or the paper's ellipse (Fig. 7b).

:func:`with_sole` returns the body with both feet's soles replaced. The ellipse is the project's
choice for the paper's Fig. 7b, which gives no dimensions: its forward semi-axis spans the foot
plus :data:`ELLIPSE_OVERHANG_M` at each end (so that the heel and toe are reached at finite foot
angles and the foot pivots on them past there, as the two-arc sole does), centred between heel and
toe, with the vertical semi-axis :data:`ELLIPSE_VERTICAL_M`; its lowest point is at sole level.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from sagittal.errors import ParameterError
from sagittal.params.body import BodyParameters, EllipseSole, Leg

__all__ = ["ELLIPSE_OVERHANG_M", "ELLIPSE_VERTICAL_M", "SOLES", "with_sole", "with_sole_parameters"]

#: Sole names of ``sagittal synthesize --sole``.
SOLES = ("two_arc", "ellipse")
#: The ellipse's forward semi-axis beyond half the foot's length [m].
ELLIPSE_OVERHANG_M = 0.01
#: The ellipse's vertical semi-axis [m] (bottom radius of curvature a²/b ≈ 0.2 m for Winter's foot,
#: between the two-arc sole's heel and toe radii).
ELLIPSE_VERTICAL_M = 0.06


def _ellipse_leg(leg: Leg) -> Leg:
    foot = leg.foot
    sole = EllipseSole(semi_axis_forward_m=0.5 * (foot.heel_m + foot.toe_m) + ELLIPSE_OVERHANG_M,
                       semi_axis_vertical_m=ELLIPSE_VERTICAL_M,
                       center_forward_m=0.5 * (foot.toe_m - foot.heel_m))
    return replace(leg, foot=replace(foot, sole=sole))


def with_sole(body: BodyParameters, sole: str) -> BodyParameters:
    """``body`` with both soles as ``sole`` (:data:`SOLES`; "two_arc" keeps the body's own).

    Raises
    ------
    ParameterError
        An unknown sole, or "two_arc" for a body whose soles are not two arcs.
    """
    if sole not in SOLES:
        raise ParameterError("sole", sole, f"one of {', '.join(SOLES)}")
    if sole == "two_arc":
        for side in ("right", "left"):
            if body.leg(side).foot.sole.kind != "two_arcs":
                raise ParameterError(f"{side}_leg.foot.sole", body.leg(side).foot.sole.kind,
                                     "a two-arc sole for --sole two_arc")
        return body
    return replace(body, right_leg=_ellipse_leg(body.right_leg), left_leg=_ellipse_leg(body.left_leg))


def with_sole_parameters(body: BodyParameters, values: Mapping[str, float]) -> BodyParameters:
    """``body`` with both feet as its right foot, the sole's shape parameters set to ``values``
    (field name → value [m], of the sole's own design: two arcs or ellipse)."""
    foot = body.right_leg.foot
    sole: Any = foot.sole  # either design; the names are its fields
    new_foot = replace(foot, sole=replace(sole, **{k: float(v) for k, v in values.items()}))
    return replace(body, right_leg=replace(body.right_leg, foot=new_foot),
                   left_leg=replace(body.left_leg, foot=new_foot))
