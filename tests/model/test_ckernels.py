"""The C extension (sagittal.model._generated._ckernels) against the numba kernels, its input
handling, and the models' fallback to numba when the extension is unavailable."""

from __future__ import annotations

import importlib
import pickle
import subprocess
import sys
import textwrap
from collections.abc import Callable
from types import ModuleType, SimpleNamespace
from typing import Any

import numpy as np
import pytest

import sagittal as sg
from sagittal.model import codegen, planar
from sagittal.model._generated import full, reduced
from sagittal.model.planar import PlanarModel
from tests.support import random_body, random_state

N_STATES = 500
RTOL = 1e-13
EXTENSION = "sagittal.model._generated._ckernels"


def _rel(a: Any, b: Any) -> float:
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


@pytest.fixture(scope="module")
def ck() -> ModuleType:
    try:
        return importlib.import_module(EXTENSION)
    except ImportError as exc:  # pragma: no cover - a broken build
        pytest.fail(f"the C extension is not built ({exc}): run `pip install -e . --no-deps`")


def _bodies(kind: str) -> list[sg.BodyParameters]:
    rng = np.random.default_rng({"reduced": 101, "full": 202}[kind])
    return [random_body(rng, symmetric=kind == "reduced") for _ in range(3)]


def _model(kind: str, body: sg.BodyParameters) -> PlanarModel:
    return sg.ReducedModel(body) if kind == "reduced" else sg.FullModel(body)


def test_extension_is_built_from_the_current_sources(ck: ModuleType) -> None:
    assert ck.SOURCE_HASH == codegen.source_hash() == reduced.SOURCE_HASH == full.SOURCE_HASH, (
        "the built extension is stale: rebuild with `pip install -e . --no-deps`")
    assert planar._ckernels is ck
    model = sg.ReducedModel(sg.presets.winter_subject())
    assert type(model._ck) is ck.ReducedKernels
    assert type(sg.FullModel(sg.presets.winter_subject())._ck) is ck.FullKernels


@pytest.mark.parametrize("kind", ["reduced", "full"])
def test_c_kernels_agree_with_numba(ck: ModuleType, kind: str) -> None:
    k = reduced if kind == "reduced" else full
    worst: dict[str, float] = {}

    def check(name: str, got: Any, ref: Any) -> None:
        worst[name] = max(worst.get(name, 0.0), _rel(got, ref))

    for seed, body in enumerate(_bodies(kind)):
        model = _model(kind, body)
        p = model.parameter_vector
        c = model._ck
        D_inv = np.linalg.inv(k.TORQUE_DISTRIBUTION) if kind == "reduced" else None
        rng = np.random.default_rng(seed)
        check("friction_matrix", c.friction_matrix(), k.friction_matrix(p))
        check("friction_matrix (model)", model.friction_matrix(), k.friction_matrix(p))
        for _ in range(N_STATES):
            q, v, a = random_state(rng, k.NQ)
            tau = rng.uniform(-50.0, 50.0, k.NU)
            gen = rng.uniform(-50.0, 50.0, k.NQ)
            check("mass_matrix", c.mass_matrix(q), k.mass_matrix(q, p))
            check("bias_forces", c.bias_forces(q, v), k.bias_forces(q, v, p))
            M, b = c.dynamics_terms(q, v)
            M_ref, b_ref = k.dynamics_terms(q, v, p)
            check("dynamics_terms M", M, M_ref)
            check("dynamics_terms b", b, b_ref)
            check("coriolis_matrix", c.coriolis_matrix(q, v), k.coriolis_matrix(q, v, p))
            check("gravity_forces", c.gravity_forces(q), k.gravity_forces(q, p))
            check("friction_forces", c.friction_forces(v), k.friction_forces(v, p))
            check("generalized_forces", c.generalized_forces(tau), k.generalized_forces(tau))
            idg = k.inverse_dynamics_generalized(q, v, a, p)
            check("inverse_dynamics_generalized", c.inverse_dynamics_generalized(q, v, a), idg)
            check("inverse_dynamics", c.inverse_dynamics(q, v, a),
                  idg if D_inv is None else D_inv @ idg)
            check("forward_dynamics", c.forward_dynamics(q, v, tau), k.forward_dynamics(q, v, tau, p))
            check("forward_dynamics_generalized", c.forward_dynamics_generalized(q, v, gen),
                  k.forward_dynamics_generalized(q, v, gen, p))
            # The public methods (one call into C each) give the same numbers.
            check("model.mass_matrix", model.mass_matrix(q), k.mass_matrix(q, p))
            check("model.bias_forces", model.bias_forces(q, v), k.bias_forces(q, v, p))
            check("model.coriolis_matrix", model.coriolis_matrix(q, v), k.coriolis_matrix(q, v, p))
            check("model.gravity", model.gravity(q), k.gravity_forces(q, p))
            check("model.friction", model.friction(v), k.friction_forces(v, p))
            check("model.generalized_inverse_dynamics", model.generalized_inverse_dynamics(q, v, a),
                  idg)
            check("model.inverse_dynamics", model.inverse_dynamics(q, v, a),
                  idg if D_inv is None else D_inv @ idg)
            check("model.forward_dynamics", model.forward_dynamics(q, v, tau),
                  k.forward_dynamics(q, v, tau, p))
            if kind == "full":
                check("model.forward_dynamics (13)", model.forward_dynamics(q, v, gen),
                      k.forward_dynamics_generalized(q, v, gen, p))
    bad = {name: e for name, e in worst.items() if not e <= RTOL}
    assert not bad, f"C vs numba max relative differences above {RTOL}: {bad}"


