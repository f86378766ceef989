"""Public Hypothesis strategies: rotation vectors, tangents and elements per group and regime.

Library authors can use these in their own tests::

    from hypothesis import given
    from verify import strategies as lst

    @given(lst.rotation_vectors(regime="near_pi"))
    def test_log_exp_round_trip(phi): ...

Every strategy is built from Hypothesis primitives (floats, integers, sampled_from), so
failing examples shrink: angles toward the simplest value of their band, float-ordinal offsets
around π toward 0 ulps, axes toward coordinate axes. Values are numpy arrays of the requested
dtype; the regime names and bands are those of ``verify.sampling.regimes`` (the same data the
harness samples from), and a drawn value always lies in the band it was asked for.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from reference import ops
from reference.conventions import NOTE, Convention
from verify.sampling import regimes as rg

__all__ = [
    "angles",
    "axes",
    "rotation_vectors",
    "translations",
    "lambdas",
    "tangents",
    "elements",
    "ANGLE_REGIMES",
]

ANGLE_REGIMES = tuple(r.name for r in rg.ANGLE_REGIMES)
_TRANSLATION = tuple(r.name for r in rg.TRANSLATION_REGIMES)
_LAMBDA = tuple(r.name for r in rg.LAMBDA_REGIMES)
_DTYPES = ("float64", "float32")
_ORDINALS = 64  # how far (in ulps) the ordinal strategies walk from π and 2π


def _check(name: str, value, allowed) -> None:
    if value is not None and value not in allowed:
        raise InvalidArgument(f"{name}={value!r}; expected one of {', '.join(map(str, allowed))}")


def _walk(center: float, k: int, dtype: str) -> float:
    dt = np.dtype(dtype)
    x = dt.type(center)
    toward = dt.type(np.inf if k > 0 else 0)
    for _ in range(abs(k)):
        x = np.nextafter(x, toward)
    return float(x)


def _band(name: str, dtype: str) -> st.SearchStrategy[float]:
    fi = np.finfo(np.dtype(dtype))
    width = 64 if dtype == "float64" else 32
    nu, sub = float(fi.smallest_normal), float(fi.smallest_subnormal)

    def inward(x, up):
        y = np.dtype(dtype).type(x)
        if (float(y) < x) if up else (float(y) > x):
            y = np.nextafter(y, np.dtype(dtype).type(np.inf if up else -np.inf))
        return float(y)

    def fl(lo, hi, **kw):  # bounds rounded inward to the dtype, as Hypothesis requires
        return st.floats(inward(lo, True), inward(hi, False), width=width, allow_nan=False,
                         allow_infinity=False, **kw)

    if name == "zero":
        return st.just(0.0)
    if name == "subnormal":
        return fl(sub, nu, exclude_max=True)
    if name == "tiny":
        return fl(nu, rg.TINY)
    if name == "small":
        return fl(rg.TINY, rg.SMALL, exclude_min=True)
    if name == "medium":
        return fl(rg.SMALL, rg.PI - rg.BAND, exclude_min=True, exclude_max=True)
    if name in ("near_pi", "near_2pi"):
        c = rg.PI if name == "near_pi" else rg.TWO_PI
        by_ordinal = st.integers(-_ORDINALS, _ORDINALS).map(lambda k: _walk(c, k, dtype))
        return st.one_of(by_ordinal, fl(c - rg.BAND, c + rg.BAND))
    if name == "beyond_pi":
        return st.one_of(fl(rg.PI + rg.BAND, rg.TWO_PI - rg.BAND, exclude_min=True),
                         fl(rg.TWO_PI + rg.BAND, 2 * rg.TWO_PI, exclude_min=True))
    raise InvalidArgument(f"regime={name!r}; expected one of {', '.join(ANGLE_REGIMES)}")


def angles(*, regime: str | None = None, dtype: str = "float64") -> st.SearchStrategy[float]:
    """θ ≥ 0 in the band of ``regime`` (any angle regime when None), a value of ``dtype``."""
    _check("regime", regime, ANGLE_REGIMES)
    _check("dtype", dtype, _DTYPES)
    if regime is None:
        return st.one_of(*(_band(r, dtype) for r in ANGLE_REGIMES))
    return _band(regime, dtype)


_COORD = [np.eye(3)[i] * s for i in range(3) for s in (1.0, -1.0)]


@st.composite
def axes(draw) -> np.ndarray:
    """A unit 3-vector (float64): a coordinate axis, a near-coordinate axis, or a general one."""
    kind = draw(st.sampled_from(["coordinate", "near", "general"]))
    if kind == "coordinate":
        return draw(st.sampled_from(_COORD)).copy()
    if kind == "near":
        base = draw(st.sampled_from(_COORD))
        tilt = draw(st.tuples(*[st.floats(-1e-6, 1e-6)] * 3))
        v = base + np.array(tilt)
    else:
        v = np.array(draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3)))
    n = math.sqrt(float(v @ v))
    if n < 1e-3:
        return _COORD[0].copy()
    return v / n


def _theta(v: np.ndarray) -> float:
    return math.hypot(*np.asarray(v, np.float64).tolist())  # no underflow for subnormal φ


@st.composite
def rotation_vectors(draw, *, regime: str | None = None, dtype: str = "float64") -> np.ndarray:
    """φ = θ·u as a (3,) array of ``dtype`` whose norm lies in the band of ``regime``.

    Angles drawn by float ordinal (π ± k ulps) go on a coordinate axis so that ‖φ‖ is exactly
    that float; otherwise the axis is drawn and the product rounded, then checked against the
    band (Hypothesis retries the rare rounding that leaves it).
    """
    _check("regime", regime, ANGLE_REGIMES)
    _check("dtype", dtype, _DTYPES)
    name = regime or draw(st.sampled_from(ANGLE_REGIMES))
    theta = draw(_band(name, dtype))
    u = draw(axes())
    if name in ("near_pi", "near_2pi", "zero", "subnormal") or draw(st.booleans()):
        u = _COORD[int(np.argmax(np.abs(u))) * 2 + (0 if u[np.argmax(np.abs(u))] > 0 else 1)]
    phi = (theta * u).astype(dtype)
    band = rg.regime(name)
    assume(bool(band.contains(np.array([_theta(phi)]), dtype)[0]))
    return phi


@st.composite
def translations(draw, *, regime: str | None = None, dtype: str = "float64") -> np.ndarray:
    """ρ as a (3,) array whose norm lies in a translation band (t_zero … t_large)."""
    _check("regime", regime, _TRANSLATION)
    name = regime or draw(st.sampled_from(_TRANSLATION))
    if name == "t_zero":
        return np.zeros(3, dtype)
    lo, hi = {"t_small": (1e-6, 1e-2), "t_unit": (1e-2, 1e2), "t_large": (1e2, 1e6)}[name]
    scale = draw(st.floats(lo, hi, exclude_max=name != "t_large"))
    v = (scale * draw(axes())).astype(dtype)
    assume(bool(rg.regime(name).contains(np.array([_theta(v)]), dtype)[0]))
    return v


@st.composite
def lambdas(draw, *, regime: str | None = None, dtype: str = "float64") -> float:
    """Sim(3)'s λ = log s, signed, with |λ| in a λ band (lam_zero … lam_large)."""
    _check("regime", regime, _LAMBDA)
    name = regime or draw(st.sampled_from(_LAMBDA))
    if name == "lam_zero":
        return 0.0
    lo, hi = {"lam_tiny": (1e-20, rg.LAMBDA_TINY), "lam_moderate": (rg.LAMBDA_TINY, 2.0),
              "lam_large": (2.0, rg.LAMBDA_LARGE)}[name]
    mag = draw(st.floats(lo, hi, exclude_min=name != "lam_tiny"))
    return float(np.dtype(dtype).type(mag * draw(st.sampled_from([1.0, -1.0]))))


