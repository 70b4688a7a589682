"""TOML round trip and the messages for malformed parameter files."""

from __future__ import annotations

from pathlib import Path

import pytest
import tomli_w

import sagittal as sg
from sagittal.params import EllipseSole, body_to_dict


def _write(tmp_path: Path, data: dict) -> Path:  # type: ignore[type-arg]
    path = tmp_path / "body.toml"
    path.write_bytes(tomli_w.dumps(data).encode())
    return path


def test_round_trip_is_exact(tmp_path: Path) -> None:
    for body in (sg.presets.winter_subject(), sg.presets.adult(82.5, 1.9)):
        path = sg.save_params(body, tmp_path / "b.toml")
        assert sg.load_params(path) == body


def test_ellipse_sole_round_trips(tmp_path: Path) -> None:
    from dataclasses import replace

    body = sg.presets.winter_subject()
    foot = replace(body.left_leg.foot, sole=EllipseSole(0.12, 0.05, 0.05))
    body = replace(body, left_leg=replace(body.left_leg, foot=foot))
    assert sg.load_params(sg.save_params(body, tmp_path / "e.toml")) == body


@pytest.mark.parametrize(("edit", "pattern"), [
    (lambda d: d["right_leg"]["thigh"].update(mass_kg=-1.0),
     r"body\.toml: right_leg\.thigh\.mass_kg = -1\.0: expected a finite number > 0 \(kg\)"),
    (lambda d: d["left_leg"]["shank"].update(com_from_proximal_m=9.0),
     r"left_leg\.shank\.com_from_proximal_m = 9\.0: expected a value in \[0, 0\.4168\] m"),
    (lambda d: d["trunk"].update(inertia_com_kg_m2=float("nan")),
     r"trunk\.inertia_com_kg_m2 = nan: expected a finite number"),
    (lambda d: d["trunk"].update(mas_kg=3.0), r"trunk\.mas_kg = 3\.0: expected no such key; Segment has"),
    (lambda d: d["trunk"].pop("length_m"), r"trunk\.length_m = '<missing>': expected a value for Segment"),
    (lambda d: d.update(colour="red"), r"colour = 'red': expected no such key"),
    (lambda d: d["right_leg"]["foot"]["sole"].update(kind="square"),
     r"right_leg\.foot\.sole\.kind = 'square': expected one of \['ellipse', 'two_arcs'\]"),
    (lambda d: d["friction"].update(hip=-0.5), r"friction\.hip = -0\.5: expected a finite number >= 0"),
    (lambda d: d["right_leg"]["foot"].update(com_forward_m=1.0),
     r"right_leg\.foot\.com_forward_m = 1\.0: expected a value in"),
])
def test_bad_files_name_file_field_value_and_range(tmp_path: Path, edit, pattern: str) -> None:  # type: ignore[no-untyped-def]
    data = body_to_dict(sg.presets.winter_subject())
    edit(data)
    with pytest.raises(sg.ParameterError, match=pattern):
        sg.load_params(_write(tmp_path, data))


def test_missing_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(sg.ParameterError, match=r"nothing\.toml.*readable TOML file"):
        sg.load_params(tmp_path / "nothing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("trunk = [unclosed\n")
    with pytest.raises(sg.ParameterError, match=r"valid TOML"):
        sg.load_params(bad)


def test_save_is_atomic_and_leaves_no_temporary_file(tmp_path: Path) -> None:
    sg.save_params(sg.presets.winter_subject(), tmp_path / "out" / "b.toml")
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["b.toml"]