@pytest.mark.parametrize("kind", ["reduced", "full"])
def test_lists_and_other_array_likes_are_converted(kind: str) -> None:
    model = _model(kind, sg.presets.winter_subject())
    q, v, a = random_state(np.random.default_rng(3), model.nq)
    tau = np.linspace(-3.0, 4.0, model.nu)
    ref = model.inverse_dynamics(q, v, a)
    np.testing.assert_array_equal(model.inverse_dynamics(list(q), tuple(v), list(a)), ref)
    np.testing.assert_array_equal(model.mass_matrix(q.tolist()), model.mass_matrix(q))
    np.testing.assert_array_equal(model.forward_dynamics(list(q), list(v), list(tau)),
                                  model.forward_dynamics(q, v, tau))
    # Strided, integer, big-endian and float32 inputs.
    wide = np.zeros(2 * model.nq)
    wide[::2] = q
    np.testing.assert_array_equal(model.mass_matrix(wide[::2]), model.mass_matrix(q))
    qi = np.arange(model.nq) - 2
    np.testing.assert_array_equal(model.gravity(qi), model.gravity(qi.astype(float)))
    np.testing.assert_array_equal(model.bias_forces(q.astype(">f8"), v), model.bias_forces(q, v))
    q32 = q.astype(np.float32)
    np.testing.assert_array_equal(model.mass_matrix(q32), model.mass_matrix(q32.astype(float)))


