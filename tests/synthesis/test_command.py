"""`sagittal synthesize`: bad input in one line (exit 2) before the solve; no folder unless converged."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from sagittal.cli import main

BAD = [(["--speed", "3.5"], "speed"), (["--weights", "angles=-1"], "weights.angles"),
       (["--weights", "legs=2"], "--weights"), (["--friction", "0"], "friction"),
       (["--weights", "angles=0,forces=0,moments=0"], "weights"),
       (["--weights", "torque=1e9"], "weights.torque"),
       (["--heel-strike", "0.2", "--heel-approach", "-0.5"], "heel_approach_m_s")]


@pytest.mark.parametrize("args,field", BAD)
def test_bad_input_is_one_line_and_exit_2(args: list[str], field: str, tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "gait"
    assert main(["synthesize", *args, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0] and not out.exists()


def _params(tmp_path: Path, **changes: str) -> Path:
    """Winter's subject as a parameter file with lines ``name = value`` changed (both legs)."""
    text = tmp_path / "body.toml"
    assert main(["params", "-o", str(text)]) == 0
    lines = text.read_text().splitlines()
    for name, value in changes.items():
        lines = [f"{name} = {value}" if line.split("=")[0].strip() == name else line for line in lines]
    text.write_text("\n".join(lines) + "\n")
    return text


@pytest.mark.parametrize("changes,field", [
    ({"toe_radius_m": "0.1"}, "right_leg.foot.sole.toe_radius_m"),  # the arc cannot reach the toe
    # Segments of 12 cm (legs, trunk and arms): Winter's step is beyond the legs' reach.
    ({"length_m": "0.12", "com_from_proximal_m": "0.05"}, "speed"),
])
def test_a_body_that_cannot_take_the_stride_is_refused_before_the_solve(
        changes: dict[str, str], field: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    params = _params(tmp_path, **changes)
    capsys.readouterr()
    out = tmp_path / "gait"
    assert main(["synthesize", "--params", str(params), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0] and not out.exists(), err


def test_missing_casadi_says_how_to_install(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "casadi" else real(name, *a))
    assert main(["synthesize", "-o", str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install 'sagittal[synthesis]'" in err[0]


def test_a_solve_that_does_not_converge_writes_nothing(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "gait"
    assert main(["synthesize", "--max-iterations", "2", "--quiet", "-o", str(out)]) == 1
    captured = capsys.readouterr()
    assert "Maximum_Iterations_Exceeded" in captured.out and "nothing written" in captured.err
    assert "last iterate" in captured.err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_an_output_holding_other_files_is_refused_before_any_work(tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["synthesize", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a sagittal run folder" in err[0]
    assert (tmp_path / "notes.txt").read_text() == "mine"
    afile = tmp_path / "notes.txt"
    assert main(["synthesize", "-o", str(afile)]) == 2


def test_the_starts_offered_are_the_solvers(capsys: pytest.CaptureFixture[str]) -> None:
    """The command's --start choices (listed without importing CasADi) are solve_gait's."""
    pytest.importorskip("casadi")
    from sagittal.synthesis.problem import STARTS

    with pytest.raises(SystemExit) as refused:
        main(["synthesize", "--start", "none"])
    err = capsys.readouterr().err.strip().splitlines()
    assert refused.value.code == 2 and len(err) == 1
    assert "(choose from " + ", ".join(f"'{s}'" for s in STARTS) + ")" in err[0]
