"""The exemplary's C kernel (``verify.exemplary.native``) against numpy's path: the same bits.

SO(3) and S³ Exp in float64 and float32, at every instruction-set level this CPU runs
(AVX-512, AVX2, the compiler's default): on the accuracy tests' inputs across regimes, on the
points where the path's choices change (θ = 0, subnormal, multiples of π/2, the reduction's
limit LARGE, ∞, NaN, beyond LARGE where numpy's path takes over), on random batches and on
Hypothesis tangents, ``native.exp`` fills every row numpy's path computes with the same bits
and ``exp`` (the kernel with numpy's path at the rows it leaves) equals ``exp_numpy``
everywhere, NaNs included. A kernel whose loops differed by one rounding anywhere would fail
the comparison on the random batch alone; bad buffers are refused by name.

``make test`` builds the kernel (``make native``); under CI a missing kernel fails here rather
than leaving the comparison unrun.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from exemplary_cases import inputs_for
from hypothesis import given, settings
from hypothesis import strategies as st

from verify.exemplary import _trig, native, s3, so3

if not native.available():
    if os.environ.get("CI") and os.environ.get("LIEVERIFY_NATIVE", "1") != "0":
        pytest.fail("the exemplary's C kernel is not built (make native)", pytrace=False)
    pytest.skip("the exemplary's C kernel is not built (make native) or is turned off",
                allow_module_level=True)

MODULES = {"SO3": so3, "S3": s3}
BITS = {np.dtype(np.float64): np.uint64, np.dtype(np.float32): np.uint32}
CASES = [(g, d, lv) for g in MODULES for d in ("float64", "float32") for lv in native.levels()]
IDS = [f"{g}-{d}-{lv}" for g, d, lv in CASES]


def _edges(dtype: str) -> np.ndarray:
    large = _trig.LARGE
    thetas = [0.0, 5e-324, 1e-310, 1e-160, 1e-40, 1e-8, np.pi / 4, np.pi / 2, np.pi,
              np.nextafter(np.pi, 4), 3 * np.pi / 2, 2 * np.pi, 1e3 * np.pi,
              np.nextafter(large, 0), large, np.nextafter(large, np.inf), 3e6, 1e12, 1e300,
              np.inf, np.nan]
    u = np.array([0.48, -0.6, 0.64])
    rows = [t * u for t in thetas] + [[t, 0.0, 0.0] for t in thetas] + [[0.0, 0.0, -t]
                                                                       for t in thetas]
    with np.errstate(all="ignore"):
        return np.array(rows).astype(dtype)


def _random(dtype: str, n: int = 20_001) -> np.ndarray:
    rng = np.random.default_rng(11)
    axis = rng.normal(size=(n, 3))
    theta = np.concatenate([rng.uniform(0, 7, n // 2), 10 ** rng.uniform(-30, 8, n - n // 2)])
    return (axis * theta[:, None]).astype(dtype)


def _batches(group: str, dtype: str) -> list[np.ndarray]:
    (phi,), _ = inputs_for(group, "exp", dtype, np.random.default_rng(0))
    return [np.asarray(phi), _edges(dtype), _random(dtype)]


def _kernel_rows(phi: np.ndarray) -> np.ndarray:
    """The rows the kernel fills: θ = fl(‖φ‖) below LARGE (norm3_split's θ, as both paths)."""
    from verify.exemplary import _rotation as rot

    with np.errstate(all="ignore"):
        theta = rot.norm3_split(phi)[0]
    return _trig.small(theta)


@pytest.mark.parametrize("group,dtype,level", CASES, ids=IDS)
def test_kernel_gives_numpys_bits(group, dtype, level):
    module = MODULES[group]
    bits = BITS[np.dtype(dtype)]
    for phi in _batches(group, dtype):
        with np.errstate(all="ignore"):
            want = module.exp_numpy(phi)
            got, left = native.exp(group, phi, level)
        rows = _kernel_rows(phi)
        assert left == int(np.count_nonzero(~rows))
        assert got.dtype == want.dtype and got.shape == want.shape
        differ = np.flatnonzero(np.any(got[rows].view(bits) != want[rows].view(bits), axis=1))
        assert differ.size == 0, (f"{group} {dtype} at {level}: {differ.size} rows differ, "
                                  f"first φ = {phi[rows][differ[0]].tolist()}")


@pytest.mark.parametrize("group", MODULES)
@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_exp_fills_what_the_kernel_leaves(group, dtype):
    module = MODULES[group]
    bits = BITS[np.dtype(dtype)]
    phi = _edges(dtype)
    with np.errstate(all="ignore"):
        got, want = module.exp(phi), module.exp_numpy(phi)
    assert np.array_equal(got.view(bits), want.view(bits))
    assert np.isnan(got[np.isnan(phi).any(axis=1)]).all()


@settings(max_examples=200, deadline=None)
@given(phi=st.tuples(*[st.floats(allow_nan=False, allow_infinity=False, width=64)] * 3),
       dtype=st.sampled_from(["float64", "float32"]), group=st.sampled_from(sorted(MODULES)))
def test_any_tangent(phi, dtype, group):
    with np.errstate(all="ignore"):
        v = np.array([phi]).astype(dtype)
        got, want = MODULES[group].exp(v), MODULES[group].exp_numpy(v)
    bits = BITS[np.dtype(dtype)]
    assert np.array_equal(got.view(bits), want.view(bits)), v


def test_a_strided_batch_is_copied_not_misread():
    phi = _random("float64", 1001)
    wide = np.zeros((phi.shape[0], 6))
    wide[:, ::2] = phi
    got = so3.exp(wide[:, ::2])
    assert np.array_equal(got.view(np.uint64), so3.exp_numpy(phi).view(np.uint64))


def test_bad_buffers_are_refused_by_name():
    module = native._load()
    level = native.levels()[-1]
    phi = np.zeros((4, 3))
    with pytest.raises(TypeError, match="float64 or both float32"):
        module.exp("SO3", phi, np.zeros((4, 9), np.float32), level)
    with pytest.raises(ValueError, match=r"not \(n, 3\) and \(n, 9\)"):
        module.exp("SO3", phi, np.zeros((4, 4)), level)
    with pytest.raises(ValueError, match="group SE3 is not SO3 or S3"):
        module.exp("SE3", phi, np.zeros((4, 9)), level)
    with pytest.raises(ValueError, match="level x86-64-v9 is not one this CPU runs"):
        module.exp("SO3", phi, np.zeros((4, 9)), "x86-64-v9")
    assert native.exp("SO3", np.zeros((4, 3), np.int64)) is None
    assert native.exp("SO3", np.zeros((4, 2))) is None


def test_the_level_follows_the_dispatch_level(monkeypatch):
    from verify import dispatch

    here = native.levels()
    assert here[-1] == "default"
    monkeypatch.delenv("NPY_DISABLE_CPU_FEATURES", raising=False)
    assert native.level() == here[0]
    for level in dispatch.lower_levels():
        monkeypatch.setenv("NPY_DISABLE_CPU_FEATURES", " ".join(dispatch.DISABLE[level]))
        want = level if level in here else "default"
        assert native.level() == want, level


def test_turned_off(monkeypatch):
    monkeypatch.setenv("LIEVERIFY_NATIVE", "0")
    assert native.exp("SO3", np.zeros((2, 3))) is None
    assert np.array_equal(so3.exp(np.zeros((2, 3))), so3.exp_numpy(np.zeros((2, 3))))