@pytest.mark.parametrize("kind", ["reduced", "full"])
def test_wrong_inputs_are_refused_with_the_argument_named(ck: ModuleType, kind: str) -> None:
    model = _model(kind, sg.presets.winter_subject())
    n, nu = model.nq, model.nu
    z = np.zeros(n)
    with pytest.raises(ValueError, match=rf"^mass_matrix: q must have {n} entries$"):
        model.mass_matrix(np.zeros(n + 1))
    with pytest.raises(ValueError, match=rf"^mass_matrix: q must have {n} entries$"):
        model.mass_matrix([0.0] * (n - 1))
    with pytest.raises(ValueError, match=rf"^bias_forces: v must have {n} entries$"):
        model.bias_forces(z, np.zeros(n - 1))
    with pytest.raises(ValueError, match=rf"^inverse_dynamics_generalized: a must have {n} entries$"):
        model.generalized_inverse_dynamics(z, z, np.zeros(2))
    with pytest.raises(ValueError, match=rf"^forward_dynamics: tau must have {nu} entries$"):
        model.forward_dynamics(z, z, np.zeros(nu + 2))
    with pytest.raises(ValueError, match=r"^gravity_forces: q must be 1-D with \d+ entries"):
        model.gravity(np.zeros((n, 1)))
    with pytest.raises(ValueError, match="must be 1-D"):
        model.mass_matrix(0.0)
    with pytest.raises(TypeError, match=r"mass_matrix\(\) takes exactly 1 argument \(2 given\)"):
        model._ck.mass_matrix(z, z)
    with pytest.raises((TypeError, ValueError)):
        model.mass_matrix(["a"] * n)
    ctype = ck.ReducedKernels if kind == "reduced" else ck.FullKernels
    with pytest.raises(ValueError, match=rf"^{ctype.__name__}: p must have {len(model.parameter_vector)} "
                       "entries$"):
        ctype(np.zeros(3))


@pytest.mark.parametrize("kind", ["reduced", "full"])
def test_results_are_fresh_arrays(kind: str) -> None:
    model = _model(kind, sg.presets.winter_subject())
    q, v, a = random_state(np.random.default_rng(5), model.nq)
    first = model.mass_matrix(q)
    second = model.mass_matrix(q)
    assert first is not second and not np.shares_memory(first, second)
    assert first.flags.writeable and first.flags.c_contiguous and first.dtype == np.float64
    assert first.shape == (model.nq, model.nq)
    first[:] = 0.0
    np.testing.assert_array_equal(model.mass_matrix(q), second)
    out = model.inverse_dynamics(q, v, a)
    assert not any(np.shares_memory(out, x) for x in (q, v, a))
    M, b = model._ck.dynamics_terms(q, v)
    assert M.shape == (model.nq, model.nq) and b.shape == (model.nq,)
    B = model._ck.friction_matrix()
    B[:] = 1.0
    assert not np.array_equal(model._ck.friction_matrix(), B)
    np.testing.assert_array_equal(model._ck.parameter_vector, model.parameter_vector)


def test_indefinite_mass_matrix_raises_linalg_error(ck: ModuleType) -> None:
    z = np.zeros(5)
    for kernels in (ck.ReducedKernels(np.zeros(len(reduced.PARAMETER_NAMES))),
                    planar._NumbaKernels(reduced, np.zeros(len(reduced.PARAMETER_NAMES)))):
        with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
            kernels.forward_dynamics(z, z, z)


@pytest.mark.parametrize("kind", ["reduced", "full"])
def test_models_pickle(kind: str) -> None:
    model = _model(kind, sg.presets.winter_subject())
    q, v, a = random_state(np.random.default_rng(8), model.nq)
    copy = pickle.loads(pickle.dumps(model))
    assert type(copy._ck) is type(model._ck)
    np.testing.assert_array_equal(copy.inverse_dynamics(q, v, a), model.inverse_dynamics(q, v, a))


# --- the fallback to numba -----------------------------------------------------------------------
HOT: list[tuple[str, Callable[[PlanarModel, Any, Any, Any, Any], Any]]] = [
    ("mass_matrix", lambda m, q, v, a, u: m.mass_matrix(q)),
    ("bias_forces", lambda m, q, v, a, u: m.bias_forces(q, v)),
    ("coriolis_matrix", lambda m, q, v, a, u: m.coriolis_matrix(q, v)),
    ("gravity", lambda m, q, v, a, u: m.gravity(q)),
    ("friction", lambda m, q, v, a, u: m.friction(v)),
    ("friction_matrix", lambda m, q, v, a, u: m.friction_matrix()),
    ("generalized_inverse_dynamics", lambda m, q, v, a, u: m.generalized_inverse_dynamics(q, v, a)),
    ("inverse_dynamics", lambda m, q, v, a, u: m.inverse_dynamics(q, v, a)),
    ("forward_dynamics", lambda m, q, v, a, u: m.forward_dynamics(q, v, u)),
    ("forward_dynamics (lists)", lambda m, q, v, a, u: m.forward_dynamics(list(q), list(v), list(u))),
    ("dynamics_terms", lambda m, q, v, a, u: np.concatenate(
        [x.ravel() for x in m._ck.dynamics_terms(q, v)])),
]