def tangents(group: str, *, regime: str | None = None, translation: str | None = None,
             lam: str | None = None, dtype: str = "float64",
             convention: Convention = NOTE) -> st.SearchStrategy[np.ndarray]:
    """A tangent vector of ``group`` in ``convention``'s order, rotation part in ``regime``."""
    if group not in ops.GROUPS:
        raise InvalidArgument(f"group={group!r}; expected one of {', '.join(ops.GROUPS)}")
    _check("dtype", dtype, _DTYPES)
    _check("regime", regime, ANGLE_REGIMES)
    _check("translation", translation, _TRANSLATION)
    _check("lam", lam, _LAMBDA)
    return _tangents(group, regime, translation, lam, dtype, convention)


@st.composite
def _tangents(draw, group, regime, translation, lam, dtype, convention) -> np.ndarray:
    if group in ("SO2", "SE2"):
        theta = draw(angles(regime=regime, dtype=dtype)) * draw(st.sampled_from([1.0, -1.0]))
        rot = np.array([theta], dtype)
    else:
        rot = draw(rotation_vectors(regime=regime, dtype=dtype))
    if group in ("SO2", "SO3", "S3"):
        return rot
    rho = draw(translations(regime=translation, dtype=dtype))
    if group == "SE2":
        rho = rho[:2]
    parts = [rot, rho] if convention.tangent_order == "phi_rho" else [rho, rot]
    if group == "Sim3":
        parts.append(np.array([draw(lambdas(regime=lam, dtype=dtype))], dtype))
    return np.concatenate(parts).astype(dtype)


def elements(group: str, *, regime: str | None = None, translation: str | None = None,
             lam: str | None = None, dtype: str = "float64",
             convention: Convention = NOTE) -> st.SearchStrategy[np.ndarray]:
    """A group element: the correctly rounded reference Exp of a drawn tangent, flattened as in
    ``reference.ops`` (so it is as close to the group as ``dtype`` allows)."""
    tangent = tangents(group, regime=regime, translation=translation, lam=lam, dtype=dtype,
                       convention=convention)
    return _elements(group, tangent, dtype, convention)


@st.composite
def _elements(draw, group, tangent, dtype, convention) -> np.ndarray:
    from reference.precise import evaluate  # the certified reference, imported when needed

    tau = draw(tangent)
    truth = evaluate(group, "exp", [tau[None, :]], convention, dtype=dtype)
    return truth.rounded[0].astype(dtype)
