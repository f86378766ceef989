"""At θ = 0 exactly: finite, exact identities (no 0/0 anywhere)."""

from __future__ import annotations

import numpy as np
import pytest

from verify.exemplary import target

DTYPES = ("float64", "float32")


def eye(k, dtype):
    return np.eye(k, dtype=dtype).reshape(1, -1)


IDENTITY_ELEMENT = {"SO3": eye(3, "float64"), "S3": np.array([[1.0, 0, 0, 0]]),
                    "SE3": eye(4, "float64"), "SO2": eye(2, "float64"), "SE2": eye(3, "float64")}
DOF = {"SO3": 3, "S3": 3, "SE3": 6, "SO2": 1, "SE2": 3}
GROUPS = list(DOF)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("group", GROUPS)
def test_exp_and_jacobians_at_zero(group, dtype):
    zero = np.zeros((2, DOF[group]), dtype)
    e = IDENTITY_ELEMENT[group].astype(dtype)
    assert np.array_equal(target.run(group, "exp", [zero], dtype), np.repeat(e, 2, axis=0))
    identity = eye(DOF[group], dtype)
    for op in ("jl", "jr", "jl_inv", "jr_inv"):
        out = target.run(group, op, [zero], dtype)
        assert out.dtype == np.dtype(dtype)
        assert np.array_equal(out, np.repeat(identity, 2, axis=0)), (op, out)
    if group == "SE3":
        for op in ("V", "V_inv"):
            assert np.array_equal(target.run(group, op, [zero], dtype), eye(3, dtype)[[0, 0]])


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("group", GROUPS)
def test_log_at_identity(group, dtype):
    e = IDENTITY_ELEMENT[group].astype(dtype)
    out = target.run(group, "log", [e], dtype)
    assert out.dtype == np.dtype(dtype)
    assert np.array_equal(out, np.zeros((1, DOF[group]), dtype))
    assert not np.signbit(out).any() or np.array_equal(out, 0 * out)


@pytest.mark.parametrize("dtype", DTYPES)
def test_quaternion_conversions_at_identity(dtype):
    r = eye(3, dtype)
    q = target.run("SO3", "to_quaternion", [r], dtype)
    assert np.array_equal(q, np.array([[1, 0, 0, 0]], dtype))
    assert np.array_equal(target.run("SO3", "from_quaternion", [q], dtype), r)
    # the other representative of the identity rotation, and w ≥ 0 on the way back
    assert np.array_equal(target.run("S3", "log", [-q], dtype), np.zeros((1, 3), dtype))


@pytest.mark.parametrize("dtype", DTYPES)
def test_subnormal_rotation_vector_survives_log(dtype):
    """‖w‖ by hypot: a subnormal rotation angle is not flushed to zero."""
    tiny = np.finfo(dtype).tiny / 16
    phi = np.array([[tiny, 0, 0]], dtype)
    r = target.run("SO3", "exp", [phi], dtype)
    assert np.array_equal(target.run("SO3", "log", [r], dtype), phi)