@pytest.mark.parametrize("kind", ["reduced", "full"])
def test_fallback_to_numba_gives_the_same_results(monkeypatch: pytest.MonkeyPatch, kind: str) -> None:
    body = _bodies(kind)[0]
    with_c = _model(kind, body)
    monkeypatch.setattr(planar, "_ckernels", None)
    without = _model(kind, body)
    assert isinstance(without._ck, planar._NumbaKernels)
    rng = np.random.default_rng(11)
    for _ in range(50):
        q, v, a = random_state(rng, with_c.nq)
        u = rng.uniform(-50.0, 50.0, with_c.nu)
        for name, call in HOT:
            assert _rel(call(without, q, v, a, u), call(with_c, q, v, a, u)) <= RTOL, name
        if kind == "full":
            assert _rel(without.forward_dynamics(q, v, a), with_c.forward_dynamics(q, v, a)) <= RTOL
    with pytest.raises(ValueError, match="entries"):
        without.mass_matrix(np.zeros(without.nq + 1))
    copy = pickle.loads(pickle.dumps(without))
    assert isinstance(copy._ck, planar._NumbaKernels)
    np.testing.assert_array_equal(copy.mass_matrix(q), without.mass_matrix(q))
    if kind == "reduced":
        paper = sg.ReducedModel.from_paper_parameters(with_c.paper_parameters())
        assert isinstance(paper._ck, planar._NumbaKernels)
        np.testing.assert_array_equal(paper.inverse_dynamics(q, v, a), without.inverse_dynamics(q, v, a))


def test_missing_or_stale_extension_is_detected(monkeypatch: pytest.MonkeyPatch) -> None:
    module, problem = planar._load_ckernels()
    assert module is not None and problem is None
    monkeypatch.setattr(planar, "_reduced_kernels", SimpleNamespace(SOURCE_HASH="0" * 64))
    module, problem = planar._load_ckernels()
    assert module is None and problem is not None and "stale" in problem
    monkeypatch.undo()
    monkeypatch.setitem(sys.modules, EXTENSION, None)  # import of it raises ImportError
    module, problem = planar._load_ckernels()
    assert module is None and problem is not None and "cannot be imported" in problem


def test_import_without_the_extension_warns_once_and_falls_back() -> None:
    code = textwrap.dedent(f"""
        import sys, warnings
        sys.modules[{EXTENSION!r}] = None  # as if it had not been built
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            import numpy as np
            import sagittal as sg
            from sagittal.model import planar
            model = sg.ReducedModel(sg.presets.winter_subject())
            tau = model.inverse_dynamics([0.1] * 5, [0.2] * 5, [0.3] * 5)
        ours = [w for w in caught if "C dynamics extension" in str(w.message)]
        assert len(ours) == 1, [str(w.message) for w in caught]
        assert issubclass(ours[0].category, RuntimeWarning)
        assert "cannot be imported" in str(ours[0].message)
        assert planar._ckernels is None and type(model._ck).__name__ == "_NumbaKernels"
        assert tau.shape == (5,) and np.all(np.isfinite(tau))
        print("fallback ok")
    """)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                            check=False)
    assert result.returncode == 0, result.stderr
    assert "fallback ok" in result.stdout
